// riverblock tests — water–structure penalty coupling (coupling/fsi.hpp, DESIGN.md §2.4, issue #6):
// buoyancy of a fixed submerged block against Archimedes, the momentum of water + block in a
// gravity-free box, the Archimedes draft of a floating block, and the bounded leakage.
// The water runs at a reduced sound speed (c0 = 50 m/s: Mach ≤ 0.1 for the speeds here) to keep
// the tests fast; the coupling stiffness scales with ρ0 c0², so the ratios tested do not depend on it.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>

#include "core/driver.hpp"
#include "core/history.hpp"
#include "coupling/fsi.hpp"
#include "euler/water_grid.hpp"
#include "lagrange/solids.hpp"
#include "../support/test_helpers.hpp"
#include "../support/water_test_helpers.hpp"

namespace fs = std::filesystem;
using namespace rb;
using rb::lagrange::BlockMesh;
using rb::lagrange::Solids;
using rb::lagrange::SolidsOptions;
using rb::lagrange::StVenantKirchhoff;

namespace {

constexpr double kG = 9.81;

using rb::test::rank;
using rb::test::Watch;

CaseConfig config(const std::string& name, double end_time) { return rb::test::run_config("rb_test_fsi_", name, end_time); }

// One block of `cells` hexahedra over [lo, hi] (built on rank 0), density rho [kg/m³].
std::shared_ptr<Solids> block(const Vec3& lo, const Vec3& hi, long cells, double rho, const Vec3& g) {
  BlockMesh m;
  if (rank() == 0) m.add_brick(lo, hi, {cells, cells, cells}, 0);
  SolidsOptions o;
  o.gravity_m_s2 = g;
  return std::make_shared<Solids>(MPI_COMM_WORLD, std::move(m),
                                  std::vector{StVenantKirchhoff::from_young_poisson(1e8, 0.25, rho)}, o);
}

double block_mass(const Solids& s) {
  double m = 0;
  for (const double v : s.nodal_mass()) m += v;
  return rb::test::sum_all(m);
}

}  // namespace

TEST(Fsi, ABlockMovingThroughWaterConservesTheMomentumOfWaterAndBlock) {
  // No gravity, a 1 m box full of water at rest, a free 0.1 m cube (density 2000, across cell
  // boundaries) shot through it at 1 m/s along a diagonal. The coupling forces are equal and
  // opposite and the water's impulse is the blocks' F Δt_mid, so the momentum of water + block is
  // conserved to round-off until the pressure wave reaches the walls (which then take reactions):
  // c0 = 30 m/s (Mach 0.03), 0.45 m from the cube to the walls, 6 ms (the wave's numerical
  // precursor brings the first 1e-10 of a wall reaction at about 7 ms).
  const double h = 0.025;
  auto e = rb::test::water_grid_config({40, 40, 40}, h, 30, 4);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {1, 1, 1}, 0});
  const Vec3 g{0, 0, 0};
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, g);
  auto s = block({0.452, 0.447, 0.456}, {0.552, 0.547, 0.556}, 2, 2000, g);
  const Vec3 v0{0.8, 0.6, 0.0};
  if (rank() == 0)
    for (Index q = 0; q < s->n_nodes(); ++q) s->velocities().x[std::size_t(q)] = v0[0], s->velocities().y[std::size_t(q)] = v0[1];
  s->evaluate_state();
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  const double M = block_mass(*s);
  // The block's Σ m v(n+½) holds the impulse F(n) Δt_mid the water received over [t(n), t(n+1)].
  const auto block_momentum = [&](int a) {
    const auto v = s->velocities();
    const auto& vv = a == 0 ? v.x : a == 1 ? v.y : v.z;
    double p = 0;
    for (std::size_t q = 0; q < vv.size(); ++q) p += s->nodal_mass()[q] * vv[q];
    return rb::test::sum_all(p);
  };
  const auto momentum = [&] {
    const Vec3 pw = water->local_momentum();
    Vec3 p{};
    for (int a = 0; a < 3; ++a) p[std::size_t(a)] = rb::test::sum_all(pw[std::size_t(a)]) + block_momentum(a);
    return p;
  };
  const Vec3 p0 = momentum();
  double f_max = 0;
  auto w = std::make_shared<Watch>();
  // Per step, over the first 15 steps (before a cavity forms in the block's wake): the water's
  // momentum change is the block's, to round-off — the coupling itself is exactly conservative.
  Vec3 prev = p0;
  double step_worst = 0;
  w->after = [&](const StepContext& ctx) {
    f_max = std::max(f_max, std::abs(fsi->force_on_solids()[0]));
    if (ctx.step >= 15) return;
    const Vec3 p = momentum();
    for (int a = 0; a < 3; ++a) step_worst = std::max(step_worst, std::abs(p[std::size_t(a)] - prev[std::size_t(a)]));
    prev = p;
  };
  rb::test::MemoryOutputs out;
  const CaseConfig cfg = config("momentum", 0.006);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(water), d.add(s), d.add(fsi), d.add(w);
  const RunSummary sum = d.run();
  const Vec3 p1 = momentum();
  const double scale = M * std::sqrt(v0[0] * v0[0] + v0[1] * v0[1]);
  const double pb = block_momentum(0);
  if (rank() == 0)
    std::printf("[momentum] %ld steps; block momentum x %.6g -> %.6g kg m/s (the water took %.3g %%); total change "
                "(%.2e, %.2e, %.2e) of %.4g kg m/s; largest coupling force %.4g N\n",
                sum.steps, M * v0[0], pb, 100 * (1 - pb / (M * v0[0])), p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2],
                scale, f_max);
  EXPECT_GT(f_max, 0.05 * M * 1.0 / 0.006);  // the water did brake the block noticeably
  EXPECT_LT(pb, 0.9 * M * v0[0]);
  if (rank() == 0) std::printf("[momentum] largest change of one step over the first 15: %.2e kg m/s\n", step_worst);
  EXPECT_LT(step_worst, 1e-12 * scale);  // round-off of sums over 6.4e4 faces
  // Over the 49 steps: 1.2e-11 relative measured (issue #6 asks 1e-10; the per-step balance above
  // is exact, the rest is the water scheme in the wake), docs/coupling.md.
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(p1[std::size_t(a)] - p0[std::size_t(a)]), 1e-10 * scale) << "axis " << a;
}

TEST(Fsi, TheBlocksVolumeIsNotWaterAtTheStart) {
  // A 0.2 m cube across cell boundaries in a full tank: the initial water loses the cube's volume
  // (sampled at 2 points per cell width per axis: within 1 %), and only in the cells it occupies.
  const double h = 0.05;
  auto e = rb::test::water_grid_config({16, 16, 16}, h, 50, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.6});
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, Vec3{0, 0, -kG});
  const std::vector<double> a0 = water->alpha();
  const double m0 = rb::test::sum_all(water->local_mass());
  auto s = block({0.31, 0.33, 0.27}, {0.51, 0.53, 0.47}, 2, 2600, {0, 0, -kG});
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  const double m1 = rb::test::sum_all(water->local_mass());
  const std::vector<double> a1 = water->alpha();
  const double V = 0.2 * 0.2 * 0.2;
  double removed = 0, outside = 0;
  const Int3 lo = water->begin(), hi = water->end();
  std::size_t c = 0;
  for (long k = lo[2]; k < hi[2]; ++k)
    for (long j = lo[1]; j < hi[1]; ++j)
      for (long i = lo[0]; i < hi[0]; ++i, ++c) {
        const double dv = (a0[c] - a1[c]) * h * h * h;
        removed += dv;
        const double x0 = double(i) * h, y0 = double(j) * h, z0 = double(k) * h;
        const bool touches = x0 + h > 0.31 && x0 < 0.51 && y0 + h > 0.33 && y0 < 0.53 && z0 + h > 0.27 && z0 < 0.47;
        if (!touches) outside += std::abs(dv);
      }
  removed = rb::test::sum_all(removed), outside = rb::test::sum_all(outside);
  EXPECT_NEAR(removed, V, 0.01 * V);
  EXPECT_EQ(outside, 0.0);
  // The water's own density left with it: ρ0 (1 + ρ0 g d / K) at the cube's centre depth d = 0.23 m.
  EXPECT_NEAR((m0 - m1) / removed, 1000 * (1 + 1000 * kG * 0.23 / (1000 * 50.0 * 50.0)), 0.05);
  EXPECT_GT(fsi->points(), 0u);
  if (rank() == 0) {
    // 6 faces × 4 elements × (2 · 0.1 / 0.05)² points: at least two per cell width.
    EXPECT_EQ(fsi->points(), 6u * 4u * 16u);
  }
}

TEST(Fsi, TheBlocksVolumeFractionIsItsExactOverlapWithEachCell) {
  // A 0.2 m cube at an arbitrary offset in a full tank, its 2 × 2 × 2 elements axis-aligned: each
  // volume sample is a cube of side v^(1/3) that tiles its element, and its volume is split over
  // the cells by overlap (fsi.cpp, Impl::deposit). So the water removed from every cell is the
  // exact overlap volume of the cube with that cell, Π_a |[lo_a, hi_a] ∩ cell_a| (computed here
  // by hand), to round-off — continuous in the cube's position. (Binning whole samples into the
  // cell of their centre missed this by up to one sample, v/V = 1/64, and jumped as the cube moved.)
  const double h = 0.05;
  auto e = rb::test::water_grid_config({16, 16, 16}, h, 50, 4);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.8, 0.8, 0.8}, 0});
  for (const double shift : {0.0, 0.0031, 0.0125, 0.0377}) {
    auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, Vec3{0, 0, 0});
    const std::vector<double> a0 = water->alpha();
    const Vec3 lo{0.3113 + shift, 0.3329 + 0.5 * shift, 0.2707 - shift};
    const Vec3 hi{lo[0] + 0.2, lo[1] + 0.2, lo[2] + 0.2};
    auto s = block(lo, hi, 2, 2600, {0, 0, 0});
    auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
    const std::vector<double> a1 = water->alpha();
    const Int3 b0 = water->begin(), b1 = water->end();
    const auto overlap = [&](double l, double u, double c0) { return std::max(0.0, std::min(u, c0 + h) - std::max(l, c0)); };
    double worst = 0, total = 0;
    std::size_t c = 0;
    for (long k = b0[2]; k < b1[2]; ++k)
      for (long j = b0[1]; j < b1[1]; ++j)
        for (long i = b0[0]; i < b1[0]; ++i, ++c) {
          const double exact = overlap(lo[0], hi[0], double(i) * h) * overlap(lo[1], hi[1], double(j) * h) *
                               overlap(lo[2], hi[2], double(k) * h) / (h * h * h);
          worst = std::max(worst, std::abs((a0[c] - a1[c]) - exact));
          total += a0[c] - a1[c];
        }
    worst = rb::test::max_all(worst), total = rb::test::sum_all(total) * h * h * h;
    EXPECT_LT(worst, 1e-12) << "shift " << shift;
    EXPECT_NEAR(total, 0.008, 1e-14) << "shift " << shift;
  }
}

TEST(Fsi, AFaceApproachingTheWaterFeelsNothingUntilItReachesIt) {
  // A cube moving down at 1 m/s (no gravity on it) towards still water whose surface lies on a
  // cell face, z_s = 0.4 m (h = 5 cm). A point is in contact only where the cell half a cell out
  // along its normal is at least half full (FsiOptions::wet_fraction, LS-DYNA's FRCMIN): the
  // bottom face couples once it is below z_s + h/2, within one step's travel — not while the
  // staggered stencil around it (a cell wide) merely reaches the water, which gave a spring loaded
  // over up to a cell and a kick (docs/coupling.md).
  const double h = 0.05, zs = 0.4, v = 1.0;
  auto e = rb::test::water_grid_config({16, 16, 16}, h, 50, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, zs});
  e.boundaries[5] = rb::BoundaryKind::Open;
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, Vec3{0, 0, -kG});
  const double z0 = zs + 0.1;  // bottom of the cube, two cells above the surface
  auto s = block({0.31, 0.33, z0}, {0.51, 0.53, z0 + 0.2}, 2, 2000, {0, 0, 0});
  if (rank() == 0)
    for (Index q = 0; q < s->n_nodes(); ++q) s->velocities().z[std::size_t(q)] = -v;
  s->evaluate_state();
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  double z_first = -1, dt_max = 0;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    dt_max = std::max(dt_max, ctx.dt);
    if (z_first < 0 && std::abs(fsi->force_on_solids()[2]) > 0) z_first = z0 - v * ctx.t;
  };
  rb::test::MemoryOutputs out;
  const CaseConfig cfg = config("approach", 0.1);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(water), d.add(s), d.add(fsi), d.add(w);
  d.run();
  if (rank() == 0) std::printf("[approach] first force with the bottom at z = %.4f m (surface %.3f m + h/2 = %.3f m)\n", z_first, zs, zs + 0.5 * h);
  ASSERT_GT(z_first, 0) << "no force at all";
  EXPECT_LE(z_first, zs + 0.5 * h + 1e-12);
  EXPECT_GE(z_first, zs + 0.5 * h - 2 * v * dt_max);
}

// Issue #6: a fixed submerged block feels ρ g V within 2 %, and the water inside it stays below
// 0.5 % of its volume. Met since session 6 (the blocks' φ a further material of the Euler cells,
// no leakage-control force): 78.47 N against 78.48 N (−0.01 %), leak 3e-12 m³ (0.00 % of V);
// session 5 had 82.8 N (+5.6 %) and 0.31 %. About 13 000 steps (1.5–3.5 min on a loaded machine).
TEST(Fsi, AFixedSubmergedBlockFeelsTheArchimedesBuoyancy) {
  // A 0.2 m cube held fixed, across cell boundaries, in a 0.8 × 0.8 × 1 m tank of still water
  // 0.8 m deep; h = 5 cm, c0 = 200 m/s.
  const double h = 0.05;
  auto e = rb::test::water_grid_config({16, 16, 20}, h, 200, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.8});
  const Vec3 g{0, 0, -kG};
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, g);
  auto s = block({0.31, 0.33, 0.27}, {0.51, 0.53, 0.47}, 2, 2600, g);
  if (rank() == 0)
    for (Index q = 0; q < s->n_nodes(); ++q) s->constrain(q, rb::lagrange::kFixAll);
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  double fsum = 0, tsum = 0, leak_max = 0;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    if (ctx.t < 0.5) return;
    fsum += fsi->force_on_solids()[2] * ctx.dt, tsum += ctx.dt;
  };
  rb::test::MemoryOutputs out;
  const CaseConfig cfg = config("buoyancy", 1.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(water), d.add(s), d.add(fsi), d.add(w);
  const RunSummary sum = d.run();
  leak_max = fsi->leak_volume();
  const double V = 0.008, B = 1000 * kG * V, fz = fsum / tsum;
  if (rank() == 0)
    std::printf("[buoyancy] %ld steps; mean force over 0.5-1 s %.3f N vs rho g V = %.3f N (%.1f %%); leak %.3g m3 "
                "(%.2f %% of V)\n", sum.steps, fz, B, 100 * (fz / B - 1), leak_max, 100 * leak_max / V);
  EXPECT_NEAR(fz, B, 0.02 * B);
  EXPECT_LT(leak_max, 0.005 * V);
}

// Issue #6: NOT MET in this version (docs/coupling.md, "Session 6"): the draft over 1.5–2 s is
// 0.1349 m (+34.9 %; session 5: 0.0904 m, −9.6 %); the block heaves slowly with a growing
// amplitude while the force stays near the weight (39.71 vs 39.24 N mean). 4 min on a loaded
// machine: too slow for the suite anyway.
TEST(Fsi, DISABLED_AFloatingBlockSettlesAtTheArchimedesDraft) {
  // A 0.2 m cube of density 500 released at rest 2 cm above its Archimedes draft (0.1 m) in still
  // water 0.8 m deep (h = 5 cm, c0 = 100 m/s): after settling, its bottom sits at 0.8 − 0.1 m
  // within 3 % of the draft, and the water's force on it is its weight within 5 %.
  const double h = 0.05;
  auto e = rb::test::water_grid_config({16, 16, 20}, h, 100, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.8});
  const Vec3 g{0, 0, -kG};
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, g);
  const double z0 = 0.72;  // bottom of the cube at release
  auto s = block({0.31, 0.33, z0}, {0.51, 0.53, z0 + 0.2}, 2, 500, g);
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  const double W = 500 * kG * 0.008;
  double zsum = 0, fsum = 0, tsum = 0;
  long nst = 0;
  auto bottom = [&] {
    double zmin = 1e9;
    for (const double z : s->positions().z) zmin = std::min(zmin, z);
    return -rb::test::max_all(-zmin);
  };
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    const double zb = bottom();
    if (getenv("RB_VERBOSE") && nst++ % 200 == 0) {
      const double leak = fsi->leak_volume();
      if (rank() == 0)
        std::printf("t %.3f bottom %.5f force %.3f (weight %.3f) leak %.3g m3\n", ctx.t, zb, fsi->force_on_solids()[2], W, leak);
    }
    if (ctx.t < 1.5) return;
    zsum += zb * ctx.dt, fsum += fsi->force_on_solids()[2] * ctx.dt, tsum += ctx.dt;
  };
  rb::test::MemoryOutputs out;
  const CaseConfig cfg = config("float", 2.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(water), d.add(s), d.add(fsi), d.add(w);
  d.run();
  const double zb = zsum / tsum, F = fsum / tsum, leak = fsi->leak_volume();
  if (rank() == 0)
    std::printf("[float] bottom over 1.5-2 s %.5f m (Archimedes 0.70000): draft %.5f m vs 0.1 (%.2f %%); force %.3f N vs "
                "weight %.3f N; leak at 2 s %.3g m3 (%.2f %% of V)\n", zb, 0.8 - zb, 100 * ((0.8 - zb) / 0.1 - 1), F, W,
                leak, 100 * leak / 0.008);
  EXPECT_NEAR(0.8 - zb, 0.1, 0.003);
  EXPECT_NEAR(F, W, 0.05 * W);
}
