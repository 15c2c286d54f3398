// PLIC geometry (euler/plic.hpp) against hand-computed volumes, brute-force quadrature,
// the inverse round trip, and the partition and mirror identities of the swept slabs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "euler/plic.hpp"

using rb::euler::plic_box_volume;
using rb::euler::plic_slab_fraction;
using rb::euler::plic_unit_constant;
using V3 = std::array<double, 3>;

namespace {

// Midpoint quadrature of {y ∈ box : m·y ≤ C} on an n³ lattice (independent of the formulas).
double brute_volume(const V3& m, double C, const V3& c, int n) {
  long inside = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = (i + 0.5) / n * c[0], y = (j + 0.5) / n * c[1], z = (k + 0.5) / n * c[2];
        inside += m[0] * x + m[1] * y + m[2] * z <= C;
      }
  return double(inside) / (double(n) * n * n) * c[0] * c[1] * c[2];
}

}  // namespace

TEST(Plic, HandComputedVolumes) {
  const V3 unit{1, 1, 1};
  EXPECT_NEAR(plic_box_volume({1, 0, 0}, 0.3, unit), 0.3, 1e-15);              // a slab
  EXPECT_NEAR(plic_box_volume({0, 0, 2}, 0.5, {2, 3, 1}), 6 * 0.25, 1e-14);    // z ≤ 0.25 of a 2×3×1 box
  EXPECT_NEAR(plic_box_volume({1, 1, 0}, 0.5, unit), 0.125, 1e-15);            // a prism of triangles
  EXPECT_NEAR(plic_box_volume({1, 1, 1}, 0.5, unit), 0.125 / 6.0, 1e-15);      // corner tetrahedron
  EXPECT_NEAR(plic_box_volume({1, 2, 3}, 3.0, unit), 0.5, 1e-15);              // through the centre
  EXPECT_NEAR(plic_box_volume({1, 1, 1}, 2.5, unit), 1.0 - 0.125 / 6.0, 1e-15); // all but a corner
  EXPECT_EQ(plic_box_volume({1, 1, 1}, -1.0, unit), 0.0);
  EXPECT_EQ(plic_box_volume({1, 1, 1}, 4.0, unit), 1.0);
}

TEST(Plic, VolumeAgreesWithQuadrature) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    V3 m{U(gen), U(gen), U(gen)};
    if (trial % 5 == 0) m[trial % 3] = 0;  // degenerate normals too
    const V3 c{0.2 + U(gen), 0.2 + U(gen), 0.2 + U(gen)};
    const double C = U(gen) * (m[0] * c[0] + m[1] * c[1] + m[2] * c[2]);
    const double v = plic_box_volume(m, C, c), q = brute_volume(m, C, c, 120);
    EXPECT_NEAR(v, q, 4e-3 * c[0] * c[1] * c[2]) << "trial " << trial;
  }
}

TEST(Plic, InverseRoundTrip) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> U(0, 1);
  const V3 unit{1, 1, 1};
  for (int trial = 0; trial < 2000; ++trial) {
    V3 m{U(gen), U(gen), U(gen)};
    if (trial % 7 == 0) m[trial % 3] = 1e-9 * U(gen);  // nearly axis-aligned planes
    if (trial % 11 == 0) m[(trial + 1) % 3] = 0, m[trial % 3] = 0;
    const double alpha = U(gen);
    const double C = plic_unit_constant(m, alpha);
    EXPECT_NEAR(plic_box_volume(m, C, unit), alpha, 1e-12) << "trial " << trial;
  }
}

TEST(Plic, SlabsPartitionTheCellAndMirrorExactly) {
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> U(-1, 1), P(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const V3 n{U(gen), U(gen), U(gen)};
    const double alpha = P(gen), nu = P(gen);
    const int d = trial % 3;
    const double lower = plic_slab_fraction(n, alpha, d, nu, false);
    const double upper = plic_slab_fraction(n, alpha, d, 1.0 - nu, true);
    EXPECT_NEAR(lower + upper, alpha, 1e-12);
    EXPECT_GE(lower, 0.0);
    EXPECT_LE(lower, std::min(alpha, nu) + 1e-12);  // no more water than the cell or the slab holds
    EXPECT_GE(lower, std::max(0.0, nu - (1.0 - alpha)) - 1e-12);  // no more void either
    V3 mirrored = n;
    mirrored[std::size_t(d)] = -n[std::size_t(d)];
    EXPECT_EQ(plic_slab_fraction(mirrored, alpha, d, nu, true), lower);  // bitwise mirror image
  }
}

TEST(Plic, SlabOfAPlaneNormalToTheSweepIsExact) {
  // Water below y_d = α: the slab at the far end of width ν holds max(0, ν − (1 − α)).
  for (double alpha : {0.1, 0.5, 0.77})
    for (double nu : {0.05, 0.3, 0.6}) {
      EXPECT_NEAR(plic_slab_fraction({0, 1, 0}, alpha, 1, nu, true), std::max(0.0, nu - (1 - alpha)), 1e-14);
      EXPECT_NEAR(plic_slab_fraction({0, 1, 0}, alpha, 1, nu, false), std::min(nu, alpha), 1e-14);
    }
}
