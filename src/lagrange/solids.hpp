// riverblock — the Lagrangian dynamics of the rock blocks (DESIGN.md §2.2, §2.5, §4).
//
// State (struct of arrays, one contiguous vector per component): node positions x (in the
// BlockMesh), velocities v at the half steps, internal and external forces f_int, f_ext, lumped
// masses m (hex8 lumped_mass, per material), the per-node Gershgorin stiffness sums g of the
// elements (hex8 accumulate_gershgorin, computed once) and a per-node constraint mask.
//
// One driver step n → n+1 (core/module.hpp), explicit central difference with a variable step:
//   stable_step()     Δt_G = min_a 2 √(m_a / g_a)                       (who "lagrange.gershgorin")
//                     × (√(1+ξ²) − ξ),  ξ = max(c1, ξ_max of the last force evaluation),
//                     if bulk viscosity is on (docs/hex8.md)
//   compute_forces()  g ← g_elements (then later modules add spring stiffness into g);
//                     f_ext = m g_grav r(t) (later modules add contact / coupling forces into f_ext);
//                     during an equilibrium stage t < T: r = ½ (1 − cos(π t / T)) and the kinetic
//                     damping −c m v(n−½) (options gravity_ramp_s, equilibrium_damping_1_s);
//                     f_int = Σ_e ∫ P ∇0N dV0 (+ bulk viscosity −q ∂V/∂x, with v(n−½))
//   advance()         a(n)     = (f_ext − f_int) / m
//                     v(n+½)  = v(n−½) + ½ (Δt(n) + Δt(n+1)) a(n)
//                     x(n+1)  = x(n) + Δt(n+1) v(n+½)
//                     a constrained component keeps its prescribed velocity (a = 0 for it).
//   check_health()    NaN/Inf in x or v; elements with det F ≤ 0 in the last force evaluation.
//
// Energies (the ledger, energy()) are those of the last state whose acceleration is complete,
// i.e. of x(n) when called after the step to x(n+1): the kinetic energy needs the full-step
// velocity v(n) = v(n−½) + ½ Δt(n) a(n), and a(n) includes every module's forces at x(n), which
// exist only after the compute_forces phase of the step n → n+1. All solid terms refer to that
// same state, so the balance is the central-difference one (exact for a free fall):
//   Ek = Σ ½ m |v(n)|²,  Ep = −r(t_n) Σ m g·(x(n) − X),  Es = Σ_e ∫ ψ dV0 at x(n),
//   W_ramp and D_damp (the stage's ramp work −ṙ Σ m g·u, damping power c Σ m |v|²): as D_q,
//   D_q(n) = Σ_(k<n) P_q(k) ½(Δt(k) + Δt(k+1)) + P_q(n) ½ Δt(n)     (trapezoidal, P_q = −q V̇)
//   W(n)   = same sum of Σ_constrained R·v̄,  R = −(f_ext − f_int)  (reaction of a prescribed dof)
// Positions written as history columns and fields are those of x(n+1), velocities v(n+½).
//
// Blocks on ranks: by default a rank's mesh is its own part (a case puts all blocks on rank 0).
// With SolidsOptions::distribute every rank holds the whole mesh and owns a contiguous range of
// block ids of about equal element counts (stored as runs of ids, so any assignment works). The
// source rocks number their blocks in lattice order, so a range is a slab of the rock: ownership
// by initial position. A rank computes the forces of its own elements, integrates its own nodes,
// and after each step every rank receives every owned node's x and v (the halo is the whole
// mesh; docs/lagrange.md "Parallel"). The energies, momentum, history and health are sums over
// the owned part; every collective method is called on all ranks.
//
// References: T. Belytschko, W. K. Liu, B. Moran, "Nonlinear Finite Elements for Continua and
// Structures", Wiley 2000, §6.2 (central difference with a variable step, Box 6.1 flow chart,
// the energy balance check with full-step velocities). Theory page: docs/lagrange.md.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "core/case.hpp"
#include "core/field_sink.hpp"
#include "core/module.hpp"
#include "lagrange/block_mesh.hpp"
#include "lagrange/hex8.hpp"

namespace rb::lagrange {

/// Parameters of the block dynamics that are not in the mesh (wired to case keys by the app).
struct SolidsOptions {
  Vec3 gravity_m_s2{0.0, 0.0, -9.81};                           ///< gravitational acceleration
  std::optional<BulkViscosity> bulk_viscosity = BulkViscosity{};  ///< on by default (c1 0.06, c2 1.2)
  GershgorinForm gershgorin = GershgorinForm::block;              ///< form of the per-node bound
  /// Initial equilibrium stage (DESIGN.md §2.3, docs/cohesive.md): gravity ramped as
  /// g r(t), r = ½ (1 − cos(π t / T)) for t < T, 1 after; T = 0: full gravity at once.
  double gravity_ramp_s = 0;
  /// Kinetic (mass-proportional) damping during the stage, f = −c m v(n−½) for t < T [1/s].
  double equilibrium_damping_1_s = 0;
  /// Blocks owned by the ranks (docs/lagrange.md "Parallel"): every rank holds the whole mesh (the
  /// same on every rank), owns a contiguous range of its block ids, of about equal element counts,
  /// and integrates only those; after each step the owned nodes' x and v are exchanged. Off: the
  /// mesh given to a rank is its own part (all blocks on rank 0 for a case).
  bool distribute = false;
};

/// r(t) of the gravity ramp [-].
double gravity_ramp_factor(double t_s, double ramp_s);

/// Constraint mask bits of a node: which velocity components are prescribed.
inline constexpr std::uint8_t kFixX = 1, kFixY = 2, kFixZ = 4, kFixAll = 7;

/// Energies [J] and momentum of the solids in the state the ledger describes (header comment).
struct SolidsSummary {
  double kinetic = 0;        ///< Σ ½ m |v(n)|²
  double translational = 0;  ///< Σ_blocks ½ M_b |v_cm,b|²
  double rotational = 0;     ///< kinetic − translational (rotation and vibration of the blocks)
  double potential = 0;      ///< −Σ m g·(x − X), zero in the reference configuration
  double strain = 0;         ///< Σ_e ∫ ψ dV0
  double bulk_viscosity = 0; ///< cumulative dissipation of the bulk viscosity (≥ 0)
  double equilibrium_damping = 0;  ///< cumulative dissipation of the stage's kinetic damping
  double work_gravity_ramp = 0;    ///< cumulative work of the ramp, ∫ −ṙ Σ m g·(x − X) dt
  double work = 0;           ///< cumulative work of the reactions of prescribed components
  Vec3 momentum_kg_m_s{};    ///< Σ m v(n), blocks and structures
  // The structures (lagrange.structures), not in the block terms above.
  double kinetic_structures = 0, potential_structures = 0, strain_structures = 0;
};

/// Stable-step bound of the case's blocks as free bodies, before the driver's factor f: 2/ω_max
/// from the per-node Gershgorin sums of one m×m×m block per body (lagrange/hex8.hpp), × the
/// bulk-viscosity factor √(1+c1²) − c1 of a block at rest if it is on. Cohesive, contact and
/// coupling springs lower it further once they exist; the driver recomputes it every step.
/// Springs on the nodes of one free block of body `rock` (its mesh `block`, material `mat`), added
/// to the block's Gershgorin sums g [N/m]; returns their name (e.g. "cohesive": the bound is then
/// that of a bonded interior block) or "" when it added none.
using BlockSprings = std::function<std::string(const SourceRockConfig& rock, const SolidMaterial& mat,
                                               const BlockMesh& block, std::span<double> g)>;
StableStep estimate_stable_step(const LagrangeConfig& cfg, const SolidsOptions& options = {},
                                const BlockSprings& springs = {});

/// The options a case asks for: its gravity and lagrange.bulk_viscosity (both 0: off).
SolidsOptions solids_options(const CaseConfig& cfg);

class Solids final : public Module {
 public:
  /// The case's solid bodies (built on rank 0). Collective.
  Solids(MPI_Comm comm, const LagrangeConfig& cfg, const SolidsOptions& options = {});
  /// A ready mesh (this rank's part) with one material law per material id. Collective.
  /// Throws rb::Error on an element material id outside [0, materials.size()).
  Solids(MPI_Comm comm, BlockMesh mesh, std::vector<StVenantKirchhoff> materials, const SolidsOptions& options = {});

  // ---- rb::Module ---------------------------------------------------------------------------
  std::string name() const override { return "lagrange"; }
  /// True if any rank holds an element (the same answer on every rank).
  bool has_dynamics() const override { return has_dynamics_; }
  StableStep stable_step() const override;
  void compute_forces(const StepContext& s) override;
  void advance(const StepContext& s) override;
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  /// Columns: blocks, blocks_mass_kg, v_bar_blocks_m_s, Ek_trans_blocks_J, Ek_rot_blocks_J,
  /// blocks_com_{x,y,z}_m, blocks_front_x_m, momentum_blocks_{x,y,z}_kg_m_s (rock blocks only;
  /// the momentum includes the structures), and per structure reaction_<name>_{x,y,z}_N (the
  /// supports' force on it: its mean over the interval since the previous row, the impulse over the
  /// time) and displacement_max_<name>_m. Collective (v̄ is reduced over the
  /// ranks here; the ledger adds Ek_blocks_J and the other energy columns).
  void history(HistoryRow& row) const override;
  /// Mesh piece "blocks": point data displacement_m, velocity_m_s; cell data block_id,
  /// material_id, cauchy_stress_Pa (xx, yy, zz, xy, yz, zx), von_mises_Pa.
  void write_fields(FieldSink& sink) const override;
  /// Checkpoint (lagrange/solids_checkpoint.cpp): node positions, velocities, forces, the
  /// Gershgorin workspace and constraint masks in rank order, the last force evaluation and the
  /// cumulative energy terms.
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;

  // ---- state ----------------------------------------------------------------------------------
  const BlockMesh& mesh() const { return mesh_; }
  Index n_nodes() const { return Index(mesh_.nodes()); }
  Index n_elements() const { return Index(mesh_.elements()); }
  /// Current node positions [m]. After changing them directly, call evaluate_state().
  ConstVec3Spans positions() const { return {mesh_.x, mesh_.y, mesh_.z}; }
  Vec3Spans positions() { return {mesh_.x, mesh_.y, mesh_.z}; }
  /// Node velocities [m/s]: v(0) before the first step, v(n+½) after the step to x(n+1).
  /// The entries of constrained components are their prescribed values.
  ConstVec3Spans velocities() const { return {vx_, vy_, vz_}; }
  Vec3Spans velocities() { return {vx_, vy_, vz_}; }
  std::span<const double> nodal_mass() const { return mass_; }
  /// Block of each node.
  std::span<const std::int32_t> node_block() const { return node_block_; }
  /// Internal forces of the last evaluation [N].
  ConstVec3Spans internal_force() const { return {fx_int_, fy_int_, fz_int_}; }
  /// External forces [N]: set to m g by compute_forces(); modules running after this one in the
  /// compute_forces phase (contact, coupling) ADD their forces on the nodes here.
  Vec3Spans external_force() { return {fx_ext_, fy_ext_, fz_ext_}; }
  ConstVec3Spans external_force() const { return {fx_ext_, fy_ext_, fz_ext_}; }
  /// Per-node stiffness sums g_a [N/m] read by the next stable_step(): reset to the elements'
  /// sums by compute_forces(); contact, cohesive and coupling springs ADD theirs here afterwards
  /// in the same phase (a spring k n⊗n between two nodes adds 2k to each, to ground k).
  std::span<double> gershgorin_workspace() { return g_work_; }
  std::span<const double> gershgorin_elements() const { return g_elem_; }
  /// Per-node φ² of a damping factor already folded into gershgorin_workspace() as g / φ² (the
  /// contact dashpots'), 1 elsewhere: only for the log, which then names springs and damping
  /// apart. Whoever writes φ² < 1 at a node sets it back to 1 when it stops damping the node.
  std::span<double> damping_factor2_workspace() { return phi2_; }
  /// Result of the last internal-force evaluation (strain energy, inverted elements, ξ_max).
  const Hex8ForceResult& last_forces() const { return last_; }

  // ---- constraints and initial state ----------------------------------------------------------
  /// Prescribe the velocity components in `dofs` (kFixX | kFixY | kFixZ) of `node` to the
  /// matching components of `velocity_m_s` (default: held fixed). advance() keeps them; a new
  /// value can be written through velocities() between steps. Repeated calls add components.
  void constrain(Index node, std::uint8_t dofs, const Vec3& velocity_m_s = {0.0, 0.0, 0.0});
  /// Free the components `dofs` of `node` again.
  void release(Index node, std::uint8_t dofs);
  std::span<const std::uint8_t> constraints() const { return fixed_; }
  /// Re-evaluate forces, strain and potential energy and the inverted-element count at the
  /// current positions and velocities, and treat the velocities as full-step ones (v(0)): for
  /// initial conditions set directly before the run. The constructor calls it once.
  void evaluate_state();

  /// Energies and momentum of the ledger's state (see the header comment), this rank's part.
  SolidsSummary summary() const;

  // ---- ownership (SolidsOptions::distribute) ----------------------------------------------------
  /// True when the blocks are distributed: every rank holds every block and owns a range of them.
  bool distributed() const { return distributed_; }
  /// Whether this rank owns block b / node n (every one when not distributed). Forces on other
  /// nodes are not used; their x and v are the owners' copies.
  bool owns_block(std::size_t b) const { return block_owner_[b] == rank_; }
  bool owns_node(std::size_t n) const { return node_owned_[n] != 0; }
  /// The rank owning block b / node n (this rank for every one when not distributed).
  int block_owner(std::size_t b) const { return block_owner_[b]; }
  int node_owner(std::size_t n) const { return block_owner_[std::size_t(node_block_[n])]; }
  /// Per node: 1 if this rank owns it.
  std::span<const std::uint8_t> node_owned() const { return node_owned_; }
  /// The number of blocks this rank owns.
  std::size_t owned_block_count() const;

  /// One more cell array of the piece "blocks", owned by another module (the cohesive damage per
  /// element): `values` holds one entry per element and must stay valid, at the same address,
  /// for the life of this object; its owner updates it before this module writes a frame.
  void add_cell_field(std::string name, std::span<const double> values);

 private:
  struct MaterialRun {  // contiguous elements of one material and kind
    ElementRange range;
    std::int32_t material = 0;
    bool structure = false;  // elements of a structure (their strain energy is booked apart)
  };
  void init(MPI_Comm comm);
  void evaluate_forces();  // f_ext, f_int, Ep, Es at the current x and v
  double acceleration(std::size_t n, int axis) const;
  // R += scale × the support's force on node n, −(f_ext − f_int) on its held components.
  void add_support_force(std::size_t n, double scale, double* R) const;

  MPI_Comm comm_;
  SolidsOptions opt_;
  BlockMesh mesh_;
  std::vector<StVenantKirchhoff> laws_;
  std::vector<MaterialRun> runs_;      // every element of the local mesh (the output's stress)
  std::vector<MaterialRun> runs_own_;  // the owned elements (the forces)
  Hex8Reference ref_;
  bool has_dynamics_ = false;
  double mass_total_global_ = 0;  ///< kg, all ranks
  // ownership (SolidsOptions::distribute): every block's rank, this rank's nodes, every rank's node runs
  bool distributed_ = false;
  int rank_ = 0;
  std::vector<int> block_owner_;              // per block: its rank
  std::vector<std::uint8_t> node_owned_;      // per node: 1 if this rank owns it
  using Runs = std::vector<std::pair<std::size_t, std::size_t>>;  // [first, last) id runs
  Runs own_node_runs_;
  std::vector<Runs> rank_node_runs_;          // every rank's node runs (the exchange unpacks them)
  std::vector<int> rank_node_count_;
  std::size_t n_owned_nodes_ = 0;
  mutable std::vector<int> exchange_counts_, exchange_firsts_;
  mutable std::vector<double> send_d_, recv_d_;
  template <class F>
  void for_owned_nodes(F&& f) const {
    for (const auto& [n0, n1] : own_node_runs_)
      for (std::size_t n = n0; n < n1; ++n) f(n);
  }
  template <class T>
  void exchange_node_arrays(std::initializer_list<T*> arrays, MPI_Datatype type, std::vector<T>& send,
                            std::vector<T>& recv) const;
  void exchange_owned();  // every rank's owned x and v to every rank

  // per node
  std::vector<double> vx_, vy_, vz_;
  std::vector<double> fx_int_, fy_int_, fz_int_, fx_ext_, fy_ext_, fz_ext_;
  std::vector<double> mass_, inv_mass_, mass_step_;  // mass_step_: +∞ at fully fixed nodes
  std::vector<double> g_elem_, g_work_;
  std::vector<double> phi2_;  // per node, see damping_factor2_workspace()
  std::vector<std::int32_t> node_block_;
  std::vector<std::int32_t> node_structure_;  // index in lagrange.structures, -1: a rock block's node
  std::vector<std::uint8_t> fixed_;
  Index n_constrained_nodes_ = 0;
  // per block
  std::vector<double> block_mass_;
  std::size_t rock_blocks_ = 0;               // blocks that are not structures (this rank)
  std::vector<std::string> structure_names_;  // history columns (every rank)
  mutable std::vector<double> structure_scratch_;  // 4 per structure: reaction x, y, z [N], max |u| [m]
  std::vector<Index> held_structure_nodes_;        // structure nodes with a held component
  // Support impulse per structure (3 each), Σ R(n) Δt_mid over the steps, and the time it spans;
  // the history reports its mean over the interval since the previous row (a load cell's reading).
  std::vector<double> impulse_;
  double impulse_time_ = 0;
  mutable std::vector<double> row_impulse_;  // impulse_ and impulse_time_ at the previous row
  mutable double row_impulse_time_ = 0;
  // per element, for output
  std::vector<double> block_id_, material_id_;

  // the last force evaluation (state n) and the cumulative terms
  Hex8ForceResult last_;
  double potential_n_ = 0;         ///< J, Ep at the last evaluated state
  double potential_structures_n_ = 0, strain_structures_n_ = 0;  ///< J, the structures' part of Ep and Es
  double dt_last_ = 0;             ///< s, Δt(n+1) of the last advance (0 before the first)
  double bulk_acc_ = 0, work_acc_ = 0;      ///< J, sums through the last advanced step
  double bulk_state_ = 0, work_state_ = 0;  ///< J, the same at the ledger's state
  // the equilibrium stage (SolidsOptions::gravity_ramp_s)
  double t_n_ = 0;                          ///< s, time of the last evaluated state
  double ramp_power_ = 0, damp_power_ = 0;  ///< W, −ṙ Σ m g·u and c Σ m |v|² at the last evaluation
  double ramp_acc_ = 0, damp_acc_ = 0, ramp_state_ = 0, damp_state_ = 0;  ///< J, as bulk_*
  bool released_logged_ = false;

  std::vector<FieldArray> extra_cells_;  // add_cell_field
  // output scratch (sized at the first frame)
  mutable std::vector<double> out_ux_, out_uy_, out_uz_;
  mutable std::vector<double> out_sxx_, out_syy_, out_szz_, out_sxy_, out_syz_, out_szx_, out_vm_;
  mutable std::vector<double> block_px_, block_py_, block_pz_;  // per-block momentum scratch
};

}  // namespace rb::lagrange
