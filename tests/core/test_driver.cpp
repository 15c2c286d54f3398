// The explicit driver, checked on modules whose exact discrete behaviour is known:
//  * free fall: central difference integrates a constant acceleration exactly, also with a
//    varying step, so x(t) = ½ g t² and the energy ledger balances to round-off;
//  * harmonic oscillator: the scheme's discrete frequency is ω_h = (2/Δt) asin(ωΔt/2), stable
//    iff ωΔt ≤ 2 — the bound the Gershgorin stable step relies on;
//  * faults, step limits, growth limit, and the rank reduction of the stable step.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/ledger.hpp"
#include "io/run_outputs.hpp"

namespace fs = std::filesystem;

namespace {

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

rb::CaseConfig make_config(const std::string& name, double end_time) {
  rb::CaseConfig c;
  c.name = name;
  c.file = "<test>";
  c.time.end_time = end_time;
  c.time.cfl = 1.0;
  c.time.dt_growth = 10.0;
  c.time.dt_max = 1e9;
  c.output.dir = (fs::temp_directory_path() / ("rb_test_driver_" + name)).string();
  c.output.history_interval = 0;
  c.output.field_interval = 0;
  c.output.progress_interval = 1e9;
  c.effective_yaml = "case: {name: " + name + "}";
  if (rank() == 0) fs::remove_all(c.output.dir);
  MPI_Barrier(MPI_COMM_WORLD);
  return c;
}

// One particle falling under gravity g along z; the stable "bound" varies with t to make the step vary.
class FreeFall : public rb::Module {
 public:
  double g = -9.81, m = 2.0;
  double z = 0, v_half = 0, a = 0, t = 0, dt_prev = 0;
  bool vary = true;
  std::string name() const override { return "freefall"; }
  bool has_dynamics() const override { return true; }
  rb::StableStep stable_step() const override {
    return {vary ? 1e-3 * (1.0 + 0.9 * std::sin(40.0 * t)) : 1e-3, "freefall", "particle"};
  }
  void compute_forces(const rb::StepContext&) override { a = g; }
  void advance(const rb::StepContext& s) override {
    v_half += s.dt_mid() * a;
    z += s.dt * v_half;
    t = s.t + s.dt;
    dt_prev = s.dt;
  }
  void energy(rb::Ledger& l) const override {
    const double v = v_half + 0.5 * dt_prev * g;  // v(n) from v(n-1/2) and a(n) = g
    l.add("Ek", rb::Ledger::Role::Stored, 0.5 * m * v * v);
    l.add("Ep", rb::Ledger::Role::Stored, -m * g * z);
  }
};

// Unit-mass oscillators x'' = -ω² x; `claimed` scales the bound it reports (1: the true 2/ω).
class Oscillator : public rb::Module {
 public:
  double omega = 1.0, claimed = 1.0, x = 1.0, v_half = 0.0, a = 0.0;
  long fail_at_step = -1, step = 0;
  std::vector<double> crossings;  ///< times of downward zero crossings
  double t = 0;
  std::string name() const override { return "oscillator"; }
  bool has_dynamics() const override { return true; }
  rb::StableStep stable_step() const override { return {claimed * 2.0 / omega, "oscillator.exact", "dof 0"}; }
  void compute_forces(const rb::StepContext&) override { a = -omega * omega * x; }
  void advance(const rb::StepContext& s) override {
    v_half += s.dt_mid() * a;
    const double x_old = x;
    x += s.dt * v_half;
    if (x_old > 0 && x <= 0) crossings.push_back(s.t + s.dt * x_old / (x_old - x));
    t = s.t + s.dt;
    ++step;
    if (step == fail_at_step) x = NAN;
  }
  std::optional<rb::HealthFault> check_health() const override {
    if (!std::isfinite(x)) return rb::HealthFault{"NaN in displacement", "dof 0", {1, 2, 3}, x};
    if (std::abs(x) > 1e6) return rb::HealthFault{"displacement beyond 1e6 m", "dof 0", {1, 2, 3}, x};
    return std::nullopt;
  }
  void history(rb::HistoryRow& r) const override { r.set("x_m", x); }
};

}  // namespace

TEST(Driver, FreeFallIsExactWithVaryingStepAndTheLedgerBalances) {
  auto cfg = make_config("freefall", 0.5);
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  auto ff = std::make_shared<FreeFall>();
  d.add(ff);
  const rb::RunSummary s = d.run();
  EXPECT_EQ(s.stop_reason, "end time reached");
  EXPECT_DOUBLE_EQ(s.t, 0.5);  // the last step is cut to land on end_time
  EXPECT_NEAR(ff->z, 0.5 * ff->g * 0.25, 1e-12 * 1.3);
  EXPECT_LT(s.energy_error_rel, 1e-12);
  EXPECT_GT(s.steps, 300);  // the step varied between 1e-4 and 1.9e-3 s
}

TEST(Driver, CentralDifferenceHasTheDiscreteOscillatorFrequency) {
  for (double omega_dt : {0.1, 0.5, 1.0, 1.9}) {
    auto cfg = make_config("osc", 200.0);
    rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
    rb::Driver d(MPI_COMM_WORLD, cfg, out);
    auto o = std::make_shared<Oscillator>();
    o->claimed = omega_dt / 2.0;  // dt = claimed · 2/ω = omega_dt / ω (cfl = 1)
    d.add(o);
    d.run();
    ASSERT_GE(o->crossings.size(), 10u);
    const double period = (o->crossings.back() - o->crossings.front()) / double(o->crossings.size() - 1);
    const double dt = omega_dt / o->omega;
    const double omega_h = 2.0 / dt * std::asin(o->omega * dt / 2.0);
    EXPECT_NEAR(period, 2 * std::numbers::pi / omega_h, 2e-3 * period) << "omega dt = " << omega_dt;
    // With v(1/2) = v(0) + dt/2 a(0) the discrete solution is exactly x_n = cos(ω_h n Δt): bounded by 1.
    EXPECT_LE(std::abs(o->x), 1.0 + 1e-9);
  }
}

TEST(Driver, AStepAboveTwoOverOmegaBlowsUpAndIsStoppedWithADiagnostic) {
  auto cfg = make_config("unstable", 1e4);
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  auto o = std::make_shared<Oscillator>();
  o->claimed = 1.05;  // 5 % above the true stability limit
  d.add(o);
  try {
    d.run();
    FAIL() << "the unstable run was not stopped";
  } catch (const rb::NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("oscillator: displacement beyond 1e6 m"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dof 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("step "), std::string::npos) << msg;
    EXPECT_NE(msg.find("last good state"), std::string::npos) << msg;
  }
  EXPECT_TRUE(fs::exists(cfg.output.dir + "/fault.h5"));
  EXPECT_TRUE(fs::exists(cfg.output.dir + "/state.h5"));
}

TEST(Driver, NaNStopsTheRunNamingStepAndTimeAndTheLastGoodStateIsReadable) {
  auto cfg = make_config("nan", 10.0);
  cfg.output.field_interval = 1.0;
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  auto o = std::make_shared<Oscillator>();
  o->claimed = 0.05;  // dt = 0.1 s
  o->fail_at_step = 37;
  d.add(o);
  std::string msg;
  try {
    d.run();
  } catch (const rb::NumericalError& e) {
    msg = e.what();
  }
  ASSERT_FALSE(msg.empty());
  EXPECT_NE(msg.find("at step 37, t = 3.7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NaN in displacement"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(x = 1, 2, 3 m)"), std::string::npos) << msg;
  // The last good state on disk is the frame at t = 3 s, whole and readable.
  const hid_t f = H5Fopen((cfg.output.dir + "/state.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  double t = -1;
  const hid_t a = H5Aopen(f, "time_s", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_DOUBLE, &t);
  H5Aclose(a);
  H5Fclose(f);
  EXPECT_NEAR(t, 3.0, 1e-9);
}

TEST(Driver, StepLimitAndGrowthLimit) {
  auto cfg = make_config("limit", 1e9);
  cfg.time.max_steps = 25;
  cfg.time.dt_growth = 1.1;
  cfg.time.cfl = 0.9;
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  struct Jump : Oscillator {
    std::vector<double> dts;
    rb::StableStep stable_step() const override { return {step < 5 ? 1e-3 : 1.0, "jump", ""}; }
    void advance(const rb::StepContext& s) override {
      dts.push_back(s.dt);
      Oscillator::advance(s);
    }
  };
  auto j = std::make_shared<Jump>();
  j->omega = 1e-3;
  d.add(j);
  const rb::RunSummary s = d.run();
  EXPECT_EQ(s.steps, 25);
  EXPECT_EQ(s.stop_reason, "step limit reached");
  EXPECT_DOUBLE_EQ(j->dts[0], 0.9e-3);  // f × bound
  for (std::size_t i = 1; i < j->dts.size(); ++i) EXPECT_LE(j->dts[i], 1.1 * j->dts[i - 1] * (1 + 1e-15));
  EXPECT_NEAR(j->dts.back(), 0.9e-3 * std::pow(1.1, 20), 1e-12);
}

TEST(Driver, StableStepIsTheMinimumOverRanksAndSaysWhere) {
  int r = 0, n = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  auto cfg = make_config("ranks", 1.0);
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  struct PerRank : rb::Module {
    double dt;
    std::string where;
    std::string name() const override { return "perrank"; }
    bool has_dynamics() const override { return true; }
    rb::StableStep stable_step() const override { return {dt, "perrank", where}; }
  };
  auto m = std::make_shared<PerRank>();
  m->dt = double(n - r);  // the last rank holds the smallest bound
  m->where = "rank " + std::to_string(r);
  d.add(m);
  const rb::StableStep s = d.global_stable_step();
  EXPECT_DOUBLE_EQ(s.dt, 1.0);
  EXPECT_EQ(s.where, "rank " + std::to_string(n - 1));
}

TEST(Driver, HistoryRowsAtTheInterval) {
  auto cfg = make_config("history", 1.0);
  cfg.output.history_interval = 0.1;
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  auto o = std::make_shared<Oscillator>();
  o->claimed = 0.0125;  // dt = 0.025 s: 4 steps per row
  d.add(o);
  d.run();
  if (rank() != 0) return;
  std::ifstream csv(cfg.output.dir + "/history.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,dt_s,step,x_m", 0), 0u) << header;
  int rows = 0;
  const double dt = 0.025, omega_h = 2.0 / dt * std::asin(dt / 2.0);
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
    EXPECT_NEAR(v[0], 0.1 * rows, 1e-9);
    // The discrete solution of x'' = -x from x = 1, v = 0 is x_n = cos(ω_h t_n) exactly; the
    // column is summed over the ranks, each of which runs the same oscillator.
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    EXPECT_NEAR(v[3], size * std::cos(omega_h * v[0]), 1e-12);
    ++rows;
  }
  EXPECT_EQ(rows, 11);
}

TEST(Driver, TheRunReportsEachModulesWallTimeAndTheyAddUpToTheLoop) {
  // A module that spins 1 ms in every advance beside a free fall that costs microseconds: the
  // summary's per-module times (the largest over the ranks) must give the spinner at least its
  // 1 ms per step, the free fall less, and with the rest of the loop ("driver") add up to the
  // loop's wall time, which lies within the run's (to the ranks' imbalance).
  struct Spinner : rb::Module {
    std::string name() const override { return "spinner"; }
    bool has_dynamics() const override { return true; }
    rb::StableStep stable_step() const override { return {1e-3, "spinner", "-"}; }
    void advance(const rb::StepContext&) override {
      const double t0 = MPI_Wtime();
      while (MPI_Wtime() - t0 < 1e-3) {
      }
    }
  };
  auto cfg = make_config("module_wall", 0.05);
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  auto ff = std::make_shared<FreeFall>();
  ff->vary = false;
  d.add(ff);
  d.add(std::make_shared<Spinner>());
  const rb::RunSummary s = d.run();
  ASSERT_EQ(s.module_wall_s.size(), 3u);
  EXPECT_EQ(s.module_wall_s[0].first, "freefall");
  EXPECT_EQ(s.module_wall_s[1].first, "spinner");
  EXPECT_EQ(s.module_wall_s[2].first, "driver");
  double sum = 0;
  for (const auto& [name, w] : s.module_wall_s) {
    EXPECT_GE(w, 0.0) << name;
    sum += w;
  }
  EXPECT_GE(s.module_wall_s[1].second, 1e-3 * double(s.steps));
  EXPECT_LT(s.module_wall_s[0].second, s.module_wall_s[1].second);
  // Each entry is a maximum over the ranks: one entry is at most the loop's wall time, and their
  // sum at most R times it (Σ_m max_r t_mr ≤ Σ_r Σ_m t_mr ≤ R wall). Measured on a loaded machine
  // with 2 ranks: 1.11 x the wall time.
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  for (const auto& [name, w] : s.module_wall_s) EXPECT_LE(w, 1.05 * s.wall_s + 1e-3) << name;
  EXPECT_LE(sum, 1.05 * ranks * s.wall_s + 1e-3);
  EXPECT_GE(sum, 0.5 * s.wall_s);  // the loop is the run's bulk (50 steps of >= 1 ms)
}

TEST(Driver, AModuleThatBooksALedgerTermOnOneRankOnlyStopsTheRun) {
  // The ledger and the history columns are summed over the ranks by position. A module that adds
  // a term on rank 0 only misaligns the sums (session 9: the coupling's two terms, added on rank 0
  // only, came out doubled on 2 ranks); the driver now refuses such a ledger. On one rank there is
  // nothing to misalign.
  struct RankZeroOnly : rb::Module {
    std::string name() const override { return "rank_zero_only"; }
    bool has_dynamics() const override { return false; }
    void energy(rb::Ledger& l) const override {
      if (rank() == 0) l.add("only_here", rb::Ledger::Role::Stored, 1.0);
    }
  };
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  auto cfg = make_config("rank_zero_only", 0.01);
  rb::io::FileOutputs out(MPI_COMM_WORLD, cfg);
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(std::make_shared<FreeFall>());
  d.add(std::make_shared<RankZeroOnly>());
  if (ranks == 1) {
    EXPECT_NO_THROW(d.run());
    return;
  }
  try {
    d.run();
    ADD_FAILURE() << "a ledger term on rank 0 only was accepted";
  } catch (const rb::Error& e) {
    EXPECT_NE(std::string(e.what()).find("energy-ledger terms"), std::string::npos) << e.what();
  }
}
