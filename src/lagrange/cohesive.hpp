// riverblock — structural planes as zero-thickness cohesive damage interfaces (DESIGN.md §2.3;
// theory, tests and measured figures: docs/cohesive.md).
//
// Elements. Every interface face of the mesh (lagrange/block_mesh.hpp: 4 nodes a_i on block A,
// the coincident b_i on block B) is integrated with the nodal (Newton–Cotes) rule: integration
// point i is the node pair (a_i, b_i) with the weight A_i = ∫ N_i dA of the reference face (a
// quarter of a rectangle). A nodal rule couples only the two nodes of a pair: no spurious
// oscillation of the traction across the face, the standard choice for explicit codes.
//
// Local frame, per face at x(n), from the current mid-surface m_i = ½ (x_ai + x_bi):
//   n  = (m2 − m0) × (m3 − m1) / |…|                  (from A to B)
//   e1 = the part of (m1 + m2 − m0 − m3) normal to n, normalised;  e2 = n × e1
// It turns with the face, so a rigid motion leaves the separations unchanged (objective).
// Separation of a pair: Δ = x_b − x_a;  δn = Δ·n, δ1 = Δ·e1, δ2 = Δ·e2, δs = √(δ1² + δ2²).
//
// Law (bilinear, damage D ∈ [0, 1] per integration point, irreversible):
//   tn = K δn (δn < 0: compression, never damaged) or (1 − D) K δn;   t1,2 = (1 − D) K δ1,2
//   initiation  λ = max(⟨δn⟩ / δn0, δs / δs0) ≥ 1,   δn0 = tn0 / K, δs0 = ts0 / K
//               (the resultant shear: a strength independent of the in-plane axes)
//   effective separation δm = √(⟨δn⟩² + δs²);  at the current mode, δm0 = δm / λ (initiation)
//   and δmf = δm0 + δ_d (failure):  D = max(D_old, δmf (δm − δm0) / (δm (δmf − δm0)))
//   (Camanho & Dávila 2002 with a mode-independent softening length δ_d instead of a mixed-mode
//   fracture energy; in a pure mode it is the linear softening from t0 at δ0 to 0 at δ0 + δ_d:
//   G_c = ½ t0 (t0 / K + δ_d).)
//   dissipation of a step, per area: ½ K (a(n−1)·a(n)) (D(n) − D(n−1)), a = (⟨δn⟩, δ1, δ2) — the
//   trapezoidal work of the damaged tractions minus the change of their stored energy, exact
//   for the linear law (docs/cohesive.md).
// Failed points (D = 1) and the hand-over to contact. A failed point carries no tension; in
// compression it keeps tn = K δn and a Coulomb shear t = K (δ − s) with |t| ≤ μ |tn| (return
// mapping on the slip s, slip work dissipated), μ of broken planes (0.2). The block pair stays
// excluded from contact until every point of its interface has failed and either none is in
// compression (the faces have opened: the force handed to contact is zero on both sides — the
// force is continuous) or one has slid by more than release_slide × its face's side (the node
// pairs no longer face each other; contact then starts from its own penalty — a jump, reported
// in docs/cohesive.md). Then the pair is released for good: release_hook(A, B) tells contact.
//
// Stable step: each point adds 2 K A_i to the Gershgorin sums of both nodes (the 3×3 block
// K A_i I couples a_i to b_i: a row sum of K A_i on the diagonal and K A_i off it), as long as
// the pair is not released — the undamaged K, which bounds every state of the law.
//
// Ledger (the solids' convention: the state x(n) of the last compute_forces):
//   Es_cohesive (stored)          Σ A_i [½ (1 − D) K (⟨δn⟩² + δs²) + ½ K ⟨−δn⟩²] (+ ½ K |δ − s|² failed)
//   damage_cohesive (dissipated)  the damage dissipation above, summed through x(n)
//   friction_cohesive (dissip.)   slip work of failed points in compression (+ the friction
//                                 springs released when a failed point opens)
//   handover_cohesive (dissip.)   the springs' energy of a pair released while still compressed
//                                 (slid: contact then starts from its own penalty energy)
//
// Module order: after Solids (it adds into their external forces and Gershgorin sums) and before
// Contact (which reads the releases of the same step and multiplies the sums by its damping
// factor).
//
// References: P. P. Camanho, C. G. Dávila, "Mixed-mode decohesion finite elements for the
// simulation of delamination in composite materials", NASA/TM-2002-211737 (bilinear law, the
// effective separation, D in terms of δm); M. J. van den Bosch, P. J. G. Schreurs, M. G. D. Geers,
// Eng. Fract. Mech. 73 (2006) 1220 (objective local frame from the current mid-surface);
// J. C. J. Schellekens, R. de Borst, Int. J. Numer. Meth. Eng. 36 (1993) 43 (nodal vs Gauss
// integration of interface elements: no spurious traction oscillations with Newton–Cotes).
#pragma once

#include <mpi.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "core/case.hpp"
#include "core/module.hpp"
#include "lagrange/solids.hpp"

namespace rb::lagrange {

/// The law of one set of planes.
struct CohesiveLaw {
  double K_Pa_m = 4e9;         ///< K (normal and shear)
  double tn0_Pa = 0.8e6;       ///< tensile strength
  double ts0_Pa = 0.8e6;       ///< shear strength (of the resultant shear traction)
  double delta_d_m = 1e-6;     ///< further effective separation from initiation to failure
  double friction = 0.2;       ///< μ of failed points in compression (broken planes)
  /// G_c = ½ t0 (t0 / K + δ_d) of pure mode I [J/m²].
  double fracture_energy_mode_I() const { return 0.5 * tn0_Pa * (tn0_Pa / K_Pa_m + delta_d_m); }
  double fracture_energy_mode_II() const { return 0.5 * ts0_Pa * (ts0_Pa / K_Pa_m + delta_d_m); }
};

/// The law of a source rock's planes from its case keys (K = E / 2.5 m when 0), μ from contact.
CohesiveLaw cohesive_law(const SourceRockConfig& rock, const SolidMaterial& material, double friction);

/// Stable-step bound of the case's blocks before the driver's factor f, as estimate_stable_step
/// (solids.hpp) but for a block inside a bonded body (k > 0, cohesion on): all 6 faces joined,
/// 2 K A_i added to each face node per face it lies on — the bound the run starts with.
StableStep estimate_bonded_stable_step(const LagrangeConfig& cfg, const SolidsOptions& options = {});

/// Storage per integration point (memory estimate): 2 node ids, the weight, D, 2 slips, 3 last
/// separations, 3 tractions.
inline constexpr double bytes_per_cohesive_point = 2 * 8 + 10 * sizeof(double);

struct CohesiveOptions {
  /// Add the cohesive stiffness to the nodes' Gershgorin sums (always, except in the test that
  /// shows the run blows up without it).
  bool stiffness_in_stable_step = true;
  /// A failed, compressed pair is handed to contact once a point slid by this × its face side.
  double release_slide = 0.1;
};

/// Counts and energies of the last evaluation (this rank).
struct CohesiveStats {
  std::int64_t points = 0, points_damaged = 0, points_failed = 0;  ///< 0 < D < 1; D = 1
  std::int64_t faces_failed = 0;   ///< element face pairs whose 4 points failed
  std::int64_t pairs = 0, pairs_released = 0;  ///< block pairs joined; handed over to contact
  double max_damage = 0;
  double stored_J = 0, damage_J = 0, friction_J = 0;  ///< at / through the state x(n)
};

class Cohesive final : public Module {
 public:
  /// The interface faces of `solids`' mesh, with laws[iface_set] each. Collective. Throws
  /// rb::Error on a set without a law or a law with a non-positive parameter.
  Cohesive(MPI_Comm comm, std::shared_ptr<Solids> solids, std::vector<CohesiveLaw> laws,
           const CohesiveOptions& options = {});

  std::string name() const override { return "cohesive"; }
  bool has_dynamics() const override { return false; }
  /// Tractions at x(n) into solids.external_force(), 2 K A into its Gershgorin sums; damage.
  void compute_forces(const StepContext& s) override;
  /// Faults (docs/robustness.md, "Numerical faults"): a non-finite damage, slip, separation or
  /// traction of a point, and bonded faces pressed into each other by more than half the face's
  /// side (−t_n / K > ½ side: the interface's compression spring failed to keep the blocks
  /// apart, as a blow-up does). Named by point, face, block pair and the mid-point of its nodes.
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  /// Columns: cohesive_points_damaged, cohesive_points_failed, interfaces_broken (element face
  /// pairs failed), interface_pairs_released, cohesive_max_damage. Collective.
  void history(HistoryRow& row) const override;
  /// Piece "interfaces" (2 triangles per face on the nodes of side A, cell data damage,
  /// released, block_a, block_b); cell data interface_damage of the piece "blocks" per block
  /// (registered with the solids: area-weighted mean D over the block's interface points).
  void write_fields(FieldSink& sink) const override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;

  /// Called once per block pair when it is handed over to contact (a < b).
  void set_release_hook(std::function<void(std::int32_t, std::int32_t)> hook) { release_hook_ = std::move(hook); }
  /// Block pairs joined by interfaces (a < b) and whether each has been released.
  const std::vector<std::pair<std::int32_t, std::int32_t>>& block_pairs() const { return pairs_; }
  bool released(std::size_t pair) const { return pair_released_[pair] != 0; }

  const CohesiveStats& stats() const { return stats_; }
  std::size_t n_faces() const { return face_set_.size(); }
  /// Per integration point (4 per face, node pair 4 f + i): damage, nodes, weight A_i [m²].
  std::span<const double> damage() const { return D_; }
  std::span<const double> point_area() const { return area_; }
  std::span<const std::int64_t> node_a() const { return node_a_; }
  std::span<const std::int64_t> node_b() const { return node_b_; }
  /// Local tractions of the last evaluation [Pa] per point: normal, shear along e1, e2.
  std::span<const double> traction_n() const { return tn_; }
  std::span<const double> traction_1() const { return t1_; }
  std::span<const double> traction_2() const { return t2_; }

 private:
  /// This rank evaluates block pair q: it holds one of its blocks (every pair unless distributed).
  bool evaluates_pair(std::size_t q) const {
    return !solids_->distributed() || solids_->owns_block(std::size_t(pairs_[q].first)) ||
           solids_->owns_block(std::size_t(pairs_[q].second));
  }
  void evaluate(bool apply);  // forces, damage, energies at the current positions
  void update_block_damage();

  MPI_Comm comm_;
  std::shared_ptr<Solids> solids_;
  std::vector<CohesiveLaw> laws_;
  std::vector<double> law_dn0_, law_ds0_;  ///< per law: tn0 / K, ts0 / K [m] (from laws_, constant)
  CohesiveOptions opt_;
  std::function<void(std::int32_t, std::int32_t)> release_hook_;

  // per face
  std::vector<std::int32_t> face_set_, face_pair_;
  std::vector<double> face_side_;  ///< m, shortest reference edge of the face
  std::vector<double> tn_limit_;   ///< Pa, −½ face_side K: check_health's deepest bonded compression
  // per point (4 per face)
  std::vector<std::int64_t> node_a_, node_b_;
  std::vector<double> area_;
  std::vector<double> D_;                   ///< damage
  /// Per interface face: the time its 4 points had all failed [s] (NaN while not) and its
  /// centroid then [m] (the mid-surface of the two sides) — the breaking sequence.
  std::vector<double> break_t_, break_x_, break_y_, break_z_;
  double t_now_ = 0;                        ///< s, the time of the state being evaluated
  std::vector<double> sp1_, sp2_;           ///< m, slip of a failed point (local components)
  std::vector<double> an_, a1_, a2_;        ///< m, the damaged part a = (⟨δn⟩, δ1, δ2) at the last evaluation
  std::vector<double> tn_, t1_, t2_;        ///< Pa, local tractions of the last evaluation
  // per block pair
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs_;
  std::vector<std::uint8_t> pair_released_, pair_bonded_, pair_pressed_, pair_slid_;
  std::vector<double> pair_energy_;  ///< J, stored in the pair's springs at the last evaluation
  // output
  mutable std::vector<std::int64_t> tri_;
  mutable std::vector<double> tri_damage_, tri_released_, tri_block_a_, tri_block_b_, tri_break_t_;
  mutable std::vector<double> all_breaks_;  ///< history(): every rank's first and last break
  std::vector<std::int64_t> new_releases_, all_releases_;  ///< evaluate(): this step's released pairs
  std::vector<int> release_counts_;                        ///< every rank's count and changed flag
  std::vector<int> release_rank_counts_, release_rank_first_;  ///< the Allgatherv layout of the releases
  std::vector<double> block_damage_, block_area_, elem_damage_;  // elem_damage_: registered with the solids
  bool damage_changed_ = true;

  CohesiveStats stats_;
  double damage_acc_ = 0, friction_acc_ = 0, handover_acc_ = 0;  ///< J, through the last evaluated state
};

}  // namespace rb::lagrange
