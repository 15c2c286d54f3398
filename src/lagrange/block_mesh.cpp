#include "lagrange/block_mesh.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"
#include "lagrange/hex8.hpp"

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
  if (!std::isfinite(c.smallest_edge_m)) c.smallest_edge_m = 0;
  return c;
}

StableStep estimate_stable_step(const LagrangeConfig& cfg) {
  StableStep best;
  for (const auto& s : cfg.source_rocks) {
    SourceRockConfig one = s;
    one.k = 0;
    one.center = {0, 0, 0};
    for (int a = 0; a < 3; ++a) one.size[std::size_t(a)] = s.size[std::size_t(a)] / double(s.k + 1);
    BlockMesh m;
    m.add_source_rock(one);
    const auto& mat = cfg.materials[std::size_t(s.material)];
    const auto law = StVenantKirchhoff::from_young_poisson(mat.E, mat.nu, mat.rho);
    const Hex8Reference ref({m.X, m.Y, m.Z}, m.hex);
    std::vector<double> mass(m.nodes(), 0.0), g(m.nodes(), 0.0);
    const ElementRange all{0, Index(m.elements())};
    lumped_mass(ref, m.hex, law, all, mass);
    accumulate_gershgorin(ref, m.hex, law, all, g);
    Index node = -1;
    const double dt = stable_step_from_gershgorin(mass, g, &node);
    if (dt < best.dt)
      best = {dt, "lagrange.gershgorin",
              fmt::format("free block of body '{}', node {} of its {}^3 elements", s.name, node, s.m)};
  }
  return best;
}

Solids::Solids(MPI_Comm comm, const LagrangeConfig& cfg) : cfg_(cfg) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  // All blocks on rank 0 until blocks are distributed by subdomain (Lagrangian-blocks issue).
  if (rank == 0)
    for (const auto& s : cfg_.source_rocks) mesh_.add_source_rock(s);
  zero_.assign(mesh_.nodes(), 0.0);
  for (std::size_t e = 0; e < mesh_.elements(); ++e) {
    block_id_.push_back(double(mesh_.elem_block[e]));
    material_id_.push_back(double(mesh_.elem_material[e]));
  }
}

std::optional<HealthFault> Solids::check_health() const {
  for (std::size_t n = 0; n < mesh_.nodes(); ++n)
    if (!std::isfinite(mesh_.x[n]) || !std::isfinite(mesh_.y[n]) || !std::isfinite(mesh_.z[n]))
      return HealthFault{"NaN/Inf in node position", fmt::format("node {}", n), {mesh_.X[n], mesh_.Y[n], mesh_.Z[n]}, NAN};
  return std::nullopt;
}

void Solids::energy(Ledger& ledger) const {
  // Potential energy needs the masses, which arrive with the elements (Lagrangian-blocks issue);
  // until then the solids contribute no ledger terms rather than wrong ones.
  (void)ledger;
}

void Solids::history(HistoryRow& row) const {
  row.set("blocks", double(mesh_.blocks()));
}

void Solids::write_fields(FieldSink& sink) const {
  MeshPiece p;
  p.name = "blocks";
  p.x = mesh_.x;
  p.y = mesh_.y;
  p.z = mesh_.z;
  p.connectivity = mesh_.hex;
  p.point_data = {{"displacement_m", {zero_, zero_, zero_}}};
  p.cell_data = {{"block_id", {block_id_}}, {"material_id", {material_id_}}};
  sink.mesh(p);
}

}  // namespace rb::lagrange
