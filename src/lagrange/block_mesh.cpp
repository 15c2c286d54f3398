#include "lagrange/block_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace rb::lagrange {

namespace {

// Rotation matrix R = Rz(γ) Ry(β) Rx(α): about global x first, then y, then z.
std::array<double, 9> rotation(const Vec3& deg) {
  const double a = deg[0] * std::numbers::pi / 180, b = deg[1] * std::numbers::pi / 180,
               g = deg[2] * std::numbers::pi / 180;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cg = std::cos(g),
               sg = std::sin(g);
  return {cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa,  //
          sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa,  //
          -sb,     cb * sa,                cb * ca};
}

}  // namespace

void BlockMesh::add_source_rock(const SourceRockConfig& cfg) {
  const long nb = cfg.k + 1, m = cfg.m;
  const auto R = rotation(cfg.rotation_deg);
  if (block_first_elem.empty()) block_first_elem.push_back(0);
  const std::int32_t first_block = std::int32_t(blocks());
  const std::int64_t first_node = std::int64_t(nodes());
  for (long bk = 0; bk < nb; ++bk)
    for (long bj = 0; bj < nb; ++bj)
      for (long bi = 0; bi < nb; ++bi) {
        const std::int64_t node0 = std::int64_t(nodes());
        const std::int32_t block = first_block + std::int32_t((bk * nb + bj) * nb + bi);
        // Nodes of this block: (m+1)^3 on a regular lattice in the body's own frame.
        for (long k = 0; k <= m; ++k)
          for (long j = 0; j <= m; ++j)
            for (long i = 0; i <= m; ++i) {
              const double u[3] = {
                  cfg.size[0] * ((double(bi) + double(i) / double(m)) / double(nb) - 0.5),
                  cfg.size[1] * ((double(bj) + double(j) / double(m)) / double(nb) - 0.5),
                  cfg.size[2] * ((double(bk) + double(k) / double(m)) / double(nb) - 0.5)};
              const double px = cfg.center[0] + R[0] * u[0] + R[1] * u[1] + R[2] * u[2];
              const double py = cfg.center[1] + R[3] * u[0] + R[4] * u[1] + R[5] * u[2];
              const double pz = cfg.center[2] + R[6] * u[0] + R[7] * u[1] + R[8] * u[2];
              X.push_back(px), Y.push_back(py), Z.push_back(pz);
              x.push_back(px), y.push_back(py), z.push_back(pz);
            }
        const auto id = [&](long i, long j, long k) { return node0 + std::int64_t((k * (m + 1) + j) * (m + 1) + i); };
        for (long k = 0; k < m; ++k)
          for (long j = 0; j < m; ++j)
            for (long i = 0; i < m; ++i) {
              const std::int64_t e[8] = {id(i, j, k),         id(i + 1, j, k),     id(i + 1, j + 1, k),
                                         id(i, j + 1, k),     id(i, j, k + 1),     id(i + 1, j, k + 1),
                                         id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
              hex.insert(hex.end(), e, e + 8);
              elem_block.push_back(block);
              elem_material.push_back(cfg.material);
            }
        block_first_elem.push_back(std::int64_t(elements()));
      }
  interface_faces += 3 * cfg.k * nb * nb * m * m;
  const std::int32_t set = source_rocks++;
  if (!cfg.cohesion) return;
  // Interface faces: for each axis a, block (.., b_a, ..) (side A, its face at lattice index m)
  // against block (.., b_a + 1, ..) (side B, index 0); m² element faces per block pair. The two
  // in-plane lattice directions (u, v) are ordered so that u × v is +a: (y, z), (z, x), (x, y).
  const std::int64_t per_block = (m + 1) * (m + 1) * (m + 1);
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (long bk = 0; bk < nb; ++bk)
      for (long bj = 0; bj < nb; ++bj)
        for (long bi = 0; bi < nb; ++bi) {
          long bl[3] = {bi, bj, bk};
          if (bl[a] + 1 >= nb) continue;
          const std::int32_t A = first_block + std::int32_t((bl[2] * nb + bl[1]) * nb + bl[0]);
          bl[a] += 1;
          const std::int32_t B = first_block + std::int32_t((bl[2] * nb + bl[1]) * nb + bl[0]);
          const std::int64_t nA = first_node + std::int64_t(A - first_block) * per_block;
          const std::int64_t nB = first_node + std::int64_t(B - first_block) * per_block;
          for (long q = 0; q < m; ++q)
            for (long p = 0; p < m; ++p) {
              std::array<std::int64_t, 4> fa{}, fb{};
              const long du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
              for (int c = 0; c < 4; ++c) {
                long la[3], lb[3];
                la[a] = m, lb[a] = 0;
                la[u] = lb[u] = p + du[c];
                la[v] = lb[v] = q + dv[c];
                fa[std::size_t(c)] = nA + std::int64_t((la[2] * (m + 1) + la[1]) * (m + 1) + la[0]);
                fb[std::size_t(c)] = nB + std::int64_t((lb[2] * (m + 1) + lb[1]) * (m + 1) + lb[0]);
              }
              add_interface_face(fa, fb, A, B, set);
            }
        }
  }
}

void BlockMesh::add_interface_face(const std::array<std::int64_t, 4>& a, const std::array<std::int64_t, 4>& b,
                                   std::int32_t block_a, std::int32_t block_b, std::int32_t set) {
  RB_CHECK(block_a >= 0 && block_a < block_b && std::size_t(block_b) < blocks(),
           "interface face: blocks " << block_a << ", " << block_b << " must satisfy 0 <= A < B < " << blocks());
  for (std::size_t c = 0; c < 4; ++c) {
    RB_CHECK(a[c] >= 0 && b[c] >= 0 && std::size_t(std::max(a[c], b[c])) < nodes(),
             "interface face: node ids " << a[c] << ", " << b[c] << " outside [0, " << nodes() << ")");
    iface_node_a.push_back(a[c]), iface_node_b.push_back(b[c]);
  }
  iface_block_a.push_back(block_a), iface_block_b.push_back(block_b), iface_set.push_back(set);
}

void BlockMesh::add_brick(const Vec3& lo, const Vec3& hi, const std::array<long, 3>& cells, std::int32_t material) {
  for (std::size_t a = 0; a < 3; ++a) {
    RB_CHECK(lo[a] < hi[a], "brick: lower corner " << lo[a] << " m must be below the upper corner " << hi[a]
                                                   << " m along axis " << a);
    RB_CHECK(cells[a] >= 1, "brick: " << cells[a] << " cells along axis " << a << ", need at least 1");
  }
  if (block_first_elem.empty()) block_first_elem.push_back(0);
  const std::int32_t block = std::int32_t(blocks());
  const long nx = cells[0], ny = cells[1], nz = cells[2];
  const std::int64_t node0 = std::int64_t(nodes());
  for (long k = 0; k <= nz; ++k)
    for (long j = 0; j <= ny; ++j)
      for (long i = 0; i <= nx; ++i) {
        // Face nodes land exactly on lo and hi.
        const double px = i == nx ? hi[0] : lo[0] + (hi[0] - lo[0]) * double(i) / double(nx);
        const double py = j == ny ? hi[1] : lo[1] + (hi[1] - lo[1]) * double(j) / double(ny);
        const double pz = k == nz ? hi[2] : lo[2] + (hi[2] - lo[2]) * double(k) / double(nz);
        X.push_back(px), Y.push_back(py), Z.push_back(pz);
        x.push_back(px), y.push_back(py), z.push_back(pz);
      }
  const auto id = [&](long i, long j, long k) { return node0 + std::int64_t((k * (ny + 1) + j) * (nx + 1) + i); };
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        const std::int64_t e[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                                   id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        hex.insert(hex.end(), e, e + 8);
        elem_block.push_back(block);
        elem_material.push_back(material);
      }
  block_first_elem.push_back(std::int64_t(elements()));
}

void BlockMesh::add_structure(const StructureConfig& cfg, std::int32_t index) {
  RB_CHECK(index >= 0, "structure '" << cfg.name << "': index " << index << " must be >= 0");
  add_brick(cfg.min, cfg.max, cfg.cells, cfg.material);
  block_structure.resize(blocks(), -1);
  block_structure.back() = index;
}

SolidCounts count_solids(const LagrangeConfig& cfg) {
  SolidCounts c;
  c.smallest_edge_m = INFINITY;
  for (const auto& s : cfg.source_rocks) {
    const double nb = double(s.k + 1), m = double(s.m);
    c.blocks += nb * nb * nb;
    c.nodes += nb * nb * nb * (m + 1) * (m + 1) * (m + 1);
    c.elements += nb * nb * nb * m * m * m;
    c.interface_faces += 3.0 * double(s.k) * nb * nb * m * m;
    for (int a = 0; a < 3; ++a) c.smallest_edge_m = std::min(c.smallest_edge_m, s.size[std::size_t(a)] / (nb * m));
  }
  for (const auto& s : cfg.structures) {
    c.structures += 1;
    c.nodes += double(s.cells[0] + 1) * double(s.cells[1] + 1) * double(s.cells[2] + 1);
    c.elements += double(s.cells[0]) * double(s.cells[1]) * double(s.cells[2]);
    for (std::size_t a = 0; a < 3; ++a) c.smallest_edge_m = std::min(c.smallest_edge_m, (s.max[a] - s.min[a]) / double(s.cells[a]));
  }
  if (!std::isfinite(c.smallest_edge_m)) c.smallest_edge_m = 0;
  return c;
}

}  // namespace rb::lagrange
