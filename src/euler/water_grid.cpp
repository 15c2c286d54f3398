#include "euler/water_grid.hpp"

#include <petscdmda.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"

namespace rb::euler {

#define RB_PETSC(call)                                                              \
  do {                                                                              \
    PetscErrorCode rb_ierr_ = (call);                                               \
    RB_CHECK(rb_ierr_ == 0, "PETSc call " #call " failed with error " << rb_ierr_); \
  } while (0)

namespace {

// Top (z, m) of primitive `r` if point x lies inside it, NaN otherwise.
double top_if_inside(const WaterRegion& r, const Vec3& x, double grid_top) {
  if (r.type == WaterRegion::Type::Below) return x[2] < r.level ? std::min(r.level, grid_top) : NAN;
  if (r.type == WaterRegion::Type::Sphere) {
    const double dx = x[0] - r.min[0], dy = x[1] - r.min[1], dz = x[2] - r.min[2];
    return dx * dx + dy * dy + dz * dz < r.level * r.level ? std::min(r.min[2] + r.level, grid_top) : NAN;
  }
  for (int a = 0; a < 3; ++a)
    if (!(x[std::size_t(a)] >= r.min[std::size_t(a)] && x[std::size_t(a)] < r.max[std::size_t(a)])) return NAN;
  return std::min(r.max[2], grid_top);
}

Face face_kind(BoundaryKind k) { return k == BoundaryKind::Wall ? Face::Wall : Face::Open; }

}  // namespace

WaterGrid::WaterGrid(MPI_Comm comm, const EulerConfig& cfg, const Vec3& gravity, const StaticSolid* solid)
    : comm_(comm), cfg_(cfg), gravity_(gravity) {
  eos_ = MieGruneisen{cfg.material.rho0, cfg.material.c0, cfg.material.s, cfg.material.gamma0, cfg.material.p_min};
  params_.h = cfg.h;
  params_.g = gravity;
  params_.bulk_c1 = cfg.bulk_linear;
  params_.bulk_c2 = cfg.bulk_quadratic;
  params_.mu = cfg.material.viscosity;
  params_.interface = cfg.interface_plic ? Interface::Plic : Interface::Thinc;
  params_.dims = double((cfg.cells[0] > 1) + (cfg.cells[1] > 1) + (cfg.cells[2] > 1));
  params_.M_min = 1e-6 * cfg.material.rho0 * cfg.h * cfg.h * cfg.h;
  params_.M_film = 1e-3 * cfg.material.rho0 * cfg.h * cfg.h * cfg.h;
  params_.rho_min = cfg.material.p_min > -INFINITY ? density_for_pressure(eos_, cfg.material.p_min) : 0.0;
  params_.rho_free = density_for_pressure(eos_, std::max(0.0, cfg.material.p_min));
  for (int f = 0; f < 6; ++f) params_.faces[std::size_t(f)] = face_kind(cfg.boundaries[std::size_t(f)]);

  // Rank layout (euler.decomposition, euler/decomposition.hpp): `water` balances the estimated
  // cost of the active tiles over the ranks, `box` takes equal boxes of the smallest exchanged
  // surface. Either way every rank gets at least `width` cells along each split axis (the
  // remap's stencil; PETSc requires it).
  constexpr long width = 3;
  int size = 1, rank = 0;
  MPI_Comm_size(comm_, &size);
  MPI_Comm_rank(comm_, &rank);
  const std::array<long, 3> n_cells{cfg.cells[0], cfg.cells[1], cfg.cells[2]};
  // Without active tiles every cell costs the same: equal boxes.
  const bool by_water = size > 1 && cfg.decomposition == EulerConfig::Decomposition::Water && cfg.active_tiles;
  const std::array<long, 3> fixed{cfg.ranks[0], cfg.ranks[1], cfg.ranks[2]};
  if (fixed[0] > 0 && fixed[0] * fixed[1] * fixed[2] != size)
    throw Error(fmt::format("euler.ranks: {} x {} x {} = {} ranks, but the run has {}", fixed[0], fixed[1], fixed[2],
                            fixed[0] * fixed[1] * fixed[2], size));
  const std::vector<float> cost = by_water ? layout_cost(solid, rank, size) : std::vector<float>{};
  // One ghost-slab cell costs about a tenth of an active cell (packed and unpacked once per exchange).
  layout_ = choose_rank_layout(n_cells, size, width, cost, kLayoutGhostCost, fixed);
  if (layout_.ranks[0] == 0 && fixed[0] > 0)
    throw Error(fmt::format("euler.ranks: {} x {} x {} leaves a rank fewer than {} cells along a split axis of the grid "
                            "{} x {} x {}",
                            fixed[0], fixed[1], fixed[2], width, cfg.cells[0], cfg.cells[1], cfg.cells[2]));
  if (layout_.ranks[0] == 0)
    throw Error(fmt::format("euler.cells: the grid {} x {} x {} is too small for {} ranks: every rank needs at least {} "
                            "cells along each axis it is split on; run on fewer ranks",
                            cfg.cells[0], cfg.cells[1], cfg.cells[2], size, width));
  if (by_water) {
    // The same factorisation with equal boxes, for the log's comparison.
    RankLayout equal = choose_rank_layout(n_cells, size, width, {}, kLayoutGhostCost, fixed);
    score_rank_layout(equal, n_cells, width, cost, kLayoutGhostCost);
    layout_box_imbalance_ = equal.imbalance();
    layout_box_ = equal.describe();
  }
  std::array<std::vector<PetscInt>, 3> lcells;
  for (std::size_t a = 0; a < 3; ++a) lcells[a].assign(layout_.cells[a].begin(), layout_.cells[a].end());
  RB_PETSC(DMDACreate3d(comm_, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DM_BOUNDARY_GHOSTED, DMDA_STENCIL_BOX,
                        PetscInt(cfg.cells[0]), PetscInt(cfg.cells[1]), PetscInt(cfg.cells[2]),
                        PetscInt(layout_.ranks[0]), PetscInt(layout_.ranks[1]), PetscInt(layout_.ranks[2]), 1,
                        PetscInt(width), lcells[0].data(), lcells[1].data(), lcells[2].data(), &da_));
  RB_PETSC(DMSetUp(da_));
  PetscInt xs, ys, zs, xm, ym, zm, gxs, gys, gzs, gxm, gym, gzm;
  RB_PETSC(DMDAGetCorners(da_, &xs, &ys, &zs, &xm, &ym, &zm));
  RB_PETSC(DMDAGetGhostCorners(da_, &gxs, &gys, &gzs, &gxm, &gym, &gzm));
  box_.os = {long(xs), long(ys), long(zs)};
  box_.oe = {long(xs + xm), long(ys + ym), long(zs + zm)};
  box_.gs = {long(gxs), long(gys), long(gzs)};
  box_.gm = {long(gxm), long(gym), long(gzm)};
  box_.n = {cfg.cells[0], cfg.cells[1], cfg.cells[2]};
  RB_CHECK(xm * ym * zm > 0, "every rank needs cells; grid " << cfg.cells[0] << "x" << cfg.cells[1] << "x" << cfg.cells[2]);

  // Neighbours for the ghost exchange (DMDAGetNeighbors: 27 ranks, (dk, dj, di) in -1..1, x fastest).
  {
    const PetscMPIInt* nb = nullptr;
    RB_PETSC(DMDAGetNeighbors(da_, &nb));
    MPI_Comm_dup(comm_, &halo_comm_);
    std::size_t offset = 0;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int q = (dk + 1) * 9 + (dj + 1) * 3 + (di + 1);
          if (q == 13 || nb[q] < 0) continue;
          Halo h;
          h.rank = nb[q], h.send_tag = q, h.recv_tag = 26 - q;  // the neighbour sends toward us: −(di, dj, dk)
          const int dir[3] = {di, dj, dk};
          h.cells = 1;
          for (std::size_t a = 0; a < 3; ++a) {
            const long os = box_.os[a], oe = box_.oe[a];
            // Along an axis the neighbour shares (dir 0), the slab is the owned range plus, where it
            // ends at the grid's upper boundary, the layer above it: the boundary faces along that
            // axis (index n) are stored there, and the neighbour's flux through the faces the two
            // ranks share reads them (an open boundary's face velocities are unknowns, not a
            // condition each rank could fill itself). The decomposition is a tensor product, so the
            // neighbour's range along that axis is the same and the slabs match.
            const long top = dir[a] == 0 && oe == box_.n[a] ? 1 : 0;
            h.s_lo[a] = dir[a] < 0 ? os : dir[a] == 0 ? os : oe - width;
            h.s_hi[a] = dir[a] < 0 ? os + width : oe + top;
            h.r_lo[a] = dir[a] < 0 ? os - width : dir[a] == 0 ? os : oe;
            h.r_hi[a] = dir[a] < 0 ? os : dir[a] == 0 ? oe + top : oe + width;
            h.cells *= std::size_t(h.s_hi[a] - h.s_lo[a]);
          }
          h.offset = offset;
          offset += h.cells;
          halo_.push_back(h);
        }
    halo_send_.assign(offset * 10, 0.0);
    halo_recv_.assign(offset * 10, 0.0);
    halo_req_.resize(2 * halo_.size());
  }

  for (Vec* v : {&m_, &W_, &E_, &P_, &u_[0], &u_[1], &u_[2], &ub_[0], &ub_[1], &ub_[2]}) {
    RB_PETSC(DMCreateLocalVector(da_, v));
    RB_PETSC(VecSet(*v, 0.0));
  }
  const std::size_t n = box_.size();
  for (auto* v : {&p_, &c_, &fm_, &fw_, &fe_, &m_old_, &pre_, &alpha_}) v->assign(n, 0.0);
  // Tiles over the ghosted box.
  for (int a = 0; a < 3; ++a) tile_n_[std::size_t(a)] = (box_.gm[std::size_t(a)] + kTile[std::size_t(a)] - 1) / kTile[std::size_t(a)];
  for (long tk = 0; tk < tile_n_[2]; ++tk)
    for (long tj = 0; tj < tile_n_[1]; ++tj)
      for (long ti = 0; ti < tile_n_[0]; ++ti) {
        TileBox t;
        const long tt[3] = {ti, tj, tk};
        bool edge = false;
        for (std::size_t a = 0; a < 3; ++a) {
          t.lo[a] = box_.gs[a] + tt[a] * kTile[a];
          t.hi[a] = std::min(t.lo[a] + kTile[a], box_.gs[a] + box_.gm[a]);
          edge = edge || t.lo[a] < box_.os[a] || t.hi[a] > box_.oe[a];
        }
        tile_box_.push_back(t);
        tile_edge_.push_back(edge);
      }
  tile_on_.assign(tile_box_.size(), 0);
  tile_wet_.assign(tile_box_.size(), 0);
  tile_active_.reserve(tile_box_.size());
  box_.tiled = cfg.active_tiles;
  if (solid) sample_solid(*solid);
  initial_state(solid);
}

std::vector<float> WaterGrid::layout_cost(const StaticSolid* solid, int rank, int size) const {
  const std::array<long, 3> n{cfg_.cells[0], cfg_.cells[1], cfg_.cells[2]};
  const std::size_t cells = std::size_t(n[0] * n[1] * n[2]);
  const auto idx = [&](long i, long j, long k) { return std::size_t((k * n[1] + j) * n[0] + i); };
  const double h = cfg_.h;
  // 1. Cells whose centre holds initial water (inside a primitive, outside the solid); the tiles of
  //    the global grid dealt to the ranks in turn.
  std::vector<unsigned char> wet(cells, 0);
  long tile = 0;
  for (long tk = 0; tk < n[2]; tk += kTile[2])
    for (long tj = 0; tj < n[1]; tj += kTile[1])
      for (long ti = 0; ti < n[0]; ti += kTile[0]) {
        if (tile++ % size != rank) continue;
        const long lo[3] = {ti, tj, tk};
        const long hi[3] = {std::min(ti + kTile[0], n[0]), std::min(tj + kTile[1], n[1]), std::min(tk + kTile[2], n[2])};
        Vec3 blo, bhi;
        for (std::size_t a = 0; a < 3; ++a)
          blo[a] = cfg_.origin[a] + h * double(lo[a]), bhi[a] = cfg_.origin[a] + h * double(hi[a]);
        const StaticSolid::Box kind = solid ? solid->classify(blo, bhi) : StaticSolid::Box::Free;
        if (kind == StaticSolid::Box::Solid) continue;
        for (long k = lo[2]; k < hi[2]; ++k)
          for (long j = lo[1]; j < hi[1]; ++j)
            for (long i = lo[0]; i < hi[0]; ++i) {
              const Vec3 x = cell_center(i, j, k);
              bool in = in_initial_water(x);
              if (in && kind == StaticSolid::Box::Cut) in = !solid->inside(x);
              wet[idx(i, j, k)] = in ? 1 : 0;
            }
      }
  for (std::size_t off = 0; off < cells; off += std::size_t(1) << 30) {
    const int count = int(std::min(cells - off, std::size_t(1) << 30));
    MPI_Allreduce(MPI_IN_PLACE, wet.data() + off, count, MPI_UNSIGNED_CHAR, MPI_MAX, comm_);
  }
  // 2. The active tiles: the wet cells dilated by one tile along each axis (a running count per
  //    line of cells).
  std::vector<unsigned char> out(cells);
  for (std::size_t a = 0; a < 3; ++a) {
    const long len = n[a], r = kTile[a];
    const std::size_t b = (a + 1) % 3, c = (a + 2) % 3;
    std::vector<long> cum(std::size_t(len) + 1);
    for (long q = 0; q < n[c]; ++q)
      for (long p = 0; p < n[b]; ++p) {
        const auto at = [&](long t) {
          std::array<long, 3> ijk{};
          ijk[a] = t, ijk[b] = p, ijk[c] = q;
          return idx(ijk[0], ijk[1], ijk[2]);
        };
        for (long t = 0; t < len; ++t) cum[std::size_t(t) + 1] = cum[std::size_t(t)] + wet[at(t)];
        for (long t = 0; t < len; ++t)
          out[at(t)] = cum[std::size_t(std::min(len, t + r + 1))] > cum[std::size_t(std::max(0L, t - r))] ? 1 : 0;
      }
    wet.swap(out);
  }
  std::vector<float> cost(cells);
  for (std::size_t q = 0; q < cells; ++q) cost[q] = wet[q] ? 1.0f : float(kLayoutVoidCost);
  return cost;
}

WaterGrid::~WaterGrid() {
  if (acquired_) release();
  for (Vec* v : {&m_, &W_, &E_, &P_, &u_[0], &u_[1], &u_[2], &ub_[0], &ub_[1], &ub_[2]})
    if (*v) VecDestroy(v);
  if (da_) DMDestroy(&da_);
  if (halo_comm_ != MPI_COMM_NULL) MPI_Comm_free(&halo_comm_);
}

FieldPtrs WaterGrid::acquire() {
  if (acquired_) return ptr_;
  PetscScalar* a;
  auto get = [&](Vec v) {
    RB_PETSC(VecGetArray(v, &a));
    return static_cast<double*>(a);
  };
  ptr_.m = get(m_), ptr_.W = get(W_), ptr_.E = get(E_), ptr_.P = get(P_);
  for (int d = 0; d < 3; ++d) ptr_.u[std::size_t(d)] = get(u_[std::size_t(d)]), ptr_.ub[std::size_t(d)] = get(ub_[std::size_t(d)]);
  if (!theta_.empty()) {
    ptr_.theta = theta_.data();
    for (std::size_t d = 0; d < 3; ++d) ptr_.ap[d] = ap_[d].data();
    ptr_.fill0 = fill0_.data();
    ptr_.share0 = share0_.data();
  }
  ptr_.phi = phi_.empty() ? nullptr : phi_.data();
  acquired_ = true;
  return ptr_;
}

void WaterGrid::release() {
  if (!acquired_) return;
  PetscScalar* a;
  auto put = [&](Vec v, double* p) {
    a = p;
    RB_PETSC(VecRestoreArray(v, &a));
  };
  put(m_, ptr_.m), put(W_, ptr_.W), put(E_, ptr_.E), put(P_, ptr_.P);
  for (int d = 0; d < 3; ++d) put(u_[std::size_t(d)], ptr_.u[std::size_t(d)]), put(ub_[std::size_t(d)], ptr_.ub[std::size_t(d)]);
  acquired_ = false;
}

void WaterGrid::exchange(std::initializer_list<Vec> vecs) {
  const FieldPtrs f = acquire();
  double* arrays[10];
  int nf = 0;
  unsigned fields = 0;
  for (Vec v : vecs) {
    if (v == m_) arrays[nf++] = f.m, fields |= kGhostM;
    if (v == W_) arrays[nf++] = f.W, fields |= kGhostW;
    if (v == E_) arrays[nf++] = f.E, fields |= kGhostE;
    if (v == P_) arrays[nf++] = f.P, fields |= kGhostP;
    for (unsigned d = 0; d < 3; ++d) {
      if (v == u_[d]) arrays[nf++] = f.u[d], fields |= kGhostU0 << d;
      if (v == ub_[d]) arrays[nf++] = f.ub[d], fields |= kGhostUb0 << d;
    }
  }
  if (!halo_.empty()) {
    // Pack the owned slabs, one message per neighbour holding every field, then unpack the ghosts.
    const auto rows = [&](const std::array<long, 3>& lo, const std::array<long, 3>& hi, auto&& fn) {
      const std::size_t len = std::size_t(hi[0] - lo[0]);
      for (long k = lo[2]; k < hi[2]; ++k)
        for (long j = lo[1]; j < hi[1]; ++j) fn(box_.idx(lo[0], j, k), len);
    };
    std::size_t nreq = 0;
    for (const Halo& h : halo_) {
      double* buf = halo_recv_.data() + h.offset * std::size_t(nf);
      MPI_Irecv(buf, int(h.cells * std::size_t(nf)), MPI_DOUBLE, h.rank, h.recv_tag, halo_comm_, &halo_req_[nreq++]);
    }
    for (const Halo& h : halo_) {
      double* buf = halo_send_.data() + h.offset * std::size_t(nf);
      for (int q = 0; q < nf; ++q)
        rows(h.s_lo, h.s_hi, [&](std::size_t c, std::size_t len) { buf = std::copy_n(arrays[q] + c, len, buf); });
      MPI_Isend(halo_send_.data() + h.offset * std::size_t(nf), int(h.cells * std::size_t(nf)), MPI_DOUBLE, h.rank,
                h.send_tag, halo_comm_, &halo_req_[nreq++]);
    }
    MPI_Waitall(int(nreq), halo_req_.data(), MPI_STATUSES_IGNORE);
    for (const Halo& h : halo_) {
      const double* buf = halo_recv_.data() + h.offset * std::size_t(nf);
      for (int q = 0; q < nf; ++q)
        rows(h.r_lo, h.r_hi, [&](std::size_t c, std::size_t len) {
          std::copy_n(buf, len, arrays[q] + c);
          buf += len;
        });
    }
  }
  // Only the arrays just exchanged: the physical ghosts of the others are still valid.
  fill_physical_ghosts(box_, f, params_, fields);
}

std::size_t WaterGrid::local_cells() const {
  return std::size_t((box_.oe[0] - box_.os[0]) * (box_.oe[1] - box_.os[1]) * (box_.oe[2] - box_.os[2]));
}

bool WaterGrid::in_initial_water(const Vec3& x) const {
  const double grid_top = cfg_.upper()[2];
  for (const auto& r : cfg_.water)
    if (!std::isnan(top_if_inside(r, x, grid_top))) return true;
  return false;
}

double WaterGrid::potential_per_kg(long i, long j, long k) const {
  const Vec3 x = cell_center(i, j, k);
  return -(gravity_[0] * x[0] + gravity_[1] * x[1] + gravity_[2] * x[2]);
}

Vec3 WaterGrid::cell_center(long i, long j, long k) const {
  return {cfg_.origin[0] + cfg_.h * (double(i) + 0.5), cfg_.origin[1] + cfg_.h * (double(j) + 0.5),
          cfg_.origin[2] + cfg_.h * (double(k) + 0.5)};
}

WaterGrid::SampleCounts WaterGrid::count_samples(long i, long j, long k, const StaticSolid* solid) const {
  const int ns = cfg_.samples;
  SampleCounts n;
  n.total = ns * ns * ns;
  for (int sk = 0; sk < ns; ++sk)
    for (int sj = 0; sj < ns; ++sj)
      for (int si = 0; si < ns; ++si) {
        const Vec3 x{cfg_.origin[0] + cfg_.h * (double(i) + (si + 0.5) / ns),
                     cfg_.origin[1] + cfg_.h * (double(j) + (sj + 0.5) / ns),
                     cfg_.origin[2] + cfg_.h * (double(k) + (sk + 0.5) / ns)};
        const bool wet = in_initial_water(x);
        const double rock = solid ? solid->occupancy(x) : 0.0;
        n.open += 1.0 - rock;
        if (wet) n.open_wet += 1.0 - rock, n.rock_wet += rock;
      }
  return n;
}

// Static solid: θ of every cell and ã of every face of the ghosted box, by sampling. A ghost cell
// outside the domain takes the geometry of its mirror image inside (walls mirror the fields too;
// beyond an open face the water is void, so its geometry does not matter). Tiles wholly free or
// wholly solid are settled by one query; cells and faces of the others one by one, and only the
// cut ones are sampled (ns³ points per cell, ns² per face, at the centres of a regular split).
void WaterGrid::sample_solid(const StaticSolid& solid) {
  const std::size_t n = box_.size();
  theta_.assign(n, 1.0);
  for (auto& a : ap_) a.assign(n, 1.0);
  const double h = cfg_.h, tiny = 1e-9 * h;
  const int ns = cfg_.samples;
  const auto mirror_cell = [&](long i, int a) {
    const long nd = box_.n[std::size_t(a)];
    return i < 0 ? -1 - i : i >= nd ? 2 * nd - 1 - i : i;
  };
  const auto mirror_face = [&](long i, int a) {
    const long nd = box_.n[std::size_t(a)];
    return i < 0 ? -i : i > nd ? 2 * nd - i : i;
  };
  const auto corner = [&](long i, long j, long k) {
    return Vec3{cfg_.origin[0] + h * double(i), cfg_.origin[1] + h * double(j), cfg_.origin[2] + h * double(k)};
  };
  // Open fraction of the box [lo, lo + h e] spanned along the axes in `span` (3 for a cell, 2 for a face).
  const auto open_part = [&](const Vec3& lo, int normal_axis) {
    const Vec3 hi{lo[0] + (normal_axis == 0 ? 0.0 : h), lo[1] + (normal_axis == 1 ? 0.0 : h),
                  lo[2] + (normal_axis == 2 ? 0.0 : h)};
    const Vec3 blo{lo[0] - tiny, lo[1] - tiny, lo[2] - tiny}, bhi{hi[0] + tiny, hi[1] + tiny, hi[2] + tiny};
    const StaticSolid::Box kind = solid.classify(blo, bhi);
    if (kind == StaticSolid::Box::Free) return 1.0;
    if (kind == StaticSolid::Box::Solid) return 0.0;
    double open = 0;
    int total = 0;
    const int n2 = normal_axis == 2 ? 1 : ns, n1 = normal_axis == 1 ? 1 : ns, n0 = normal_axis == 0 ? 1 : ns;
    for (int sk = 0; sk < n2; ++sk)
      for (int sj = 0; sj < n1; ++sj)
        for (int si = 0; si < n0; ++si) {
          const Vec3 x{lo[0] + (normal_axis == 0 ? 0.0 : h * (si + 0.5) / ns),
                       lo[1] + (normal_axis == 1 ? 0.0 : h * (sj + 0.5) / ns),
                       lo[2] + (normal_axis == 2 ? 0.0 : h * (sk + 0.5) / ns)};
          ++total;
          open += 1.0 - solid.occupancy(x);
        }
    return open / double(total);
  };
  for (const TileBox& t : tile_box_) {
    bool in_domain = true;
    for (std::size_t a = 0; a < 3; ++a) in_domain = in_domain && t.lo[a] >= 0 && t.hi[a] <= box_.n[a];
    if (in_domain) {
      const Vec3 lo = corner(t.lo[0], t.lo[1], t.lo[2]), hi = corner(t.hi[0], t.hi[1], t.hi[2]);
      const StaticSolid::Box kind =
          solid.classify({lo[0] - tiny, lo[1] - tiny, lo[2] - tiny}, {hi[0] + tiny, hi[1] + tiny, hi[2] + tiny});
      if (kind != StaticSolid::Box::Cut) {
        const double v = kind == StaticSolid::Box::Free ? 1.0 : 0.0;
        for (long k = t.lo[2]; k < t.hi[2]; ++k)
          for (long j = t.lo[1]; j < t.hi[1]; ++j)
            for (long i = t.lo[0]; i < t.hi[0]; ++i) {
              const std::size_t c = box_.idx(i, j, k);
              theta_[c] = v;
              for (auto& a : ap_) a[c] = v;
            }
        continue;
      }
    }
    for (long k = t.lo[2]; k < t.hi[2]; ++k)
      for (long j = t.lo[1]; j < t.hi[1]; ++j)
        for (long i = t.lo[0]; i < t.hi[0]; ++i) {
          const std::size_t c = box_.idx(i, j, k);
          theta_[c] = open_part(corner(mirror_cell(i, 0), mirror_cell(j, 1), mirror_cell(k, 2)), -1);
          // The lower face of the cell along each axis.
          ap_[0][c] = open_part(corner(mirror_face(i, 0), mirror_cell(j, 1), mirror_cell(k, 2)), 0);
          ap_[1][c] = open_part(corner(mirror_cell(i, 0), mirror_face(j, 1), mirror_cell(k, 2)), 1);
          ap_[2][c] = open_part(corner(mirror_cell(i, 0), mirror_cell(j, 1), mirror_face(k, 2)), 2);
        }
  }
  // The knot of the rock share (remap.cpp solid_share) of every cut cell: the initial fill of its
  // open part and the submerged part of its rock, from the same sample points as θ and the water.
  fill0_.assign(n, 1.0);
  share0_.assign(n, 1.0);
  for (long k = box_.gs[2]; k < box_.gs[2] + box_.gm[2]; ++k)
    for (long j = box_.gs[1]; j < box_.gs[1] + box_.gm[1]; ++j)
      for (long i = box_.gs[0]; i < box_.gs[0] + box_.gm[0]; ++i) {
        const std::size_t c = box_.idx(i, j, k);
        if (!(theta_[c] > 0 && theta_[c] < 1)) continue;
        const std::array<double, 2> fs = cut_cell_water(mirror_cell(i, 0), mirror_cell(j, 1), mirror_cell(k, 2), solid);
        fill0_[c] = fs[0], share0_[c] = fs[1];
      }
  // Effective apertures ã = min(a, θ_L, θ_R): a face is never more open than the cells it joins, so
  // that a small cut cell neither limits the stable step nor makes the weight term exceed M_f g.
  // The faces on the lower planes of the ghosted box need θ of the cell beyond it: sampled here,
  // so that every rank holds the same ã for a face whatever its decomposition.
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(box_.stride(d));
    for (long k = box_.gs[2]; k < box_.gs[2] + box_.gm[2]; ++k)
      for (long j = box_.gs[1]; j < box_.gs[1] + box_.gm[1]; ++j)
        for (long i = box_.gs[0]; i < box_.gs[0] + box_.gm[0]; ++i) {
          const std::size_t c = box_.idx(i, j, k);
          std::array<long, 3> lower{i, j, k};
          lower[std::size_t(d)] -= 1;
          const double th_lower =
              lower[std::size_t(d)] >= box_.gs[std::size_t(d)]
                  ? theta_[c - sd]
                  : open_part(corner(mirror_cell(lower[0], 0), mirror_cell(lower[1], 1), mirror_cell(lower[2], 2)), -1);
          ap_[std::size_t(d)][c] = std::min({ap_[std::size_t(d)][c], theta_[c], th_lower});
        }
  }
  double open = 0;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) open += theta_[box_.idx(i, j, k)];
  double total = 0;
  MPI_Allreduce(&open, &total, 1, MPI_DOUBLE, MPI_SUM, comm_);
  solid_open_volume_ = total * h * h * h;
}

// The fill of the open part and the submerged share of the rock of cell (i, j, k) in the initial water.
std::array<double, 2> WaterGrid::cut_cell_water(long i, long j, long k, const StaticSolid& solid) const {
  const SampleCounts n = count_samples(i, j, k, &solid);
  const double rock = n.total - n.open;
  return {n.open > 0 ? n.open_wet / n.open : 1.0, rock > 0 ? n.rock_wet / rock : 1.0};
}

// Initial water: α by sub-cell sampling; the discrete hydrostatic state of each column, from its
// top down, so that every vertical face is in exact balance (well balanced, free surface included):
//   P_k − P_{k+1} = ½ g h (α_k ρ_k + α_{k+1} ρ_{k+1}),   P = α p(ρ),   p(ρ) from the EOS.
// This is p = ρ̄ g d with ρ̄ the mean density above (it differs from ρ0 g d by O(p/K) ~ 1e-6).
// With a static solid α is the fraction of the cell's open volume (W / (θ V)), which balances the
// cut faces' weight ã M* g (remap.hpp, accelerate); a face closed by the solid starts a new column.
void WaterGrid::initial_state(const StaticSolid* solid) {
  FieldPtrs f = acquire();
  const double V = cfg_.h * cfg_.h * cfg_.h, gz = -gravity_[2], h = cfg_.h;
  const long nz = cfg_.cells[2];
  std::vector<double> alpha(static_cast<std::size_t>(nz)), rho(static_cast<std::size_t>(nz)),
      P(static_cast<std::size_t>(nz)), alpha_whole(static_cast<std::size_t>(nz));
  for (long j = box_.os[1]; j < box_.oe[1]; ++j)
    for (long i = box_.os[0]; i < box_.oe[0]; ++i) {
      // Water fraction of each cell and its stress weight (water and submerged rock, counted as
      // water: remap.cpp). θ from the arrays where this rank holds the cell (the same samples),
      // otherwise (beyond the ghost layers of a z-split grid) counted here.
      for (long k = 0; k < nz; ++k) {
        const bool held = k >= box_.gs[2] && k < box_.gs[2] + box_.gm[2];
        const double th_held = !solid ? 1.0 : held ? theta_[box_.idx(i, j, k)] : -1.0;  // −1: not known here
        double a = 0, sub = 0;
        if (th_held == 1) {
          const SampleCounts n = count_samples(i, j, k, nullptr);
          a = n.open_wet / n.total;
        } else if (th_held != 0) {
          const SampleCounts n = count_samples(i, j, k, solid);
          const double th = held ? th_held : n.open / n.total;
          const double rock = n.total - n.open;
          a = n.open_wet / n.total;
          if (th < 1) sub = (1.0 - th) * (rock > 0 ? n.rock_wet / rock : 1.0);
        }
        alpha_whole[std::size_t(k)] = a;
        alpha[std::size_t(k)] = a > 0 ? std::min(1.0, a + sub) : 0.0;
      }
      double P_above = 0, m_above_per_area = 0;  // ½ g h α ρ of the cell above, as a pressure
      for (long k = nz - 1; k >= 0; --k) {
        const double a = alpha[std::size_t(k)];
        // The face above this cell closed by the solid: the column above does not rest on it.
        if (solid && k + 1 < nz && k + 1 >= box_.gs[2] && k + 1 < box_.gs[2] + box_.gm[2] &&
            ap_[2][box_.idx(i, j, k + 1)] == 0)
          P_above = 0, m_above_per_area = 0;
        if (a <= 0) {
          P[std::size_t(k)] = 0, rho[std::size_t(k)] = cfg_.material.rho0;
          P_above = 0, m_above_per_area = 0;
          continue;
        }
        const double B = P_above + m_above_per_area;  // = α_k p(ρ_k) − ½ g h α_k ρ_k
        double r = cfg_.material.rho0;
        for (int it = 0; it < 50; ++it) {
          const double r_new = density_for_pressure(eos_, B / a + 0.5 * gz * h * r);
          if (r_new == r) break;
          r = r_new;
        }
        rho[std::size_t(k)] = r;
        P[std::size_t(k)] = B + 0.5 * gz * h * a * r;
        P_above = P[std::size_t(k)];
        m_above_per_area = 0.5 * gz * h * a * r;
      }
      for (long k = box_.os[2]; k < box_.oe[2]; ++k) {
        const std::size_t c = box_.idx(i, j, k);
        const double a = alpha_whole[std::size_t(k)];
        f.W[c] = a * V;
        f.m[c] = a * V * rho[std::size_t(k)];
        f.E[c] = 0;
        f.P[c] = P[std::size_t(k)];
      }
    }
  exchange({m_, W_, E_, P_, u_[0], u_[1], u_[2], ub_[0], ub_[1], ub_[2]});
  update_tiles(true);
  compute_stress();
}

void WaterGrid::update_tiles(bool zero_all_inactive) {
  const FieldPtrs f = acquire();
  const std::size_t nt = tile_box_.size();
  // Which tiles hold water: only active tiles and those touching the ghost layer (water from a
  // neighbouring rank) can; every other tile is void by construction.
  for (std::size_t t = 0; t < nt; ++t) {
    tile_wet_[t] = 0;
    if (!tile_on_[t] && !tile_edge_[t] && !zero_all_inactive) continue;
    const TileBox& b = tile_box_[t];
    bool wet = false;
    for (long k = b.lo[2]; k < b.hi[2] && !wet; ++k)
      for (long j = b.lo[1]; j < b.hi[1] && !wet; ++j) {
        const std::size_t r0 = box_.idx(b.lo[0], j, k);
        for (std::size_t c = r0; c < r0 + std::size_t(b.hi[0] - b.lo[0]); ++c)
          if (f.m[c] != 0 || f.W[c] != 0) {
            wet = true;
            break;
          }
      }
    tile_wet_[t] = wet;
  }
  // Active: wet or next to a wet tile (26 neighbours; a tile spans more cells than any stencil).
  tile_active_.clear();
  const long nx = tile_n_[0], ny = tile_n_[1], nz = tile_n_[2];
  for (long tk = 0; tk < nz; ++tk)
    for (long tj = 0; tj < ny; ++tj)
      for (long ti = 0; ti < nx; ++ti) {
        bool on = false;
        for (long dk = -1; dk <= 1 && !on; ++dk)
          for (long dj = -1; dj <= 1 && !on; ++dj)
            for (long di = -1; di <= 1 && !on; ++di) {
              const long a = ti + di, b = tj + dj, c = tk + dk;
              if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
              on = tile_wet_[std::size_t((c * ny + b) * nx + a)] != 0;
            }
        const std::size_t t = std::size_t((tk * ny + tj) * nx + ti);
        if (!on && (tile_on_[t] || zero_all_inactive)) {
          // Leaving the active set (or a fresh start): exact void at rest.
          const TileBox& tb = tile_box_[t];
          for (long k = tb.lo[2]; k < tb.hi[2]; ++k)
            for (long j = tb.lo[1]; j < tb.hi[1]; ++j) {
              const std::size_t r0 = box_.idx(tb.lo[0], j, k), len = std::size_t(tb.hi[0] - tb.lo[0]);
              for (double* a : {f.m, f.W, f.E, f.P, f.u[0], f.u[1], f.u[2], f.ub[0], f.ub[1], f.ub[2], p_.data(), c_.data(),
                                fm_.data(), fw_.data(), fe_.data(), m_old_.data(), pre_.data(), alpha_.data()})
                std::fill_n(a + r0, len, 0.0);
            }
        }
        tile_on_[t] = on;
        if (on) tile_active_.push_back(tile_box_[t]);
      }
  box_.tiles = tile_active_.data();
  box_.n_tiles = tile_active_.size();
  box_.tile_on = tile_on_.data();
  box_.tile_size = kTile;
  box_.tile_count = tile_n_;
}

std::size_t WaterGrid::active_cells() const {
  if (!box_.tiled) return box_.size();
  std::size_t n = 0;
  for (const auto& t : tile_active_) n += std::size_t((t.hi[0] - t.lo[0]) * (t.hi[1] - t.lo[1]) * (t.hi[2] - t.lo[2]));
  return n;
}

std::array<long, 6> WaterGrid::active_cell_bounds() const {
  if (!box_.tiled)
    return {box_.gs[0], box_.gs[1], box_.gs[2], box_.gs[0] + box_.gm[0], box_.gs[1] + box_.gm[1], box_.gs[2] + box_.gm[2]};
  std::array<long, 6> b{LONG_MAX, LONG_MAX, LONG_MAX, LONG_MIN, LONG_MIN, LONG_MIN};
  for (const auto& t : tile_active_)
    for (std::size_t a = 0; a < 3; ++a) b[a] = std::min(b[a], t.lo[a]), b[3 + a] = std::max(b[3 + a], t.hi[a]);
  return b;
}

void WaterGrid::compute_stress() {
  FieldPtrs f = acquire();
  stress_ = eos_and_stress(box_, f, eos_, params_, p_.data(), c_.data());
  exchange({P_});
}

StableStep WaterGrid::stable_step() const {
  StableStep s;
  s.who = "euler.cfl";
  if (stress_.dt_min >= 1e299) return s;
  s.dt = stress_.dt_min;
  const long c = long(stress_.dt_cell);
  const long i = box_.gs[0] + c % box_.gm[0], j = box_.gs[1] + (c / box_.gm[0]) % box_.gm[1],
             k = box_.gs[2] + c / (box_.gm[0] * box_.gm[1]);
  s.where = fmt::format("cell ({}, {}, {})", i, j, k);
  return s;
}

void WaterGrid::advance(const StepContext& s) {
  const double dt = s.dt;
  FieldPtrs f = acquire();
  // Stress of t(n) + Δt/2 (predictor): P is the time-centred stress of both the acceleration and
  // the PdV work, so the Lagrange phase exchanges kinetic and internal energy exactly.
  eos_and_stress(box_, f, eos_, params_, nullptr, nullptr, dt);
  exchange({P_});
  f = acquire();
  // External (coupling) forces act for the solids' Δt_mid, the central-difference impulse: the
  // water takes the same impulse F Δt_mid over its step Δt (equal and opposite impulses).
  // Only the rows of the active tiles: accelerate reads no other face, and the coupling zeroes
  // the faces it wrote before writing again (a loop over the whole box cost a fifth of a river step).
  const std::array<long, 3> ghi{box_.gs[0] + box_.gm[0], box_.gs[1] + box_.gm[1], box_.gs[2] + box_.gm[2]};
  if (!fext_[0].empty() && s.dt > 0 && s.dt_mid() != s.dt) {
    const double r = s.dt_mid() / s.dt;
    for_rows(box_, box_.gs, ghi, [&](long j, long k, long i0, long i1) {
      const std::size_t c0 = box_.idx(i0, j, k), c1 = box_.idx(i1, j, k);
      for (auto& a : fext_)
        for (std::size_t c = c0; c < c1; ++c) a[c] *= r;
    });
  }
  if (params_.mu > 0) {
    // Viscous forces of t(n) into the (free at this point) remap scratch arrays.
    const double power = viscous_forces(box_, f, params_, {fm_.data(), fw_.data(), fe_.data()}, alpha_.data());
    viscous_dissipation_ += power * dt;
    if (!fext_[0].empty()) {
      double* v[3] = {fm_.data(), fw_.data(), fe_.data()};
      for_rows(box_, box_.gs, ghi, [&](long j, long k, long i0, long i1) {
        const std::size_t c0 = box_.idx(i0, j, k), c1 = box_.idx(i1, j, k);
        for (std::size_t d = 0; d < 3; ++d)
          for (std::size_t c = c0; c < c1; ++c) v[d][c] += fext_[d][c];
      });
    }
    accelerate(box_, f, params_, dt, {fm_.data(), fw_.data(), fe_.data()});
  } else if (!fext_[0].empty()) {
    accelerate(box_, f, params_, dt, {fext_[0].data(), fext_[1].data(), fext_[2].data()});
  } else {
    accelerate(box_, f, params_, dt);
  }
  exchange({u_[0], u_[1], u_[2], ub_[0], ub_[1], ub_[2]});
  free_surface_work_ += free_surface_faces(box_, acquire(), params_);
  exchange({u_[0], u_[1], u_[2], ub_[0], ub_[1], ub_[2]});
  lagrange_phase(box_, acquire(), params_, dt);
  exchange({m_, W_, E_});
  const double ke_before = local_kinetic_energy();
  // Sweep order alternates between x y z and z y x (CloverLeaf), which keeps the splitting
  // error from accumulating in one direction.
  const int order[2][3] = {{0, 1, 2}, {2, 1, 0}};
  std::array<bool, 3> remaining{true, true, true};
  for (int n = 0; n < 3; ++n) {
    const int d = order[step_ % 2][n];
    f = acquire();
    remap_sweep(box_, f, params_, dt, d, remaining, fm_.data(), fw_.data(), fe_.data(), m_old_.data(), pre_.data(),
                alpha_.data(), p_.data(), c_.data());
    // Mass and energy leaving through this rank's open boundary faces along d.
    for (int side = 0; side < 2; ++side) {
      if (params_.faces[std::size_t(2 * d + side)] != Face::Open) continue;
      if (side == 0 && box_.os[std::size_t(d)] != 0) continue;
      if (side == 1 && box_.oe[std::size_t(d)] != box_.n[std::size_t(d)]) continue;
      // The boundary faces: index 0 (stored at cell 0) or n (stored at the first ghost cell).
      std::array<long, 3> lo = box_.os, hi = box_.oe;
      lo[std::size_t(d)] = side == 0 ? 0 : box_.n[std::size_t(d)];
      hi[std::size_t(d)] = lo[std::size_t(d)] + 1;
      for (long k = lo[2]; k < hi[2]; ++k)
        for (long j = lo[1]; j < hi[1]; ++j)
          for (long i = lo[0]; i < hi[0]; ++i) {
            const std::size_t c = box_.idx(i, j, k);
            const double dm = side == 0 ? -fm_[c] : fm_[c];  // > 0: out of the grid
            if (dm == 0) continue;
            outflow_mass_ += dm;
            // Internal energy and the potential energy the mass had in its donor cell (the one
            // inside); its kinetic energy is part of the remap's kinetic-energy change.
            std::array<long, 3> donor{i, j, k};
            if (side == 1) donor[std::size_t(d)] -= 1;
            outflow_energy_ += (side == 0 ? -fe_[c] : fe_[c]) + dm * potential_per_kg(donor[0], donor[1], donor[2]);
          }
    }
    remaining[std::size_t(d)] = false;
    exchange({m_, W_, E_, u_[0], u_[1], u_[2]});
  }
  const double ke_after = local_kinetic_energy();
  remap_dissipation_ += ke_before - ke_after;
  if (cfg_.trace_cutoff > 0) remove_traces(ke_after);
  update_tiles(false);
  compute_stress();
  ++step_;
}

void WaterGrid::remove_traces(double ke_before) {
  FieldPtrs f = acquire();
  const double V = cfg_.h * cfg_.h * cfg_.h, full = cfg_.trace_cutoff * cfg_.material.rho0 * V;
  // The cutoff of cell c: a fraction of its open volume (θ V with a static solid).
  const auto cutoff = [&](std::size_t c) { return f.theta ? full * f.theta[c] : full; };
  // Decided on the state after the remap (ghosts current), then applied: the order of the cells
  // does not matter, and a cell and its neighbour across a rank boundary see the same values.
  trace_cells_.clear();
  const long sy = box_.stride(1), sz = box_.stride(2);
  for_rows(box_, box_.os, box_.oe, [&](long j, long k, long i0, long i1) {
    for (long i = i0; i < i1; ++i) {
      const std::size_t c = box_.idx(i, j, k);
      if (!(f.m[c] > 0 || f.W[c] > 0) || f.m[c] >= cutoff(c)) continue;
      bool isolated = true;
      for (long dk = -1; dk <= 1 && isolated; ++dk)
        for (long dj = -1; dj <= 1 && isolated; ++dj)
          for (long di = -1; di <= 1 && isolated; ++di) {
            const std::size_t q = std::size_t(long(c) + dk * sz + dj * sy + di);
            isolated = f.m[q] < cutoff(q) || (f.m[q] == 0 && f.W[q] == 0);
          }
      if (isolated) trace_cells_.push_back({i, j, k});
    }
  });
  double dm = 0, de = 0;
  for (const auto& ijk : trace_cells_) {
    const std::size_t c = box_.idx(ijk[0], ijk[1], ijk[2]);
    dm += f.m[c];
    de += f.E[c] + f.m[c] * potential_per_kg(ijk[0], ijk[1], ijk[2]);
    f.m[c] = f.W[c] = f.E[c] = 0;
  }
  exchange({m_, W_, E_});
  trace_mass_ += dm;
  // The faces of the emptied cells lose their share of the face mass, and with it kinetic energy.
  trace_energy_ += de + (ke_before - local_kinetic_energy());
}

std::array<double*, 3> WaterGrid::external_face_force() {
  if (fext_[0].empty())
    for (auto& a : fext_) a.assign(box_.size(), 0.0);
  return {fext_[0].data(), fext_[1].data(), fext_[2].data()};
}

double* WaterGrid::solid_fraction() {
  if (phi_.empty()) phi_.assign(box_.size(), 0.0);
  ptr_.phi = phi_.data();
  return phi_.data();
}

void WaterGrid::remove_initial_water(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                                     std::span<const double> dV) {
  FieldPtrs f = acquire();
  const double h = cfg_.h;
  for (std::size_t q = 0; q < dV.size(); ++q) {
    const long i = long(std::floor((x[q] - cfg_.origin[0]) / h)), j = long(std::floor((y[q] - cfg_.origin[1]) / h)),
               k = long(std::floor((z[q] - cfg_.origin[2]) / h));
    if (i < box_.os[0] || i >= box_.oe[0] || j < box_.os[1] || j >= box_.oe[1] || k < box_.os[2] || k >= box_.oe[2])
      continue;
    const std::size_t c = box_.idx(i, j, k);
    if (!(f.W[c] > 0)) continue;
    const double keep = std::max(0.0, 1.0 - dV[q] / f.W[c]);
    f.W[c] *= keep, f.m[c] *= keep, f.E[c] *= keep;
    if (keep == 0) f.W[c] = f.m[c] = f.E[c] = 0;
  }
  release();
  exchange({m_, W_, E_});
  update_tiles(true);
  compute_stress();
}

double WaterGrid::local_mass() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  double m = 0;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) m += f.m[box_.idx(i, j, k)];
  return m;
}

// Owned faces of axis d in the active tiles (sums of quantities that vanish in void): lower faces
// of owned cells and the grid's upper boundary face if owned.
template <class Fn>
static void for_active_owned_faces(const LocalBox& b, int d, Fn&& fn) {
  std::array<long, 3> hi = b.oe;
  if (b.oe[std::size_t(d)] == b.n[std::size_t(d)]) hi[std::size_t(d)] += 1;
  for_rows(b, b.os, hi, [&](long j, long k, long i0, long i1) {
    for (long i = i0; i < i1; ++i) fn(i, j, k, b.idx(i, j, k));
  });
}

// Every owned face of axis d, in grid order (x fastest), active or not (inputs and outputs).
template <class Fn>
static void for_owned_faces(const LocalBox& b, int d, Fn&& fn) {
  LocalBox dense = b;
  dense.tiled = false;
  for_active_owned_faces(dense, d, std::forward<Fn>(fn));
}

Vec3 WaterGrid::local_momentum() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  Vec3 p{0, 0, 0};
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(box_.stride(d));
    for_active_owned_faces(box_, d, [&](long, long, long, std::size_t c) {
      p[std::size_t(d)] += 0.5 * (f.m[c - sd] + f.m[c]) * f.u[std::size_t(d)][c];
    });
  }
  return p;
}

double WaterGrid::local_kinetic_energy() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  double ek = 0;
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(box_.stride(d));
    for_active_owned_faces(box_, d, [&](long, long, long, std::size_t c) {
      const double u = f.u[std::size_t(d)][c];
      ek += 0.25 * (f.m[c - sd] + f.m[c]) * u * u;
    });
  }
  return ek;
}

double WaterGrid::local_max_speed() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  double u = 0;
  for (int d = 0; d < 3; ++d)
    for_active_owned_faces(box_, d, [&](long, long, long, std::size_t c) { u = std::max(u, std::abs(f.u[std::size_t(d)][c])); });
  return u;
}

std::vector<double> WaterGrid::face_velocity(int d) const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  std::vector<double> u;
  for_owned_faces(box_, d, [&](long, long, long, std::size_t c) { u.push_back(f.u[std::size_t(d)][c]); });
  return u;
}

void WaterGrid::set_face_velocity(const std::function<double(const Vec3&, int)>& u_of_x) {
  FieldPtrs f = acquire();
  for (int d = 0; d < 3; ++d)
    for_owned_faces(box_, d, [&](long i, long j, long k, std::size_t c) {
      Vec3 x = cell_center(i, j, k);
      x[std::size_t(d)] -= 0.5 * cfg_.h;
      const long id = d == 0 ? i : d == 1 ? j : k;
      const bool wall = (id == 0 && params_.faces[std::size_t(2 * d)] == Face::Wall) ||
                        (id == box_.n[std::size_t(d)] && params_.faces[std::size_t(2 * d + 1)] == Face::Wall);
      f.u[std::size_t(d)][c] = wall ? 0.0 : u_of_x(x, d);
    });
  exchange({u_[0], u_[1], u_[2]});
  update_tiles(true);  // the void is at rest (the first step would stop it there anyway)
  compute_stress();
}

std::vector<double> WaterGrid::alpha() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  std::vector<double> a;
  const double V = cfg_.h * cfg_.h * cfg_.h;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) a.push_back(f.W[box_.idx(i, j, k)] / V);
  return a;
}

std::vector<double> WaterGrid::open_fraction() const {
  std::vector<double> t;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) t.push_back(theta_.empty() ? 1.0 : theta_[box_.idx(i, j, k)]);
  return t;
}

std::vector<double> WaterGrid::face_aperture(int d) const {
  std::vector<double> a;
  for_owned_faces(box_, d, [&](long, long, long, std::size_t c) {
    a.push_back(theta_.empty() ? 1.0 : ap_[std::size_t(d)][c]);
  });
  return a;
}

std::vector<double> WaterGrid::rho() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  std::vector<double> r;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) {
        const std::size_t c = box_.idx(i, j, k);
        r.push_back(f.W[c] > 0 ? f.m[c] / f.W[c] : 0.0);
      }
  return r;
}

std::vector<double> WaterGrid::pressure() const {
  std::vector<double> p;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) p.push_back(p_[box_.idx(i, j, k)]);
  return p;
}

std::optional<HealthFault> WaterGrid::check_health() const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  const double V = cfg_.h * cfg_.h * cfg_.h, tol = 1e-9;
  // Only the active tiles (for_rows): an inactive tile is exact void at rest, every field zero
  // (update_tiles), so it cannot hold a fault; the whole box cost 11 % of a river-case step.
  std::optional<HealthFault> fault;
  for_rows(box_, box_.os, box_.oe, [&](long j, long k, long i0, long i1) {
    if (fault) return;
    for (long i = i0; i < i1; ++i) {
        const std::size_t c = box_.idx(i, j, k);
        const double a = f.W[c] / V;
        const char* what = nullptr;
        double value = 0;
        if (!std::isfinite(a) || a < -tol || a > 1 + tol) what = "volume fraction alpha outside [0, 1]", value = a;
        else if (!theta_.empty() && a > theta_[c] + tol)
          what = "water inside the terrain (volume fraction alpha above the open fraction 1 - phi_s)", value = a - theta_[c];
        else if (!std::isfinite(f.m[c])) what = "NaN/Inf in water mass", value = f.m[c];
        else if (f.m[c] < -tol * V * cfg_.material.rho0) what = "negative water mass (density)", value = f.m[c];
        else if (!std::isfinite(p_[c])) what = "NaN/Inf in pressure or state outside the EOS", value = f.W[c] > 0 ? f.m[c] / f.W[c] : 0;
        else if (!std::isfinite(f.u[0][c]) || !std::isfinite(f.u[1][c]) || !std::isfinite(f.u[2][c]))
          what = "NaN/Inf in velocity", value = f.u[0][c] + f.u[1][c] + f.u[2][c];
        if (!what) continue;
        fault = HealthFault{what, fmt::format("cell ({}, {}, {})", i, j, k), cell_center(i, j, k), value};
        return;
    }
  });
  return fault;
}

void WaterGrid::energy(Ledger& ledger) const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  double ep = 0, ei = 0;
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) {
        const std::size_t c = box_.idx(i, j, k);
        ep += f.m[c] * potential_per_kg(i, j, k);
        ei += f.E[c];
      }
  ledger.add("Ek_water", Ledger::Role::Stored, local_kinetic_energy());
  ledger.add("Ep_water", Ledger::Role::Stored, ep);
  ledger.add("Eint_water", Ledger::Role::Stored, ei);
  ledger.add("remap_dissipation", Ledger::Role::Dissipated, remap_dissipation_);
  ledger.add("viscous_dissipation", Ledger::Role::Dissipated, viscous_dissipation_);
  ledger.add("Eout_water", Ledger::Role::Dissipated, outflow_energy_);
  if (cfg_.trace_cutoff > 0) ledger.add("Etrace_water", Ledger::Role::Dissipated, trace_energy_);
  ledger.add("free_surface_work_water", Ledger::Role::Work, free_surface_work_);
}

void WaterGrid::history(HistoryRow& row) const {
  row.set("water_mass_kg", local_mass());
  row.set("water_outflow_kg", outflow_mass_);
  if (cfg_.trace_cutoff > 0) row.set("water_trace_removed_kg", trace_mass_);
  double vol = 0;
  for (double a : alpha()) vol += a;
  row.set("water_volume_m3", vol * cfg_.h * cfg_.h * cfg_.h);
  double pmax = 0;
  for (double p : pressure()) pmax = std::max(pmax, p);
  row.set("p_max_water_Pa", pmax, HistoryRow::Reduce::Max);
  row.set("u_max_water_m_s", local_max_speed(), HistoryRow::Reduce::Max);
  // The same over the bulk water: cells at least half full (α = W/V ≥ 0.5, the free surface's and
  // the front's threshold), faces between two such cells. The plain maxima include spray and
  // interface cells holding a trace of water, whose speed and pressure are not the water's
  // (docs/outputs.md: in the river case 606 m/s and 321 MPa against 40–90 m/s and 0.2–8 MPa).
  {
    const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
    const double half = 0.5 * cfg_.h * cfg_.h * cfg_.h;
    double pb = 0, ub = 0;
    for (long k = box_.os[2]; k < box_.oe[2]; ++k)
      for (long j = box_.os[1]; j < box_.oe[1]; ++j)
        for (long i = box_.os[0]; i < box_.oe[0]; ++i) {
          const std::size_t c = box_.idx(i, j, k);
          if (f.W[c] >= half) pb = std::max(pb, p_[c]);
        }
    for (int d = 0; d < 3; ++d) {
      const std::size_t sd = std::size_t(box_.stride(d));
      for_active_owned_faces(box_, d, [&](long, long, long, std::size_t c) {
        if (f.W[c] >= half && f.W[c - sd] >= half) ub = std::max(ub, std::abs(f.u[std::size_t(d)][c]));
      });
    }
    row.set("p_max_bulk_water_Pa", pb, HistoryRow::Reduce::Max);
    row.set("u_max_bulk_water_m_s", ub, HistoryRow::Reduce::Max);
  }
  // Surge front along the floor (dam break): the largest x reached by the water of the bottom
  // row of cells, x_lo + α h of the furthest bottom cell with α >= 0.5 (−inf if none on this rank).
  double front = -INFINITY;
  if (box_.os[2] == 0) {
    const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
    const double V = cfg_.h * cfg_.h * cfg_.h;
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) {
        const double a = f.W[box_.idx(i, j, 0)] / V;
        if (a >= 0.5) front = std::max(front, cfg_.origin[0] + cfg_.h * (double(i) + std::min(1.0, a)));
      }
  }
  row.set("water_front_x_m", front, HistoryRow::Reduce::Max);
  // Gauges: the water depth h Σ_k α over the column above (x, y); the ranks holding parts of the
  // column add their parts.
  if (!cfg_.gauges.empty()) {
    const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
    const double V = cfg_.h * cfg_.h * cfg_.h;
    for (const auto& g : cfg_.gauges) {
      const long i = std::clamp(long(std::floor((g.x - cfg_.origin[0]) / cfg_.h)), 0L, box_.n[0] - 1);
      const long j = std::clamp(long(std::floor((g.y - cfg_.origin[1]) / cfg_.h)), 0L, box_.n[1] - 1);
      double depth = 0;
      if (i >= box_.os[0] && i < box_.oe[0] && j >= box_.os[1] && j < box_.oe[1])
        for (long k = box_.os[2]; k < box_.oe[2]; ++k) depth += std::clamp(f.W[box_.idx(i, j, k)] / V, 0.0, 1.0);
      row.set("depth_" + g.name + "_m", depth * cfg_.h);
    }
  }
  const Vec3 mom = local_momentum();
  row.set("momentum_water_x_kg_m_s", mom[0]);
  row.set("momentum_water_y_kg_m_s", mom[1]);
  row.set("momentum_water_z_kg_m_s", mom[2]);
}

void WaterGrid::write_fields(FieldSink& sink) const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  // Owned-cell copies (x fastest); velocities averaged from the faces to the cell centre.
  std::vector<double> a = alpha(), r = rho(), p = pressure(), u[3];
  for (long k = box_.os[2]; k < box_.oe[2]; ++k)
    for (long j = box_.os[1]; j < box_.oe[1]; ++j)
      for (long i = box_.os[0]; i < box_.oe[0]; ++i) {
        const std::size_t c = box_.idx(i, j, k);
        for (int d = 0; d < 3; ++d)
          u[d].push_back(0.5 * (f.u[std::size_t(d)][c] + f.u[std::size_t(d)][c + std::size_t(box_.stride(d))]));
      }
  ImagePiece piece;
  piece.name = "water";
  piece.global_cells = cfg_.cells;
  piece.begin = begin();
  piece.end = end();
  piece.origin = cfg_.origin;
  piece.h = cfg_.h;
  piece.cell_data = {{"alpha", {a}}, {"density_kg_m3", {r}}, {"pressure_Pa", {p}}, {"velocity_m_s", {u[0], u[1], u[2]}}};
  const std::vector<double> theta = has_solid() ? open_fraction() : std::vector<double>{};
  if (has_solid()) piece.cell_data.push_back({"open_fraction", {theta}});
  sink.image(piece);
}

}  // namespace rb::euler
