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
  // Work exchanged (issue #6 item 5). The coupling's work on the block is its change of kinetic +
  // strain energy + bulk-viscosity dissipation (work-energy theorem; the history's first and last
  // rows), and what the springs pass on to the water is the water's change of energy (its own
  // ledger: kinetic + internal + remap and viscous dissipation; no gravity, closed box).
  ASSERT_GE(out.rows.size(), 2u);
  const auto& r0 = out.rows.front();
  const auto& r1 = out.rows.back();
  using rb::test::column;
  const auto block_energy = [&](const rb::HistoryRow& r) {
    return column(r, "Ek_blocks_J") + column(r, "Es_blocks_J") + column(r, "bulk_viscosity_blocks_J");
  };
  const auto water_energy = [&](const rb::HistoryRow& r) {
    return column(r, "Ek_water_J") + column(r, "Eint_water_J") + column(r, "remap_dissipation_J") +
           column(r, "viscous_dissipation_J");
  };
  const double dE_block = block_energy(r1) - block_energy(r0), dE_water = water_energy(r1) - water_energy(r0);
  const double W_s = column(r1, "fsi_work_on_solids_J"), W_w = column(r1, "fsi_work_on_water_J");
  if (rank() == 0)
    std::printf("[momentum] work on the block %.6g J vs its dEk + dEs + bulk viscosity %.6g J (%.3f %%); passed on to "
                "the water %.6g J vs its energy change %.6g J; stored %.4g J, damped %.4g J\n",
                W_s, dE_block, 100 * (W_s / dE_block - 1), W_w, dE_water, column(r1, "E_fsi_penalty_J"),
                column(r1, "D_fsi_damping_J"));
  if (rank() == 0)
    std::printf("[momentum] the water's terms at the end: Ek %.4g J, Eint %.4g J, remap %.4g J, viscous %.4g J, "
                "free-surface work %.4g J\n",
                column(r1, "Ek_water_J"), column(r1, "Eint_water_J"), column(r1, "remap_dissipation_J"),
                column(r1, "viscous_dissipation_J"), column(r1, "free_surface_work_water_J"));
  EXPECT_LT(dE_block, 0.0);
  // (0.15 % measured: the first and last half steps, whose full-step velocities the ledger estimates)
  EXPECT_NEAR(W_s, dE_block, 5e-3 * std::abs(dE_block));
  // The water's work is Σ F·u_b Δt over its faces, exact in its own kinetic-energy update, and its
  // Lagrange phase exchanges kinetic and internal energy exactly: its ledger changes by that work
  // (measured 1e-7 J of 0.1 J; before session 10 the work was inferred from the dampers' model and
  // differed by 4e-3 J).
  EXPECT_NEAR(W_w, dE_water, 1e-5 * std::abs(dE_block));
  // The coupling's dissipation is what the two works leave beyond the springs' energy: ≥ 0.
  EXPECT_GE(column(r1, "D_fsi_damping_J"), 0.0);
}

// Issue #6 item 7: a block crossing the boundary between two ranks' subdomains, entering the water
// there, gives the same result on 1 and 2 ranks to round-off. Run under mpirun -n 2 (ctest's
// test_fsi.np2); on one rank there is nothing to compare and the test is skipped.
namespace {
// A pool 1.6 m long along x (32 cells of 5 cm, so PETSc splits it at x = 0.8 m on 2 ranks), 0.4 ×
// 0.5 m, with the water `region`; a 0.1 m cube of density 2000 with its lower corner at `lo`,
// falling at 1 m/s (c0 = 50 m/s), for 400 steps, on `comm`. Returns the cube's centre and velocity,
// the coupling force, the water's mass and momentum, the step count and the x split.
struct RankRun {
  Vec3 x{}, v{}, F{}, pw{};
  double mw = 0;
  long steps = 0, split = -1;
};
RankRun block_into_pool(MPI_Comm comm, const std::string& tag, const rb::WaterRegion& region, const Vec3& lo) {
  const double h = 0.05;
  RankRun r;
  auto e = rb::test::water_grid_config({32, 8, 10}, h, 50, 4);
  e.water.push_back(region);
  e.boundaries[5] = rb::BoundaryKind::Open;
  const Vec3 g{0, 0, -kG};
  auto water = std::make_shared<rb::euler::WaterGrid>(comm, e, g);
  int me = 0;
  MPI_Comm_rank(comm, &me);
  BlockMesh m;
  if (me == 0) m.add_brick(lo, {lo[0] + 0.1, lo[1] + 0.1, lo[2] + 0.1}, {2, 2, 2}, 0);
  SolidsOptions o;
  o.gravity_m_s2 = g;
  auto s = std::make_shared<Solids>(comm, std::move(m), std::vector{StVenantKirchhoff::from_young_poisson(1e8, 0.25, 2000)}, o);
  if (me == 0)
    for (Index q = 0; q < s->n_nodes(); ++q) s->velocities().z[std::size_t(q)] = -1.0;
  s->evaluate_state();
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(comm, water, s);
  r.split = water->local_box().oe[0];  // this rank's last x cell + 1
  rb::CaseConfig cfg = config("ranks_" + tag, 1.0);
  cfg.time.max_steps = 400;
  rb::test::MemoryOutputs out;
  Driver d(comm, cfg, out);
  d.add(water), d.add(s), d.add(fsi);
  r.steps = d.run().steps;
  double loc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  if (me == 0) {
    const auto X = s->positions();
    const auto V = s->velocities();
    const double n = double(X.x.size());
    for (std::size_t q = 0; q < X.x.size(); ++q)
      loc[0] += X.x[q] / n, loc[1] += X.y[q] / n, loc[2] += X.z[q] / n, loc[3] += V.x[q] / n, loc[4] += V.y[q] / n,
          loc[5] += V.z[q] / n;
  }
  const Vec3 pw = water->local_momentum();
  double wsum[4] = {water->local_mass(), pw[0], pw[1], pw[2]};
  MPI_Allreduce(MPI_IN_PLACE, loc, 8, MPI_DOUBLE, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, wsum, 4, MPI_DOUBLE, MPI_SUM, comm);
  r.x = {loc[0], loc[1], loc[2]}, r.v = {loc[3], loc[4], loc[5]}, r.F = fsi->force_on_solids();
  r.mw = wsum[0], r.pw = {wsum[1], wsum[2], wsum[3]};
  return r;
}

// The same case on MPI_COMM_SELF (rank 0 alone) and on both ranks must agree to round-off (the sums
// over ranks only change the order of additions).
void expect_same_on_one_and_two_ranks(const RankRun& one, const RankRun& two) {
  EXPECT_EQ(one.steps, two.steps);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(one.x[std::size_t(a)], two.x[std::size_t(a)], 1e-12) << "centre, axis " << a;
    EXPECT_NEAR(one.v[std::size_t(a)], two.v[std::size_t(a)], 1e-10) << "velocity, axis " << a;
    EXPECT_NEAR(one.F[std::size_t(a)], two.F[std::size_t(a)], 1e-9 * (1 + std::abs(one.F[2]))) << "force, axis " << a;
    EXPECT_NEAR(one.pw[std::size_t(a)], two.pw[std::size_t(a)], 1e-10 * (1 + std::abs(one.pw[2]))) << "water momentum, axis " << a;
  }
  EXPECT_NEAR(one.mw, two.mw, 1e-12 * one.mw);
}
}  // namespace

TEST(Fsi, ABlockEnteringWaterAcrossTheRankBoundaryGivesTheSameResultOnOneAndTwoRanks) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 2) GTEST_SKIP() << "needs 2 ranks";
  // Water below 0.3 m; the cube straddles x = 0.8 m, its bottom 1 cm above the water: it enters the
  // water in both subdomains within the run.
  const double h = 0.05;
  const rb::WaterRegion below{rb::WaterRegion::Type::Below, {}, {}, 0.3};
  const Vec3 lo{0.752, 0.153, 0.31};
  RankRun one;
  if (rank() == 0) one = block_into_pool(MPI_COMM_SELF, "1", below, lo);
  MPI_Barrier(MPI_COMM_WORLD);
  const RankRun two = block_into_pool(MPI_COMM_WORLD, "2", below, lo);
  if (rank() != 0) return;
  // The cube must have crossed into the water on both sides of the split (rank 0 owns x < split).
  EXPECT_GT(two.split, 0);
  EXPECT_LT(two.split, 32);
  const double x_split = h * double(two.split);
  EXPECT_GT(x_split, 0.752);
  EXPECT_LT(x_split, 0.852);
  EXPECT_LT(two.x[2] - 0.05, 0.3 - 0.01) << "the cube's bottom is not in the water";
  EXPECT_GT(std::abs(two.F[2]), 0.01 * 2000 * 0.001 * kG) << "no coupling force";
  std::printf("[ranks] split at x = %.3f m; 400 steps: centre z %.12f vs %.12f m, vz %.12f vs %.12f m/s, Fz %.10g vs "
              "%.10g N, water mass %.15g vs %.15g kg\n",
              x_split, one.x[2], two.x[2], one.v[2], two.v[2], one.F[2], two.F[2], one.mw, two.mw);
  expect_same_on_one_and_two_ranks(one, two);
}

// A rank without any water (no active tile) must not switch the coupling off on the others. Until
// session 14 it did: its empty tile bounds (hi = LONG_MIN) were negated before the MPI_MIN that
// unites every rank's wet box, which overflowed and left an empty wet box, so no block was near
// water. The river case on 2 ranks, whose grid splits across the valley with the river on one
// side, ran with its blocks passing through the water (fsi_points_wet = 0 throughout). Here the
// water fills only x < 0.4 m (rank 0's half) and the cube falls into it at x = 0.2 m.
TEST(Fsi, ABlockEnteringWaterWhileAnotherRankHoldsNoWaterIsCoupled) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 2) GTEST_SKIP() << "needs 2 ranks";
  const rb::WaterRegion box{rb::WaterRegion::Type::Box, {0, 0, 0}, {0.4, 0.4, 0.3}, 0};
  const Vec3 lo{0.15, 0.153, 0.31};
  RankRun one;
  if (rank() == 0) one = block_into_pool(MPI_COMM_SELF, "dry1", box, lo);
  MPI_Barrier(MPI_COMM_WORLD);
  const RankRun two = block_into_pool(MPI_COMM_WORLD, "dry2", box, lo);
  if (rank() != 0) return;
  std::printf("[dry rank] 400 steps: Fz %.10g vs %.10g N, centre z %.12f vs %.12f m\n", one.F[2], two.F[2], one.x[2],
              two.x[2]);
  EXPECT_GT(std::abs(one.F[2]), 0.005 * 2000 * 0.001 * kG) << "no coupling force on one rank";
  EXPECT_GT(std::abs(two.F[2]), 0.005 * 2000 * 0.001 * kG) << "no coupling force on two ranks";
  expect_same_on_one_and_two_ranks(one, two);
}

// Issue #6 item 2: bounded leakage — the water found inside a block entering the water stays below
// 0.5 % of its submerged volume for entry speeds up to 10 m/s; at 40 m/s it is measured and
// reported (docs/coupling.md). A 0.2 m cube (density 2000) shot down into a pool 0.6 m deep
// (h = 5 cm) from 1 cm above it, at v = 2, 10 and 40 m/s, with c0 = 10 v (Mach 0.1: the tests may
// reduce c0, issue #6), for the time of 0.3 m of travel at v (the water slows it). The leak is the
// coupling's own measure, Σ_c max(0, W_c − (θ_c − φ_c) V), and the submerged volume the cube's part
// below the still surface, counted from one cell deep on (below that the ratio of two small
// numbers says nothing).
TEST(Fsi, TheWaterInsideABlockEnteringAtUpTo10MetresPerSecondStaysBelowHalfAPercent) {
  const double h = 0.05, a = 0.2, zs = 0.6;
  for (const double v : {2.0, 10.0, 40.0}) {
    auto e = rb::test::water_grid_config({16, 16, 20}, h, 10 * v, 4);
    e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, zs});
    e.boundaries[5] = rb::BoundaryKind::Open;
    const Vec3 g{0, 0, -kG};
    auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, g);
    const double z0 = zs + 0.01;
    auto s = block({0.31, 0.33, z0}, {0.31 + a, 0.33 + a, z0 + a}, 2, 2000, g);
    if (rank() == 0)
      for (Index q = 0; q < s->n_nodes(); ++q) s->velocities().z[std::size_t(q)] = -v;
    s->evaluate_state();
    auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
    double worst = 0, worst_depth = 0, depth_end = 0;
    auto w = std::make_shared<Watch>();
    w->after = [&](const StepContext&) {
      double zmin = 1e9;
      for (const double z : s->positions().z) zmin = std::min(zmin, z);
      zmin = -rb::test::max_all(-zmin);
      const double depth = zs - zmin;
      depth_end = depth;
      if (depth < h) return;
      const double sub = a * a * std::min(a, depth), leak = fsi->leak_volume();
      if (leak / sub > worst) worst = leak / sub, worst_depth = depth;
    };
    rb::test::MemoryOutputs out;
    const CaseConfig cfg = config("leak_" + std::to_string(int(v)), 0.3 / v);  // 0.3 m of travel at the entry speed
    Driver d(MPI_COMM_WORLD, cfg, out);
    d.add(water), d.add(s), d.add(fsi), d.add(w);
    const RunSummary sum = d.run();
    if (rank() == 0)
      std::printf("[leak] entry at %.0f m/s (c0 %.0f m/s): %ld steps, bottom %.3f m deep at the end; largest leak %.3g %% of "
                  "the submerged volume (at %.3f m deep)\n",
                  v, 10 * v, sum.steps, depth_end, 100 * worst, worst_depth);
    EXPECT_GT(depth_end, 0.1) << "the cube did not enter";
    if (v <= 10) {
      EXPECT_LT(worst, 0.005) << "entry at " << v << " m/s";
    }
  }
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

TEST(Fsi, TheCouplingSpringFollowsItsHardeningLawAndItsStoredEnergyIsItsIntegral) {
  // The force law of a coupling point, against its formula (fsi.hpp): a 0.1 m cube (2 × 2 cells
  // of 5 cm per face) deep in still water, given a velocity −v along z but not moved, and the water
  // not advanced: each evaluation adds Δt v to the penetration of every bottom point (n = −z, the
  // water at rest), nothing to the sides (n ⊥ v) and the top (moving away). After N evaluations
  // d = N Δt v, and the water's force on the cube is n_b [k d (1 + (d/d_h)²) + c v] with
  // k = f K A² / h³, c = 2 ζ √(k ρ0 A h) (A the points' area, n_b of them), the stored energy
  // n_b k (d²/2 + d⁴/(4 d_h²)) — for the linear spring (hardening_depth 0) and the default
  // d_h = h/4, with d up to 1.2 d_h. Then the water leaves the points: their stored energy must
  // be booked as dissipated.
  const double h = 0.05, v = 2.0, dt = 1e-4, c0 = 50;
  for (const double hd : {0.0, 0.25}) {
    auto e = rb::test::water_grid_config({12, 12, 12}, h, c0, 4);
    e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.55});
    auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, Vec3{0, 0, 0});
    auto s = block({0.25, 0.25, 0.25}, {0.35, 0.35, 0.35}, 1, 2000, {0, 0, 0});
    if (rank() == 0)
      for (Index q = 0; q < s->n_nodes(); ++q) s->velocities().z[std::size_t(q)] = -v;
    s->evaluate_state();
    rb::coupling::FsiOptions o;
    o.hardening_depth = hd;
    auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s, o);
    const double K = 1000 * c0 * c0, A = 0.025 * 0.025;  // 16 points on a 0.1 m face
    const double k = o.penalty_factor * K * A * A / (h * h * h), c = 2 * o.damping_ratio * std::sqrt(k * 1000 * A * h);
    const double dh = hd > 0 ? hd * h : INFINITY;
    const int n_b = 4;  // ⌈2 × 0.1 / 0.05⌉ = 4 points per side on one face of a 1-element cube: 16
    StepContext ctx;
    ctx.dt_prev = dt, ctx.dt = dt;
    const int N = int(std::ceil(1.2 * 0.25 * h / (v * dt)));
    for (int step = 1; step <= N; ++step) {
      ctx.step = step;
      fsi->compute_forces(ctx);
      const double d = step * dt * v;
      const double F = 4 * n_b * (k * d * (1 + (d / dh) * (d / dh)) + c * v);
      ASSERT_NEAR(fsi->force_on_solids()[2], F, 1e-9 * F) << "hardening " << hd << ", d = " << d;
      if (step == N) {
        Ledger L;
        fsi->energy(L);
        double E = NAN;
        for (const auto& term : L.terms())
          if (term.name == "E_fsi_penalty") E = term.value;
        const double E_exact = 4 * n_b * k * d * d * (0.5 + 0.25 * (d / dh) * (d / dh));
        if (rank() == 0) {
          EXPECT_NEAR(E, E_exact, 1e-9 * E_exact);
          std::printf("[spring] hardening %.2f: d = %.4g m = %.2f d_h, F = %.6g N, stored %.6g J\n", hd, d, d / (0.25 * h), F, E);
        }
      }
    }
    // The water leaves the points (the cube is lifted out of the pool in one jump): they forget
    // their penetration without doing work, and the ledger must book the stored energy as
    // dissipated — stored + dissipated unchanged.
    const auto terms = [&] {
      Ledger L;
      fsi->energy(L);
      double E = 0, D = 0;
      for (const auto& term : L.terms()) {
        if (term.name == "E_fsi_penalty") E = term.value;
        if (term.name == "D_fsi_damping") D = term.value;
      }
      return std::pair{E, D};
    };
    const auto [E0, D0] = terms();
    if (rank() == 0)
      for (Index q = 0; q < s->n_nodes(); ++q) s->positions().z[std::size_t(q)] += 0.4, s->velocities().z[std::size_t(q)] = 0;
    ctx.step = N + 1;
    fsi->compute_forces(ctx);
    const auto [E1, D1] = terms();
    EXPECT_EQ(fsi->force_on_solids()[2], 0.0);
    if (rank() == 0) {
      EXPECT_EQ(E1, 0.0);
      EXPECT_NEAR(D1 - D0, E0, 1e-12 * E0) << "the spring energy of the points the water left must be booked";
    }
  }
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

// Issue #6: a floating block settles at the Archimedes draft within 3 % and stays there. Sessions 5
// and 6 floated a 0.2 m cube of density 500 and measured its lowest node 35 % too deep. That cube
// is not stable upright: with the draft d = a/2 its metacentric height is GM = a²/(12 d) − (a − d)/2
// = −a/12 < 0 (a cube floats flat only for ρ/ρw < 0.211 or > 0.789), so it rolled, and the lowest
// node of a tilted cube is a corner (the column under its centre sat at the right depth: session 8).
// This test floats a slab that is stable upright: 0.32 × 0.32 × 0.16 m, density 500, so d = 0.08 m
// and GM = 0.32²/(12 · 0.08) − (0.16 − 0.08)/2 = +0.067 m.
TEST(Fsi, AFloatingSlabSettlesAtTheArchimedesDraft) {
  // Released at rest 2 cm above its equilibrium in still water 0.8 m deep (h = 5 cm, c0 = 100 m/s).
  // Equilibrium: the draft d = m / (ρ A_b) = 0.08 m below the free surface z_s, which rises as the
  // slab sinks in: A_t z_s − A_b d = V_w (A_t = 0.64 m² the tank, A_b = 0.1024 m², V_w the water's
  // volume, fixed). The slab heaves about its equilibrium with a slowly decaying amplitude (period
  // about 1.3 s: the added mass of the water, confined by the tank, is several times the slab's);
  // measured over its last full period (between its last two troughs, by 2.6 s): the mean depth of
  // the slab's bottom face (the mean z of its bottom nodes, not the lowest node) below z_s within
  // 3 % of d, its tilt below 1°, and the mean force of the water its weight within 5 %, its rms
  // about that mean below 5 % of it (issue #6 item 3: no oscillation above 5 % of the weight).
  const double h = 0.05;
  auto e = rb::test::water_grid_config({16, 16, 20}, h, 100, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.8});
  const Vec3 g{0, 0, -kG};
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, g);
  const double a = 0.32, t = 0.16, rho_s = 500, Ab = a * a, At = 0.64, d_eq = rho_s * t / 1000;  // 0.08 m
  // Initial water: below 0.8 m less the slab's part below it; z_s at equilibrium from the volume.
  const double z0 = 0.8 - d_eq + 0.02;                       // bottom at release
  const double Vw = At * 0.8 - Ab * (0.8 - z0);
  const double zs_eq = (Vw + Ab * d_eq) / At, zb_eq = zs_eq - d_eq;
  auto s = block({0.24, 0.24, z0}, {0.24 + a, 0.24 + a, z0 + t}, 2, rho_s, g);
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  const double W = rho_s * kG * Ab * t;
  double tilt_max = 0;
  long nst = 0;
  std::vector<double> ts, zs, fs, dts;
  // Mean z of the bottom face's nodes (the 9 nodes at the slab's lowest node level at the start)
  // and the tilt: the largest z difference across the bottom face over its width.
  std::vector<Index> bottom_nodes;
  if (rank() == 0)
    for (Index q = 0; q < s->n_nodes(); ++q)
      if (std::abs(s->positions().z[std::size_t(q)] - z0) < 1e-9) bottom_nodes.push_back(q);
  auto bottom = [&](double& tilt) {
    double zm = 0, lo = 1e9, hi = -1e9;
    for (const Index q : bottom_nodes) {
      const double z = s->positions().z[std::size_t(q)];
      zm += z / double(bottom_nodes.size()), lo = std::min(lo, z), hi = std::max(hi, z);
    }
    tilt = rank() == 0 ? std::atan((hi - lo) / a) * 180 / M_PI : 0.0;
    tilt = rb::test::max_all(tilt);
    return rb::test::sum_all(zm);
  };
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    double tilt = 0;
    const double zb = bottom(tilt);
    if (getenv("RB_VERBOSE") && nst++ % 200 == 0) {
      const double leak = fsi->leak_volume();
      if (rank() == 0)
        std::printf("t %.3f bottom %.5f (equilibrium %.5f) tilt %.2f deg force %.3f (weight %.3f) leak %.3g m3\n", ctx.t,
                    zb, zb_eq, tilt, fsi->force_on_solids()[2], W, leak);
    }
    if (ctx.t < 0.3) return;
    ts.push_back(ctx.t), zs.push_back(zb), fs.push_back(fsi->force_on_solids()[2]), dts.push_back(ctx.dt);
    tilt_max = std::max(tilt_max, tilt);
  };
  rb::test::MemoryOutputs out;
  const CaseConfig cfg = config("float", 2.6);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(water), d.add(s), d.add(fsi), d.add(w);
  d.run();
  // Troughs: samples lower than every sample within 0.2 s on either side.
  std::vector<std::size_t> troughs;
  for (std::size_t i = 0, lo = 0, hi = 0; i < ts.size(); ++i) {
    while (ts[lo] < ts[i] - 0.2) ++lo;
    while (hi + 1 < ts.size() && ts[hi + 1] <= ts[i] + 0.2) ++hi;
    if (ts[i] - 0.2 < ts.front() || ts[i] + 0.2 > ts.back()) continue;
    bool low = true;
    for (std::size_t j = lo; j <= hi && low; ++j) low = j == i || zs[j] > zs[i];
    if (low) troughs.push_back(i);
  }
  ASSERT_GE(troughs.size(), 2u) << "no full heave period by the end of the run";
  const std::size_t i0 = troughs[troughs.size() - 2], i1 = troughs.back();
  double zsum = 0, fsum = 0, f2sum = 0, tsum = 0;
  for (std::size_t i = i0; i < i1; ++i) zsum += zs[i] * dts[i], fsum += fs[i] * dts[i], f2sum += fs[i] * fs[i] * dts[i], tsum += dts[i];
  const double zb = zsum / tsum, F = fsum / tsum, Frms = std::sqrt(std::max(0.0, f2sum / tsum - F * F));
  const double leak = fsi->leak_volume(), draft = zs_eq - zb;
  if (rank() == 0)
    std::printf("[float] heave period %.3f s (troughs at %.3f and %.3f s); slab bottom over it %.5f m (equilibrium %.5f, surface %.5f): draft %.5f m vs %.3f (%.2f %%); "
                "tilt <= %.2f deg; force %.3f N vs weight %.3f N, rms %.3f N (%.1f %%); leak at the end %.3g m3 (%.3f %% of "
                "the submerged volume)\n",
                ts[i1] - ts[i0], ts[i0], ts[i1], zb, zb_eq, zs_eq, draft, d_eq, 100 * (draft / d_eq - 1), tilt_max, F, W, Frms, 100 * Frms / W, leak,
                100 * leak / (Ab * d_eq));
  EXPECT_NEAR(draft, d_eq, 0.03 * d_eq);
  EXPECT_LT(tilt_max, 1.0);
  EXPECT_NEAR(F, W, 0.05 * W);
  EXPECT_LT(Frms, 0.05 * W);
  EXPECT_LT(leak, 0.005 * Ab * d_eq);
}

// The blocks owned by the ranks (SolidsOptions::distribute, the default of a run on several ranks)
// with the water coupling: every rank builds the coupling points of the whole mesh from its copy
// of every node and applies the forces, of which each rank's solids use those on their own nodes.
// Four cubes (2³ elements each) falling at 1 m/s into a pool that 2 ranks share,
// the cubes spread along x so that each rank owns two: the result must be the one-rank result,
// and that of the same 2-rank run with every block on rank 0, to round-off.
namespace {
struct BlocksRun {
  std::vector<double> z, vz;  // per block: mean node z and vz
  Vec3 F{};
  double mw = 0;
  long steps = 0;
  std::size_t owned = 0;
};
BlocksRun blocks_into_pool(MPI_Comm comm, const std::string& tag, bool distribute) {
  const double h = 0.05;
  auto e = rb::test::water_grid_config({32, 8, 10}, h, 50, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.3});
  e.boundaries[5] = rb::BoundaryKind::Open;
  const Vec3 g{0, 0, -kG};
  auto water = std::make_shared<rb::euler::WaterGrid>(comm, e, g);
  int me = 0;
  MPI_Comm_rank(comm, &me);
  const double xs[4] = {0.302, 0.553, 0.904, 1.255};
  BlockMesh m;
  if (distribute || me == 0)  // distributed: every rank holds the whole mesh
    for (int b = 0; b < 4; ++b) m.add_brick({xs[b], 0.153, 0.31 + 0.01 * b}, {xs[b] + 0.1, 0.253, 0.41 + 0.01 * b}, {2, 2, 2}, 0);
  SolidsOptions o;
  o.gravity_m_s2 = g;
  o.distribute = distribute;
  auto s = std::make_shared<Solids>(comm, std::move(m), std::vector{StVenantKirchhoff::from_young_poisson(1e8, 0.25, 2000)}, o);
  for (Index q = 0; q < s->n_nodes(); ++q) s->velocities().z[std::size_t(q)] = -1.0;
  s->evaluate_state();
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(comm, water, s);
  rb::CaseConfig cfg = config("blocks_" + tag, 1.0);
  cfg.time.max_steps = 300;
  rb::test::MemoryOutputs out;
  Driver d(comm, cfg, out);
  d.add(water), d.add(s), d.add(fsi);
  BlocksRun r;
  r.steps = d.run().steps;
  r.owned = s->owned_block_count();
  // Every rank holds every node's x and v when distributed, rank 0 all of them otherwise.
  r.z.assign(4, 0.0), r.vz.assign(4, 0.0);
  if (distribute || me == 0) {
    const auto X = s->positions();
    const auto V = s->velocities();
    const std::size_t per = X.z.size() / 4;  // 27 nodes per block, in block order
    for (std::size_t q = 0; q < X.z.size(); ++q) r.z[q / per] += X.z[q] / double(per), r.vz[q / per] += V.z[q] / double(per);
  }
  r.F = fsi->force_on_solids();
  r.mw = water->local_mass();
  MPI_Allreduce(MPI_IN_PLACE, &r.mw, 1, MPI_DOUBLE, MPI_SUM, comm);
  return r;
}
}  // namespace

TEST(Fsi, BlocksOwnedByTheRanksGiveTheResultOfBlocksOnOneRank) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 2) GTEST_SKIP() << "needs 2 ranks";
  BlocksRun one;
  if (rank() == 0) one = blocks_into_pool(MPI_COMM_SELF, "1", false);
  MPI_Barrier(MPI_COMM_WORLD);
  const BlocksRun held = blocks_into_pool(MPI_COMM_WORLD, "held", false);
  const BlocksRun dist = blocks_into_pool(MPI_COMM_WORLD, "dist", true);
  EXPECT_EQ(dist.owned, 2u) << "each rank owns two of the four blocks";
  if (rank() != 0) return;
  std::printf("[distributed] 300 steps: block z %.12f %.12f %.12f %.12f (one rank %.12f ... %.12f), Fz %.10g vs %.10g "
              "vs %.10g N\n",
              dist.z[0], dist.z[1], dist.z[2], dist.z[3], one.z[0], one.z[3], one.F[2], held.F[2], dist.F[2]);
  EXPECT_LT(dist.z[0], 0.36 - 0.01) << "the first cube has not entered the water";
  EXPECT_GT(std::abs(dist.F[2]), 0.01 * 4 * 2000 * 0.001 * kG) << "no coupling force";
  for (const BlocksRun* r : {&held, &dist}) {
    EXPECT_EQ(r->steps, one.steps);
    for (int b = 0; b < 4; ++b) {
      EXPECT_NEAR(r->z[std::size_t(b)], one.z[std::size_t(b)], 1e-12) << "block " << b;
      EXPECT_NEAR(r->vz[std::size_t(b)], one.vz[std::size_t(b)], 1e-10) << "block " << b;
    }
    EXPECT_NEAR(r->F[2], one.F[2], 1e-9 * (1 + std::abs(one.F[2])));
    EXPECT_NEAR(r->mw, one.mw, 1e-12 * one.mw);
  }
}
