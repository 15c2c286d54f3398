// riverblock — Lagrangian block dynamics. Equations: solids.hpp and docs/lagrange.md.
#include "lagrange/solids.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <limits>
#include <numbers>
#include <utility>

#include <spdlog/spdlog.h>

#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"

namespace rb::lagrange {

namespace {

std::vector<StVenantKirchhoff> laws_of(const LagrangeConfig& cfg) {
  std::vector<StVenantKirchhoff> laws;
  for (const auto& m : cfg.materials) laws.push_back(StVenantKirchhoff::from_young_poisson(m.E, m.nu, m.rho));
  return laws;
}

BlockMesh mesh_of(MPI_Comm comm, const LagrangeConfig& cfg, bool every_rank) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  BlockMesh mesh;
  // All blocks on rank 0, or the whole mesh on every rank when the blocks are distributed.
  if (rank == 0 || every_rank) {
    for (const auto& s : cfg.source_rocks) mesh.add_source_rock(s);
    for (std::size_t i = 0; i < cfg.structures.size(); ++i) mesh.add_structure(cfg.structures[i], std::int32_t(i));
  }
  return mesh;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// Factor by which damping ratio ξ lowers the central-difference limit (docs/hex8.md).
double damped_factor(double xi) { return std::sqrt(1.0 + xi * xi) - xi; }

}  // namespace

StableStep estimate_stable_step(const LagrangeConfig& cfg, const SolidsOptions& options, const BlockSprings& springs) {
  // The bound of one free body `m` of material `mat` (2/ω_max from its Gershgorin sums, with
  // `add_springs` adding spring stiffness to them first), and the node that sets it.
  const auto body_step = [&](const BlockMesh& m, const SolidMaterial& mat,
                             const std::function<void(std::span<double>)>& add_springs) {
    const auto law = StVenantKirchhoff::from_young_poisson(mat.E, mat.nu, mat.rho);
    const Hex8Reference ref({m.X, m.Y, m.Z}, m.hex);
    std::vector<double> mass(m.nodes(), 0.0), g(m.nodes(), 0.0);
    const ElementRange all{0, Index(m.elements())};
    lumped_mass(ref, m.hex, law, all, mass);
    accumulate_gershgorin(ref, m.hex, law, all, g, options.gershgorin);
    if (add_springs) add_springs(g);
    Index node = -1;
    double dt = stable_step_from_gershgorin(mass, g, &node);
    if (options.bulk_viscosity) dt *= damped_factor(options.bulk_viscosity->c1);
    return std::pair{dt, node};
  };
  const char* bulk = options.bulk_viscosity ? ", with the bulk-viscosity factor" : "";
  StableStep best;
  for (const auto& s : cfg.source_rocks) {
    SourceRockConfig one = s;
    one.k = 0;
    one.center = {0, 0, 0};
    for (int a = 0; a < 3; ++a) one.size[std::size_t(a)] = s.size[std::size_t(a)] / double(s.k + 1);
    BlockMesh m;
    m.add_source_rock(one);
    const auto& mat = cfg.materials[std::size_t(s.material)];
    std::string spring;
    const auto [dt, node] = body_step(m, mat, [&](std::span<double> g) {
      if (springs) spring = springs(s, mat, m, g);
    });
    if (dt < best.dt)
      best = {dt, spring.empty() ? "lagrange.gershgorin" : "lagrange.gershgorin + " + spring,
              fmt::format("{} block of body '{}', node {} of its {}^3 elements{}", spring.empty() ? "free" : "bonded interior",
                          s.name, node, s.m, bulk)};
  }
  for (const auto& s : cfg.structures) {
    // As a free body (its supports only raise the bound): the elements' own limit.
    BlockMesh m;
    m.add_brick(s.min, s.max, s.cells, 0);
    const auto [dt, node] = body_step(m, cfg.materials[std::size_t(s.material)], {});
    if (dt < best.dt)
      best = {dt, "lagrange.gershgorin",
              fmt::format("structure '{}', node {} of its {} x {} x {} elements, as a free body{}", s.name, node,
                          s.cells[0], s.cells[1], s.cells[2], bulk)};
  }
  return best;
}

Solids::Solids(MPI_Comm comm, const LagrangeConfig& cfg, const SolidsOptions& options)
    : Solids(comm, mesh_of(comm, cfg, options.distribute), laws_of(cfg), options) {
  // init() named them structure0, 1, ... on every rank (their count reduced over the ranks).
  for (std::size_t i = 0; i < cfg.structures.size(); ++i) structure_names_[i] = cfg.structures[i].name;
  // Supports: every node of a structure on one of its fixed faces (reference position on the face).
  for (std::size_t n = 0; n < mesh_.nodes(); ++n) {
    const std::int32_t i = node_structure_[n];
    if (i < 0) continue;
    const auto& st = cfg.structures[std::size_t(i)];
    const double p[3] = {mesh_.X[n], mesh_.Y[n], mesh_.Z[n]};
    bool held = false;
    for (std::size_t a = 0; a < 3; ++a) {
      const double tol = 1e-9 * (st.max[a] - st.min[a]);
      held = held || (st.fixed_faces[2 * a] && std::abs(p[a] - st.min[a]) <= tol) ||
             (st.fixed_faces[2 * a + 1] && std::abs(p[a] - st.max[a]) <= tol);
    }
    if (held) {
      constrain(Index(n), kFixAll);
      if (owns_node(n)) held_structure_nodes_.push_back(Index(n));  // its reaction: the owner's
    }
  }
}

Solids::Solids(MPI_Comm comm, BlockMesh mesh, std::vector<StVenantKirchhoff> materials, const SolidsOptions& options)
    : comm_(comm), opt_(options), mesh_(std::move(mesh)), laws_(std::move(materials)) {
  init(comm);
}

void Solids::init(MPI_Comm comm) {
  const std::size_t nn = mesh_.nodes(), ne = mesh_.elements(), nb = mesh_.blocks();
  RB_CHECK(mesh_.Y.size() == nn && mesh_.Z.size() == nn && mesh_.x.size() == nn && mesh_.y.size() == nn &&
               mesh_.z.size() == nn,
           "block mesh: coordinate arrays of unequal length (" << nn << " reference x)");
  RB_CHECK(mesh_.hex.size() == 8 * ne, "block mesh: " << mesh_.hex.size() << " connectivity entries for " << ne
                                                      << " elements (need 8 each)");
  RB_CHECK(mesh_.elem_material.size() == ne, "block mesh: " << mesh_.elem_material.size()
                                                             << " material ids for " << ne << " elements");
  if (opt_.bulk_viscosity)
    RB_CHECK(opt_.bulk_viscosity->c1 >= 0 && opt_.bulk_viscosity->c2 >= 0,
             "bulk viscosity coefficients c1 = " << opt_.bulk_viscosity->c1 << ", c2 = " << opt_.bulk_viscosity->c2
                                                 << " must be >= 0");

  // Contiguous runs of one material: the kernels take one law per element range.
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t mat = mesh_.elem_material[e];
    RB_CHECK(mat >= 0 && std::size_t(mat) < laws_.size(),
             "element " << e << " has material id " << mat << ", outside [0, " << laws_.size() << ")");
    RB_CHECK(mesh_.elem_block[e] >= 0 && std::size_t(mesh_.elem_block[e]) < nb,
             "element " << e << " has block id " << mesh_.elem_block[e] << ", outside [0, " << nb << ")");
    const bool structure = mesh_.structure_of(std::size_t(mesh_.elem_block[e])) >= 0;
    if (runs_.empty() || runs_.back().material != mat || runs_.back().structure != structure)
      runs_.push_back({{Index(e), Index(e)}, mat, structure});
    runs_.back().range.end = Index(e) + 1;
  }
  ref_ = Hex8Reference({mesh_.X, mesh_.Y, mesh_.Z}, mesh_.hex);

  // Ownership (SolidsOptions::distribute): contiguous ranges of block ids of about equal element
  // counts. The source rocks number their blocks in lattice order, so a range is a slab of the
  // rock (ownership by initial position). A recursive coordinate bisection of the centroids was
  // measured slower on 2 ranks (docs/lagrange.md "Parallel"): its ranks' blocks interleave in
  // memory. The runs below take any assignment.
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  rank_ = rank;
  distributed_ = opt_.distribute && size > 1;
  block_owner_.assign(nb, distributed_ ? 0 : rank);  // not distributed: the local mesh is this rank's own
  if (distributed_)
    for (std::size_t b = 0; b < nb; ++b) {
      // The rank whose share of the elements holds the block's middle element.
      const std::size_t mid2 = std::size_t(mesh_.block_first_elem[b] + mesh_.block_first_elem[b + 1]);  // 2 × middle
      block_owner_[b] = int(std::min<std::size_t>(std::size_t(size) - 1, mid2 * std::size_t(size) / (2 * ne)));
    }
  // The owned elements as runs of consecutive ids (a block's elements are consecutive).
  Runs own_elem_runs;
  for (std::size_t b = 0; b < nb; ++b) {
    if (block_owner_[b] != rank) continue;
    const auto e0 = std::size_t(mesh_.block_first_elem[b]), e1 = std::size_t(mesh_.block_first_elem[b + 1]);
    if (!own_elem_runs.empty() && own_elem_runs.back().second == e0) own_elem_runs.back().second = e1;
    else own_elem_runs.push_back({e0, e1});
  }
  runs_own_.clear();
  for (const auto& r : runs_)
    for (const auto& [e0, e1] : own_elem_runs) {
      const Index b = std::max(r.range.begin, Index(e0)), e = std::min(r.range.end, Index(e1));
      if (b < e) runs_own_.push_back({{b, e}, r.material, r.structure});
    }
  std::sort(runs_own_.begin(), runs_own_.end(),
            [](const MaterialRun& a, const MaterialRun& b) { return a.range.begin < b.range.begin; });

  vx_.assign(nn, 0.0), vy_.assign(nn, 0.0), vz_.assign(nn, 0.0);
  fx_int_.assign(nn, 0.0), fy_int_.assign(nn, 0.0), fz_int_.assign(nn, 0.0);
  fx_ext_.assign(nn, 0.0), fy_ext_.assign(nn, 0.0), fz_ext_.assign(nn, 0.0);
  mass_.assign(nn, 0.0);
  g_elem_.assign(nn, 0.0);
  fixed_.assign(nn, 0);
  for (const auto& r : runs_) {
    const auto& law = laws_[std::size_t(r.material)];
    lumped_mass(ref_, mesh_.hex, law, r.range, mass_);
    accumulate_gershgorin(ref_, mesh_.hex, law, r.range, g_elem_, opt_.gershgorin);
  }
  g_work_ = g_elem_;
  phi2_.assign(nn, 1.0);

  node_block_.assign(nn, -1);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t a = 0; a < 8; ++a) node_block_[std::size_t(mesh_.hex[8 * e + a])] = mesh_.elem_block[e];
  block_mass_.assign(nb, 0.0);
  inv_mass_.resize(nn);
  node_structure_.assign(nn, -1);
  std::int32_t n_structures = mesh_.structures();
  for (std::size_t n = 0; n < nn; ++n)
    if (node_block_[n] >= 0) node_structure_[n] = mesh_.structure_of(std::size_t(node_block_[n]));
  for (std::size_t n = 0; n < nn; ++n) {
    RB_CHECK(node_block_[n] >= 0 && mass_[n] > 0.0,
             "node " << n << " at (" << mesh_.X[n] << ", " << mesh_.Y[n] << ", " << mesh_.Z[n]
                     << ") m belongs to no element (mass " << mass_[n] << " kg)");
    inv_mass_[n] = 1.0 / mass_[n];
    block_mass_[std::size_t(node_block_[n])] += mass_[n];
  }
  mass_step_ = mass_;
  // The owned nodes (those of the owned blocks) as runs of consecutive ids, for every rank (the
  // exchange unpacks the others' runs).
  node_owned_.assign(nn, 0);
  rank_node_runs_.assign(std::size_t(size), {});
  rank_node_count_.assign(std::size_t(size), 0);
  for (std::size_t n = 0; n < nn; ++n) {
    const int r = block_owner_[std::size_t(node_block_[n])];
    node_owned_[n] = std::uint8_t(r == rank);
    auto& runs = rank_node_runs_[std::size_t(r)];
    if (!runs.empty() && runs.back().second == n) ++runs.back().second;
    else runs.push_back({n, n + 1});
    ++rank_node_count_[std::size_t(r)];
  }
  own_node_runs_ = rank_node_runs_[std::size_t(rank)];
  n_owned_nodes_ = std::size_t(rank_node_count_[std::size_t(rank)]);
  block_px_.assign(nb, 0.0), block_py_.assign(nb, 0.0), block_pz_.assign(nb, 0.0);
  for (std::size_t e = 0; e < ne; ++e) {
    block_id_.push_back(double(mesh_.elem_block[e]));
    material_id_.push_back(double(mesh_.elem_material[e]));
  }

  // The block metrics' total mass: rock blocks only (a structure is not a block of the metrics).
  double local[2] = {0.0, 0.0};
  for (const auto& [e0, e1] : own_elem_runs) local[0] += double(e1 - e0);
  for_owned_nodes([&](std::size_t n) {
    if (node_structure_[n] < 0) local[1] += mass_[n];
  });
  rock_blocks_ = 0;
  for (std::size_t b = 0; b < nb; ++b) rock_blocks_ += owns_block(b) && mesh_.structure_of(b) < 0 ? 1 : 0;
  // Every rank names the same structures (the mesh lives on rank 0): the history columns are collective.
  MPI_Allreduce(MPI_IN_PLACE, &n_structures, 1, MPI_INT32_T, MPI_MAX, comm);
  for (std::int32_t i = 0; i < n_structures; ++i) structure_names_.push_back(fmt::format("structure{}", i));
  impulse_.assign(3 * std::size_t(n_structures), 0.0);
  row_impulse_ = impulse_;
  double global[2] = {0.0, 0.0};
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_SUM, comm);
  has_dynamics_ = global[0] > 0;
  mass_total_global_ = global[1];

  evaluate_state();
}

// ---- constraints and initial state ------------------------------------------------------------

void Solids::constrain(Index node, std::uint8_t dofs, const Vec3& velocity) {
  RB_CHECK(node >= 0 && node < n_nodes(), "constrain: node " << node << " outside [0, " << n_nodes() << ")");
  RB_CHECK((dofs & ~kFixAll) == 0, "constrain: component mask " << int(dofs) << " outside kFixAll");
  const auto n = std::size_t(node);
  fixed_[n] = std::uint8_t(fixed_[n] | dofs);
  if (dofs & kFixX) vx_[n] = velocity[0];
  if (dofs & kFixY) vy_[n] = velocity[1];
  if (dofs & kFixZ) vz_[n] = velocity[2];
  // A node with every component prescribed has no dynamics of its own: it cannot limit the step
  // (Gershgorin on the free rows only, with all columns: still a bound).
  mass_step_[n] = fixed_[n] == kFixAll ? kInf : mass_[n];
}

void Solids::release(Index node, std::uint8_t dofs) {
  RB_CHECK(node >= 0 && node < n_nodes(), "release: node " << node << " outside [0, " << n_nodes() << ")");
  const auto n = std::size_t(node);
  fixed_[n] = std::uint8_t(fixed_[n] & ~dofs & kFixAll);
  mass_step_[n] = fixed_[n] == kFixAll ? kInf : mass_[n];
}

void Solids::evaluate_state() {
  evaluate_forces();
  dt_last_ = 0.0;  // the velocities are full-step ones now
}

double gravity_ramp_factor(double t, double T) {
  if (!(T > 0) || t >= T) return 1.0;
  return 0.5 * (1.0 - std::cos(std::numbers::pi * std::max(t, 0.0) / T));
}

void Solids::evaluate_forces() {
  const double T = opt_.gravity_ramp_s, ramp = gravity_ramp_factor(t_n_, T);
  const Vec3 g0 = opt_.gravity_m_s2;
  const Vec3 g{ramp * g0[0], ramp * g0[1], ramp * g0[2]};
  double ep0 = 0.0, ep0_structures = 0.0;  // −Σ m g0·(x − X): Ep at full gravity (all nodes; structures')
  // The owned nodes only (all of them when not distributed): the others are the owners' copies.
  for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
    const double m = mass_[n];
    fx_ext_[n] = m * g[0], fy_ext_[n] = m * g[1], fz_ext_[n] = m * g[2];
    fx_int_[n] = 0.0, fy_int_[n] = 0.0, fz_int_[n] = 0.0;
    const double ep = -m * (g0[0] * (mesh_.x[n] - mesh_.X[n]) + g0[1] * (mesh_.y[n] - mesh_.Y[n]) +
                            g0[2] * (mesh_.z[n] - mesh_.Z[n]));
    ep0 += ep;
    if (node_structure_[n] >= 0) ep0_structures += ep;
  }
  potential_n_ = ramp * ep0;
  potential_structures_n_ = ramp * ep0_structures;
  // The stage: d(Ek + Ep)/dt = ṙ ep0 + (the other forces' power), so the ramp does the work ṙ ep0.
  ramp_power_ = 0.0, damp_power_ = 0.0;
  if (T > 0 && t_n_ < T) {
    ramp_power_ = 0.5 * std::numbers::pi / T * std::sin(std::numbers::pi * t_n_ / T) * ep0;
    const double c = opt_.equilibrium_damping_1_s;
    if (c > 0)
      for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
        const double cm = c * mass_[n];
        fx_ext_[n] -= cm * vx_[n], fy_ext_[n] -= cm * vy_[n], fz_ext_[n] -= cm * vz_[n];
        damp_power_ += cm * (vx_[n] * vx_[n] + vy_[n] * vy_[n] + vz_[n] * vz_[n]);
      }
  }
  Hex8ForceOptions o;
  o.bulk_viscosity = opt_.bulk_viscosity;
  o.v = {vx_, vy_, vz_};
  Hex8ForceResult res;
  strain_structures_n_ = 0.0;
  for (const auto& r : runs_own_) {
    const Hex8ForceResult one = internal_forces(ref_, mesh_.hex, laws_[std::size_t(r.material)], r.range,
                                                {mesh_.x, mesh_.y, mesh_.z}, {fx_int_, fy_int_, fz_int_}, o);
    if (r.structure) strain_structures_n_ += one.strain_energy_J;
    res.merge(one);
  }
  last_ = res;
}

// ---- the phases ---------------------------------------------------------------------------------

StableStep Solids::stable_step() const {
  StableStep s;
  // The bulk viscosity's ξ: the largest over all ranks' elements when distributed, so that the
  // step does not depend on the rank count (collective: before any return).
  double xi = opt_.bulk_viscosity ? std::max(opt_.bulk_viscosity->c1, last_.max_damping_ratio) : 0.0;
  if (distributed_) MPI_Allreduce(MPI_IN_PLACE, &xi, 1, MPI_DOUBLE, MPI_MAX, comm_);
  if (mesh_.nodes() == 0) return s;
  Index node = -1;
  s.dt = kInf;
  for (const auto& [n0, n1] : own_node_runs_) {
    Index who = -1;
    const double dt = stable_step_from_gershgorin(std::span<const double>(mass_step_).subspan(n0, n1 - n0),
                                                  std::span<const double>(g_work_).subspan(n0, n1 - n0), &who);
    if (who >= 0 && dt < s.dt) s.dt = dt, node = who + Index(n0);
  }
  if (node < 0) return s;  // nothing stiff: no limit from the solids
  s.who = "lagrange.gershgorin";
  const auto n = std::size_t(node);
  s.where = fmt::format("node {} (block {}) at ({:.6g}, {:.6g}, {:.6g}) m", node, node_block_[n], mesh_.x[n],
                        mesh_.y[n], mesh_.z[n]);
  // What the other modules added to the node's sum (cohesive and contact springs, the contact
  // dashpots' factor 1/φ²): the step there is √(g_elements / g) of the elements' own, of which φ
  // is the dashpots'.
  if (g_elem_[n] > 0 && g_work_[n] > g_elem_[n] * (1 + 1e-12)) {
    const double phi2 = phi2_[n];
    s.where += fmt::format(", x {:.4f} for springs", std::sqrt(g_elem_[n] / (g_work_[n] * phi2)));
    if (phi2 < 1) s.where += fmt::format(", x {:.4f} for contact damping", std::sqrt(phi2));
  }
  if (opt_.bulk_viscosity) {
    // Damping lowers the central-difference limit to (2/ω)(√(1+ξ²) − ξ); ξ ≥ c1 in any element
    // that compresses, and ξ_max of the last evaluation (one step old) beyond that.
    s.dt *= damped_factor(xi);
    s.where += fmt::format(", x {:.4f} for bulk viscosity (xi = {:.3g})", damped_factor(xi), xi);
  }
  return s;
}

void Solids::compute_forces(const StepContext& s) {
  std::copy(g_elem_.begin(), g_elem_.end(), g_work_.begin());
  t_n_ = s.t;
  evaluate_forces();
  const double T = opt_.gravity_ramp_s;
  // Logged at the step that crosses T (not again after a restart past it).
  if (T > 0 && !released_logged_ && s.t >= T && s.t - s.dt_prev < T) {
    released_logged_ = true;
    int rank = 0;
    MPI_Comm_rank(comm_, &rank);
    if (rank == 0)
      spdlog::info("equilibrium stage over at t = {:.6g} s (step {}): full gravity{}; the blocks are released", s.t,
                   s.step, opt_.equilibrium_damping_1_s > 0 ? ", kinetic damping off" : "");
  }
}

void Solids::add_support_force(std::size_t n, double scale, double* R) const {
  const std::uint8_t c = fixed_[n];
  if (c & kFixX) R[0] -= scale * (fx_ext_[n] - fx_int_[n]);
  if (c & kFixY) R[1] -= scale * (fy_ext_[n] - fy_int_[n]);
  if (c & kFixZ) R[2] -= scale * (fz_ext_[n] - fz_int_[n]);
}

double Solids::acceleration(std::size_t n, int axis) const {
  // Constrained components have a prescribed (constant) velocity: a = 0.
  if (fixed_[n] & (1u << axis)) return 0.0;
  const double f = axis == 0 ? fx_ext_[n] - fx_int_[n] : axis == 1 ? fy_ext_[n] - fy_int_[n] : fz_ext_[n] - fz_int_[n];
  return f * inv_mass_[n];
}

void Solids::advance(const StepContext& s) {
  const double dt = s.dt, dt_mid = s.dt_mid(), half_prev = 0.5 * s.dt_prev;

  double* x = mesh_.x.data();
  double* y = mesh_.y.data();
  double* z = mesh_.z.data();
  double reaction_power = 0.0;  // W, Σ R·v̄ of the prescribed components at x(n), R = −(f_ext − f_int)
  for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
    const std::uint8_t c = fixed_[n];
    const double k = dt_mid * inv_mass_[n];
    const double Fx = fx_ext_[n] - fx_int_[n], Fy = fy_ext_[n] - fy_int_[n], Fz = fz_ext_[n] - fz_int_[n];
    if (c == 0) {
      vx_[n] += k * Fx;
      vy_[n] += k * Fy;
      vz_[n] += k * Fz;
    } else {
      // A prescribed component keeps its velocity; its reaction R = −F does work R·v̄.
      if (c & kFixX) {
        reaction_power -= Fx * vx_[n];
      } else {
        vx_[n] += k * Fx;
      }
      if (c & kFixY) {
        reaction_power -= Fy * vy_[n];
      } else {
        vy_[n] += k * Fy;
      }
      if (c & kFixZ) {
        reaction_power -= Fz * vz_[n];
      } else {
        vz_[n] += k * Fz;
      }
    }
    x[n] += dt * vx_[n];
    y[n] += dt * vy_[n];
    z[n] += dt * vz_[n];
  }
  // Cumulative terms by the trapezoidal rule; the *_state_ values belong to x(n).
  const double bulk_power = last_.bulk_viscosity_power_W;
  bulk_state_ = bulk_acc_ + half_prev * bulk_power;
  bulk_acc_ += dt_mid * bulk_power;
  ramp_state_ = ramp_acc_ + half_prev * ramp_power_;
  ramp_acc_ += dt_mid * ramp_power_;
  damp_state_ = damp_acc_ + half_prev * damp_power_;
  damp_acc_ += dt_mid * damp_power_;
  work_state_ = work_acc_ + half_prev * reaction_power;
  work_acc_ += dt_mid * reaction_power;
  // The structures' support impulse R(n) Δt_mid, R = −(f_ext − f_int) on the held components.
  if (!held_structure_nodes_.empty()) {
    for (const Index q : held_structure_nodes_)
      add_support_force(std::size_t(q), dt_mid, impulse_.data() + 3 * std::size_t(node_structure_[std::size_t(q)]));
  }
  impulse_time_ += dt_mid;
  dt_last_ = dt;
  if (distributed_) exchange_owned();
}

template <class T>
void Solids::exchange_node_arrays(std::initializer_list<T*> arrays, MPI_Datatype type, std::vector<T>& send,
                                  std::vector<T>& recv) const {
  // Pack this rank's runs (array by array), gather every rank's packs, unpack the others' runs.
  const std::size_t na = arrays.size();
  send.resize(na * n_owned_nodes_);
  std::size_t k = 0;
  for (T* a : arrays)
    for (const auto& [n0, n1] : own_node_runs_)
      for (std::size_t n = n0; n < n1; ++n) send[k++] = a[n];
  const int size = int(rank_node_runs_.size());
  exchange_counts_.resize(std::size_t(size)), exchange_firsts_.resize(std::size_t(size));
  int total = 0;
  for (int r = 0; r < size; ++r) {
    exchange_counts_[std::size_t(r)] = int(na) * rank_node_count_[std::size_t(r)];
    exchange_firsts_[std::size_t(r)] = total;
    total += exchange_counts_[std::size_t(r)];
  }
  recv.resize(std::size_t(total));
  MPI_Allgatherv(send.data(), int(send.size()), type, recv.data(), exchange_counts_.data(), exchange_firsts_.data(), type,
                 comm_);
  for (int r = 0; r < size; ++r) {
    if (r == rank_) continue;
    std::size_t q = std::size_t(exchange_firsts_[std::size_t(r)]);
    for (T* a : arrays)
      for (const auto& [n0, n1] : rank_node_runs_[std::size_t(r)])
        for (std::size_t n = n0; n < n1; ++n) a[n] = recv[q++];
  }
}

std::size_t Solids::owned_block_count() const {
  std::size_t k = 0;
  for (const int r : block_owner_) k += r == rank_ ? 1 : 0;
  return k;
}

void Solids::exchange_owned() {
  exchange_node_arrays<double>({mesh_.x.data(), mesh_.y.data(), mesh_.z.data(), vx_.data(), vy_.data(), vz_.data()},
                               MPI_DOUBLE, send_d_, recv_d_);
}

std::optional<HealthFault> Solids::check_health() const {
  // Branch-free scan first (NaN and ±Inf fail |a| <= max), then locate.
  bool bad = false;
  const double big = std::numeric_limits<double>::max();
  for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n)
    bad |= !(std::abs(mesh_.x[n]) <= big) | !(std::abs(mesh_.y[n]) <= big) | !(std::abs(mesh_.z[n]) <= big) |
           !(std::abs(vx_[n]) <= big) | !(std::abs(vy_[n]) <= big) | !(std::abs(vz_[n]) <= big);
  if (bad)
    for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
      const double p[3] = {mesh_.x[n], mesh_.y[n], mesh_.z[n]}, v[3] = {vx_[n], vy_[n], vz_[n]};
      for (int a = 0; a < 3; ++a) {
        const bool bp = !std::isfinite(p[a]), bv = !std::isfinite(v[a]);
        if (bp || bv)
          return HealthFault{bp ? "NaN/Inf in node position" : "NaN/Inf in node velocity",
                             fmt::format("node {} (block {}), component {}, reference position", n, node_block_[n],
                                         "xyz"[a]),
                             {mesh_.X[n], mesh_.Y[n], mesh_.Z[n]},
                             bp ? p[a] : v[a]};
      }
    }
  if (last_.n_inverted > 0) {
    // The count is from the force evaluation at x(n); its positions are x(n+1) − Δt(n+1) v(n+½)
    // (x itself before the first step or after evaluate_state()).
    const Index e = last_.first_inverted;
    const Index* nodes = mesh_.hex.data() + 8 * e;
    double p[kHex8Nodes][3];
    Vec3 c{0, 0, 0};
    for (int a = 0; a < kHex8Nodes; ++a) {
      const auto n = std::size_t(nodes[a]);
      p[a][0] = mesh_.x[n] - dt_last_ * vx_[n];
      p[a][1] = mesh_.y[n] - dt_last_ * vy_[n];
      p[a][2] = mesh_.z[n] - dt_last_ * vz_[n];
      for (std::size_t i = 0; i < 3; ++i) c[i] += p[a][i] / kHex8Nodes;
    }
    double J_min = kInf;
    for (int g = 0; g < kHex8Gauss; ++g) {
      const auto gx = ref_.dN_dX(e, g), gy = ref_.dN_dY(e, g), gz = ref_.dN_dZ(e, g);
      Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
      for (int a = 0; a < kHex8Nodes; ++a)
        for (int i = 0; i < 3; ++i) {
          const double r = p[a][i] - p[0][i];  // relative to node 0, as the kernel does
          F(i, 0) += r * gx[std::size_t(a)], F(i, 1) += r * gy[std::size_t(a)], F(i, 2) += r * gz[std::size_t(a)];
        }
      J_min = std::min(J_min, F.determinant());
    }
    return HealthFault{"inverted element, min det F",
                       fmt::format("element {} (block {}; {} inverted element{}), centroid", e,
                                   mesh_.elem_block[std::size_t(e)], last_.n_inverted,
                                   last_.n_inverted > 1 ? "s" : ""),
                       c, J_min};
  }
  return std::nullopt;
}

// ---- energies, history, fields --------------------------------------------------------------------

SolidsSummary Solids::summary() const {
  SolidsSummary E;
  std::fill(block_px_.begin(), block_px_.end(), 0.0);
  std::fill(block_py_.begin(), block_py_.end(), 0.0);
  std::fill(block_pz_.begin(), block_pz_.end(), 0.0);
  // Full-step velocity of the ledger's state: v(n) = v(n+½) − ½ Δt(n+1) a(n)  (= v(0) before a step).
  const double h = 0.5 * dt_last_;
  double ek = 0.0, ek_structures = 0.0;
  for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
    const double v[3] = {vx_[n] - h * acceleration(n, 0), vy_[n] - h * acceleration(n, 1),
                         vz_[n] - h * acceleration(n, 2)};
    const double m = mass_[n];
    const double e = 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    (node_structure_[n] < 0 ? ek : ek_structures) += e;
    const auto b = std::size_t(node_block_[n]);
    block_px_[b] += m * v[0], block_py_[b] += m * v[1], block_pz_[b] += m * v[2];
  }
  double et = 0.0;
  for (std::size_t b = 0; b < block_mass_.size(); ++b) {
    if (!owns_block(b)) continue;
    E.momentum_kg_m_s[0] += block_px_[b], E.momentum_kg_m_s[1] += block_py_[b], E.momentum_kg_m_s[2] += block_pz_[b];
    if (mesh_.structure_of(b) >= 0) continue;
    et += 0.5 * (block_px_[b] * block_px_[b] + block_py_[b] * block_py_[b] + block_pz_[b] * block_pz_[b]) /
          block_mass_[b];
  }
  E.kinetic = ek;
  E.translational = et;
  E.rotational = ek - et;
  E.potential = potential_n_ - potential_structures_n_;
  E.strain = last_.strain_energy_J - strain_structures_n_;
  E.kinetic_structures = ek_structures;
  E.potential_structures = potential_structures_n_;
  E.strain_structures = strain_structures_n_;
  E.bulk_viscosity = bulk_state_;
  E.work = work_state_;
  E.equilibrium_damping = damp_state_;
  E.work_gravity_ramp = ramp_state_;
  return E;
}

void Solids::energy(Ledger& ledger) const {
  // Every rank adds the same terms in the same order (the driver sums them by position).
  const SolidsSummary E = summary();
  ledger.add("Ek_blocks", Ledger::Role::Stored, E.kinetic);
  ledger.add("Ep_blocks", Ledger::Role::Stored, E.potential);
  ledger.add("Es_blocks", Ledger::Role::Stored, E.strain);
  ledger.add("bulk_viscosity_blocks", Ledger::Role::Dissipated, E.bulk_viscosity);
  ledger.add("work_prescribed_blocks", Ledger::Role::Work, E.work);
  if (!structure_names_.empty()) {
    // Only with structures (the columns of other runs stay as they were).
    ledger.add("Ek_structures", Ledger::Role::Stored, E.kinetic_structures);
    ledger.add("Ep_structures", Ledger::Role::Stored, E.potential_structures);
    ledger.add("Es_structures", Ledger::Role::Stored, E.strain_structures);
  }
  if (opt_.gravity_ramp_s > 0) {
    // Only with an equilibrium stage (the columns of other runs stay as they were).
    ledger.add("damping_equilibrium_blocks", Ledger::Role::Dissipated, E.equilibrium_damping);
    ledger.add("work_gravity_ramp_blocks", Ledger::Role::Work, E.work_gravity_ramp);
  }
}

void Solids::history(HistoryRow& row) const {
  const SolidsSummary E = summary();
  double ek = E.kinetic, ek_global = 0.0;
  MPI_Allreduce(&ek, &ek_global, 1, MPI_DOUBLE, MPI_SUM, comm_);
  const double M = mass_total_global_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double mx = 0, my = 0, mz = 0, front = -kInf, m_local = 0, v2_max = 0;
  for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
    if (node_structure_[n] >= 0) continue;
    const double m = mass_[n];
    m_local += m;
    mx += m * mesh_.x[n], my += m * mesh_.y[n], mz += m * mesh_.z[n];
    front = std::max(front, mesh_.x[n]);
    v2_max = std::max(v2_max, vx_[n] * vx_[n] + vy_[n] * vy_[n] + vz_[n] * vz_[n]);
  }
  row.set("blocks", double(rock_blocks_));
  row.set("blocks_mass_kg", m_local);
  // v̄ = √(2 Ek / m_t) over all ranks: reduced here, so every rank emits the same value (Max).
  row.set("v_bar_blocks_m_s", M > 0 ? std::sqrt(2.0 * ek_global / M) : nan, HistoryRow::Reduce::Max);
  row.set("Ek_trans_blocks_J", E.translational);
  row.set("Ek_rot_blocks_J", E.rotational);
  // Centre of mass: Σ_ranks (Σ m x) / m_t is a plain sum, with m_t known on every rank.
  row.set("blocks_com_x_m", M > 0 ? mx / M : nan);
  row.set("blocks_com_y_m", M > 0 ? my / M : nan);
  row.set("blocks_com_z_m", M > 0 ? mz / M : nan);
  row.set("blocks_front_x_m", front, HistoryRow::Reduce::Max);
  // The fastest node of the rock blocks: blocks flung out of a pile show here first.
  row.set("v_max_blocks_m_s", std::sqrt(v2_max), HistoryRow::Reduce::Max);
  row.set("momentum_blocks_x_kg_m_s", E.momentum_kg_m_s[0]);
  row.set("momentum_blocks_y_kg_m_s", E.momentum_kg_m_s[1]);
  row.set("momentum_blocks_z_kg_m_s", E.momentum_kg_m_s[2]);
  if (structure_names_.empty()) return;
  // Structures: the supports' force on each (R = −(f_ext − f_int) over its held components; its
  // mean since the previous row, from the impulse; at the first row the value at x(n)) and its
  // largest displacement |x − X|.
  const std::size_t ns = structure_names_.size();
  std::fill(structure_scratch_.begin(), structure_scratch_.end(), 0.0);
  structure_scratch_.resize(4 * ns, 0.0);
  for (const auto& [run0, run1] : own_node_runs_) for (std::size_t n = run0; n < run1; ++n) {
    const std::int32_t i = node_structure_[n];
    if (i < 0) continue;
    double* r = structure_scratch_.data() + 4 * std::size_t(i);
    const double ux = mesh_.x[n] - mesh_.X[n], uy = mesh_.y[n] - mesh_.Y[n], uz = mesh_.z[n] - mesh_.Z[n];
    r[3] = std::max(r[3], std::sqrt(ux * ux + uy * uy + uz * uz));
  }
  const double span = impulse_time_ - row_impulse_time_;
  if (span > 0)
    for (std::size_t i = 0; i < 3 * ns; ++i) structure_scratch_[4 * (i / 3) + i % 3] = (impulse_[i] - row_impulse_[i]) / span;
  else  // no step since the previous row (the first one): the force itself
    for (const Index q : held_structure_nodes_)
      add_support_force(std::size_t(q), 1.0, structure_scratch_.data() + 4 * std::size_t(node_structure_[std::size_t(q)]));
  row_impulse_ = impulse_, row_impulse_time_ = impulse_time_;
  for (std::size_t i = 0; i < ns; ++i) {
    const double* r = structure_scratch_.data() + 4 * i;
    const std::string& name = structure_names_[i];
    row.set("reaction_" + name + "_x_N", r[0]);
    row.set("reaction_" + name + "_y_N", r[1]);
    row.set("reaction_" + name + "_z_N", r[2]);
    row.set("displacement_max_" + name + "_m", r[3], HistoryRow::Reduce::Max);
  }
}

void Solids::write_fields(FieldSink& sink) const {
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (distributed_ && rank != 0) {
    // Rank 0 holds every block's x and v after the exchange and writes the whole mesh; the others
    // give an empty piece with the same arrays.
    MeshPiece p;
    p.name = "blocks";
    const std::span<const double> none;
    p.point_data = {{"displacement_m", {none, none, none}}, {"velocity_m_s", {none, none, none}}};
    p.cell_data = {{"block_id", {none}},
                   {"material_id", {none}},
                   {"cauchy_stress_Pa", {none, none, none, none, none, none}},
                   {"von_mises_Pa", {none}}};
    for (const auto& a : extra_cells_) {
      FieldArray e = a;
      for (auto& c : e.components) c = none;
      p.cell_data.push_back(e);
    }
    sink.mesh(p);
    return;
  }
  const std::size_t nn = mesh_.nodes(), ne = mesh_.elements();
  if (out_ux_.size() != nn) out_ux_.resize(nn), out_uy_.resize(nn), out_uz_.resize(nn);
  if (out_vm_.size() != ne)
    for (auto* v : {&out_sxx_, &out_syy_, &out_szz_, &out_sxy_, &out_syz_, &out_szx_, &out_vm_}) v->resize(ne);
  // Elastic Cauchy stress at the current positions (the force output goes to the scratch that
  // then takes the displacement).
  std::fill(out_ux_.begin(), out_ux_.end(), 0.0);
  std::fill(out_uy_.begin(), out_uy_.end(), 0.0);
  std::fill(out_uz_.begin(), out_uz_.end(), 0.0);
  Hex8ForceOptions o;
  o.cauchy = {out_sxx_, out_syy_, out_szz_, out_sxy_, out_syz_, out_szx_};
  for (const auto& r : runs_)
    internal_forces(ref_, mesh_.hex, laws_[std::size_t(r.material)], r.range, positions(),
                    {out_ux_, out_uy_, out_uz_}, o);
  for (std::size_t e = 0; e < ne; ++e) {
    const double dxy = out_sxx_[e] - out_syy_[e], dyz = out_syy_[e] - out_szz_[e], dzx = out_szz_[e] - out_sxx_[e];
    out_vm_[e] = std::sqrt(0.5 * (dxy * dxy + dyz * dyz + dzx * dzx) +
                           3.0 * (out_sxy_[e] * out_sxy_[e] + out_syz_[e] * out_syz_[e] + out_szx_[e] * out_szx_[e]));
  }
  for (std::size_t n = 0; n < nn; ++n) {
    out_ux_[n] = mesh_.x[n] - mesh_.X[n];
    out_uy_[n] = mesh_.y[n] - mesh_.Y[n];
    out_uz_[n] = mesh_.z[n] - mesh_.Z[n];
  }
  MeshPiece p;
  p.name = "blocks";
  p.x = mesh_.x;
  p.y = mesh_.y;
  p.z = mesh_.z;
  p.connectivity = mesh_.hex;
  p.point_data = {{"displacement_m", {out_ux_, out_uy_, out_uz_}}, {"velocity_m_s", {vx_, vy_, vz_}}};
  p.cell_data = {{"block_id", {block_id_}},
                 {"material_id", {material_id_}},
                 {"cauchy_stress_Pa", {out_sxx_, out_syy_, out_szz_, out_sxy_, out_syz_, out_szx_}},
                 {"von_mises_Pa", {out_vm_}}};
  for (const auto& a : extra_cells_) p.cell_data.push_back(a);
  sink.mesh(p);
}

void Solids::add_cell_field(std::string name, std::span<const double> values) {
  RB_CHECK(values.size() == mesh_.elements(), "cell field '" << name << "': " << values.size() << " values for "
                                                             << mesh_.elements() << " elements");
  extra_cells_.push_back({std::move(name), {values}});
}

SolidsOptions solids_options(const CaseConfig& cfg) {
  SolidsOptions o;
  o.gravity_m_s2 = cfg.gravity;
  if (cfg.lagrange && (cfg.lagrange->bulk_linear > 0 || cfg.lagrange->bulk_quadratic > 0))
    o.bulk_viscosity = BulkViscosity{cfg.lagrange->bulk_linear, cfg.lagrange->bulk_quadratic};
  else
    o.bulk_viscosity.reset();
  if (cfg.lagrange) {
    o.gravity_ramp_s = cfg.lagrange->gravity_ramp;
    o.equilibrium_damping_1_s = cfg.lagrange->equilibrium_damping;
  }
  return o;
}

}  // namespace rb::lagrange
