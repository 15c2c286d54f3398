// riverblock — the contact's part of a checkpoint (docs/checkpoint.md).
//
// After the force phase of step n the contact holds what the next step reads:
//   * the points of x(n) (cur_), which become the previous step's points: their feature keys and
//     normals find the history of the next points, their tangential springs, penetration rates
//     and damping forces are that history, and their nodes, weights and stiffness give the last
//     half step of a point that ends (contact.hpp, "Ledger");
//   * the Verlet lists and the positions they were built at (the rebuild test), and whether
//     they were built at all;
//   * the stiffness memory of the stable step: per node the remembered stiffness and damping and
//     the step its stiffness last reached them, the list of nodes with a memory (in its order),
//     and the counter of force evaluations that applied forces;
//   * the block pairs excluded while a cohesive interface joins them;
//   * the cumulative friction and damping dissipation, the penalty energy and the statistics of
//     the last evaluation (the ledger and history of a row written before the next step).
// Everything is saved as it is, so the continuation is bitwise that of the uninterrupted run.
// Each rank writes its own points (distributed blocks: those of the pairs it evaluates); a rank
// without blocks writes empty pieces.
// Rebuilt (constant) from the case: the block and terrain geometry, the stiffness and masses.
// Scratch of one evaluation (the per-step node stiffness, the ordering of the
// previous points, the manifold counts, the geometry of x(n)) is recomputed by the next one.
#include <array>

#include "core/error.hpp"
#include "coupling/contact.hpp"

namespace rb::coupling {

namespace {

// Sizes of the variable-length lists, one record per rank with blocks.
enum : std::size_t { kPoints, kBlockPairs, kTerrainPairs, kMemNodes, kExcluded, kCount, kBuilt, kSizes };
constexpr std::size_t kStats = 15;  // doubles of the statistics record

template <class T>
std::vector<std::int64_t> widen(const std::vector<T>& v) {
  return std::vector<std::int64_t>(v.begin(), v.end());
}

template <class T>
void narrow(const std::vector<std::int64_t>& in, std::vector<T>& out) {
  out.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = T(in[i]);
}

}  // namespace

void Contact::save_state(StateWriter& w) const {
  const bool mine = !node0_.empty();
  const Points& P = cur_;
  std::vector<std::int64_t> sizes;
  if (mine)
    sizes = {std::int64_t(P.size()),      std::int64_t(bb_pairs_.size()),  std::int64_t(bt_pairs_.size()),
             std::int64_t(mem_nodes_.size()), std::int64_t(excluded_.size()), count_,
             built_ ? 1 : 0};
  w.pieces("sizes", std::span<const std::int64_t>(sizes));

  // The points of x(n).
  const std::pair<const char*, const std::vector<double>*> point_reals[] = {
      {"point_w_a", &P.w_a},     {"point_w_b", &P.w_b},     {"point_nx", &P.nx},
      {"point_ny", &P.ny},       {"point_nz", &P.nz},       {"point_depth_m", &P.depth},
      {"point_px_m", &P.px},     {"point_py_m", &P.py},     {"point_pz_m", &P.pz},
      {"point_k_N_m", &P.k},     {"point_mu", &P.mu},       {"point_m_eff_kg", &P.m_eff},
      {"point_sx_m", &P.sx},     {"point_sy_m", &P.sy},     {"point_sz_m", &P.sz},
      {"point_ddot_m_s", &P.ddot}, {"point_fd_N", &P.fd},   {"point_ddot_prev_m_s", &P.ddot_prev},
      {"point_fd_prev_N", &P.fd_prev}, {"point_offset_m", &P.off}};
  for (const auto& [name, v] : point_reals) w.pieces(name, std::span<const double>(*v));
  const std::pair<const char*, std::vector<std::int64_t>> point_ints[] = {
      {"point_key_a", P.key_a},          {"point_key_b", P.key_b},         {"point_kind", widen(P.kind)},
      {"point_na", widen(P.na)},         {"point_nb", widen(P.nb)},        {"point_node_a", P.node_a},
      {"point_node_b", P.node_b},        {"point_manifold", widen(P.manifold)}, {"point_block", widen(P.block)},
      {"point_has_prev", widen(P.has_prev)}, {"point_matched", widen(P.matched)},
      {"point_lateral", widen(P.lat)}, {"point_face", widen(P.face)}};
  for (const auto& [name, v] : point_ints) w.pieces(name, std::span<const std::int64_t>(v));

  // Verlet lists and where they were built.
  std::vector<std::int64_t> bb, bt;
  for (const auto& [a, b] : bb_pairs_) bb.push_back(a), bb.push_back(b);
  for (const auto& [a, b] : bt_pairs_) bt.push_back(a), bt.push_back(b);
  w.pieces("block_pairs", std::span<const std::int64_t>(bb));
  w.pieces("block_terrain_pairs", std::span<const std::int64_t>(bt));
  w.pieces("x_build_m", std::span<const double>(x_build_));
  w.pieces("y_build_m", std::span<const double>(y_build_));
  w.pieces("z_build_m", std::span<const double>(z_build_));

  // Stiffness memory of the stable step.
  w.pieces("node_k_memory_N_m", std::span<const double>(node_kmem_));
  w.pieces("node_c_memory_N_s_m", std::span<const double>(node_cmem_));
  w.pieces("node_loaded_step", std::span<const std::int64_t>(node_loaded_));
  w.pieces("memory_nodes", std::span<const std::int64_t>(mem_nodes_));
  w.pieces("excluded_pairs", std::span<const std::int64_t>(excluded_));

  // Ledger terms and the statistics of the last evaluation.
  w.per_rank("penalty_energy_J", e_pen_);
  w.per_rank("friction_J", d_fric_);
  w.per_rank("damping_J", d_damp_);
  w.per_rank("onset_J", onset_J_);
  w.per_rank("offset_J", offset_J_);
  w.per_rank("onset_entry_J", onset_entry_J_);
  w.per_rank("offset_exit_J", offset_exit_J_);
  w.per_rank("onset_depth_rel", onset_depth_rel_);  // the deepest new point since the last history row
  std::vector<double> st;
  if (mine) {
    const ContactStats& s = stats_;
    st = {double(s.points),          double(s.points_block_block), double(s.points_block_terrain),
          double(s.edge_points),     double(s.pairs_block_block),  double(s.pairs_block_terrain),
          double(s.pair_evaluations), double(s.rebuilds),          s.area_block_terrain_m2,
          s.max_depth_m,             s.max_depth_rel,              s.max_depth_at[0],
          s.max_depth_at[1],         s.max_depth_at[2],            double(s.max_depth_block)};
  }
  w.pieces("stats_record", std::span<const double>(st));
}

void Contact::load_state(StateReader& r) {
  const bool mine = !node0_.empty();
  std::vector<std::int64_t> sizes(mine ? std::size_t(kSizes) : 0);
  r.pieces("sizes", std::span<std::int64_t>(sizes));
  const auto n = mine ? std::size_t(sizes[kPoints]) : 0;
  const auto n_bb = mine ? std::size_t(sizes[kBlockPairs]) : 0, n_bt = mine ? std::size_t(sizes[kTerrainPairs]) : 0;
  const auto n_mem = mine ? std::size_t(sizes[kMemNodes]) : 0, n_ex = mine ? std::size_t(sizes[kExcluded]) : 0;
  const std::size_t nb = node0_.size(), nn = node_kmem_.size();

  Points& P = cur_;
  const std::pair<const char*, std::vector<double>*> point_reals[] = {
      {"point_w_a", &P.w_a},     {"point_w_b", &P.w_b},     {"point_nx", &P.nx},
      {"point_ny", &P.ny},       {"point_nz", &P.nz},       {"point_depth_m", &P.depth},
      {"point_px_m", &P.px},     {"point_py_m", &P.py},     {"point_pz_m", &P.pz},
      {"point_k_N_m", &P.k},     {"point_mu", &P.mu},       {"point_m_eff_kg", &P.m_eff},
      {"point_sx_m", &P.sx},     {"point_sy_m", &P.sy},     {"point_sz_m", &P.sz},
      {"point_ddot_m_s", &P.ddot}, {"point_fd_N", &P.fd},   {"point_ddot_prev_m_s", &P.ddot_prev},
      {"point_fd_prev_N", &P.fd_prev}};
  for (const auto& [name, v] : point_reals) {
    v->assign(v == &P.w_a || v == &P.w_b ? 4 * n : n, 0.0);
    r.pieces(name, std::span<double>(*v));
  }
  // The vertex–face points' stress-free offsets (session 13); before them none.
  P.off.assign(n, 0.0);
  if (r.has("point_offset_m")) r.pieces("point_offset_m", std::span<double>(P.off));
  auto ints = [&](const char* name, std::size_t count) {
    std::vector<std::int64_t> v(count);
    r.pieces(name, std::span<std::int64_t>(v));
    return v;
  };
  P.key_a = ints("point_key_a", n);
  P.key_b = ints("point_key_b", n);
  narrow(ints("point_kind", n), P.kind);
  narrow(ints("point_na", n), P.na);
  narrow(ints("point_nb", n), P.nb);
  P.node_a = ints("point_node_a", 4 * n);
  P.node_b = ints("point_node_b", 4 * n);
  narrow(ints("point_manifold", n), P.manifold);
  narrow(ints("point_block", n), P.block);
  narrow(ints("point_has_prev", n), P.has_prev);
  narrow(ints("point_matched", n), P.matched);
  // Band-entry mode of the vertex–face points (session 7); checkpoints before it have none: 0.
  if (r.has("point_lateral"))
    narrow(ints("point_lateral", n), P.lat);
  else
    P.lat.assign(n, 0);
  // The face of a vertex–face point (session 13); before it none: no face kept for one step.
  if (r.has("point_face"))
    narrow(ints("point_face", n), P.face);
  else
    P.face.assign(n, kNoFace);
  prev_.clear();

  const auto bb = ints("block_pairs", 2 * n_bb), bt = ints("block_terrain_pairs", 2 * n_bt);
  bb_pairs_.resize(n_bb), bt_pairs_.resize(n_bt);
  sep_axis_.assign(n_bb, kNoAxis);
  for (std::size_t p = 0; p < n_bb; ++p) bb_pairs_[p] = {std::int32_t(bb[2 * p]), std::int32_t(bb[2 * p + 1])};
  for (std::size_t p = 0; p < n_bt; ++p) bt_pairs_[p] = {std::int32_t(bt[2 * p]), std::int32_t(bt[2 * p + 1])};
  const bool built = mine && sizes[kBuilt] != 0;
  for (auto* v : {&x_build_, &y_build_, &z_build_}) v->assign(built ? nn : 0, 0.0);
  r.pieces("x_build_m", std::span<double>(x_build_));
  r.pieces("y_build_m", std::span<double>(y_build_));
  r.pieces("z_build_m", std::span<double>(z_build_));
  built_ = built;
  ++list_epoch_;  // the restored points' manifolds: find_history searches all of them once

  r.pieces("node_k_memory_N_m", std::span<double>(node_kmem_));
  r.pieces("node_c_memory_N_s_m", std::span<double>(node_cmem_));
  r.pieces("node_loaded_step", std::span<std::int64_t>(node_loaded_));
  mem_nodes_ = ints("memory_nodes", n_mem);
  excluded_ = ints("excluded_pairs", n_ex);
  bb_excluded_stale_ = true;
  active_stale_ = true, geom_all_ = true;
  count_ = mine ? sizes[kCount] : 0;

  e_pen_ = r.per_rank_share("penalty_energy_J");
  d_fric_ = r.per_rank_share("friction_J");
  d_damp_ = r.per_rank_share("damping_J");
  if (r.has("onset_J")) onset_J_ = r.per_rank_share("onset_J"), offset_J_ = r.per_rank_share("offset_J");
  if (r.has("onset_entry_J"))  // session 16; before it none counted
    onset_entry_J_ = r.per_rank_share("onset_entry_J"), offset_exit_J_ = r.per_rank_share("offset_exit_J");
  onset_depth_rel_ = r.has("onset_depth_rel") ? r.per_rank_share("onset_depth_rel") : 0.0;
  std::vector<double> st(mine ? kStats : 0);
  r.pieces("stats_record", std::span<double>(st));
  if (mine) {
    ContactStats& s = stats_;
    s.points = std::size_t(st[0]), s.points_block_block = std::size_t(st[1]);
    s.points_block_terrain = std::size_t(st[2]), s.edge_points = std::size_t(st[3]);
    s.pairs_block_block = std::size_t(st[4]), s.pairs_block_terrain = std::size_t(st[5]);
    s.pair_evaluations = std::size_t(st[6]), s.rebuilds = std::size_t(st[7]);
    s.area_block_terrain_m2 = st[8], s.max_depth_m = st[9], s.max_depth_rel = st[10];
    s.max_depth_at = {st[11], st[12], st[13]};
    s.max_depth_block = std::int32_t(st[14]);
  }

  RB_CHECK(loaded_nodes_.empty(), "contact: per-step node stiffness left over at a restart");
  // Checks of the shapes the case cannot vouch for (a checkpoint of another block set is
  // refused by the solids' node arrays before this point).
  for (std::size_t p = 0; p < n_bb; ++p)
    RB_CHECK(std::size_t(bb_pairs_[p].first) < nb && std::size_t(bb_pairs_[p].second) < nb,
             "contact: checkpoint block pair " << p << " refers to a block beyond the " << nb << " of this case");
  for (std::size_t p = 0; p < n_bt; ++p)
    RB_CHECK(std::size_t(bt_pairs_[p].first) < nb && std::size_t(bt_pairs_[p].second) < terrain_.triangles(),
             "contact: checkpoint block-terrain pair " << p << " does not fit the blocks and terrain of this case");
  for (std::size_t i = 0; i < n; ++i)
    RB_CHECK(std::size_t(P.block[i]) < nb && P.na[i] <= 4 && P.nb[i] <= 4,
             "contact: checkpoint point " << i << " does not fit the blocks of this case");
  for (const auto node : mem_nodes_)
    RB_CHECK(std::size_t(node) < nn, "contact: checkpoint memory node " << node << " beyond the " << nn << " nodes");
  for (std::size_t i = 0; i < n; ++i)
    RB_CHECK(P.manifold[i] >= 0 && std::size_t(P.manifold[i]) < n_bb + nb,
             "contact: checkpoint point " << i << " names manifold " << P.manifold[i] << ", beyond the lists");
  // A checkpoint written before session 16 holds both ranks' copies of a pair across them.
  drop_points_evaluated_elsewhere();
}

}  // namespace rb::coupling
