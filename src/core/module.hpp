// riverblock — the interface through which a physics module plugs into the explicit driver.
//
// The driver (core/driver.hpp) runs one fixed sequence of phases per step; every module
// (Euler water, Lagrangian solids, coupling) contributes to each phase through this interface.
// Per step n → n+1, central difference (DESIGN.md §2.2):
//   1. stable_step()     each module proposes a bound {dt, who, where}; the driver takes
//                        dt(n+1) = min(f · min bound, growth · dt(n), dt_max, t_end − t)
//   2. compute_forces()  forces / accelerations a(n) at the state x(n)   (physics modules first,
//                        coupling modules after them, in the order they were added)
//   3. advance()         v(n+½) = v(n−½) + dt_mid a(n), dt_mid = ½(dt(n) + dt(n+1));
//                        x(n+1) = x(n) + dt(n+1) v(n+½)   (Euler: its Lagrange + remap step)
//   4. check_health()    NaN/Inf, negative density, inverted element → a HealthFault
//   5. energy(), history(), write_fields()  at the output intervals
// Checkpoints (docs/checkpoint.md): save_state() at the end of a step, after its outputs;
// load_state() on restart, into a module constructed from the same case (its initial state is
// then overwritten). Together they must carry everything the next steps read — a restarted run
// continues bitwise like an uninterrupted one on the same rank count.
// Hot loops live in the modules' kernels; this interface is called once per module per phase.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "core/error.hpp"
#include "core/state_io.hpp"
#include "core/types.hpp"

namespace rb {

class Ledger;
class HistoryRow;
class FieldSink;
struct CaseConfig;

/// A stable-step bound and what set it: e.g. {3.1e-4, "lagrange.gershgorin", "node 1234 (x, y, z)"}.
struct StableStep {
  double dt = std::numeric_limits<double>::infinity();  ///< s
  std::string who;
  std::string where;
};

/// A numerical blow-up found by a module on this rank.
struct HealthFault {
  std::string quantity;  ///< e.g. "density", "NaN in velocity", "inverted element (det J <= 0)"
  std::string where;     ///< e.g. "cell 1234 (i=3, j=4, k=5)"
  Vec3 position{};       ///< m
  double value = 0;
};

/// What the driver tells the modules about the step being taken.
struct StepContext {
  long step = 0;       ///< number of completed steps
  double t = 0;        ///< s, time of the current state x(n)
  double dt_prev = 0;  ///< s, dt(n)  (0 before the first step)
  double dt = 0;       ///< s, dt(n+1)
  double dt_mid() const { return 0.5 * (dt_prev + dt); }
};

class Module {
 public:
  virtual ~Module() = default;
  virtual std::string name() const = 0;
  /// False for a module that only sets up and writes a state (nothing in it evolves in time).
  virtual bool has_dynamics() const = 0;

  virtual StableStep stable_step() const { return {}; }
  virtual void compute_forces(const StepContext&) {}
  virtual void advance(const StepContext&) {}
  /// Local (this rank's) fault, if any; the driver reduces over ranks and stops the run.
  virtual std::optional<HealthFault> check_health() const { return std::nullopt; }

  /// Local contributions; the driver sums them over ranks.
  virtual void energy(Ledger&) const {}
  virtual void history(HistoryRow&) const {}
  virtual void write_fields(FieldSink&) const {}

  /// Checkpoint hook (collective; see core/state_io.hpp). A module that evolves state must
  /// implement both; the defaults refuse, so a run with such a module cannot checkpoint rather
  /// than restart into a wrong state.
  virtual void save_state(StateWriter&) const { throw Error(name() + ": no checkpoint support"); }
  virtual void load_state(StateReader&) { throw Error(name() + ": no checkpoint support"); }
};

}  // namespace rb
