// Wave metrics (euler/wave_metrics.hpp): η = h Σα − d per column against hand-computed values —
// zero on a still pool, the height of a raised box of water over a still level, the splash zone,
// the gauges and the end rows — and the running maximum and the threshold arrival on synthetic
// sequences. Run on 1 and 2 ranks (ctest): the 4 x 4 x 16 grid is split along z on 2 ranks, so the
// column sums cross ranks and the same hand values must come out.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/history.hpp"
#include "euler/water_grid.hpp"
#include "euler/wave_metrics.hpp"
#include "../support/water_test_helpers.hpp"

namespace {

double column(const rb::HistoryRow& row, const std::string& name) {
  for (const auto& c : row.columns())
    if (c.name == name) return c.value;
  ADD_FAILURE() << "no column " << name;
  return NAN;
}

// 4 x 4 x 16 cells of 0.1 m (0.4 x 0.4 x 1.6 m), walls; water below z = 0.85 (aligned with the 4
// sub-cell samples: the cut cell is exactly half full), optionally a box raising the surface.
rb::EulerConfig pool(bool raised) {
  rb::EulerConfig e = rb::test::water_grid_config({4, 4, 16}, 0.1, 30.0);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.85});
  // Raised: the columns x < 0.2, y < 0.2 (cells i, j in {0, 1}) hold water up to z = 1.05.
  if (raised) e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.2, 0.2, 1.05}, 0});
  e.gauges.push_back({"in", 0.05, 0.05});
  e.gauges.push_back({"out", 0.35, 0.35});
  return e;
}

}  // namespace

TEST(WaveMetrics, GridIsSplitAlongZOnTwoRanks) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, pool(false), rb::Vec3{0, 0, -9.81});
  if (size == 2) {
    // Otherwise this test file would not exercise the column reduction across ranks.
    EXPECT_EQ(water->begin()[0], 0);
    EXPECT_EQ(water->end()[0], 4);
    EXPECT_EQ(water->end()[1] - water->begin()[1], 4);
    // Split along z (the only axis with room for 2 × 3 cells), where the water's cost balances
    // (euler.decomposition: water), not necessarily 8 + 8: each rank holds part of every column.
    EXPECT_GT(water->end()[2] - water->begin()[2], 2);
    EXPECT_LT(water->end()[2] - water->begin()[2], 14);
  }
}

TEST(WaveMetrics, StillPoolHasZeroWaveHeight) {
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, pool(false), rb::Vec3{0, 0, -9.81});
  rb::euler::WaveMetrics wave(MPI_COMM_WORLD, water, rb::WaveMetricsConfig{});
  rb::HistoryRow row0;
  wave.history(row0);  // takes d = the initial depth
  EXPECT_EQ(column(row0, "eta_max_m"), 0.0);
  EXPECT_EQ(column(row0, "eta_min_m"), 0.0);
  EXPECT_EQ(column(row0, "eta_in_m"), 0.0);
  EXPECT_TRUE(std::isnan(column(row0, "wave_arrival_y_min_s")));
  // The well-balanced still pool stays still: η at round-off after 50 steps.
  rb::test::WaterRunner run{*water};
  for (int n = 0; n < 50; ++n) {
    run.step();
    rb::StepContext s;
    s.t = run.t - run.dt_prev, s.dt = run.dt_prev;
    wave.advance(s);
  }
  rb::HistoryRow row;
  wave.history(row);
  EXPECT_LT(std::abs(column(row, "eta_max_m")), 1e-9);
  EXPECT_LT(std::abs(column(row, "eta_min_m")), 1e-9);
  EXPECT_TRUE(std::isnan(column(row, "wave_arrival_y_max_s")));
  // The still depth itself: 8 full cells and a half one, 0.85 m, in every column.
  for (double d : wave.still_depth()) EXPECT_NEAR(d, 0.85, 1e-14);
}

TEST(WaveMetrics, StillLevelGivesTheStillDepth) {
  // With metrics.wave.still_level = 0.85 m, d = h Σ θ clamp((L − z_k)/h, 0, 1) = 0.85 m: a still
  // pool at that level has η = 0 at t = 0 (to round-off of the two sums).
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, pool(false), rb::Vec3{0, 0, -9.81});
  rb::WaveMetricsConfig cfg;
  cfg.still_level = 0.85;
  rb::euler::WaveMetrics wave(MPI_COMM_WORLD, water, cfg);
  rb::HistoryRow row;
  wave.history(row);
  EXPECT_NEAR(column(row, "eta_max_m"), 0.0, 1e-14);
  EXPECT_NEAR(column(row, "eta_min_m"), 0.0, 1e-14);
}

TEST(WaveMetrics, RaisedSurfaceOverTheStillLevel) {
  // Water up to z = 1.05 in the columns x < 0.2, y < 0.2, the still level 0.85: η = 0.2 m there,
  // 0 elsewhere. Those columns touch the y_min end (j = 0) but not the y_max end.
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, pool(true), rb::Vec3{0, 0, -9.81});
  rb::WaveMetricsConfig cfg;
  cfg.still_level = 0.85;
  cfg.arrival_threshold = 0.05;
  {
    rb::euler::WaveMetrics wave(MPI_COMM_WORLD, water, cfg);
    rb::HistoryRow row;
    wave.history(row);
    EXPECT_NEAR(column(row, "eta_max_m"), 0.2, 1e-13);
    EXPECT_NEAR(column(row, "eta_min_m"), 0.0, 1e-13);
    EXPECT_NEAR(column(row, "eta_max_outside_splash_m"), 0.2, 1e-13);  // no splash zone
    EXPECT_NEAR(column(row, "eta_in_m"), 0.2, 1e-13);
    EXPECT_NEAR(column(row, "eta_out_m"), 0.0, 1e-13);
    EXPECT_NEAR(column(row, "eta_abs_max_y_min_m"), 0.2, 1e-13);
    EXPECT_NEAR(column(row, "eta_abs_max_y_max_m"), 0.0, 1e-13);
    EXPECT_EQ(column(row, "wave_arrival_y_min_s"), 0.0);  // above the threshold in the first row
    EXPECT_TRUE(std::isnan(column(row, "wave_arrival_y_max_s")));
    EXPECT_NEAR(column(row, "eta_max_running_m"), 0.2, 1e-13);
    EXPECT_EQ(column(row, "eta_max_running_t_s"), 0.0);
  }
  // The metrics' history row with a splash zone [0, x_max] × [0, y_max] (m).
  const auto with_zone = [&](double x_max, double y_max) {
    rb::WaveMetricsConfig z = cfg;
    z.has_splash_zone = true;
    z.splash_x_min = 0.0, z.splash_x_max = x_max, z.splash_y_min = 0.0, z.splash_y_max = y_max;
    rb::euler::WaveMetrics wave(MPI_COMM_WORLD, water, z);
    rb::HistoryRow row;
    wave.history(row);
    return row;
  };
  {
    // A splash zone over the raised columns (centres x, y = 0.05, 0.15): outside it, η = 0.
    const rb::HistoryRow row = with_zone(0.2, 0.2);
    EXPECT_NEAR(column(row, "eta_max_m"), 0.2, 1e-13);
    EXPECT_NEAR(column(row, "eta_max_outside_splash_m"), 0.0, 1e-13);
  }
  {
    // A zone covering only one of the four raised columns (centre 0.05, 0.05) changes nothing.
    const rb::HistoryRow row = with_zone(0.1, 0.1);
    EXPECT_NEAR(column(row, "eta_max_outside_splash_m"), 0.2, 1e-13);
  }
}

TEST(WaveMetrics, SplashZoneAroundTheBlocks) {
  // Block material (φ = 0.3) in one cell of column (0, 0), k = 2, of the raised pool: with a margin
  // of 0 only that column is splash zone (the other three raised columns still give 0.2 m); with a
  // margin of one cell (0.1 m) the four raised columns are, and outside them η = 0.
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, pool(true), rb::Vec3{0, 0, -9.81});
  const rb::euler::LocalBox& b = water->local_box();
  double* phi = water->solid_fraction();
  if (b.os[0] == 0 && b.os[1] == 0 && b.os[2] <= 2 && 2 < b.oe[2]) phi[b.idx(0, 0, 2)] = 0.3;
  rb::WaveMetricsConfig cfg;
  cfg.still_level = 0.85;
  for (double margin : {0.0, 0.1}) {
    rb::WaveMetricsConfig c = cfg;
    c.splash_margin = margin;
    rb::euler::WaveMetrics wave(MPI_COMM_WORLD, water, c);
    rb::HistoryRow row;
    wave.history(row);
    EXPECT_NEAR(column(row, "eta_max_m"), 0.2, 1e-13) << margin;
    EXPECT_NEAR(column(row, "eta_max_outside_splash_m"), margin == 0.0 ? 0.2 : 0.0, 1e-13) << margin;
  }
  {
    // Block material in column (3, 3), far from the raised columns, with a one-cell margin: they
    // stay outside the zone.
    std::fill(phi, phi + b.size(), 0.0);
    if (b.oe[0] == 4 && b.oe[1] == 4 && b.os[2] <= 2 && 2 < b.oe[2]) phi[b.idx(3, 3, 2)] = 1.0;
    rb::WaveMetricsConfig c = cfg;
    c.splash_margin = 0.1;
    rb::euler::WaveMetrics wave(MPI_COMM_WORLD, water, c);
    rb::HistoryRow row;
    wave.history(row);
    EXPECT_NEAR(column(row, "eta_max_outside_splash_m"), 0.2, 1e-13);
  }
}

TEST(WaveMetrics, RunningMaximumOfASyntheticSequence) {
  rb::euler::RunningMax m;
  const double t[] = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  const double v[] = {0.0, 0.3, NAN, 0.7, 0.7, 0.2};
  for (int k = 0; k < 6; ++k) m.add(t[k], v[k]);
  EXPECT_EQ(m.value, 0.7);
  EXPECT_EQ(m.t, 0.3);  // the first of two equal maxima
}

TEST(WaveMetrics, ArrivalInterpolatesBetweenTheBracketingRows) {
  rb::euler::Arrival a;
  a.threshold = 0.05;
  a.add(0.0, 0.0);
  a.add(1.0, 0.02);
  EXPECT_TRUE(std::isnan(a.t));
  a.add(2.0, 0.08);  // crosses 0.05 a half of the way from t = 1 to t = 2
  EXPECT_DOUBLE_EQ(a.t, 1.5);
  a.add(3.0, 0.5);
  a.add(4.0, 0.0);
  EXPECT_DOUBLE_EQ(a.t, 1.5);  // the first arrival is kept
  rb::euler::Arrival b;
  b.threshold = 0.05;
  b.add(0.7, 0.1);  // above the threshold in the first row: that row's time
  EXPECT_EQ(b.t, 0.7);
}
