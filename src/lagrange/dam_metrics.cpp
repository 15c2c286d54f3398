#include "lagrange/dam_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace rb::lagrange {

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
// Corner signs of the trilinear hexahedron: nodes 0–3 the bottom face counter-clockwise, 4–7 above.
constexpr std::array<std::array<double, 3>, 8> kCorner{{{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                                       {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}};
}  // namespace

double DamMap::height(long i, long j) const {
  const double t = top_z[std::size_t(j * nx + i)];
  return std::isfinite(t) ? t - cfg.bed_z : 0.0;
}

DamMap empty_dam_map(const DamMetricsConfig& cfg) {
  DamMap m;
  m.cfg = cfg;
  m.nx = std::max(1L, long(std::ceil((cfg.x_max - cfg.x_min) / cfg.bin - 1e-12)));
  m.ny = std::max(1L, long(std::ceil((cfg.y_max - cfg.y_min) / cfg.bin - 1e-12)));
  m.top_z.assign(std::size_t(m.nx * m.ny), kNegInf);
  m.volume.assign(std::size_t(m.nx * m.ny), 0.0);
  return m;
}

void bin_deposit(const BlockMesh& mesh, DamMap& map) {
  const DamMetricsConfig& c = map.cfg;
  const int n = c.samples;
  // The bin of a plan-view point, −1 outside the region.
  auto bin_of = [&](double x, double y) -> long {
    if (!(x >= c.x_min && x < c.x_max && y >= c.y_min && y < c.y_max)) return -1;
    const long i = std::min(map.nx - 1, long((x - c.x_min) / c.bin));
    const long j = std::min(map.ny - 1, long((y - c.y_min) / c.bin));
    return j * map.nx + i;
  };
  const double w = std::pow(2.0 / double(n), 3);
  for (std::size_t e = 0; e < mesh.elements(); ++e) {
    if (mesh.structure_of(std::size_t(mesh.elem_block[e])) >= 0) continue;  // a structure is not deposit
    std::array<std::array<double, 3>, 8> xa;
    for (int a = 0; a < 8; ++a) {
      const std::size_t nd = std::size_t(mesh.hex[8 * e + std::size_t(a)]);
      xa[std::size_t(a)] = {mesh.x[nd], mesh.y[nd], mesh.z[nd]};
    }
    // Top: the lattice points, faces included, shrunk by 1e-6 towards the centre so that a face on
    // a bin edge is not attributed to the bin beyond it.
    constexpr double shrink = 1 - 1e-6;
    for (int k = 0; k <= n; ++k)
      for (int jj = 0; jj <= n; ++jj)
        for (int ii = 0; ii <= n; ++ii) {
          const double xi[3] = {shrink * (-1 + 2.0 * ii / n), shrink * (-1 + 2.0 * jj / n), shrink * (-1 + 2.0 * k / n)};
          double p[3] = {0, 0, 0};
          for (int a = 0; a < 8; ++a) {
            const auto& s = kCorner[std::size_t(a)];
            const double N = 0.125 * (1 + s[0] * xi[0]) * (1 + s[1] * xi[1]) * (1 + s[2] * xi[2]);
            for (int d = 0; d < 3; ++d) p[d] += N * xa[std::size_t(a)][std::size_t(d)];
          }
          const long b = bin_of(p[0], p[1]);
          if (b >= 0) map.top_z[std::size_t(b)] = std::max(map.top_z[std::size_t(b)], p[2]);
        }
    // Volume: the sub-cell midpoints with |det J| (2/n)³.
    for (int k = 0; k < n; ++k)
      for (int jj = 0; jj < n; ++jj)
        for (int ii = 0; ii < n; ++ii) {
          const double xi[3] = {-1 + (2.0 * ii + 1) / n, -1 + (2.0 * jj + 1) / n, -1 + (2.0 * k + 1) / n};
          double p[3] = {0, 0, 0}, J[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // J[d][r] = ∂x_d/∂ξ_r
          for (int a = 0; a < 8; ++a) {
            const auto& s = kCorner[std::size_t(a)];
            const double f0 = 1 + s[0] * xi[0], f1 = 1 + s[1] * xi[1], f2 = 1 + s[2] * xi[2];
            const double N = 0.125 * f0 * f1 * f2;
            const double dN[3] = {0.125 * s[0] * f1 * f2, 0.125 * f0 * s[1] * f2, 0.125 * f0 * f1 * s[2]};
            for (int d = 0; d < 3; ++d) {
              const double xd = xa[std::size_t(a)][std::size_t(d)];
              p[d] += N * xd;
              for (int r = 0; r < 3; ++r) J[d][r] += dN[r] * xd;
            }
          }
          const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                             J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                             J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
          const double dv = std::abs(det) * w;
          map.volume_blocks += dv;
          const long b = bin_of(p[0], p[1]);
          if (b >= 0) map.volume[std::size_t(b)] += dv;
        }
  }
}

DamMap dam_map(MPI_Comm comm, const BlockMesh& mesh, const DamMetricsConfig& cfg) {
  DamMap m = empty_dam_map(cfg);
  bin_deposit(mesh, m);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const int nb = int(m.top_z.size());
  std::vector<double> top(m.top_z.size()), vol(m.volume.size());
  MPI_Reduce(m.top_z.data(), top.data(), nb, MPI_DOUBLE, MPI_MAX, 0, comm);
  MPI_Reduce(m.volume.data(), vol.data(), nb, MPI_DOUBLE, MPI_SUM, 0, comm);
  double vb = 0;
  MPI_Reduce(&m.volume_blocks, &vb, 1, MPI_DOUBLE, MPI_SUM, 0, comm);
  if (rank == 0) m.top_z = std::move(top), m.volume = std::move(vol), m.volume_blocks = vb;
  return m;
}

DamSummary dam_summary(const DamMap& m) {
  DamSummary s;
  long i0 = m.nx, i1 = -1, j0 = m.ny, j1 = -1;
  for (long j = 0; j < m.ny; ++j)
    for (long i = 0; i < m.nx; ++i) {
      const double v = m.volume[std::size_t(j * m.nx + i)];
      s.volume_in_river_m3 += v;
      s.height_m = std::max(s.height_m, m.height(i, j));
      if (v > 0) i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
    }
  if (i1 >= 0) {
    s.width_m = m.x_hi(i1) - m.x_lo(i0);
    s.length_m = m.y_hi(j1) - m.y_lo(j0);
  }
  return s;
}

}  // namespace rb::lagrange
