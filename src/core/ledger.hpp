// riverblock — the energy ledger (DESIGN.md §2.1, §4).
//
// Every module adds its terms each time the ledger is taken:
//   stored      energies of the current state: kinetic, potential, elastic strain, water internal
//               energy, penalty (contact spring) energy;
//   dissipated  cumulative energy lost since t = 0: remap, friction, cohesive damage, hourglass,
//               bulk viscosity, damping;
//   work        cumulative work done on the system by external agents since t = 0 (prescribed
//               motions, inflow).
// Conservation of energy says  E_total(t) = Σ stored + Σ dissipated − Σ work  is constant;
// the balance error is |E_total(t) − E_total(0)| and is reported relative to a scale
// (the largest stored or dissipated term seen so far), as explicit codes (Abaqus ETOTAL) do.
#pragma once

#include <string>
#include <vector>

namespace rb {

class Ledger {
 public:
  enum class Role { Stored, Dissipated, Work };
  struct Term {
    std::string name;  ///< column name, e.g. "Ek_blocks"
    Role role;
    double value;  ///< J
  };

  /// Add `value_J` to the term `name` (created at first use; the same name adds up).
  void add(const std::string& name, Role role, double value_J);
  void clear_values();
  const std::vector<Term>& terms() const { return terms_; }
  std::vector<Term>& terms() { return terms_; }

  double total() const;
  /// Record the current total as E_total(0).
  void set_reference() { reference_total_ = total(); has_reference_ = true; }
  double balance_error() const { return has_reference_ ? total() - reference_total_ : 0.0; }
  /// Scale for the relative error: the largest |term| seen (or the reference total).
  double scale() const;

  /// What the ledger carries from step to step (checkpoints): E_total(0) and the scale so far.
  struct Memory {
    double reference_total = 0, scale = 0;
    bool has_reference = false;
  };
  Memory memory() const { return {reference_total_, scale_, has_reference_}; }
  void restore(const Memory& m) {
    reference_total_ = m.reference_total, scale_ = m.scale, has_reference_ = m.has_reference;
  }

 private:
  std::vector<Term> terms_;
  double reference_total_ = 0;
  bool has_reference_ = false;
  mutable double scale_ = 0;
};

}  // namespace rb
