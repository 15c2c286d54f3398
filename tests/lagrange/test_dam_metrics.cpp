// The landslide dam (lagrange/dam_metrics.hpp) of synthetic block arrangements against hand-computed
// height maps, profiles and volumes: two bricks, one of them half outside the river region; a
// rotated cube whose volume is exact (an affine element); the same on 1 and 2 ranks (the mesh on
// rank 0 only, the bins reduced).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>

#include "lagrange/block_mesh.hpp"
#include "lagrange/dam_metrics.hpp"

namespace {

rb::DamMetricsConfig region() {
  rb::DamMetricsConfig c;
  c.x_min = 0, c.x_max = 4, c.y_min = 0, c.y_max = 2;
  c.bed_z = -0.5;
  c.bin = 1;
  c.samples = 4;
  return c;
}

// Brick A [0, 2] x [0, 1] x [0, 3] (2 x 1 x 3 hexahedra), brick B [3.5, 4.5] x [1, 2] x [0, 1]
// (one hexahedron, half of it beyond x_max = 4); on rank 0 only.
rb::lagrange::BlockMesh two_bricks() {
  rb::lagrange::BlockMesh m;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return m;
  m.add_brick({0, 0, 0}, {2, 1, 3}, {2, 1, 3}, 0);
  m.add_brick({3.5, 1, 0}, {4.5, 2, 1}, {1, 1, 1}, 0);
  return m;
}

}  // namespace

TEST(DamMetrics, TwoBricksHandComputed) {
  const rb::lagrange::DamMap m = rb::lagrange::dam_map(MPI_COMM_WORLD, two_bricks(), region());
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  ASSERT_EQ(m.nx, 4);
  ASSERT_EQ(m.ny, 2);
  // Heights above bed_z = -0.5: 3.5 over brick A (bins (0,0), (1,0)), 1.5 over B's inside half
  // (bin (3,1)), 0 elsewhere — the bricks' faces on bin edges do not spill into the next bin.
  const double tol = 1e-5;  // the top lattice is shrunk by 1e-6 of the element towards its centre
  const double h[2][4] = {{3.5, 3.5, 0, 0}, {0, 0, 0, 1.5}};
  const double v[2][4] = {{3, 3, 0, 0}, {0, 0, 0, 0.5}};
  for (long j = 0; j < 2; ++j)
    for (long i = 0; i < 4; ++i) {
      EXPECT_NEAR(m.height(i, j), h[j][i], tol) << i << ", " << j;
      EXPECT_NEAR(m.volume[std::size_t(j * 4 + i)], v[j][i], 1e-12) << i << ", " << j;
    }
  EXPECT_NEAR(m.volume_blocks, 7.0, 1e-12);
  const rb::lagrange::DamSummary s = rb::lagrange::dam_summary(m);
  EXPECT_NEAR(s.volume_in_river_m3, 6.5, 1e-12);
  EXPECT_NEAR(s.height_m, 3.5, tol);
  EXPECT_DOUBLE_EQ(s.width_m, 4.0);   // bins 0..3 along x hold volume
  EXPECT_DOUBLE_EQ(s.length_m, 2.0);  // rows 0 and 1
}

TEST(DamMetrics, PartialBinsAndAnEmptyRegion) {
  // A region 3.5 m x 1.5 m in 1 m bins: 4 x 2 bins, the last of each axis partial.
  rb::DamMetricsConfig c = region();
  c.x_max = 3.5, c.y_max = 1.5;
  const rb::lagrange::DamMap empty = rb::lagrange::empty_dam_map(c);
  EXPECT_EQ(empty.nx, 4);
  EXPECT_EQ(empty.ny, 2);
  EXPECT_DOUBLE_EQ(empty.x_hi(3), 3.5);
  EXPECT_DOUBLE_EQ(empty.y_hi(1), 1.5);
  const rb::lagrange::DamSummary s = rb::lagrange::dam_summary(empty);
  EXPECT_EQ(s.volume_in_river_m3, 0.0);
  EXPECT_EQ(s.length_m, 0.0);
  EXPECT_EQ(s.height_m, 0.0);
}

TEST(DamMetrics, RotatedCubeVolumeIsExact) {
  // A 2 m cube of 2 x 2 x 2 hexahedra rotated 30° about z and 20° about x: every element stays a
  // parallelepiped, so the midpoint rule gives its volume exactly: 8 m³ in all.
  rb::lagrange::BlockMesh m;
  m.add_brick({-1, -1, -1}, {1, 1, 1}, {2, 2, 2}, 0);
  const double a = 30 * M_PI / 180, b = 20 * M_PI / 180;
  for (std::size_t n = 0; n < m.nodes(); ++n) {
    const double x = m.x[n], y = m.y[n], z = m.z[n];
    const double y1 = std::cos(b) * y - std::sin(b) * z, z1 = std::sin(b) * y + std::cos(b) * z;
    m.x[n] = std::cos(a) * x - std::sin(a) * y1 + 10;
    m.y[n] = std::sin(a) * x + std::cos(a) * y1 + 10;
    m.z[n] = z1 + 5;
  }
  rb::DamMetricsConfig c = region();
  c.x_min = 0, c.x_max = 20, c.y_min = 0, c.y_max = 20, c.bed_z = 0, c.bin = 0.5;
  rb::lagrange::DamMap map = rb::lagrange::empty_dam_map(c);
  rb::lagrange::bin_deposit(m, map);
  EXPECT_NEAR(map.volume_blocks, 8.0, 1e-12);
  const rb::lagrange::DamSummary s = rb::lagrange::dam_summary(map);
  EXPECT_NEAR(s.volume_in_river_m3, 8.0, 1e-12);
  // The highest corner: z = 5 + max over the corners of sin(b) y + cos(b) z = 5 + sin b + cos b.
  EXPECT_NEAR(s.height_m, 5 + std::sin(b) + std::cos(b), 1e-5);
}
