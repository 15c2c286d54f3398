// riverblock — block–terrain and block–block penalty contact with Coulomb friction
// (DESIGN.md §2.4; theory, tests and measured figures: docs/contact.md).
//
// Geometry. Every block is an m_x × m_y × m_z lattice of hexahedra (lagrange/block_mesh.hpp);
// while its strain is small it is a convex hexahedron with 8 corners, 6 faces (outward normal
// from the corner diagonals, n = (c2 − c0) × (c3 − c1)/|…|) and 12 edges. The terrain is a fixed
// triangle soup whose normals point to the free side (lagrange/terrain.hpp).
//
// Narrow phase, block pair (A, B) — separating-axis test with one manifold per pair:
//   face axes   n_f of the 6 faces of A and of B:  s_f = min_(corners of the other) n_f·x − n_f·c_f
//   edge axes   n = ±(e_A × e_B)/|…| for the 144 edge pairs that form a Minkowski face (n lies in
//               the arc of B's two face normals at e_B and −n in A's), s_e = n·(p_A − p_B); a
//               pre-filter (Gregorius' test on the face normals, four dot products) skips pairs
//               whose arcs do not cross at least ~1e-4 rad inside both (degenerate axes that
//               repeat a face axis)
//   any s > margin: separated, margin = 1.5 kFaceTol (1e-2) × the longer block extent + both
//   blocks' face warps (how far a bilinear face and the tolerance band reach beyond the corner
//   hull and mean planes the axes use: within it the points decide by their own bilinear depth,
//   so that no point appears at finite depth when the hull test changes its mind; docs/contact.md).
//   Otherwise the face axis of largest s gives the reference face f of R (incident block I), and
//   * every surface node of I below the bilinear face f (0 < depth < ½ side of R) whose projection
//     lies in f (within the band kFaceTol) is a vertex–face point; so is, with the face g of I
//     most opposed to n_f as reference, every surface node of R below g within g. A point that
//     starts in the band (beyond an edge of the face) is "lateral": its depth is the minimum of
//     its depth below f and of φ_e = (depth behind the side face across that edge) + kFaceTol ×
//     f's extent, 0 at the band's edge, until f's depth is the minimum; then it is an ordinary
//     point for good (the mode is carried by the point's history);
//   * one residual point, when the pair's separating-axis penetration δ = −max(s) exceeds the
//     deepest face point d_v: at the closest points of the two edges if an edge axis is the
//     least-penetration axis (they must lie on both edges), else at I's support corner against
//     f; depth δ − d_v, and its gradient with respect to d_v acts on that face point ("partner").
//     Its potential is continuous: 0 for resting faces, and equal on both sides of a face/edge
//     axis switch.
// Narrow phase, block–terrain triangle (B, t):
//   * vertex–terrain: per surface node of B and connected piece of the welded terrain, the
//     closest point q over B's Verlet triangles and its feature (face, edge, vertex); the node is
//     inside when below the face, or behind the feature's pseudo-normal (edge: sum of the two
//     face normals; vertex: angle-weighted). Depth |x − q| < ½ side, normal (q − x)/|q − x|: the
//     signed distance to the surface, continuous across concave folds. Boundary edges and
//     vertices (the open rim) give no point;
//   * edge–edge: the 12 block edges against the feature edges of t (a boundary edge, or a convex
//     ridge with a dihedral above 1°, each assigned to one triangle), valid when n lies in the
//     arc of the terrain's normals at the edge and −n in the block edge's, and both closest points
//     are interior. A convex terrain ridge pressing into the middle of a block face is not found
//     (the built-in generators have no convex ridges; docs/contact.md).
// A point's force is distributed with the same weights w (1 for a vertex, linear along an edge
// segment, bilinear on a face sub-quad) to the nodes of both sides: equal and opposite, so the
// momentum of a block–block collision is conserved to round-off.
//
// Normal law (per point, d > 0 penetration, n from B to A):
//   F_n = k_p d + c ḋ(n),  ḋ(n) ≈ 3/2 ḋ(n−½) − 1/2 ḋ(n−3/2) (second-order in time; ḋ(n−½) from the
//   velocities v(n−½) of the nodes, a new point uses ḋ(n−½)),   k_p = f_p K V_e^(1/3)   (f_p: contact.penalty_factor, K = λ + 2μ/3 of the
//   block's material, V_e its element volume; block–block: the smaller k_p of the two)
//   c = 2 ζ √(k_p m_eff),  ζ = −ln e / √(π² + ln² e)   (e: coefficient of restitution)
//   m_eff = M_A M_B / (M_A + M_B) / n_pair, or M_B / n_B on the terrain (n: points of the manifold)
//   c ← c / √n_node when the point's nodes are acted on by up to n_node manifolds (pairs) at once:
//   their springs act in parallel on the node (n k), and the dashpot that gives that parallel
//   spring the damping ratio ζ is √n c, not n c (docs/contact.md); an isolated pair keeps c.
//   The damping may pull while d > 0: then a linear spring–dashpot rebounds with exactly e.
// Tangential law (elastic spring k_t = k_p with a return mapping onto the Coulomb cone):
//   s_trial = R s_old + Δu_t,  Δu_t = (v_rel − (v_rel·n) n) Δt(n)
//   F_t = −k_t s_trial if |k_t s_trial| ≤ μ max(F_n, 0); else F_t = −μ F_n s_trial/|s_trial|,
//   s = −F_t/k_t and the slip work (Ledger below) is dissipated. R: the old spring projected
//   on the new tangent plane and rescaled to its old length (rotation with the contact frame).
//   A point's history s is found next step by its feature key (node or edge, other block, kind);
//   a point that disappears releases ½ k_t |s|² into the friction dissipation (the cone closes).
// Stable step: every point adds k_g w_i S to the contact stiffness k_c of each of its nodes
//   (S = 2 block–block, 1 on the terrain; k_g = max(k_p, k_t)) and c w_i S to its damping c_c;
//   then the node's Gershgorin sum becomes g ← (g + k_c) / φ², φ = √(1+ξ²) − ξ,
//   ξ = c_c / (2 √((g + k_c) m)) the damping ratio of the node's highest mode (hex8.hpp: the same
//   factor as the bulk viscosity's). k_c and c_c are the largest of this step's and a memory that
//   holds for 100 steps after the node's stiffness last reached it and then fades by 1 % per step:
//   a resting contact that opens for a step must not let the step grow past its limit, and the
//   step must not follow the phases of a chattering contact (a state-dependent step pumps energy).
//   The driver takes the stable step again after the force phase, so a point that appears at x(n)
//   is integrated with a step that is stable for it (core/driver.cpp).
// Ledger: Ep_contact (stored) = Σ ½ k_p d² + ½ k_t |s|² at x(n); friction_contact (dissipated),
//   the slip work by the trapezoid, Σ ½ k_t (s(n−1) + s(n))·(s_trial − s(n)); damping_contact
//   (dissipated), the work of the damping forces by the trapezoidal rule,
//   Σ ½ (F_d(n−1) + F_d(n)) ḋ(n−½) Δt(n) — the rule the solids' kinetic energy follows
//   (ΔEk = ½ (F(n−1) + F(n))·Δx). A point that ended at x(n) still adds its half step of x(n−1):
//   ½ F_d(n−1) ḋ(n−½) Δt(n) to the damping, ½ k_t |s|² − ½ F_t(n−1)·Δx_rel to the friction.
//
// Broad phase: coupling/broad_phase.hpp (hashed grids, Verlet skin, rebuilt when some node moved
// more than half the skin since the last build).
//
// Distributed blocks (lagrange::Solids::distributed): each pair is evaluated by one rank
// (evaluates_pair), which sends its forces on other ranks' nodes to their owners (docs/lagrange.md).
//
// References: J. O. Hallquist, G. L. Goudreau, D. J. Benson, CMAME 51 (1985) 107 (penalty
// stiffness f K A²/V of the segment); P. Wriggers, "Computational Contact Mechanics", 2nd ed.,
// Springer 2006, §4.2 and §6.3 (penalty, return mapping of the Coulomb law); P. A. Cundall,
// "Formulation of a three-dimensional distinct element model", Int. J. Rock Mech. 25 (1988) 107
// (block contact by a single plane per pair); D. Gregorius, "The separating axis test between
// convex polyhedra", GDC 2013 (edge–edge axes restricted to Minkowski faces); E. Catto, Box2D
// b2CollidePolygons (face-axis bias); C. Thornton, K. Yin / LAMMPS GRANULAR (damping ratio from
// the restitution coefficient, tangential history rotation by projection and rescaling).
#pragma once

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/module.hpp"
#include "coupling/broad_phase.hpp"
#include "lagrange/hex8.hpp"
#include "lagrange/solids.hpp"
#include "lagrange/terrain.hpp"

namespace rb {
struct ContactConfig;
}

namespace rb::coupling {

struct ContactOptions {
  double penalty_factor = 0.2;             ///< f_p in k_p = f_p K V_e^(1/3) [-]
  double friction_block_block = 0.2;       ///< μ [-]
  double friction_block_terrain = 0.2;     ///< μ [-]
  double restitution_block_block = 1.0;    ///< e in (0, 1]; 1: no damping
  double restitution_block_terrain = 1.0;  ///< e in (0, 1]
  double skin = 0;                         ///< m, Verlet skin; 0: 0.2 × the smallest block side
  double tangential_ratio = 1.0;           ///< k_t / k_p [-]
  /// Update every block's geometry every step, not only the active blocks' (a reference for the
  /// tests of the active set; not a case-file key).
  bool full_geometry = false;
};

/// The options of a case's contact map (defaults when it has none).
ContactOptions contact_options(const ContactConfig* cfg);

/// ζ = −ln e / √(π² + ln² e) (0 for e = 1).
double damping_ratio_from_restitution(double e);

/// What the last compute_forces found (this rank).
struct ContactStats {
  std::size_t points = 0, points_block_block = 0, points_block_terrain = 0;
  std::size_t edge_points = 0;          ///< edge–edge points among them
  std::size_t pairs_block_block = 0;    ///< Verlet pairs
  std::size_t pairs_block_terrain = 0;  ///< Verlet (block, triangle) pairs
  std::size_t pair_evaluations = 0;     ///< narrow-phase pair tests done in the last step
  std::size_t rebuilds = 0;             ///< Verlet list builds so far
  double area_block_terrain_m2 = 0;     ///< tributary area of the block–terrain vertex points
  double max_depth_m = 0, max_depth_rel = 0;  ///< deepest point, and its depth / block side
  Vec3 max_depth_at{};                  ///< m
  std::int32_t max_depth_block = -1;
  /// The largest contact damping ratio ξ = c_c / (2 √((g + k_c) m)) of a node's highest mode (its
  /// damping factor φ = √(1+ξ²) − ξ multiplies that node's stable step), from the memory.
  double max_node_damping_ratio = 0;
};

class Contact final : public Module {
 public:
  /// Contact of the blocks of `solids` with each other and with `terrain`. `materials`: the
  /// solids' laws by material id (for K). Throws rb::Error if a block is not a hexahedral lattice.
  Contact(MPI_Comm comm, std::shared_ptr<lagrange::Solids> solids, std::vector<lagrange::StVenantKirchhoff> materials,
          lagrange::TerrainMesh terrain, const ContactOptions& options = {});

  std::string name() const override { return "contact"; }
  bool has_dynamics() const override { return false; }
  /// Adds contact forces into solids.external_force() and stiffness into its Gershgorin sums.
  void compute_forces(const StepContext& s) override;
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  /// Columns: contacts, contacts_block_terrain, contacts_edge, contact_area_blocks_terrain_m2,
  /// contact_max_penetration_m, contact_max_penetration_rel, contact_max_penetration_{x,y,z}_m,
  /// contact_max_node_damping_ratio, contact_onset_energy_J, contact_offset_energy_J,
  /// contact_onset_max_depth_rel, blocks_below_terrain (blocks wholly below the terrain's lowest
  /// point: they left the model; a warning in the log the first time).
  /// Collective.
  void history(HistoryRow& row) const override;
  /// The terrain (piece "terrain"; rank 0 holds it, the others an empty piece). Collective.
  void write_fields(FieldSink& sink) const override;
  /// Checkpoint (coupling/contact_checkpoint.cpp, docs/checkpoint.md): the points of the last
  /// evaluation with their history, the Verlet lists, the stable step's stiffness memory, the
  /// excluded pairs and the ledger's sums. Collective.
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;

  const ContactStats& stats() const { return stats_; }
  /// Stored penalty energy of the last evaluation, dissipations through it [J].
  double penalty_energy() const { return e_pen_; }
  double friction_dissipation() const { return d_fric_; }
  double damping_dissipation() const { return d_damp_; }
  /// Normal penalty stiffness of block b [N/m].
  double block_stiffness(std::size_t b) const { return kp_[b]; }
  double block_side(std::size_t b) const { return side_[b]; }
  const lagrange::TerrainMesh& terrain() const { return terrain_; }
  /// Verlet lists (for tests).
  const std::vector<std::pair<std::int32_t, std::int32_t>>& block_pairs() const { return bb_pairs_; }

  /// Block pairs still joined by a cohesive interface (lagrange/cohesive.hpp): contact skips them,
  /// so that their faces are never pushed twice, until include_block_pair() hands them back when
  /// the interface has failed (coupling/cohesive_contact.hpp wires the two). Order-free (a, b).
  void exclude_block_pair(std::int32_t a, std::int32_t b);
  void include_block_pair(std::int32_t a, std::int32_t b);
  bool excluded_block_pair(std::int32_t a, std::int32_t b) const;
  /// The same for many pairs at once, O((n + m) log) instead of a sorted insert each.
  void exclude_block_pairs(const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs);
  void include_block_pairs(const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs);

 private:
  // One contact point: node sets and weights of both sides (side B empty on the terrain).
  static constexpr std::uint8_t kNoFace = 255;
  struct Points {
    std::vector<std::int64_t> key_a, key_b;
    std::vector<std::uint8_t> kind, na, nb;
    std::vector<std::int64_t> node_a, node_b;  // 4 per point
    std::vector<double> w_a, w_b;              // 4 per point
    std::vector<double> nx, ny, nz, depth, px, py, pz;
    std::vector<double> k, mu, m_eff;
    std::vector<std::int32_t> manifold, block;  // manifold id; block of side A (for the depth check)
    std::vector<double> sx, sy, sz;             // tangential spring [m]
    std::vector<double> ddot, fd;               // penetration rate (v(n−½)) [m/s], damping force [N]
    std::vector<std::uint8_t> lat;              // vertex–face: 1 if the point is on the lateral side face (band entry)
    std::vector<std::uint8_t> face;             // vertex–face: the face of block R it acts on (kNoFace: other kinds)
    std::vector<double> off;                    // vertex–face: stress-free depth [m]; depth is d_f − off
    std::vector<std::int32_t> partner;          // edge–edge: the face point its depth is measured beyond (−1: none)
    std::vector<double> ddot_prev, fd_prev;     // the same of the previous step (from the history)
    std::vector<std::uint8_t> has_prev;
    std::vector<std::uint8_t> matched;
    void clear();
    /// Keep the points i with keep[i] != 0, in their order (the others are dropped).
    void keep(const std::vector<std::uint8_t>& keep);
    std::size_t size() const { return kind.size(); }
    /// Append a new point without history (tangential spring, rates and the previous step's
    /// values zero, unmatched): na / nb nodes and weights of sides A / B (the rest of the 4 slots 0),
    /// normal (nx, ny, nz), depth [m], the point p [m], its stiffness, friction and mass.
    void push(std::int64_t ka, std::int64_t kb, std::uint8_t kd, std::uint8_t n_a, const std::int64_t* nodes_a,
              const double* weights_a, std::uint8_t n_b, const std::int64_t* nodes_b, const double* weights_b,
              double n_x, double n_y, double n_z, double d, double p_x, double p_y, double p_z, double kp,
              double mu_, double m, std::int32_t manifold_id, std::int32_t block_a);
  };

  void update_geometry();                     // every block's geometry
  void block_geometry(std::size_t b);         // corners, faces, edges and boxes of block b at x(n)
  void refresh_active(bool geometry_is_current);
  /// This rank owns the block: it evaluates the block's terrain pairs (every block unless distributed).
  bool own_block(std::int32_t b) const { return !solids_->distributed() || solids_->owns_block(std::size_t(b)); }
  /// The one rank that evaluates block pair (a, b), counts its energy and keeps its history: the
  /// blocks' owner, or for a pair across two ranks the owner of the lower block id when a + b is
  /// even and of the higher when odd (a fixed rule, so a pair's history stays on one rank; the
  /// pairs across two ranks split about evenly). Its forces on the other rank's nodes are sent
  /// there (apply_node_sums).
  bool evaluates_pair(std::int32_t a, std::int32_t b) const {
    if (!solids_->distributed()) return true;
    const int ra = solids_->block_owner(std::size_t(a)), rb = solids_->block_owner(std::size_t(b));
    if (ra == rb) return ra == rank_;
    return ((a + b) % 2 == 0) == (a < b) ? ra == rank_ : rb == rank_;
  }
  /// Add a point's force on node j and its Gershgorin stiffness and damping sums to the node's
  /// sums (double-double: the order the points come in does not change the rounded result).
  void load_node(std::size_t j, double fx, double fy, double fz, double k, double c);
  /// The loaded nodes' sums, rounded, into f, node_k_ and node_c_ (and loaded_nodes_); distributed,
  /// first every rank's sums on this rank's nodes to here (collective).
  void apply_node_sums(lagrange::Vec3Spans f);
  /// After a restart from a checkpoint that evaluated a pair across two ranks on both (before
  /// session 16): drop this rank's copies of the points of pairs evaluated elsewhere.
  void drop_points_evaluated_elsewhere();
  void build_lists();
  void block_pair(std::size_t pair, std::int32_t a, std::int32_t b);
  void block_terrain_vertices(std::int32_t b, std::size_t first, std::size_t last);
  void block_terrain_edges(std::int32_t b, std::int32_t t);
  void add_vertex_face(std::int32_t manifold, std::int32_t vb, std::int64_t node, std::int32_t rb, int face,
                       double nx, double ny, double nz, double depth, double u, double v, double k, double mu,
                       double m_eff, std::uint8_t kind);
  std::int64_t lattice_node(std::size_t b, long i, long j, long k) const;
  void corner_lattice(std::size_t b, int c, long& i, long& j, long& k) const;
  void edge_nodes(std::size_t b, int e, double t, std::int64_t nodes[2], double w[2]) const;
  bool face_uv(std::size_t b, int f, const double p[3], double& u, double& v) const;
  void face_weights(std::size_t b, int f, double u, double v, std::int64_t nodes[4], double w[4]) const;
  /// Depth of the point p below face f of block b, n_f·(Σ w_i x_i − p), from the face point at
  /// (u, v) with its nodes and bilinear weights (also returned).
  double face_depth(std::size_t b, int f, const double p[3], double u, double v, std::int64_t nodes[4],
                    double w[4]) const;
  double node_area(std::size_t b, std::int64_t node, int face) const;
  void index_prev();  // prev_first_ or prev_order_ for prev_point() and find_history()
  /// The point of prev_ with keys (ka, kb) in `manifold`, or prev_.size().
  std::size_t prev_point(std::int32_t manifold, std::int64_t ka, std::int64_t kb) const;
  void find_history();
  void take_history(std::size_t i, std::size_t best);  // point i of cur_ continues point best of prev_

  MPI_Comm comm_;
  std::shared_ptr<lagrange::Solids> solids_;
  lagrange::TerrainMesh terrain_;
  ContactOptions opt_;
  double zeta_bb_ = 0, zeta_bt_ = 0;

  // per block (constant)
  std::vector<std::int64_t> node0_;
  std::vector<long> lx_, ly_, lz_;              // lattice cells per axis
  std::vector<double> kp_, side_, mass_, face_area_;  // face_area_: 6 per block (reference)
  std::vector<std::int64_t> surf_first_, surf_nodes_;
  // per block (current): 8 corners, 6 face normals and offsets, bounding box
  std::vector<double> cx_, cy_, cz_;          // 8 per block
  std::vector<double> fnx_, fny_, fnz_, fo_;  // 6 per block
  std::vector<double> fw_, bw_;               // face warp (6 per block) and its largest per block [m]
  std::vector<double> fcx_, fcy_, fcz_, fr2_;  // per face: centroid [m], corners' largest squared distance from it [m²]
  std::vector<double> ex_, ey_, ez_;          // per edge (12 per block): n_f2 × n_f1 of its two faces (Minkowski test)
  std::vector<double> ext_;                   // per block: longest reference edge [m]
  Boxes box_, vbox_;                          // tight, and inflated by ½ skin (Verlet)
  // terrain (constant)
  TriangleGrid tgrid_;
  std::vector<double> tnx_, tny_, tnz_, to_;  // per triangle normal and offset
  std::vector<std::uint8_t> tfeature_;        // 3 bits per triangle: its edge k is a feature edge
  std::vector<double> tarc_x_, tarc_y_, tarc_z_;  // 3 per triangle: the other normal of the edge's arc
  std::vector<double> tepn_x_, tepn_y_, tepn_z_;  // 3 per triangle: edge pseudo-normal (0: boundary edge)
  std::vector<double> vpn_x_, vpn_y_, vpn_z_;     // per terrain point: angle-weighted pseudo-normal
  std::vector<std::uint8_t> vbnd_;                // per terrain point: on a boundary or non-manifold edge
  std::vector<std::int32_t> tpiece_;              // per triangle: its connected piece of the welded surface
  std::vector<std::uint8_t> tbnd_;                // 3 bits per triangle: its edge k is a boundary (rim) edge
  std::vector<double> tin_x_, tin_y_, tin_z_;     // 3 per triangle: a rim edge's inward in-plane unit perpendicular
  // Verlet lists
  double skin_ = 0;
  BoxGrid grid_;
  std::vector<std::pair<std::int32_t, std::int32_t>> bb_pairs_, bt_pairs_;
  // per listed block pair: the face axis (6 side + face, side 0 the pair's first block) that last
  // separated it, kNoAxis: none yet; a hint only (block_pair), reset with the lists
  static constexpr std::uint8_t kNoAxis = 0xff;
  std::vector<std::uint8_t> sep_axis_;
  std::vector<double> x_build_, y_build_, z_build_;
  bool built_ = false;
  std::vector<std::int32_t> query_;
  // points of this step and of the previous one
  Points cur_, prev_;
  std::vector<std::uint32_t> prev_order_;
  // find_history by manifold: the Verlet lists' epoch (bumped by build_lists and load_state), the
  // epoch the points of cur_ / prev_ were made in, and prev_'s first point per manifold.
  std::uint64_t list_epoch_ = 0, cur_epoch_ = ~std::uint64_t(0), prev_epoch_ = ~std::uint64_t(0);
  std::vector<std::uint32_t> prev_first_;
  std::vector<std::int32_t> manifold_count_;
  struct PieceBest {  // block_terrain_vertices: a node's closest point so far on one terrain piece
    std::int32_t piece, tri, region;
    double d2, sd;  // squared distance to it [m²], signed distance to the triangle's plane [m]
    double qx, qy, qz;  // the closest point [m]
  };
  std::vector<PieceBest> piece_best_;
  std::vector<std::pair<std::int64_t, std::uint8_t>> sticky_;  // block_pair: vertices whose point was on another face
  std::vector<double> node_k_, node_c_;     // per node: contact stiffness and damping of this step
  // per node: the manifolds acting on it this step, and the last manifold counted (the dashpots'
  // shared budget, docs/contact.md "Damping at a node shared by several manifolds")
  std::vector<std::int32_t> node_manifolds_, node_last_manifold_;
  std::vector<std::int64_t> manifold_nodes_;  // the nodes with node_manifolds_ > 0
  std::vector<std::int64_t> loaded_nodes_;
  // The points' sums per node of this step (load_node): force x, y, z, stiffness and damping sums,
  // each as a double-double (hi + lo), and the nodes touched; distributed, the exchange's buffers.
  int rank_ = 0;
  static constexpr int kSums = 5;
  std::vector<double> sum_hi_, sum_lo_;  // kSums per node
  std::vector<std::uint8_t> sum_mark_;
  std::vector<std::int64_t> sum_nodes_;
  std::vector<int> ff_send_n_, ff_recv_n_, ff_send_at_, ff_recv_at_;
  std::vector<double> ff_send_, ff_recv_;
  std::vector<double> node_kmem_, node_cmem_;  // per node: remembered contact stiffness, damping
  std::vector<std::int64_t> node_loaded_;      // per node: the last step (count_) its stiffness reached the memory
  std::int64_t count_ = 0;                     // compute_forces calls that applied forces
  std::vector<std::int64_t> mem_nodes_;

  std::vector<std::int64_t> excluded_;  // sorted keys min(a, b) · 2^31 + max(a, b) of bonded pairs
  // Per pair of bb_pairs_: 1 if excluded (bonded). Refreshed when the list or the excluded set
  // changed: a binary search over the ~10⁵ bonded keys per listed pair and step was a third of a
  // k = 19 step.
  std::vector<unsigned char> bb_excluded_;
  bool bb_excluded_stale_ = true;
  // The blocks whose geometry is updated every step (refresh_active), refreshed with the lists or
  // the excluded set; geom_all_: update every block at the next step (a restart).
  std::vector<std::uint8_t> geom_active_, geom_was_active_;
  std::vector<std::int32_t> active_blocks_;
  bool active_stale_ = true, geom_all_ = true;

  // energies
  double e_pen_ = 0, d_fric_ = 0, d_damp_ = 0;
  // Diagnostics (not ledger terms): the cumulative penalty energy ½ k d² of points at their first
  // step (onset) and at their last step (the depth they ended at), and the deepest new point over
  // its block's side since the last history row.
  double onset_J_ = 0, offset_J_ = 0;
  // … of them the points that entered from outside (d − ḋ Δt ≤ 0 at birth) and that left to
  // outside (d − n·v_rel Δt ≤ 0 at the end): impacts and separations, not re-made points.
  double onset_entry_J_ = 0, offset_exit_J_ = 0;
  mutable double onset_depth_rel_ = 0;
  double terrain_lo_z_ = -std::numeric_limits<double>::infinity();  // m, the terrain's lowest point
  mutable bool warned_below_ = false;  // the blocks_below_terrain warning was given
  ContactStats stats_;
};

/// ω bound helper for docs and tests: the factor by which one contact point of stiffness k_p on
/// a node with element stiffness sum g lowers that node's Gershgorin step, √(g / (g + S k_p)).
double contact_step_factor(double g_element_N_m, double kp_N_m, double S);

}  // namespace rb::coupling
