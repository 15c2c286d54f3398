// The source-rock generator: counts against (k+1)³ and (m+1)³, volume conservation under
// rotation, and the number of interface face pairs against a brute-force search for
// coincident element faces of different blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "lagrange/block_mesh.hpp"
#include "lagrange/hex8.hpp"
#include "lagrange/solids.hpp"

using namespace rb::lagrange;

namespace {

rb::SourceRockConfig rock(long k, long m, rb::Vec3 rot = {0, 0, 0}) {
  rb::SourceRockConfig c;
  c.name = "src";
  c.material = 0;
  c.size = {25, 20, 15};
  c.center = {3, -4, 50};
  c.rotation_deg = rot;
  c.k = k;
  c.m = m;
  return c;
}

// Brute force: faces (4 node positions, rounded) shared by elements of two different blocks.
long coincident_faces(const BlockMesh& mesh) {
  static const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::map<std::tuple<long, long, long>, int> seen;  // face centroid → block
  long pairs = 0;
  for (std::size_t e = 0; e < mesh.elements(); ++e)
    for (const auto& f : faces) {
      double cx = 0, cy = 0, cz = 0;
      for (int a : f) {
        const auto n = std::size_t(mesh.hex[8 * e + std::size_t(a)]);
        cx += mesh.x[n] / 4, cy += mesh.y[n] / 4, cz += mesh.z[n] / 4;
      }
      const auto key = std::make_tuple(std::lround(cx * 1e6), std::lround(cy * 1e6), std::lround(cz * 1e6));
      auto it = seen.find(key);
      if (it == seen.end()) seen[key] = mesh.elem_block[e];
      else if (it->second != mesh.elem_block[e]) ++pairs;
    }
  return pairs;
}

}  // namespace

TEST(BlockMesh, CountsFollowKAndM) {
  for (long k : {0L, 1L, 4L})
    for (long m : {1L, 2L, 3L}) {
      BlockMesh mesh;
      mesh.add_source_rock(rock(k, m));
      const double nb = double((k + 1) * (k + 1) * (k + 1));
      EXPECT_EQ(double(mesh.blocks()), nb);
      EXPECT_EQ(double(mesh.elements()), nb * double(m * m * m));
      EXPECT_EQ(double(mesh.nodes()), nb * double((m + 1) * (m + 1) * (m + 1)));
      EXPECT_EQ(mesh.interface_faces, coincident_faces(mesh)) << "k " << k << " m " << m;
      rb::LagrangeConfig lc;
      lc.source_rocks = {rock(k, m)};
      const SolidCounts c = count_solids(lc);
      EXPECT_EQ(c.blocks, nb);
      EXPECT_EQ(c.interface_faces, double(mesh.interface_faces));
    }
}

TEST(BlockMesh, VolumeAndCentroidAreInvariantUnderRotation) {
  for (rb::Vec3 rot : {rb::Vec3{0, 0, 0}, rb::Vec3{0, 45, 0}, rb::Vec3{12, -33, 71}}) {
    BlockMesh mesh;
    mesh.add_source_rock(rock(2, 2, rot));
    const Hex8Reference ref({mesh.X, mesh.Y, mesh.Z}, mesh.hex);  // throws if any det J0 <= 0
    double v = 0;
    for (rb::Index e = 0; e < ref.n_elements(); ++e) v += ref.volume0(e);
    EXPECT_NEAR(v, 25.0 * 20 * 15, 1e-9 * 7500);
    double cx = 0, cy = 0, cz = 0;
    for (std::size_t n = 0; n < mesh.nodes(); ++n) cx += mesh.x[n], cy += mesh.y[n], cz += mesh.z[n];
    const double nn = double(mesh.nodes());
    EXPECT_NEAR(cx / nn, 3, 1e-9);
    EXPECT_NEAR(cy / nn, -4, 1e-9);
    EXPECT_NEAR(cz / nn, 50, 1e-9);
  }
}

TEST(BlockMesh, RotationAboutZTurnsTheLocalXEdgeIntoY) {
  BlockMesh mesh;
  mesh.add_source_rock(rock(0, 1, {0, 0, 90}));
  // Nodes 0 and 1 of the single element span the body's local x edge (25 m).
  EXPECT_NEAR(mesh.x[1] - mesh.x[0], 0.0, 1e-12);
  EXPECT_NEAR(mesh.y[1] - mesh.y[0], 25.0, 1e-12);
}

TEST(BlockMesh, FreeBlockStableStepIsBelowTheElementLimit) {
  // One free fully integrated hexahedron is stable to ≈ 0.78 L/c_d (DESIGN.md §2.5); the
  // Gershgorin estimate must be safe (below it) but not absurdly small.
  rb::LagrangeConfig lc;
  lc.materials = {{"rock", 10e9, 0.25, 2500}};
  auto r = rock(0, 1);
  r.size = {2, 2, 2};
  lc.source_rocks = {r};
  const rb::StableStep s = estimate_stable_step(lc);
  const double lambda = 10e9 * 0.25 / (1.25 * 0.5), mu = 10e9 / 2.5;
  const double cd = std::sqrt((lambda + 2 * mu) / 2500);
  EXPECT_LT(s.dt, 0.78 * 2 / cd);
  EXPECT_GT(s.dt, 0.3 * 2 / cd);
  EXPECT_EQ(s.who, "lagrange.gershgorin");
}
