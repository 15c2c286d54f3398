// riverblock — water–structure coupling: penalty contact between the Euler water and the
// Lagrangian blocks (DESIGN.md §2.4, docs/coupling.md).
//
// Coupling points sit on every exterior element face of every block, n_p × n_p per face with
// n_p = max(2, ⌈s L / h⌉) (s = points_per_cell ≥ 2 per Euler cell width h, L the face's longer
// reference edge), at the centres of an n_p × n_p split of the face's (ξ, η) square. Per step, at
// the state x(n) (module phase compute_forces, after the solids reset their forces):
//   x_p = Σ N_a x_a,  v_p = Σ N_a v_a(n−½),  n_p dA = x,ξ × x,η dξ dη (outward normal, area A_p)
//   u_p,d = Σ_f w_f u_f / Σ_f w_f      for each axis d: trilinear weights w_f over the 8 staggered
//                                      faces of that axis around x_p, restricted to faces that carry
//                                      water (M_f > M_c) and can take a force (not walls, not closed)
//   ḋ_p = (v_p − u_p)·n_p             rate at which the solid advances into the water
//   d_p ← max(0, d_p + Δt(n) ḋ_p)     penetration, accumulated while water is present (else 0)
//   F_p = (k_p d_p (1 + (d_p/d_h)²) + c_p ḋ_p) n_p, only pushing (F_p·n_p ≥ 0); optionally (FsiOptions::leak_control,
//                                      off) plus the leak pressure f K max(0, W − (θ − φ) V)/V times A_p
// The blocks' volume fraction φ_c of every cell is written to the water each step: the Euler kernels
// treat it as a further material (euler/remap.hpp), so no force keeps the water out of the blocks.
//   k_p = f K A_p² / h³ (K = ρ0 c0² the water's bulk modulus), c_p = 2 ζ √(k_p ρ0 A_p h)
// The water receives F_p on the faces of its stencil with the same normalised weights (per axis:
// F_p,d w_f / Σ w), the block −F_p on its face nodes with the weights N_a: the forces are equal and
// opposite, so the momentum of water + blocks is conserved. The water's impulse is F_p Δt_mid (the
// solids' central-difference impulse), applied in its acceleration phase of the step.
// Stable step: the springs add (with their tangent stiffness k_p (1 + 3 (d_p/d_h)²)) 2 k_p N_a to the nodes' Gershgorin sums (the solids' bound) and
// 2 k_p w_f |n_d| Σ_d' |n_d'| to their faces'; this module proposes 2 √(M_f / g_f) (√(1+ζ²) − ζ).
// Ledger: the penalty energy Σ k_p (d_p²/2 + d_p⁴/(4 d_h²)) (stored) and the damping dissipation Σ c_p ḋ_p² Δt.
//
// Parallel: all blocks are on rank 0; rank 0 broadcasts the point geometry, the rank that owns the
// cell holding a point computes its penetration and force, an allreduce gives every rank every
// point's force, and each rank applies to its own faces the share of every point near them (the
// weights use the ghost copies of the fields, the same values on every rank).
//
// References: N. Aquelet, M. Souli, L. Olovsson, "Euler–Lagrange coupling with damping effects",
// CMAME 195 (2006); LS-DYNA theory manual, *CONSTRAINED_LAGRANGE_IN_SOLID.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "core/case.hpp"
#include "core/module.hpp"

namespace rb::euler {
class WaterGrid;
}
namespace rb::lagrange {
class Solids;
}

namespace rb::coupling {

struct FsiOptions {
  double penalty_factor = 0.1;   ///< f in k_p = f K A_p² / h³
  double damping_ratio = 0.5;    ///< ζ, of the critical damping of the point's spring with ρ0 A_p h of water
  double points_per_cell = 2;    ///< coupling points per Euler cell width on every face (≥ 2)
  /// d_h / h: the spring hardens with its penetration, F = k_p d (1 + (d/d_h)²) (stored energy
  /// k_p (d²/2 + d⁴/(4 d_h²)), tangent stiffness k_p (1 + 3 (d/d_h)²) in the stable step); 0: linear.
  /// A linear spring let the squeeze jets between a block and the submerged slope of the river case
  /// (10⁸ Pa, 250 m/s) push a point 2 m = h deep in 0.05 s (docs/coupling.md "Session 8").
  double hardening_depth = 0.25;
  double mass_fraction = 2e-2;   ///< M_c = this × ρ0 h³: lighter faces are not coupled (traces that leaked
                                 ///< into a block were flung at 10³ m/s with 1e-3: docs/coupling.md)
  double volume_samples_per_cell = 4;  ///< block volume samples per Euler cell width, per axis (φ, leak)
  double wet_fraction = 0.5;     ///< a point is in contact where the water fills this much of the cell outside it (LS-DYNA FRCMIN)
  /// The water beyond a cell's open volume pushes its points: p = f K excess / V (session 5). Off
  /// by default since session 6: the blocks' φ is a further material of the Euler cells (the water's
  /// open volume is (θ − φ) V in the Lagrange phase and the remap, euler/remap.hpp), which holds the
  /// leak to 0.00 % of a fixed block's volume without a force; this control's work was −4e8 J
  /// against a released 4e7 J in the block-into-pool case (docs/coupling.md). Its ledger term
  /// W_fsi_leak is booked when it is on.
  bool leak_control = false;
};

FsiOptions fsi_options(const CouplingConfig* cfg);

class FsiCoupling final : public Module {
 public:
  /// Builds the coupling points of every block of `solids` and removes the blocks' volume from
  /// the initial water of `water` (the water in a cell less the volume of the block samples that
  /// lie in both). Collective.
  FsiCoupling(MPI_Comm comm, std::shared_ptr<euler::WaterGrid> water, std::shared_ptr<lagrange::Solids> solids,
              const FsiOptions& options = {});
  ~FsiCoupling() override;

  std::string name() const override { return "fsi"; }
  bool has_dynamics() const override { return true; }
  StableStep stable_step() const override;
  void compute_forces(const StepContext& s) override;
  /// Books the work of this step's coupling forces on the water (exact) and the first half of
  /// their work on the solids; runs after the water and the solids have advanced.
  void advance(const StepContext& s) override;
  /// NaN/Inf in a coupling point's penetration, or a penetration deeper than one Euler cell (the
  /// water has passed through the block's face): the point, its block face nodes and position.
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  /// Columns: fsi_force_{x,y,z}_N (the water's force on the blocks), fsi_points_wet (points in
  /// contact), fsi_penetration_max_m, fsi_leak_m3 (water inside the blocks, see leak_volume()),
  /// fsi_work_on_solids_J (cumulative work of the coupling forces on the solids, Σ −F(n)·½ (v(n−½) +
  /// v(n+½)) Δt_mid over the points) and fsi_work_on_water_J (Σ F_w·u_b Δt over the water's faces, u_b
  /// their time-centred velocity: the work the coupling did on the water). D_fsi_damping is
  /// −(both works) − E_fsi_penalty.
  void history(HistoryRow& row) const override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;

  std::size_t points() const { return n_points_; }
  /// Force of the water on the blocks at the last evaluation [N] (the same on every rank).
  Vec3 force_on_solids() const { return force_; }
  /// Water volume inside the blocks [m³] (every rank): Σ_c max(0, W_c − (θ_c V − V_s,c)) over the
  /// cells holding block volume V_s,c (sampled, as the initial exclusion). Collective.
  double leak_volume() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
  std::size_t n_points_ = 0;
  Vec3 force_{};
};

}  // namespace rb::coupling
