// riverblock — the Euler grid and the initial water (DESIGN.md §2.1, "volume fraction tool").
//
// The fixed Cartesian grid of cubic cells (side h) is a PETSc DMDA decomposed over the ranks;
// each rank holds the fields of its owned box as structure-of-arrays (x fastest):
//   alpha  water volume fraction [-], α ∈ [0, 1]
//   rho    water density [kg/m^3] (of the water in the cell, not α-weighted)
//   p      pressure [Pa];  ux, uy, uz  velocity [m/s]
// Initial placement: α from samples³ sub-cell points tested against the union of the case's
// water primitives (box, half-space z < level). The water starts hydrostatic: p = ρ0 |g| d with
// d the depth below the top of the primitive that holds the cell centre, and ρ from the EOS so
// that p(ρ, e = 0) = p.
//
// This version sets up the water and writes it; the Lagrange-plus-remap solver that moves it is
// the Euler issue's work, so has_dynamics() is false and nothing here pretends to evolve.
#pragma once

#include <mpi.h>

#include <vector>

#include "core/case.hpp"
#include "core/module.hpp"

typedef struct _p_DM* DM;  // PETSc's DM handle, without PETSc's headers

namespace rb::euler {

class WaterGrid final : public Module {
 public:
  WaterGrid(MPI_Comm comm, const EulerConfig& cfg, const Vec3& gravity);
  ~WaterGrid() override;
  WaterGrid(const WaterGrid&) = delete;
  WaterGrid& operator=(const WaterGrid&) = delete;

  std::string name() const override { return "euler"; }
  bool has_dynamics() const override { return false; }
  StableStep stable_step() const override;
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  void history(HistoryRow& row) const override;
  void write_fields(FieldSink& sink) const override;

  /// This rank's owned cells [begin, end) per axis.
  const Int3& begin() const { return begin_; }
  const Int3& end() const { return end_; }
  std::size_t local_cells() const { return alpha_.size(); }
  /// Water mass on this rank, kg: Σ α ρ h³.
  double local_mass() const;
  const std::vector<double>& alpha() const { return alpha_; }
  const std::vector<double>& rho() const { return rho_; }
  const std::vector<double>& pressure() const { return p_; }

  /// Bytes of field storage per cell (for the memory estimate of `riverblock check`).
  static constexpr double bytes_per_cell = 6 * sizeof(double);

 private:
  Vec3 cell_center(long i, long j, long k) const;
  std::size_t local_index(long i, long j, long k) const;

  MPI_Comm comm_;
  EulerConfig cfg_;
  Vec3 gravity_;
  DM da_ = nullptr;
  Int3 begin_{}, end_{};
  std::vector<double> alpha_, rho_, p_, ux_, uy_, uz_;
};

}  // namespace rb::euler
