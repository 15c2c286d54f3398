#include "coupling/fsi.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include <spdlog/spdlog.h>

#include "core/error.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"
#include "euler/water_grid.hpp"
#include "lagrange/solids.hpp"

namespace rb::coupling {

FsiOptions fsi_options(const CouplingConfig* cfg) {
  FsiOptions o;
  if (cfg) {
    o.penalty_factor = cfg->penalty_factor;
    o.damping_ratio = cfg->damping_ratio;
    o.points_per_cell = cfg->points_per_cell;
    o.hardening_depth = cfg->hardening_depth;
  }
  return o;
}

namespace {

constexpr int kGeo = 9;  // per point: x, y, z, v (3), n A (3)
constexpr int kRes = 8;  // per point: d, ḋ, F (3, on the axes with water), |F|, F_leak (its leak part), in contact (1/0)

// Hexahedron faces (lagrange/block_mesh.hpp node order), each in a cyclic order.
constexpr int kHexFace[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
// Reference-cube corner signs of the 8 nodes.
constexpr int kSign[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                             {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

// Bilinear shape functions of a face's 4 nodes at the face coordinates (ξ, η) ∈ [0, 1]².
std::array<double, 4> face_shape(double xi, double et) {
  return {(1 - xi) * (1 - et), xi * (1 - et), xi * et, (1 - xi) * et};
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

}  // namespace

struct FsiCoupling::Impl {
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0;
  // Blocks distributed over the ranks (lagrange/solids.hpp: every rank holds the whole mesh and,
  // after each step, every node's x and v): every rank then builds and evaluates the points' and
  // samples' geometry itself (the same on all, no broadcast) and applies the forces (the solids
  // use those on their owned nodes). Otherwise rank 0 holds the blocks and broadcasts.
  bool replicated = false;
  bool lead() const { return rank == 0 || replicated; }
  std::shared_ptr<euler::WaterGrid> water;
  std::shared_ptr<lagrange::Solids> solids;
  FsiOptions opt;
  double h = 1, rho0 = 1000, K = 0, Mc = 0;
  Vec3 origin{};
  std::array<long, 3> n{};
  std::array<bool, 6> open{};  // boundary faces that are open (walls take no coupling force)

  // rank 0: exterior element faces (4 node ids, outward cyclic order) and the points on them
  std::vector<std::int64_t> face_nodes;
  std::vector<std::int32_t> pt_face;
  std::vector<double> pt_xi, pt_eta;
  // rank 0: volume samples of the elements (element, reference coordinates, weight 1/n_s³)
  std::vector<std::int64_t> vs_elem;
  std::vector<double> vs_r;  // 3 per sample, in [−1, 1]
  std::vector<double> vs_w;  // (2/n_s)³

  // every rank, per point
  std::vector<double> d, geo, res;
  // The points inside the grid this step and the last (gather_geometry puts the points of faces away
  // from the water outside it): the same lists on every rank, since geo is. Only they are zeroed,
  // evaluated and summed over the ranks (all points were: 27 MB per step for k = 19).
  std::vector<std::uint32_t> live, live_prev;
  std::vector<double> res_packed;
  std::vector<double> e_spring;  // the stored energy of each point's spring at the last evaluation [J]
  // faces written last step, per axis (local indices), and their stiffness sums
  std::array<std::vector<std::size_t>, 3> touched;
  std::array<std::vector<double>, 3> g_face;
  double dt_bound = INFINITY;
  std::string dt_where;
  std::vector<std::size_t> phi_cells;          // cells with φ > 0 (local indices)
  std::vector<double> sx, sy, sz, sv;           // volume samples of this step
  double damping_J = 0;  // cumulative (rank 0)
  double leak_work_J = 0;  // cumulative work of the leakage control's forces (rank 0)
  // Cumulative work of the coupling forces on the solids and on the water (rank 0; diagnostics, not
  // ledger terms: their sum is −(the springs' stored energy change + the damping), which the
  // ledger has already).
  double work_solids_J = 0, work_water_J = 0;
  std::vector<double> f_prev;  // F(n−1) of every point (3 each, on the water), for the solids' work
  double dt_mid_prev = 0;      // s, Δt_mid of the step that applied f_prev
  double stored_J = 0;   // Σ ½ k d² at the last evaluation (rank 0)
  double penetration_max = 0;
  long wet_points = 0;

  struct Stencil {
    std::array<std::array<std::size_t, 8>, 3> c{};  // local storage index per axis and corner
    std::array<std::array<double, 8>, 3> w{};       // normalised weights (0 for invalid faces)
    std::array<std::array<bool, 8>, 3> own{};       // face owned by this rank
    std::array<double, 3> sum{};                    // Σ raw weights of valid faces
  };

  /// Trilinear stencil of the staggered faces of every axis around x; false if x is outside
  /// the grid. Faces that cannot take a force (walls, closed, too light, outside the domain)
  /// get weight 0; the weights of each axis are normalised over the rest.
  bool stencil(const Vec3& x, const euler::FieldPtrs& f, Stencil& s) const {
    const euler::LocalBox& b = water->local_box();
    std::array<double, 3> q{};
    for (int a = 0; a < 3; ++a) {
      q[std::size_t(a)] = (x[std::size_t(a)] - origin[std::size_t(a)]) / h;
      if (!(q[std::size_t(a)] >= 0 && q[std::size_t(a)] <= double(n[std::size_t(a)]))) return false;
    }
    for (int ax = 0; ax < 3; ++ax) {
      std::array<double, 3> sgrid{};
      for (int a = 0; a < 3; ++a) sgrid[std::size_t(a)] = q[std::size_t(a)] - (a == ax ? 0.0 : 0.5);
      std::array<long, 3> base{};
      std::array<double, 3> fr{};
      for (int a = 0; a < 3; ++a) {
        base[std::size_t(a)] = long(std::floor(sgrid[std::size_t(a)]));
        fr[std::size_t(a)] = sgrid[std::size_t(a)] - double(base[std::size_t(a)]);
      }
      const std::size_t sd = std::size_t(b.stride(ax));
      double sum = 0;
      for (int corner = 0; corner < 8; ++corner) {
        std::array<long, 3> id{};
        double w = 1;
        for (int a = 0; a < 3; ++a) {
          const int up = (corner >> a) & 1;
          id[std::size_t(a)] = base[std::size_t(a)] + up;
          w *= up ? fr[std::size_t(a)] : 1.0 - fr[std::size_t(a)];
        }
        auto& wc = s.w[std::size_t(ax)][std::size_t(corner)];
        wc = 0;
        s.own[std::size_t(ax)][std::size_t(corner)] = false;
        bool ok = w > 0;
        for (int a = 0; a < 3 && ok; ++a) {
          const long lim = a == ax ? n[std::size_t(a)] + 1 : n[std::size_t(a)];
          ok = id[std::size_t(a)] >= 0 && id[std::size_t(a)] < lim;
          // storage cell and the cell below it along ax must be in the ghosted box
          const long lo = b.gs[std::size_t(a)] + (a == ax ? 1 : 0), hi = b.gs[std::size_t(a)] + b.gm[std::size_t(a)];
          ok = ok && id[std::size_t(a)] >= lo && id[std::size_t(a)] < hi;
        }
        if (!ok) continue;
        const long idd = id[std::size_t(ax)];
        if ((idd == 0 && !open[std::size_t(2 * ax)]) || (idd == n[std::size_t(ax)] && !open[std::size_t(2 * ax + 1)]))
          continue;  // a wall face: held at rest by the boundary condition
        const std::size_t c = b.idx(id[0], id[1], id[2]);
        if (!(0.5 * (f.m[c - sd] + f.m[c]) > Mc)) continue;
        if (f.ap[std::size_t(ax)] && !(f.ap[std::size_t(ax)][c] > 0)) continue;
        s.c[std::size_t(ax)][std::size_t(corner)] = c;
        wc = w;  // trilinear (not mass-weighted: fsi.hpp)
        sum += wc;
        bool own = true;
        for (int a = 0; a < 3; ++a) {
          const long i = id[std::size_t(a)];
          own = own && i >= b.os[std::size_t(a)] &&
                (i < b.oe[std::size_t(a)] || (a == ax && i == n[std::size_t(a)] && b.oe[std::size_t(a)] == n[std::size_t(a)]));
        }
        s.own[std::size_t(ax)][std::size_t(corner)] = own;
      }
      s.sum[std::size_t(ax)] = sum;
      if (sum > 0)
        for (auto& w : s.w[std::size_t(ax)]) w /= sum;
    }
    return true;
  }

  /// True if the global cell (i, j, k) lies in this rank's ghosted box.
  bool in_ghosted(long i, long j, long k) const {
    const euler::LocalBox& b = water->local_box();
    return i >= b.gs[0] && i < b.gs[0] + b.gm[0] && j >= b.gs[1] && j < b.gs[1] + b.gm[1] && k >= b.gs[2] &&
           k < b.gs[2] + b.gm[2];
  }
  /// Global cell indices of the cell holding x (may lie outside the grid).
  std::array<long, 3> cell_of(const Vec3& x) const {
    std::array<long, 3> c{};
    for (std::size_t a = 0; a < 3; ++a) c[a] = long(std::floor((x[a] - origin[a]) / h));
    return c;
  }
  /// The same, clamped into the grid (a point on the upper boundary: the last cell).
  std::array<long, 3> grid_cell_of(const Vec3& x) const {
    std::array<long, 3> c = cell_of(x);
    for (std::size_t a = 0; a < 3; ++a) c[a] = std::clamp(c[a], 0L, n[a] - 1);
    return c;
  }
  /// Splits the volume sample at x of volume v over the cells it overlaps: the sample is a cube
  /// of side δ = v^⅓ (at most h) centred at x, and each cell gets the volume of its overlap
  /// (a tensor product of the 1-D overlaps). φ is then a continuous, piecewise-linear function
  /// of the block's position — binning whole samples into the cell of their centre made it jump
  /// by v/V whenever a sample crossed a cell face, and the leakage control with it.
  /// fn(i, j, k, dv) gets global cell indices (possibly outside the grid).
  template <class Fn>
  void deposit(const Vec3& x, double v, Fn&& fn) const {
    const double delta = std::min(std::cbrt(v), h);
    std::array<long, 3> lo{};
    std::array<std::array<double, 2>, 3> fr{};
    for (std::size_t a = 0; a < 3; ++a) {
      const double s0 = (x[a] - 0.5 * delta - origin[a]) / h, s1 = (x[a] + 0.5 * delta - origin[a]) / h;
      lo[a] = long(std::floor(s0));
      const double split = std::clamp((double(lo[a] + 1) - s0) / (s1 - s0), 0.0, 1.0);
      fr[a] = {split, 1.0 - split};
    }
    for (int c = 0; c < 8; ++c) {
      const int ui = c & 1, uj = (c >> 1) & 1, uk = (c >> 2) & 1;
      const double w = fr[0][std::size_t(ui)] * fr[1][std::size_t(uj)] * fr[2][std::size_t(uk)];
      if (w > 0) fn(lo[0] + ui, lo[1] + uj, lo[2] + uk, w * v);
    }
  }
  bool owns_cell(const Vec3& x) const {
    const euler::LocalBox& b = water->local_box();
    const std::array<long, 3> c = grid_cell_of(x);
    for (std::size_t a = 0; a < 3; ++a)
      if (c[a] < b.os[a] || c[a] >= b.oe[a]) return false;
    return true;
  }

  double stiffness(double a) const { return opt.penalty_factor * K * a * a / (h * h * h); }
  // The hardening spring (fsi.hpp): F = k0 d (1 + (d/d_h)²), E = k0 (d²/2 + d⁴/(4 d_h²)),
  // tangent k0 (1 + 3 (d/d_h)²); d_h = hardening_depth × h (0: linear).
  double d_h = INFINITY;
  double secant(double k0, double pen) const { return k0 * (1 + (pen / d_h) * (pen / d_h)); }
  double tangent(double k0, double pen) const { return k0 * (1 + 3 * (pen / d_h) * (pen / d_h)); }
  double spring_energy(double k0, double pen) const { return k0 * pen * pen * (0.5 + 0.25 * (pen / d_h) * (pen / d_h)); }
  double damping(double k, double a) const { return 2 * opt.damping_ratio * std::sqrt(k * rho0 * a * h); }

  // Where the water can be this step: the union of every rank's active tiles, grown by one cell,
  // as a physical box [m]. Blocks outside it are skipped (their points and volume samples): the
  // river case's source rock starts 100 m above the river, and its million volume samples cost a
  // third of a step while it cannot touch water.
  Vec3 wet_lo{-INFINITY, -INFINITY, -INFINITY}, wet_hi{INFINITY, INFINITY, INFINITY};
  void update_wet_box() {
    const std::array<long, 6> b = water->active_cell_bounds();
    // One MPI_MIN over (lo, −hi). A rank without active tiles has hi = LONG_MIN, whose negation
    // overflows (it stays LONG_MIN and won the minimum: an empty wet box on every rank, so no block
    // was near water whenever one rank was dry). Its −hi is LONG_MAX, which never wins.
    const auto neg = [](long x) { return x == LONG_MIN ? LONG_MAX : -x; };
    long v[6] = {b[0], b[1], b[2], neg(b[3]), neg(b[4]), neg(b[5])};
    MPI_Allreduce(MPI_IN_PLACE, v, 6, MPI_LONG, MPI_MIN, comm);
    for (std::size_t a = 0; a < 3; ++a) {
      wet_lo[a] = origin[a] + h * double(v[a] - 1);
      wet_hi[a] = origin[a] + h * double(-v[3 + a] + 1);
    }
  }
  /// True if the box [lo, hi] overlaps the wet box.
  bool near_water(const Vec3& lo, const Vec3& hi) const {
    for (std::size_t a = 0; a < 3; ++a)
      if (hi[a] < wet_lo[a] || lo[a] > wet_hi[a]) return false;
    return true;
  }
  template <class Nodes>
  bool nodes_near_water(const Nodes& X, const std::int64_t* q, int nq) const {
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (int a = 0; a < nq; ++a) {
      const std::size_t nd = std::size_t(q[a]);
      const double x[3] = {X.x[nd], X.y[nd], X.z[nd]};
      for (std::size_t c = 0; c < 3; ++c) lo[c] = std::min(lo[c], x[c]), hi[c] = std::max(hi[c], x[c]);
    }
    return near_water(lo, hi);
  }

  /// Rank 0: the current geometry of every point into geo (then broadcast). Points of faces away
  /// from the water are put outside the grid (no stencil: skipped, their penetration reset).
  void gather_geometry() {
    const std::size_t np = pt_face.size();
    if (lead()) {
      const auto X = solids->positions();
      const auto V = solids->velocities();
      std::int32_t face = -1;
      bool face_near = true;
      for (std::size_t p = 0; p < np; ++p) {
        const std::int64_t* fn = &face_nodes[4 * std::size_t(pt_face[p])];
        if (pt_face[p] != face) face = pt_face[p], face_near = nodes_near_water(X, fn, 4);
        double* g = &geo[kGeo * p];
        if (!face_near) {
          for (int c = 0; c < 9; ++c) g[c] = 0;
          for (int a = 0; a < 3; ++a) g[a] = origin[std::size_t(a)] - 10 * h;  // outside the grid
          continue;
        }
        const double xi = pt_xi[p], et = pt_eta[p];
        const std::array<double, 4> N = face_shape(xi, et);
        Vec3 P[4];
        for (int c = 0; c < 9; ++c) g[c] = 0;
        for (int a = 0; a < 4; ++a) {
          const std::size_t q = std::size_t(fn[a]);
          P[a] = {X.x[q], X.y[q], X.z[q]};
          g[0] += N[a] * X.x[q], g[1] += N[a] * X.y[q], g[2] += N[a] * X.z[q];
          g[3] += N[a] * V.x[q], g[4] += N[a] * V.y[q], g[5] += N[a] * V.z[q];
        }
        Vec3 ex, ee;
        for (int a = 0; a < 3; ++a) {
          ex[std::size_t(a)] = (1 - et) * (P[1][std::size_t(a)] - P[0][std::size_t(a)]) + et * (P[2][std::size_t(a)] - P[3][std::size_t(a)]);
          ee[std::size_t(a)] = (1 - xi) * (P[3][std::size_t(a)] - P[0][std::size_t(a)]) + xi * (P[2][std::size_t(a)] - P[1][std::size_t(a)]);
        }
        const Vec3 nA = cross(ex, ee);
        const double w = point_weight[p];  // dξ dη of the point
        g[6] = nA[0] * w, g[7] = nA[1] * w, g[8] = nA[2] * w;
      }
    }
    if (!geo.empty() && !replicated) MPI_Bcast(geo.data(), int(geo.size()), MPI_DOUBLE, 0, comm);
  }
  std::vector<double> point_weight;  // rank 0

  /// Rank 0: positions and volumes of the volume samples of the elements near the water at the
  /// current state, broadcast.
  void volume_samples(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z, std::vector<double>& v) {
    x.clear(), y.clear(), z.clear(), v.clear();
    if (lead()) {
      const auto X = solids->positions();
      const auto& hex = solids->mesh().hex;
      std::int64_t elem = -1;
      bool near = false;
      for (std::size_t s = 0; s < vs_w.size(); ++s) {
        if (vs_elem[s] != elem) elem = vs_elem[s], near = nodes_near_water(X, &hex[8 * std::size_t(elem)], 8);
        if (!near) continue;
        const std::int64_t* e = &hex[8 * std::size_t(vs_elem[s])];
        const double r[3] = {vs_r[3 * s], vs_r[3 * s + 1], vs_r[3 * s + 2]};
        double J[3][3] = {};
        double px = 0, py = 0, pz = 0;
        for (int a = 0; a < 8; ++a) {
          const std::size_t q = std::size_t(e[a]);
          const double f0 = 1 + kSign[a][0] * r[0], f1 = 1 + kSign[a][1] * r[1], f2 = 1 + kSign[a][2] * r[2];
          const double N = 0.125 * f0 * f1 * f2;
          const double dN[3] = {0.125 * kSign[a][0] * f1 * f2, 0.125 * kSign[a][1] * f0 * f2, 0.125 * kSign[a][2] * f0 * f1};
          const double xa[3] = {X.x[q], X.y[q], X.z[q]};
          px += N * xa[0], py += N * xa[1], pz += N * xa[2];
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) J[i][j] += xa[i] * dN[j];
        }
        const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                           J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                           J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
        x.push_back(px), y.push_back(py), z.push_back(pz), v.push_back(std::abs(det) * vs_w[s]);
      }
    }
    if (replicated) return;
    long ns = long(v.size());
    MPI_Bcast(&ns, 1, MPI_LONG, 0, comm);
    if (rank != 0) x.assign(std::size_t(ns), 0), y.assign(std::size_t(ns), 0), z.assign(std::size_t(ns), 0), v.assign(std::size_t(ns), 0);
    if (ns > 0) {
      MPI_Bcast(x.data(), int(ns), MPI_DOUBLE, 0, comm);
      MPI_Bcast(y.data(), int(ns), MPI_DOUBLE, 0, comm);
      MPI_Bcast(z.data(), int(ns), MPI_DOUBLE, 0, comm);
      MPI_Bcast(v.data(), int(ns), MPI_DOUBLE, 0, comm);
    }
  }
};

FsiCoupling::FsiCoupling(MPI_Comm comm, std::shared_ptr<euler::WaterGrid> water, std::shared_ptr<lagrange::Solids> solids,
                         const FsiOptions& options)
    : p_(std::make_unique<Impl>()) {
  Impl& I = *p_;
  I.comm = comm;
  MPI_Comm_rank(comm, &I.rank);
  I.replicated = solids && solids->distributed();
  I.water = std::move(water);
  I.solids = std::move(solids);
  I.opt = options;
  RB_CHECK(I.opt.points_per_cell >= 2, "fsi: fewer than two coupling points per Euler cell width");
  const EulerConfig& ec = I.water->config();
  I.h = ec.h, I.rho0 = ec.material.rho0, I.origin = ec.origin;
  I.K = ec.material.rho0 * ec.material.c0 * ec.material.c0;
  I.Mc = std::max(I.opt.mass_fraction * I.rho0 * I.h * I.h * I.h, 2 * I.water->solver_params().M_min);
  for (int a = 0; a < 3; ++a) I.n[std::size_t(a)] = ec.cells[std::size_t(a)];
  RB_CHECK(I.opt.hardening_depth >= 0, "fsi: negative hardening depth");
  I.d_h = I.opt.hardening_depth > 0 ? I.opt.hardening_depth * I.h : INFINITY;
  for (int f = 0; f < 6; ++f) I.open[std::size_t(f)] = ec.boundaries[std::size_t(f)] == BoundaryKind::Open;

  if (I.lead()) {
    const lagrange::BlockMesh& m = I.solids->mesh();
    // Exterior faces: element faces that appear once among the elements of their block.
    std::map<std::array<std::int64_t, 4>, std::pair<int, std::array<std::int64_t, 4>>> seen;
    for (std::size_t e = 0; e < m.elements(); ++e) {
      const std::int64_t* hx = &m.hex[8 * e];
      Vec3 ce{0, 0, 0};
      for (int a = 0; a < 8; ++a) {
        const std::size_t q = std::size_t(hx[a]);
        ce[0] += m.X[q] / 8, ce[1] += m.Y[q] / 8, ce[2] += m.Z[q] / 8;
      }
      for (const auto& lf : kHexFace) {
        std::array<std::int64_t, 4> nodes{hx[lf[0]], hx[lf[1]], hx[lf[2]], hx[lf[3]]};
        const auto P = [&](int a) {
          const std::size_t q = std::size_t(nodes[std::size_t(a)]);
          return Vec3{m.X[q], m.Y[q], m.Z[q]};
        };
        const Vec3 nn = cross(sub(P(2), P(0)), sub(P(3), P(1)));
        Vec3 fc{0, 0, 0};
        for (int a = 0; a < 4; ++a)
          for (int c = 0; c < 3; ++c) fc[std::size_t(c)] += P(a)[std::size_t(c)] / 4;
        if (dot(nn, sub(fc, ce)) < 0) std::swap(nodes[1], nodes[3]);
        std::array<std::int64_t, 4> key = nodes;
        std::sort(key.begin(), key.end());
        auto [it, fresh] = seen.try_emplace(key, 0, nodes);
        it->second.first += 1;
      }
    }
    for (const auto& [key, v] : seen) {
      if (v.first != 1) continue;
      const std::int32_t fi = std::int32_t(I.face_nodes.size() / 4);
      for (const auto q : v.second) I.face_nodes.push_back(q);
      const auto P = [&](int a) {
        const std::size_t q = std::size_t(v.second[std::size_t(a)]);
        return Vec3{m.X[q], m.Y[q], m.Z[q]};
      };
      const double L = std::max({norm(sub(P(1), P(0))), norm(sub(P(2), P(1))), norm(sub(P(3), P(2))), norm(sub(P(0), P(3)))});
      const long np = std::max(2L, long(std::ceil(I.opt.points_per_cell * L / I.h - 1e-9)));
      for (long a = 0; a < np; ++a)
        for (long b = 0; b < np; ++b) {
          I.pt_face.push_back(fi);
          I.pt_xi.push_back((double(a) + 0.5) / double(np));
          I.pt_eta.push_back((double(b) + 0.5) / double(np));
          I.point_weight.push_back(1.0 / double(np * np));
        }
    }
    // Volume samples: n_s³ per element, volume_samples_per_cell per Euler cell width.
    for (std::size_t e = 0; e < m.elements(); ++e) {
      const std::int64_t* hx = &m.hex[8 * e];
      double L = 0;
      for (int a = 0; a < 8; ++a)
        for (int b = a + 1; b < 8; ++b) {
          const std::size_t qa = std::size_t(hx[a]), qb = std::size_t(hx[b]);
          L = std::max(L, norm(Vec3{m.X[qa] - m.X[qb], m.Y[qa] - m.Y[qb], m.Z[qa] - m.Z[qb]}) / std::sqrt(3.0));
        }
      const long ns = std::max(2L, long(std::ceil(I.opt.volume_samples_per_cell * L / I.h - 1e-9)));
      const double w = std::pow(2.0 / double(ns), 3);
      for (long a = 0; a < ns; ++a)
        for (long b = 0; b < ns; ++b)
          for (long c = 0; c < ns; ++c) {
            I.vs_elem.push_back(std::int64_t(e));
            I.vs_r.push_back(-1 + 2 * (double(a) + 0.5) / double(ns));
            I.vs_r.push_back(-1 + 2 * (double(b) + 0.5) / double(ns));
            I.vs_r.push_back(-1 + 2 * (double(c) + 0.5) / double(ns));
            I.vs_w.push_back(w);
          }
    }
  }
  long np = long(I.pt_face.size());
  if (!I.replicated) MPI_Bcast(&np, 1, MPI_LONG, 0, comm);
  n_points_ = std::size_t(np);
  I.d.assign(n_points_, 0.0);
  I.e_spring.assign(n_points_, 0.0);
  I.geo.assign(kGeo * n_points_, 0.0);
  I.res.assign(kRes * n_points_, 0.0);
  I.f_prev.assign(3 * n_points_, 0.0);
  const auto& b = I.water->local_box();
  for (auto& g : I.g_face) g.assign(b.size(), 0.0);
  // The blocks' volume is not water: remove it from the initial water.
  // The samples are split over the cells they overlap, as for φ (Impl::deposit): each piece is
  // passed at the centre of its cell.
  std::vector<double> x, y, z, v, px, py, pz, pv;
  I.update_wet_box();
  I.volume_samples(x, y, z, v);
  for (std::size_t q = 0; q < v.size(); ++q)
    I.deposit({x[q], y[q], z[q]}, v[q], [&](long i, long j, long k, double dv) {
      px.push_back(I.origin[0] + (double(i) + 0.5) * I.h);
      py.push_back(I.origin[1] + (double(j) + 0.5) * I.h);
      pz.push_back(I.origin[2] + (double(k) + 0.5) * I.h);
      pv.push_back(dv);
    });
  I.water->remove_initial_water(px, py, pz, pv);
  if (I.rank == 0)
    spdlog::info("fsi: {} coupling points on {} block faces (>= {} per Euler cell width), {} volume samples; "
                 "penalty factor {}, damping ratio {}",
                 n_points_, I.face_nodes.size() / 4, I.opt.points_per_cell, I.vs_w.size(), I.opt.penalty_factor,
                 I.opt.damping_ratio);
}

FsiCoupling::~FsiCoupling() = default;

StableStep FsiCoupling::stable_step() const {
  if (!std::isfinite(p_->dt_bound)) return {};
  return {p_->dt_bound, "fsi.penalty", p_->dt_where};
}

void FsiCoupling::compute_forces(const StepContext& s) {
  Impl& I = *p_;
  const std::size_t np = n_points_;
  if (np == 0) return;
  euler::FieldPtrs f = I.water->fields();
  auto fext = I.water->external_face_force();
  for (int d = 0; d < 3; ++d) {
    for (const std::size_t c : I.touched[std::size_t(d)]) fext[std::size_t(d)][c] = 0, I.g_face[std::size_t(d)][c] = 0;
    I.touched[std::size_t(d)].clear();
  }
  // The blocks' volume fraction of every cell of the ghosted box (euler: no free surface against it).
  {
    I.update_wet_box();
    double* phi = I.water->solid_fraction();
    for (const std::size_t c : I.phi_cells) phi[c] = 0;
    I.phi_cells.clear();
    I.volume_samples(I.sx, I.sy, I.sz, I.sv);
    const euler::LocalBox& b = I.water->local_box();
    const double V = I.h * I.h * I.h;
    for (std::size_t q = 0; q < I.sv.size(); ++q)
      I.deposit({I.sx[q], I.sy[q], I.sz[q]}, I.sv[q], [&](long i, long j, long k, double dv) {
        if (!I.in_ghosted(i, j, k)) return;
        const std::size_t c = b.idx(i, j, k);
        if (phi[c] == 0) I.phi_cells.push_back(c);
        phi[c] += dv / V;
      });
    f = I.water->fields();
  }
  I.gather_geometry();
  // 1. Owners: penetration and force of their points.
  I.live.swap(I.live_prev);
  I.live.clear();
  for (std::size_t p = 0; p < np; ++p) {
    const double* g = &I.geo[kGeo * p];
    bool in = true;
    for (std::size_t a = 0; a < 3; ++a) {
      const double q = (g[a] - I.origin[a]) / I.h;
      in = in && q >= 0 && q <= double(I.n[a]);
    }
    if (in) I.live.push_back(std::uint32_t(p));
  }
  for (const std::uint32_t p : I.live_prev) std::fill_n(&I.res[kRes * p], kRes, 0.0);
  Impl::Stencil st;
  // Leakage control: the water a cell holds beyond its open volume, W − (θ − φ) V, is a volumetric
  // strain of the water that the block compresses into its own volume. It acts as the pressure
  // p_leak = f K (W − (θ − φ) V)⁺ / V on the block's surface, interpolated trilinearly from the
  // cell centres to each point (continuous in the point's position and, with the deposit of φ,
  // in the block's), and on the water with the opposite sign through the same stencil.
  const euler::LocalBox& lb = I.water->local_box();
  const double Vcell = I.h * I.h * I.h;
  const auto p_leak_cell = [&](long i, long j, long k) {
    if (!I.in_ghosted(i, j, k)) return 0.0;
    const std::size_t c = lb.idx(i, j, k);
    if (!(f.phi[c] > 0)) return 0.0;
    const double open = std::max(0.0, (f.theta ? f.theta[c] : 1.0) - f.phi[c]) * Vcell;
    return I.opt.penalty_factor * I.K * std::max(0.0, f.W[c] - open) / Vcell;
  };
  const auto p_leak = [&](const Vec3& x) {
    if (!I.opt.leak_control) return 0.0;
    std::array<long, 3> base{};
    std::array<double, 3> fr{};
    for (std::size_t a = 0; a < 3; ++a) {
      const double sc = (x[a] - I.origin[a]) / I.h - 0.5;
      base[a] = long(std::floor(sc));
      fr[a] = sc - double(base[a]);
    }
    double p = 0;
    for (int c = 0; c < 8; ++c) {
      const int ui = c & 1, uj = (c >> 1) & 1, uk = (c >> 2) & 1;
      const double w = (ui ? fr[0] : 1 - fr[0]) * (uj ? fr[1] : 1 - fr[1]) * (uk ? fr[2] : 1 - fr[2]);
      if (w > 0) p += w * p_leak_cell(base[0] + ui, base[1] + uj, base[2] + uk);
    }
    return p;
  };
  for (const std::uint32_t p : I.live) {
    const double* g = &I.geo[kGeo * p];
    const Vec3 x{g[0], g[1], g[2]};
    if (!I.owns_cell(x) || !I.stencil(x, f, st)) continue;
    const Vec3 nA{g[6], g[7], g[8]};
    const double A = norm(nA);
    if (!(A > 0)) continue;
    const Vec3 nn{nA[0] / A, nA[1] / A, nA[2] / A};
    bool wet = false;
    double rel = 0;  // (v_s − u)·n over the axes with water
    for (int dd = 0; dd < 3; ++dd) {
      if (!(st.sum[std::size_t(dd)] > 0)) continue;
      wet = true;
      double u = 0;
      for (int c = 0; c < 8; ++c)
        if (st.w[std::size_t(dd)][std::size_t(c)] > 0)
          u += st.w[std::size_t(dd)][std::size_t(c)] * f.u[std::size_t(dd)][st.c[std::size_t(dd)][std::size_t(c)]];
      rel += (g[3 + dd] - u) * nn[std::size_t(dd)];
    }
    double* r = &I.res[kRes * p];
    if (!wet) {
      r[0] = 0;  // no water: the penetration is forgotten
      continue;
    }
    // In contact only where the water is at the face: the cell half a cell out along the normal is
    // filled to at least wet_fraction of its open volume (LS-DYNA's FRCMIN). The stencil reaches a
    // cell beyond the point, so without this a face approaching the free surface would build up
    // penetration against water still up to a cell away, and hit it with that spring.
    const bool contact = [&] {
      const auto [ci, cj, ck] = I.cell_of({x[0] + 0.5 * I.h * nn[0], x[1] + 0.5 * I.h * nn[1], x[2] + 0.5 * I.h * nn[2]});
      if (!I.in_ghosted(ci, cj, ck)) return false;
      const std::size_t c = lb.idx(ci, cj, ck);
      const double open = ((f.theta ? f.theta[c] : 1.0) - (f.phi ? f.phi[c] : 0.0)) * Vcell;
      return open > 1e-3 * Vcell && f.W[c] >= I.opt.wet_fraction * open;
    }();
    const double dpen = contact ? std::max(0.0, I.d[p] + s.dt_prev * rel) : 0.0;
    const double k = I.stiffness(A), cdamp = I.damping(k, A);
    const double Fleak = p_leak(x) * A;
    const double Fn = dpen > 0 || Fleak > 0 ? std::max(0.0, I.secant(k, dpen) * dpen + Fleak + cdamp * rel) : 0.0;
    r[0] = dpen, r[1] = rel, r[5] = Fn, r[6] = Fn > 0 ? Fleak : 0.0, r[7] = contact ? 1.0 : 0.0;
    // Only the axes that have water can take the force (equal and opposite on both sides).
    for (int dd = 0; dd < 3; ++dd) r[2 + dd] = st.sum[std::size_t(dd)] > 0 ? Fn * nn[std::size_t(dd)] : 0.0;
  }
  if (!I.live.empty()) {
    I.res_packed.resize(kRes * I.live.size());
    for (std::size_t q = 0; q < I.live.size(); ++q)
      std::copy_n(&I.res[kRes * I.live[q]], kRes, &I.res_packed[kRes * q]);
    MPI_Allreduce(MPI_IN_PLACE, I.res_packed.data(), int(I.res_packed.size()), MPI_DOUBLE, MPI_SUM, I.comm);
    for (std::size_t q = 0; q < I.live.size(); ++q)
      std::copy_n(&I.res_packed[kRes * q], kRes, &I.res[kRes * I.live[q]]);
  }
  // 2. Every rank: the water's share on its own faces; the stiffness for the stable step.
  Vec3 F_solid{0, 0, 0};
  double pen_max = 0, stored = 0, leak_power = 0;
  long wet = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const double* r = &I.res[kRes * p];
    // A point whose water has gone (no wet stencil, the cell beyond it drained, or no owner) forgets
    // its penetration: the spring's energy leaves the model without doing work, and the measured
    // D_fsi_damping (below) books it as dissipated (the hardening spring holds up to 17 x the linear
    // one's energy at d = h; the river case lost 7.7e8 J of stored energy in 0.2 s before it was).
    I.d[p] = r[0];
    I.e_spring[p] = 0;
    const double Fx = r[2], Fy = r[3], Fz = r[4];
    const double* g = &I.geo[kGeo * p];
    const double A = norm(Vec3{g[6], g[7], g[8]});
    const double Fn = r[5];
    if (r[0] > 0 || Fn > 0) {
      ++wet;
      pen_max = std::max(pen_max, r[0]);
      const double k = I.stiffness(A);
      I.e_spring[p] = I.spring_energy(k, r[0]);
      stored += I.e_spring[p];
      leak_power += r[6] * r[1];  // the leak force's power on the relative motion (F_leak ḋ)
    }
    F_solid[0] -= Fx, F_solid[1] -= Fy, F_solid[2] -= Fz;
    if (Fx == 0 && Fy == 0 && Fz == 0) continue;
    const Vec3 x{g[0], g[1], g[2]};
    if (!I.stencil(x, f, st)) continue;
    const double k = I.tangent(I.stiffness(A), r[0]);
    const double nsum = (std::abs(g[6]) + std::abs(g[7]) + std::abs(g[8])) / A;
    const double F[3] = {Fx, Fy, Fz};
    for (int dd = 0; dd < 3; ++dd)
      for (int c = 0; c < 8; ++c) {
        const double w = st.w[std::size_t(dd)][std::size_t(c)];
        // (F[dd] = 0: the face takes nothing, and is not marked touched — a face marked with a zero
        // stiffness sum would be listed again by the next point, and counted twice in advance())
        if (!(w > 0) || F[dd] == 0 || !st.own[std::size_t(dd)][std::size_t(c)]) continue;
        const std::size_t q = st.c[std::size_t(dd)][std::size_t(c)];
        if (I.g_face[std::size_t(dd)][q] == 0) I.touched[std::size_t(dd)].push_back(q);
        fext[std::size_t(dd)][q] += w * F[dd];  // the water scales it to the impulse F Δt_mid
        // ω² of the face: its acceleration per unit relative displacement, k N_f / Σ N M, both sides
        const double M = 0.5 * (f.m[q] + f.m[q - std::size_t(I.water->local_box().stride(dd))]);
        I.g_face[std::size_t(dd)][q] += 2 * k * (w / M) * std::abs(g[6 + dd]) / A * nsum;
      }
  }
  // Stable step of the coupled faces: 2 / ω_f (√(1+ζ²) − ζ).
  I.dt_bound = INFINITY;
  const double zf = std::sqrt(1 + I.opt.damping_ratio * I.opt.damping_ratio) - I.opt.damping_ratio;
  for (int dd = 0; dd < 3; ++dd)
    for (const std::size_t q : I.touched[std::size_t(dd)]) {
      const double dtq = 2 / std::sqrt(I.g_face[std::size_t(dd)][q]) * zf;
      if (dtq < I.dt_bound) {
        I.dt_bound = dtq;
        I.dt_where = fmt::format("face of axis {} at local index {}", "xyz"[dd], q);
      }
    }
  // 3. Rank 0 (every rank when the blocks are distributed): the opposite force on the blocks' face
  //    nodes, and their springs.
  if (I.lead()) {
    auto fe = I.solids->external_force();
    auto gw = I.solids->gershgorin_workspace();
    for (std::size_t p = 0; p < np; ++p) {
      const double* r = &I.res[kRes * p];
      if (r[2] == 0 && r[3] == 0 && r[4] == 0) continue;
      const std::int64_t* fn = &I.face_nodes[4 * std::size_t(I.pt_face[p])];
      const double xi = I.pt_xi[p], et = I.pt_eta[p];
      const std::array<double, 4> N = face_shape(xi, et);
      const double* g = &I.geo[kGeo * p];
      const double k = I.tangent(I.stiffness(norm(Vec3{g[6], g[7], g[8]})), r[0]);
      for (int a = 0; a < 4; ++a) {
        const std::size_t q = std::size_t(fn[a]);
        fe.x[q] -= N[a] * r[2], fe.y[q] -= N[a] * r[3], fe.z[q] -= N[a] * r[4];
        gw[q] += 2 * k * N[a];
      }
    }
    I.leak_work_J += leak_power * s.dt_mid();
    // Work of the coupling on the solids, in the central difference's own form: the impulse F(n) Δt_mid
    // changes the point's velocity from v(n−½) to v(n+½), so its work is F(n)·½ (v(n−½) + v(n+½)) Δt_mid,
    // booked half in advance() (with v(n−½)) and half here at the next step (v(n+½) is then the
    // points' velocity).
    double w = 0;
    for (std::size_t p = 0; p < np; ++p) {
      const double* g = &I.geo[kGeo * p];
      const double* fp = &I.f_prev[3 * p];
      w -= 0.5 * I.dt_mid_prev * (fp[0] * g[3] + fp[1] * g[4] + fp[2] * g[5]);
    }
    I.work_solids_J += w;
    // The coupling is springs and dampers between the solids and the water, which start unloaded:
    // what the forces took from both bodies over the steps so far and the springs do not hold now
    // was dissipated. Measured from the two works, each exact in its integrator's own form
    // (advance()), so the ledger closes whatever the dampers' law (a negative value would be energy
    // the coupling made). The leak control's work is its own term.
    I.damping_J = 0.0 - (I.work_solids_J + I.work_water_J + stored + I.leak_work_J);  // (0 − 0: +0, not −0)
  }
  force_ = F_solid;
  I.penetration_max = pen_max;
  I.wet_points = wet;
  I.stored_J = stored;
}

void FsiCoupling::advance(const StepContext& s) {
  Impl& I = *p_;
  const std::size_t np = n_points_;
  if (np == 0) return;
  // The water's faces took the impulse F Δt_mid (scaled in place to F Δt_mid / Δt by the water's
  // advance, which ran before this module) at their time-centred velocity ub: its work is exact in
  // the water's own kinetic-energy update, ½ M (u(n+1)² − u(n)²) = M (u(n+1) − u(n)) ub.
  const euler::FieldPtrs f = I.water->fields();
  auto fext = I.water->external_face_force();
  double ww = 0;
  for (int d = 0; d < 3; ++d)
    for (const std::size_t c : I.touched[std::size_t(d)]) ww += fext[std::size_t(d)][c] * f.ub[std::size_t(d)][c] * s.dt;
  MPI_Allreduce(MPI_IN_PLACE, &ww, 1, MPI_DOUBLE, MPI_SUM, I.comm);
  if (!I.lead()) return;
  I.work_water_J += ww;
  // The first half of the solids' work of this step, with the final Δt_mid (the step may have
  // shrunk after the forces): −½ F(n)·v(n−½) Δt_mid.
  double w = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const double* r = &I.res[kRes * p];
    const double* g = &I.geo[kGeo * p];
    double* fp = &I.f_prev[3 * p];
    w -= 0.5 * s.dt_mid() * (r[2] * g[3] + r[3] * g[4] + r[4] * g[5]);
    fp[0] = r[2], fp[1] = r[3], fp[2] = r[4];
  }
  I.dt_mid_prev = s.dt_mid();
  I.work_solids_J += w;
}

std::optional<HealthFault> FsiCoupling::check_health() const {
  const Impl& I = *p_;
  if (I.rank != 0) return std::nullopt;  // the penetrations are replicated: rank 0 reports
  for (std::size_t p = 0; p < I.d.size(); ++p) {
    const double d = I.d[p];
    const bool bad = !std::isfinite(d);
    if (!bad && !(d > I.h)) continue;
    const std::int64_t* fn = &I.face_nodes[4 * std::size_t(I.pt_face[p])];
    const auto X = I.solids->positions();
    const double xi = I.pt_xi[p], et = I.pt_eta[p];
    const std::array<double, 4> N = face_shape(xi, et);
    Vec3 x{0, 0, 0};
    for (int a = 0; a < 4; ++a) {
      const std::size_t q = std::size_t(fn[a]);
      x[0] += N[a] * X.x[q], x[1] += N[a] * X.y[q], x[2] += N[a] * X.z[q];
    }
    HealthFault f;
    f.quantity = bad ? "NaN/Inf in coupling penetration" : "coupling penetration deeper than one Euler cell";
    f.where = fmt::format("coupling point {} (block face nodes {}, {}, {}, {})", p, fn[0], fn[1], fn[2], fn[3]);
    f.position = x;
    f.value = d;
    return f;
  }
  return std::nullopt;
}

void FsiCoupling::energy(Ledger& ledger) const {
  // Every rank adds the same terms (the driver sums them by position); the values are rank 0's.
  // (Before session 9 only rank 0 added them: on 2 ranks the sum over mismatched term lists
  // doubled E_fsi_penalty and D_fsi_damping.)
  const bool own = p_->rank == 0;
  ledger.add("E_fsi_penalty", Ledger::Role::Stored, own ? p_->stored_J : 0.0);
  ledger.add("D_fsi_damping", Ledger::Role::Dissipated, own ? p_->damping_J : 0.0);
  // The net work the leakage-control pressure took from water and blocks, Σ ∫ F_leak ḋ dt: it is
  // booked as absorbed (it is not the derivative of a stored energy the ledger could evaluate);
  // negative if it gave energy back. docs/coupling.md.
  if (p_->opt.leak_control) ledger.add("W_fsi_leak", Ledger::Role::Dissipated, own ? p_->leak_work_J : 0.0);
}

void FsiCoupling::history(HistoryRow& row) const {
  row.set("fsi_force_x_N", force_[0], HistoryRow::Reduce::Max);
  row.set("fsi_force_y_N", force_[1], HistoryRow::Reduce::Max);
  row.set("fsi_force_z_N", force_[2], HistoryRow::Reduce::Max);
  row.set("fsi_points_wet", double(p_->wet_points), HistoryRow::Reduce::Max);
  row.set("fsi_penetration_max_m", p_->penetration_max, HistoryRow::Reduce::Max);
  row.set("fsi_leak_m3", leak_volume(), HistoryRow::Reduce::Max);
  // (rank 0's values, 0 elsewhere: a sum; they may be negative)
  row.set("fsi_work_on_solids_J", p_->rank == 0 ? p_->work_solids_J : 0.0);
  row.set("fsi_work_on_water_J", p_->rank == 0 ? p_->work_water_J : 0.0);
}

double FsiCoupling::leak_volume() const {
  // φ of the last force evaluation (compute_forces deposits the samples, Impl::deposit).
  const euler::LocalBox& b = p_->water->local_box();
  const euler::FieldPtrs f = p_->water->fields();
  const double V = p_->h * p_->h * p_->h;
  double leak = 0;
  if (f.phi)
    for (long k = b.os[2]; k < b.oe[2]; ++k)
      for (long j = b.os[1]; j < b.oe[1]; ++j)
        for (long i = b.os[0]; i < b.oe[0]; ++i) {
          const std::size_t c = b.idx(i, j, k);
          if (!(f.phi[c] > 0)) continue;
          const double open = (f.theta ? f.theta[c] : 1.0) * V;
          leak += std::max(0.0, f.W[c] - std::max(0.0, open - f.phi[c] * V));
        }
  MPI_Allreduce(MPI_IN_PLACE, &leak, 1, MPI_DOUBLE, MPI_SUM, p_->comm);
  return leak;
}

void FsiCoupling::save_state(StateWriter& w) const {
  w.array("penetration_m", p_->d);
  w.array("spring_energy_J", p_->e_spring);
  w.per_rank("dt_bound_s", p_->dt_bound);  // this rank's faces (its "where" text is not kept)
  w.per_rank("damping_J", p_->damping_J);
  w.per_rank("stored_J", p_->stored_J);
  w.per_rank("leak_work_J", p_->leak_work_J);
  w.per_rank("work_solids_J", p_->work_solids_J);
  w.per_rank("work_water_J", p_->work_water_J);
  w.per_rank("work_dt_mid_prev_s", p_->dt_mid_prev);
  w.array("work_force_prev_N", p_->f_prev);
  w.array("force_on_solids_N", std::vector<double>{force_[0], force_[1], force_[2]});
}

void FsiCoupling::load_state(StateReader& r) {
  const std::vector<double> d = r.array("penetration_m");
  if (d.size() != p_->d.size())
    throw Error("fsi: the checkpoint has " + std::to_string(d.size()) + " coupling points, this case " +
                std::to_string(p_->d.size()));
  p_->d = d;
  // (checkpoints before session 8 have no spring energies: a point that loses its water in the
  // first step after such a restart books nothing)
  if (r.has("spring_energy_J")) {
    const std::vector<double> e = r.array("spring_energy_J");
    if (e.size() != d.size())
      throw Error("fsi: the checkpoint has " + std::to_string(e.size()) + " spring energies for " +
                  std::to_string(d.size()) + " coupling points");
    p_->e_spring = e;
  }
  p_->dt_bound = r.per_rank_share("dt_bound_s");
  p_->dt_where = "faces of this rank (restart)";
  p_->damping_J = r.per_rank_share("damping_J");
  p_->stored_J = r.per_rank_share("stored_J");
  p_->leak_work_J = r.per_rank_share("leak_work_J");
  // (checkpoints before session 9 have no exchanged work: it restarts from 0)
  if (r.has("work_solids_J")) p_->work_solids_J = r.per_rank_share("work_solids_J");
  if (r.has("work_water_J")) p_->work_water_J = r.per_rank_share("work_water_J");
  if (r.has("work_dt_mid_prev_s")) p_->dt_mid_prev = r.per_rank_share("work_dt_mid_prev_s");
  if (r.has("work_force_prev_N")) {
    const std::vector<double> f = r.array("work_force_prev_N");
    if (f.size() != p_->f_prev.size())
      throw Error("fsi: the checkpoint has " + std::to_string(f.size()) + " previous point forces for " +
                  std::to_string(p_->f_prev.size() / 3) + " coupling points");
    p_->f_prev = f;
  }
  const std::vector<double> F = r.array("force_on_solids_N");
  if (F.size() == 3) force_ = {F[0], F[1], F[2]};
}

}  // namespace rb::coupling
