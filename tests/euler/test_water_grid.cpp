// Initial water: volume fractions against exact volumes, the hydrostatic start against
// p = ρ0 g d and the EOS inverse in closed form, and decomposition invariance of the water
// mass (the same case on 1, 2, 4 ranks: run by ctest under mpirun).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/case.hpp"
#include "core/error.hpp"
#include "core/history.hpp"
#include "euler/water_grid.hpp"

namespace {

rb::EulerConfig grid(rb::Int3 cells, double h, int samples) {
  rb::EulerConfig e;
  e.origin = {0, 0, 0};
  e.cells = cells;
  e.h = h;
  e.samples = samples;
  return e;
}

double global_sum(double v, MPI_Comm comm) {
  double s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_DOUBLE, MPI_SUM, comm);
  return s;
}

double volume(const rb::euler::WaterGrid& g, double h, MPI_Comm comm) {
  double v = 0;
  for (double a : g.alpha()) v += a;
  return global_sum(v * h * h * h, comm);
}

}  // namespace

TEST(WaterGrid, SampleAlignedBoxGivesExactFractions) {
  // Box faces at multiples of h/samples: every partial cell's fraction is exact.
  auto e = grid({8, 6, 10}, 0.1, 4);
  e.water.push_back({rb::WaterRegion::Type::Box, {0.025, 0.0, 0.0}, {0.475, 0.6, 0.55}, 0});
  rb::euler::WaterGrid g(MPI_COMM_WORLD, e, {0, 0, -9.81});
  EXPECT_NEAR(volume(g, e.h, MPI_COMM_WORLD), 0.45 * 0.6 * 0.55, 1e-15);
  for (double a : g.alpha()) EXPECT_TRUE(a == 0 || a == 1 || a == 0.25 || a == 0.5 || a == 0.75 || a == 0.125 || a == 0.375 || a == 0.1875 || a == 0.0625) << a;
}

TEST(WaterGrid, VolumeOfAnUnalignedBoxConvergesWithSamples) {
  // Exact volume of the box; the sampling error is bounded by (area of the faces) × h / (2 n).
  const rb::Vec3 lo{0.0123, 0.031, 0.0}, hi{0.7077, 0.4441, 0.3333};
  const double exact = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
  const double area = 2 * ((hi[0] - lo[0]) * (hi[1] - lo[1]) + (hi[1] - lo[1]) * (hi[2] - lo[2]) +
                           (hi[0] - lo[0]) * (hi[2] - lo[2]));
  double first = 0;
  for (int n : {1, 2, 4, 8, 16}) {
    auto e = grid({12, 6, 6}, 0.1, n);
    e.water.push_back({rb::WaterRegion::Type::Box, lo, hi, 0});
    rb::euler::WaterGrid g(MPI_COMM_WORLD, e, {0, 0, -9.81});
    const double err = std::abs(volume(g, e.h, MPI_COMM_WORLD) - exact);
    EXPECT_LE(err, area * e.h / (2.0 * n)) << "samples " << n;
    if (n == 1) first = err;
    if (n == 16) {
      EXPECT_LT(err, first / 4) << "midpoint sampling must converge";
    }
  }
}

TEST(WaterGrid, HydrostaticStartIsTheDiscreteBalanceAndFollowsTheEquationOfState) {
  // Level 0.825 m: the top water cell is half full, so the free surface is inside a cell.
  auto e = grid({4, 4, 20}, 0.05, 2);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.825});
  const double g = 9.81, rho0 = e.material.rho0, c0 = e.material.c0, h = e.h;
  rb::euler::WaterGrid w(MPI_COMM_SELF, e, {0, 0, -g});
  const auto a = w.alpha(), r = w.rho(), p = w.pressure();
  const auto at = [&](long k) { return std::size_t(k * 16); };  // column (0, 0)
  EXPECT_EQ(a[at(16)], 0.5);
  EXPECT_EQ(a[at(17)], 0.0);
  for (long k = 0; k <= 16; ++k) {
    // Every face in exact balance: P_k − P_{k+1} = ½ g h (α_k ρ_k + α_{k+1} ρ_{k+1}), P = α p.
    const double Pk = a[at(k)] * p[at(k)], Pk1 = a[at(k + 1)] * p[at(k + 1)];
    const double w_face = 0.5 * g * h * (a[at(k)] * r[at(k)] + a[at(k + 1)] * r[at(k + 1)]);
    // Exact up to the round-off of p(ρ) with ρ = m/W: |δp| ≈ ρ0 c0² ε per cell.
    const double round_off = 8 * rho0 * c0 * c0 * 2.2e-16;
    EXPECT_NEAR(Pk - Pk1, w_face, round_off) << "k " << k;
    // The EOS holds in every water cell: s = Γ0 = 0, p = ρ0 c0² (1 − ρ0/ρ).
    EXPECT_NEAR(p[at(k)], rho0 * c0 * c0 * (1 - rho0 / r[at(k)]), 1e-6);
  }
  for (long k = 0; k < 16; ++k) {
    // and it is p = ρ0 g d up to the compression of the water above, O(p / (ρ0 c0²)).
    const double d = 0.825 - (double(k) + 0.5) * h, pd = rho0 * g * d;
    EXPECT_NEAR(p[at(k)], pd, 2 * pd * pd / (rho0 * c0 * c0) + 1e-9 * pd) << "k " << k;
  }
}

TEST(WaterGrid, WaterMassDoesNotDependOnTheRankCount) {
  auto e = grid({13, 7, 11}, 0.01, 4);
  e.water.push_back({rb::WaterRegion::Type::Box, {0.0, 0.0, 0.0}, {0.0537, 0.07, 0.0871}, 0});
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.0333});
  rb::euler::WaterGrid serial(MPI_COMM_SELF, e, {0, 0, -9.81});
  rb::euler::WaterGrid parallel(MPI_COMM_WORLD, e, {0, 0, -9.81});
  const double m1 = serial.local_mass(), mp = global_sum(parallel.local_mass(), MPI_COMM_WORLD);
  EXPECT_NEAR(mp, m1, 1e-12 * m1);
  EXPECT_GT(m1, 0);
  // Every rank owns a non-empty box when the grid has at least as many cells as ranks.
  EXPECT_GT(parallel.local_cells(), 0u);
}

TEST(WaterGrid, TwoRanksShareATroughOfWaterNotTheBox) {
  // A trough of water (x in [40, 56) of 128 cells, all y, the lowest 4 of 8 layers). Equal boxes
  // cut x at 64 and leave all the water to one rank; the default layout (euler.decomposition:
  // water) balances the cost of the water's active tiles, so both ranks hold part of it. The mass
  // is the serial one either way.
  int size = 1, rank = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (size != 2) GTEST_SKIP() << "needs 2 ranks";
  auto e = grid({128, 16, 8}, 0.1, 1);
  e.water.push_back({rb::WaterRegion::Type::Box, {4.0, 0.0, 0.0}, {5.6, 1.6, 0.4}, 0});
  rb::euler::WaterGrid serial(MPI_COMM_SELF, e, {0, 0, -9.81});
  const double m1 = serial.local_mass();
  for (auto d : {rb::EulerConfig::Decomposition::Water, rb::EulerConfig::Decomposition::Box}) {
    e.decomposition = d;
    rb::euler::WaterGrid g(MPI_COMM_WORLD, e, {0, 0, -9.81});
    const double share = g.local_mass() / m1;
    EXPECT_NEAR(global_sum(g.local_mass(), MPI_COMM_WORLD), m1, 1e-12 * m1);
    if (d == rb::EulerConfig::Decomposition::Water) {
      EXPECT_GT(share, 0.25) << "rank " << rank << ": " << g.layout().describe();
      EXPECT_LT(share, 0.75) << "rank " << rank << ": " << g.layout().describe();
      EXPECT_GT(g.layout_box_imbalance(), 1.3);  // what equal boxes would have cost
    } else {
      EXPECT_TRUE(share == 0 || std::abs(share - 1) < 1e-12) << "rank " << rank << " holds " << share;
      EXPECT_EQ(g.layout().cells[0], (std::vector<long>{64, 64}));
    }
  }
  // A factorisation that does not match the rank count is a one-line input error.
  e.ranks = {1, 1, 1};
  try {
    rb::euler::WaterGrid g(MPI_COMM_WORLD, e, {0, 0, -9.81});
    ADD_FAILURE() << "euler.ranks 1 x 1 x 1 accepted on 2 ranks";
  } catch (const rb::Error& err) {
    EXPECT_NE(std::string(err.what()).find("euler.ranks: 1 x 1 x 1 = 1 ranks, but the run has 2"), std::string::npos)
        << err.what();
  }
}

TEST(WaterGrid, StableStepIsTheCflBoundAtRest) {
  auto e = grid({4, 4, 4}, 0.02, 1);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.015});  // only the bottom layer, ~50 Pa
  rb::euler::WaterGrid w(MPI_COMM_SELF, e, {0, 0, -9.81});
  const rb::StableStep s = w.stable_step();
  // The staggered acoustic bound in 3-D is h / (c √3) (docs/euler.md); c² = c0² (ρ0/ρ)² for
  // s = Γ0 = 0 (∂p/∂ρ = c0² ρ0²/ρ²): at 50 Pa c differs from c0 by 3e-8.
  const double expected = e.h / (e.material.c0 * std::sqrt(3.0));
  EXPECT_NEAR(s.dt, expected, 1e-5 * expected);
  EXPECT_EQ(s.who, "euler.cfl");
}

TEST(WaterGrid, BulkMaximaLeaveOutTracesOfWater) {
  // A pool filled to z = 0.45 m (its top cells half full) moving at 1 m/s along x, and a trace of
  // water (a quarter of one cell) above it moving at 100 m/s: the plain maximum speed is the
  // trace's, the bulk one (cells at least half full) the pool's. The bulk pressure is the largest
  // over the cells at least half full.
  auto e = grid({4, 4, 8}, 0.1, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.45});
  e.water.push_back({rb::WaterRegion::Type::Box, {0.1, 0.1, 0.6}, {0.2, 0.2, 0.625}, 0});
  rb::euler::WaterGrid w(MPI_COMM_SELF, e, {0, 0, -9.81});
  const auto a0 = w.alpha();
  EXPECT_EQ(a0[std::size_t(1 + 4 * 1 + 16 * 6)], 0.25);  // the trace
  EXPECT_EQ(a0[std::size_t(16 * 4)], 0.5);               // the pool's top layer
  w.set_face_velocity([](const rb::Vec3& x, int d) { return d != 0 ? 0.0 : x[2] > 0.55 ? 100.0 : 1.0; });
  rb::HistoryRow row;
  w.history(row);
  const auto get = [&](const std::string& name) -> double {
    for (const auto& c : row.columns())
      if (c.name == name) return c.value;
    ADD_FAILURE() << "no column " << name;
    return NAN;
  };
  EXPECT_EQ(get("u_max_water_m_s"), 100.0);
  EXPECT_EQ(get("u_max_bulk_water_m_s"), 1.0);
  const auto a = w.alpha(), p = w.pressure();
  double pb = 0, pmax = 0;
  for (std::size_t c = 0; c < a.size(); ++c) {
    pmax = std::max(pmax, p[c]);
    if (a[c] >= 0.5) pb = std::max(pb, p[c]);
  }
  EXPECT_GT(pb, 0.0);
  EXPECT_EQ(get("p_max_bulk_water_Pa"), pb);
  EXPECT_EQ(get("p_max_water_Pa"), pmax);
}

TEST(WaterGrid, SphereVolumeConvergesWithSamples) {
  // Midpoint sampling of a ball: the volume error is bounded by (surface area) × h / (2 n).
  const double R = 0.123, exact = 4.0 / 3.0 * M_PI * R * R * R, area = 4.0 * M_PI * R * R;
  for (int n : {1, 4, 16}) {
    auto e = grid({16, 16, 16}, 0.025, n);
    rb::WaterRegion s;
    s.type = rb::WaterRegion::Type::Sphere;
    s.min = {0.2, 0.19, 0.21};
    s.level = R;
    e.water.push_back(s);
    rb::euler::WaterGrid g(MPI_COMM_WORLD, e, {0, 0, -9.81});
    EXPECT_LE(std::abs(volume(g, e.h, MPI_COMM_WORLD) - exact), area * e.h / (2.0 * n)) << "samples " << n;
  }
}

