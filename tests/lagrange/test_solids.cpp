// Tests of the Lagrangian block dynamics (src/lagrange/solids.*), run through the real driver.
// Every expected value is an independent truth:
//  * free fall: central difference integrates a constant acceleration exactly, so every node
//    sits at X + ½ g t², the block carries no stress and the ledger balances to round-off;
//  * a freely spinning block: angular momentum Σ m x(n+1) × v(n+½) is an exact invariant of the
//    central-difference scheme with torque-free internal forces; energy is conserved;
//  * waves: the step front of a bar on rollers travels at c_d = √((λ+2μ)/ρ), in a free slender
//    bar at c0 = √(E/ρ); the driven end works at the impedance rate ρ c A v0²;
//  * the first axial mode of a free–free bar has f1 = c0 / (2L);
//  * a freely vibrating block conserves Ek + Es (and, with bulk viscosity, Ek + Es + D);
//  * stability: the automatic step is stable, a step 10 % above the true 2/ω_max (eigenvalues of
//    the finite-difference tangent of the internal forces and masses ρh³/8 per element corner,
//    both computed here) blows up and the driver names the module;
//  * an inverted element is reported with its element id, block id and centroid.
// Meshes live on rank 0 (as in the module); every rank runs the driver.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop

#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "io/run_outputs.hpp"
#include "lagrange/solids.hpp"
#include "../support/test_helpers.hpp"

namespace fs = std::filesystem;
using namespace rb;
using namespace rb::lagrange;

namespace {

// Rock of DESIGN.md §2.2, and its wave speeds written out here: λ = μ = 4 GPa.
constexpr double kE = 10e9, kNu = 0.25, kRho = 2500;
const double kCd = std::sqrt((4e9 + 2 * 4e9) / kRho);  // 2190.89 m/s
const double kC0 = std::sqrt(kE / kRho);               // 2000 m/s
StVenantKirchhoff rock() { return StVenantKirchhoff::from_young_poisson(kE, kNu, kRho); }

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

/// One brick on rank 0, nothing elsewhere.
BlockMesh brick(Vec3 lo, Vec3 hi, std::array<long, 3> cells, std::int32_t material = 0) {
  BlockMesh m;
  if (rank() == 0) m.add_brick(lo, hi, cells, material);
  return m;
}

SolidsOptions no_gravity(bool bulk_viscosity) {
  SolidsOptions o;
  o.gravity_m_s2 = {0, 0, 0};
  if (!bulk_viscosity) o.bulk_viscosity.reset();
  return o;
}

CaseConfig config(const std::string& name, double end_time, long max_steps = 0) {
  CaseConfig c = rb::test::run_config("rb_test_solids_", name, end_time, max_steps);
  if (rank() == 0) fs::remove_all(c.output.dir);
  MPI_Barrier(MPI_COMM_WORLD);
  return c;
}

using rb::test::column;
using rb::test::MemoryOutputs;
using rb::test::NullSink;

// Keeps a copy of the "blocks" piece's cell data.
class CaptureSink final : public FieldSink {
 public:
  std::map<std::string, std::vector<std::vector<double>>> cell, point;
  void image(const ImagePiece&) override {}
  void mesh(const MeshPiece& p) override {
    for (const auto& a : p.cell_data)
      for (const auto& c : a.components) cell[a.name].emplace_back(c.begin(), c.end());
    for (const auto& a : p.point_data)
      for (const auto& c : a.components) point[a.name].emplace_back(c.begin(), c.end());
  }
};

// Forwards every phase to the solids; optionally forces the step (dt = cfl × forced_bound) and
// calls `after` once a step is complete (x(n+1), v(n+½) at t(n+1) = s.t + s.dt).
class Probe final : public Module {
 public:
  explicit Probe(std::shared_ptr<Solids> s) : s_(std::move(s)) {}
  double forced_bound = 0;  // s; 0: the module's own bound
  std::function<void(const Solids&, const StepContext&)> after;
  std::string name() const override { return s_->name(); }
  bool has_dynamics() const override { return s_->has_dynamics(); }
  StableStep stable_step() const override {
    if (forced_bound > 0) return {forced_bound, "lagrange.gershgorin", "forced by the test"};
    return s_->stable_step();
  }
  void compute_forces(const StepContext& c) override { s_->compute_forces(c); }
  void advance(const StepContext& c) override {
    s_->advance(c);
    if (after) after(*s_, c);
  }
  std::optional<HealthFault> check_health() const override { return s_->check_health(); }
  void energy(Ledger& l) const override { s_->energy(l); }
  void history(HistoryRow& r) const override { s_->history(r); }
  void write_fields(FieldSink& f) const override { s_->write_fields(f); }

 private:
  std::shared_ptr<Solids> s_;
};

struct RunResult {
  RunSummary summary;
  std::vector<HistoryRow> rows;
};
RunResult run(const CaseConfig& cfg, std::shared_ptr<Module> m) {
  MemoryOutputs out;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(std::move(m));
  RunResult r;
  r.summary = d.run();
  r.rows = out.rows;
  return r;
}

double total_energy(const SolidsSummary& E) { return E.kinetic + E.potential + E.strain + E.bulk_viscosity - E.work; }

Eigen::Vector3d angular_momentum(const Solids& s, const Eigen::Vector3d& about) {
  Eigen::Vector3d L = Eigen::Vector3d::Zero();
  const auto x = s.positions();
  const auto v = s.velocities();
  for (std::size_t n = 0; n < std::size_t(s.n_nodes()); ++n) {
    const Eigen::Vector3d r = Eigen::Vector3d(x.x[n], x.y[n], x.z[n]) - about;
    L += s.nodal_mass()[n] * r.cross(Eigen::Vector3d(v.x[n], v.y[n], v.z[n]));
  }
  return L;
}

// Time at which `v` first reaches `level`, linear between samples (t_k, v_k).
double first_crossing(const std::vector<double>& t, const std::vector<double>& v, double level) {
  for (std::size_t k = 1; k < v.size(); ++k)
    if (v[k - 1] < level && v[k] >= level) return t[k - 1] + (level - v[k - 1]) / (v[k] - v[k - 1]) * (t[k] - t[k - 1]);
  return NAN;
}

}  // namespace

// ---- rigid motion -----------------------------------------------------------------------------

TEST(Solids, FreeBlocksFallAtHalfGTSquaredWithoutStressAndTheLedgerBalances) {
  // Two blocks of different materials, far from the origin, in an oblique gravity field: both fall
  // as rigid bodies. The real file outputs are used (history.csv, blocks.pvd).
  const Vec3 g{0.4, -0.3, -9.81};
  BlockMesh mesh;
  if (rank() == 0) {
    mesh.add_brick({150, -80, 300}, {151, -79, 301}, {2, 2, 2}, 0);
    mesh.add_brick({153, -80, 300}, {154.5, -79, 300.5}, {3, 2, 1}, 1);
  }
  SolidsOptions opt;
  opt.gravity_m_s2 = g;
  const auto glass = StVenantKirchhoff::from_young_poisson(78.5e9, 0.3, 1800);
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, mesh, std::vector{rock(), glass}, opt);
  EXPECT_TRUE(s->has_dynamics());
  CaseConfig cfg = config("freefall", 0.2);
  cfg.output.history_interval = 0.05;
  cfg.output.field_interval = 0.1;
  io::FileOutputs out(MPI_COMM_WORLD, cfg);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s);
  const RunSummary sum = d.run();
  EXPECT_EQ(sum.stop_reason, "end time reached");
  EXPECT_EQ(sum.last_limit.who, "lagrange.gershgorin");
  EXPECT_GT(sum.steps, 1000);
  // Round-off: positions 300 m from the origin carry ulp(300 m) ≈ 6e-14 m per step.
  EXPECT_LT(sum.energy_error_rel, 1e-11);
  if (rank() != 0) return;

  const double t = 0.2;
  double worst = 0;
  for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
    worst = std::max({worst, std::abs(s->positions().x[n] - s->mesh().X[n] - 0.5 * g[0] * t * t),
                      std::abs(s->positions().y[n] - s->mesh().Y[n] - 0.5 * g[1] * t * t),
                      std::abs(s->positions().z[n] - s->mesh().Z[n] - 0.5 * g[2] * t * t)});
  }
  std::printf("[free fall] %ld steps; max |x - X - g t^2/2| = %.3g m; ledger error %.3g\n", sum.steps, worst,
              sum.energy_error_rel);
  EXPECT_LT(worst, 1e-10);
  // Mass of each material: ρ V.
  double m_total = 0;
  for (double m : s->nodal_mass()) m_total += m;
  EXPECT_NEAR(m_total, 2500.0 * 1.0 + 1800.0 * 0.75, 1e-9 * m_total);

  CaptureSink cap;
  s->write_fields(cap);
  double vm = 0;
  for (double v : cap.cell.at("von_mises_Pa")[0]) vm = std::max(vm, v);
  std::printf("[free fall] max von Mises stress %.3g Pa (a block resting on its base: rho g L = %.3g Pa)\n", vm,
              2500 * 9.81);
  EXPECT_LT(vm, 1e-9 * kE);
  ASSERT_EQ(cap.cell.at("cauchy_stress_Pa").size(), 6u);
  EXPECT_EQ(cap.point.at("velocity_m_s").size(), 3u);
  EXPECT_NEAR(cap.point.at("displacement_m")[2][0], 0.5 * g[2] * t * t, 1e-10);
  EXPECT_LT(s->summary().strain, 1e-12 * s->summary().kinetic);

  // The last history row: centre of mass of x(n+1) at t, v̄ of the ledger's state x(n).
  std::ifstream csv(cfg.output.dir + "/history.csv");
  std::string header, line, last;
  std::getline(csv, header);
  while (std::getline(csv, line)) last = line;
  std::map<std::string, double> row;
  std::stringstream hs(header), ls(last);
  for (std::string name, value; std::getline(hs, name, ',') && std::getline(ls, value, ',');)
    row[name] = std::stod(value);
  ASSERT_TRUE(row.count("blocks_com_z_m")) << header;
  // Initial centre of mass, by hand: block 0 (2500 kg) centred at (150.5, -79.5, 300.5),
  // block 1 (1350 kg) at (153.75, -79.5, 300.25).
  const double m0 = 2500, m1 = 1350;
  const double c0[3] = {(m0 * 150.5 + m1 * 153.75) / (m0 + m1), -79.5, (m0 * 300.5 + m1 * 300.25) / (m0 + m1)};
  EXPECT_DOUBLE_EQ(row["t_s"], t);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(row[std::string("blocks_com_") + "xyz"[a] + "_m"], c0[a] + 0.5 * g[std::size_t(a)] * t * t, 1e-10);
  const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  EXPECT_NEAR(row["v_bar_blocks_m_s"], gn * (t - row["dt_s"]), 1e-10);
  EXPECT_NEAR(row["Ek_blocks_J"], 0.5 * (m0 + m1) * std::pow(gn * (t - row["dt_s"]), 2), 1e-9 * row["Ek_blocks_J"]);
  EXPECT_NEAR(row["Ek_rot_blocks_J"], 0.0, 1e-9 * row["Ek_blocks_J"]);
  EXPECT_NEAR(row["blocks_front_x_m"], 154.5 + 0.5 * g[0] * t * t, 1e-10);
  EXPECT_DOUBLE_EQ(row["blocks_mass_kg"], m0 + m1);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(row[std::string("momentum_blocks_") + "xyz"[a] + "_kg_m_s"],
                (m0 + m1) * g[std::size_t(a)] * (t - row["dt_s"]), 1e-9 * (m0 + m1) * gn * t);
  EXPECT_TRUE(fs::exists(cfg.output.dir + "/blocks.pvd"));
}

TEST(Solids, AMeshGivenToTheLastRankIsThatRanksOwnAndFallsFreely) {
  // Without SolidsOptions::distribute the mesh a rank is given is its own part, whichever rank it
  // is: a block given to the last rank alone falls at g t²/2 there, and the history reduces its
  // mass and centre of mass from that rank (on one rank it is rank 0's).
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const bool mine = rank() == size - 1;
  BlockMesh mesh;
  if (mine) mesh.add_brick({0, 0, 10}, {1, 1, 11}, {1, 1, 1}, 0);
  SolidsOptions opt;
  opt.gravity_m_s2 = {0, 0, -9.81};
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, mesh, std::vector{rock()}, opt);
  EXPECT_FALSE(s->distributed());
  EXPECT_TRUE(s->has_dynamics());
  MemoryOutputs out;
  CaseConfig cfg = config("last_rank", 0.1);
  cfg.output.history_interval = 0.1;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s);
  const RunSummary sum = d.run();
  ASSERT_FALSE(out.rows.empty());
  const double t = sum.t, z = column(out.rows.back(), "blocks_com_z_m");
  EXPECT_NEAR(z, 10.5 - 0.5 * 9.81 * t * t, 1e-10);  // central difference: exact for constant g
  EXPECT_NEAR(column(out.rows.back(), "blocks_mass_kg"), 2500.0, 1e-9);
  if (mine) {
    EXPECT_EQ(s->owned_block_count(), 1u);
  }
}

TEST(Solids, SpinningFreeBlockConservesAngularMomentumExactlyAndEnergy) {
  // 1 m cube, 3×3×3 elements, ω = 50 rad/s about an oblique axis through its centre (corner speed
  // 43 m/s, centrifugal stress ≈ ρ ω² r² ≈ 3 MPa), 10⁴ steps at the automatic step (≈ 8 turns).
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, brick({0, 0, 0}, {1, 1, 1}, {3, 3, 3}), std::vector{rock()},
                                    no_gravity(true));
  const Eigen::Vector3d c(0.5, 0.5, 0.5), w = 50.0 * Eigen::Vector3d(1, 2, 3).normalized();
  for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
    const Eigen::Vector3d r = Eigen::Vector3d(s->mesh().X[n], s->mesh().Y[n], s->mesh().Z[n]) - c;
    const Eigen::Vector3d v = w.cross(r);
    s->velocities().x[n] = v(0), s->velocities().y[n] = v(1), s->velocities().z[n] = v(2);
  }
  s->evaluate_state();
  const double E0 = total_energy(s->summary());
  const Eigen::Vector3d L0 = angular_momentum(*s, c);
  auto probe = std::make_shared<Probe>(s);
  double es_max = 0, de_max = 0;
  long steps = 0;
  probe->after = [&](const Solids& so, const StepContext&) {
    ++steps;
    const SolidsSummary E = so.summary();
    es_max = std::max(es_max, E.strain);
    de_max = std::max(de_max, std::abs(total_energy(E) - E0));
  };
  const RunResult r = run(config("spin", 1e9, 10000), probe);
  EXPECT_EQ(r.summary.steps, 10000);
  if (rank() != 0) return;
  const Eigen::Vector3d L = angular_momentum(*s, c);
  const double turns = w.norm() * r.summary.t / (2 * M_PI);
  std::printf("[spin] %.2f turns in 1e4 steps (w dt = %.2e); |L - L0|/|L0| = %.2e; max |E - E0|/E0 = %.2e "
              "(bulk viscosity %.2e of E0); max Es/E0 = %.2e\n",
              turns, w.norm() * r.summary.t / 1e4, (L - L0).norm() / L0.norm(), de_max / E0,
              s->summary().bulk_viscosity / E0, es_max / E0);
  EXPECT_GT(turns, 5);
  EXPECT_LT((L - L0).norm(), 1e-10 * L0.norm());
  EXPECT_LT(de_max, 5e-3 * E0);
  // Strain energy stays at the centrifugal level: stress ≤ ρ ω² r_max² with r_max² ≤ ¾ m², energy
  // density ≤ σ²/(2μ) (a generous bound, ×2 for the dynamic overshoot).
  const double sigma = kRho * w.squaredNorm() * 0.75;
  EXPECT_LT(es_max, 2 * sigma * sigma / (2 * 4e9) * 1.0);
  // No net momentum, so no translational kinetic energy.
  const Vec3 p = s->summary().momentum_kg_m_s;
  EXPECT_LT(std::hypot(p[0], p[1], p[2]), 1e-12 * L0.norm());
  EXPECT_LT(s->summary().translational, 1e-20 * E0);
}

// ---- waves ----------------------------------------------------------------------------------------

namespace {

struct WaveRun {
  double arrival_s = NAN;  // half-amplitude arrival at the station
  double work_J = NAN, ek_J = NAN, es_J = NAN, t_end = NAN, ledger_rel = NAN;
  double lateral_drift_m = 0;
};

// A bar along x of nx × ny × nz unit cubes, pushed at x = 0 with vx = v0 from t = 0; records the
// mean vx of the nodes at x = station.
WaveRun wave_run(const char* name, long nx, long ny, long nz, bool rollers, double station, double t_end,
                 bool bulk_viscosity) {
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD,
                                    brick({0, 0, 0}, {double(nx), double(ny), double(nz)}, {nx, ny, nz}),
                                    std::vector{rock()}, no_gravity(bulk_viscosity));
  const double v0 = 1.0;  // m/s: strain v0/c ≈ 5e-4
  std::vector<std::size_t> at_station;
  for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
    const double X = s->mesh().X[n], Y = s->mesh().Y[n], Z = s->mesh().Z[n];
    std::uint8_t dofs = 0;
    if (X == 0.0) dofs |= kFixX;
    if (rollers && (Y == 0.0 || Y == double(ny))) dofs |= kFixY;
    if (rollers && (Z == 0.0 || Z == double(nz))) dofs |= kFixZ;
    if (dofs) s->constrain(Index(n), dofs, {X == 0.0 ? v0 : 0.0, 0.0, 0.0});
    if (X == station) at_station.push_back(n);
  }
  auto probe = std::make_shared<Probe>(s);
  std::vector<double> t, v;
  WaveRun w;
  probe->after = [&](const Solids& so, const StepContext& c) {
    double sum = 0;
    for (std::size_t n : at_station) sum += so.velocities().x[n];
    t.push_back(c.t + 0.5 * c.dt);  // v(n+½) belongs to the half step
    v.push_back(at_station.empty() ? 0.0 : sum / double(at_station.size()));
  };
  const RunResult r = run(config(name, t_end), probe);
  w.ledger_rel = r.summary.energy_error_rel;
  if (rank() != 0) return w;
  w.arrival_s = first_crossing(t, v, 0.5 * v0);
  const SolidsSummary E = s->summary();
  w.work_J = E.work, w.ek_J = E.kinetic, w.es_J = E.strain;
  w.t_end = r.summary.t - column(r.rows.back(), "dt_s");  // the ledger's state: t − dt
  for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
    const auto fixed = s->constraints()[n];
    if (fixed & kFixY) w.lateral_drift_m = std::max(w.lateral_drift_m, std::abs(s->positions().y[n] - s->mesh().Y[n]));
    if (fixed & kFixZ) w.lateral_drift_m = std::max(w.lateral_drift_m, std::abs(s->positions().z[n] - s->mesh().Z[n]));
  }
  return w;
}

}  // namespace

TEST(Solids, StepFrontInBarOnRollersTravelsAtDilatationalSpeed) {
  // 200 × 2 × 2 unit cubes, lateral faces on rollers: uniaxial strain, c_d = √((λ+2μ)/ρ).
  const double station = 150, t_end = 170 / kCd;
  for (bool bv : {false, true}) {
    const WaveRun w = wave_run(bv ? "rollers_bv" : "rollers", 200, 2, 2, true, station, t_end, bv);
    if (rank() != 0) continue;
    const double c = station / w.arrival_s;
    // The driven end works at the impedance rate: W = ρ c_d A v0² t, half of it kinetic.
    const double W = kRho * kCd * 4.0 * 1.0 * w.t_end;
    std::printf("[rollers%s] front speed %.2f m/s vs c_d %.2f m/s (error %+.3f %%); work %.4g J vs rho c A v0^2 t "
                "%.4g J (%+.2f %%), Ek/W = %.3f, ledger error %.2e\n",
                bv ? ", bulk viscosity" : "", c, kCd, 100 * (c / kCd - 1), w.work_J, W, 100 * (w.work_J / W - 1),
                w.ek_J / w.work_J, w.ledger_rel);
    EXPECT_NEAR(c, kCd, 0.01 * kCd);
    EXPECT_NEAR(w.work_J, W, 0.02 * W);
    EXPECT_EQ(w.lateral_drift_m, 0.0);  // rollers hold exactly
    if (!bv) {
      EXPECT_NEAR(w.ek_J, 0.5 * w.work_J, 0.02 * w.work_J);
    }
    EXPECT_LT(w.ledger_rel, 0.01);
  }
}

TEST(Solids, StepFrontInFreeSlenderBarTravelsAtBarSpeed) {
  // 200 × 1 × 1 unit cubes, lateral faces free: uniaxial stress, c0 = √(E/ρ) < c_d.
  const double station = 150;
  const WaveRun w = wave_run("freebar", 200, 1, 1, false, station, 170 / kC0, false);
  if (rank() != 0) return;
  const double c = station / w.arrival_s;
  std::printf("[free bar] front speed %.2f m/s vs c0 = sqrt(E/rho) %.2f m/s (error %+.3f %%; c_d would be %+.1f %%)\n",
              c, kC0, 100 * (c / kC0 - 1), 100 * (kCd / kC0 - 1));
  EXPECT_NEAR(c, kC0, 0.01 * kC0);
}

TEST(Solids, FirstAxialFrequencyOfFreeFreeBar) {
  // L = 20 m bar of 20 × 1 × 1 unit cubes (slenderness 20), initial vx = v0 cos(π X / L): the
  // first free–free axial mode, f1 = c0 / (2L) = 50 Hz. Default options (bulk viscosity on).
  const double L = 20, v0 = 0.1;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, brick({0, 0, 0}, {L, 1, 1}, {20, 1, 1}), std::vector{rock()},
                                    no_gravity(true));
  std::vector<std::size_t> end;
  for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
    s->velocities().x[n] = v0 * std::cos(M_PI * s->mesh().X[n] / L);
    if (s->mesh().X[n] == L) end.push_back(n);
  }
  s->evaluate_state();
  auto probe = std::make_shared<Probe>(s);
  std::vector<double> crossings;  // downward zero crossings of the end's mean vx
  double v_prev = NAN, t_prev = 0;
  probe->after = [&](const Solids& so, const StepContext& c) {
    if (end.empty()) return;
    double v = 0;
    for (std::size_t n : end) v += so.velocities().x[n] / double(end.size());
    const double t = c.t + 0.5 * c.dt;
    if (v_prev > 0 && v <= 0) crossings.push_back(t_prev + v_prev / (v_prev - v) * (t - t_prev));
    v_prev = v, t_prev = t;
  };
  const double f1 = kC0 / (2 * L);
  run(config("axial", 10.5 / f1), probe);
  if (rank() != 0) return;
  ASSERT_GE(crossings.size(), 10u);
  const double f = double(crossings.size() - 1) / (crossings.back() - crossings.front());
  std::printf("[free-free bar, 20 x 1 x 1 elements] f1 = %.3f Hz vs c0/(2L) = %.3f Hz (error %+.3f %%)\n", f, f1,
              100 * (f / f1 - 1));
  EXPECT_NEAR(f, f1, 0.02 * f1);
}

// ---- energy and stability -------------------------------------------------------------------------

TEST(Solids, FreelyVibratingBlockConservesEnergy) {
  // A 20 m × 1 m × 1 m block (20 × 1 × 1 elements), free, started with a smooth deformation
  // velocity field: the first axial mode vx = v0 cos(π X/L) plus a transverse field
  // vz = v0 cos(2π X/L) (no net momentum or angular momentum). 10⁴ steps at the automatic step.
  // Without bulk viscosity Ek + Es is conserved; with it, the ledger's Ek + Es + D. (With v(n) at
  // the full step, central difference makes Ek + Es of a mode oscillate by (ω Δt)²/4 without
  // drift: 0.2 % for this mode, but 8 % for the fundamental of a 3 × 3 × 3 cube, whose ω Δt ≈ 0.6.)
  const double L = 20, v0 = 0.1;
  for (bool bv : {false, true}) {
    auto s = std::make_shared<Solids>(MPI_COMM_WORLD, brick({0, 0, 0}, {L, 1, 1}, {20, 1, 1}), std::vector{rock()},
                                      no_gravity(bv));
    for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
      s->velocities().x[n] = v0 * std::cos(M_PI * s->mesh().X[n] / L);
      s->velocities().z[n] = v0 * std::cos(2 * M_PI * s->mesh().X[n] / L);
    }
    s->evaluate_state();
    const double E0 = total_energy(s->summary());
    auto probe = std::make_shared<Probe>(s);
    double de_max = 0, es_max = 0, de_first = 0, de_last = 0;  // the last two: steps 1–1000, 9001–10⁴
    long k = 0;
    probe->after = [&](const Solids& so, const StepContext&) {
      const SolidsSummary E = so.summary();
      const double de = std::abs(total_energy(E) - E0);
      de_max = std::max(de_max, de);
      if (++k <= 1000) de_first = std::max(de_first, de);
      if (k > 9000) de_last = std::max(de_last, de);
      es_max = std::max(es_max, E.strain);
    };
    const RunResult r = run(config(bv ? "vibration_bv" : "vibration", 1e9, 10000), probe);
    EXPECT_EQ(r.summary.steps, 10000);
    if (rank() != 0) continue;
    const SolidsSummary E = s->summary();
    std::printf("[vibration%s] %.3g s: max |E - E0|/E0 = %.3e over 1e4 steps (%.3e in the first 1000, %.3e in the "
                "last 1000); Es reached %.2f E0; dissipated %.3f E0; ledger error %.2e\n",
                bv ? ", bulk viscosity" : "", r.summary.t, de_max / E0, de_first / E0, de_last / E0, es_max / E0,
                E.bulk_viscosity / E0, r.summary.energy_error_rel);
    EXPECT_GT(es_max, 0.3 * E0);  // energy really goes back and forth
    EXPECT_LT(de_max, 5e-3 * E0);
    EXPECT_LT(de_last, 1.2 * de_first);  // an oscillation, no drift
    if (bv) {
      EXPECT_GT(E.bulk_viscosity, 0.1 * E0);
    }
  }
}

namespace {

// True 2/ω_max of a free mesh: eigenvalues of M^(-1/2) K M^(-1/2), K by central differences of
// the internal forces at the reference state, M = ρ h³/8 per element corner (regular brick).
double true_stable_step(const BlockMesh& mesh, double h) {
  const Hex8Reference ref({mesh.X, mesh.Y, mesh.Z}, mesh.hex);
  const auto law = rock();
  const std::size_t nn = mesh.nodes();
  const Index nd = Index(3 * nn);
  Eigen::MatrixXd K(nd, nd);
  std::vector<double> x = mesh.X, y = mesh.Y, z = mesh.Z;
  const double dx = 1e-7 * h;
  for (Index d = 0; d < nd; ++d) {
    std::vector<double>* comp[3] = {&x, &y, &z};
    double& xd = (*comp[d % 3])[std::size_t(d / 3)];
    const double x0 = xd;
    std::vector<double> fp[3], fm[3];
    for (auto* f : {fp, fm})
      for (int a = 0; a < 3; ++a) f[a].assign(nn, 0.0);
    xd = x0 + dx;
    internal_forces(ref, mesh.hex, law, {0, Index(mesh.elements())}, {x, y, z}, {fp[0], fp[1], fp[2]});
    xd = x0 - dx;
    internal_forces(ref, mesh.hex, law, {0, Index(mesh.elements())}, {x, y, z}, {fm[0], fm[1], fm[2]});
    xd = x0;
    for (std::size_t n = 0; n < nn; ++n)
      for (int a = 0; a < 3; ++a) K(Index(3 * n) + a, d) = (fp[a][n] - fm[a][n]) / (2 * dx);
  }
  std::vector<double> m(nn, 0.0);
  for (std::size_t e = 0; e < mesh.elements(); ++e)
    for (std::size_t a = 0; a < 8; ++a) m[std::size_t(mesh.hex[8 * e + a])] += kRho * h * h * h / 8;
  Eigen::VectorXd s(nd);
  for (Index d = 0; d < nd; ++d) s(d) = 1 / std::sqrt(m[std::size_t(d / 3)]);
  const Eigen::MatrixXd H = s.asDiagonal() * (0.5 * (K + K.transpose())) * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H, Eigen::EigenvaluesOnly);
  return 2 / std::sqrt(es.eigenvalues().maxCoeff());
}

std::shared_ptr<Solids> jittered_block(double h) {
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, brick({0, 0, 0}, {2 * h, 2 * h, 2 * h}, {2, 2, 2}),
                                    std::vector{rock()}, no_gravity(false));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);  // m/s: a linear-amplitude mix of all modes
  for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n)
    s->velocities().x[n] = u(rng), s->velocities().y[n] = u(rng), s->velocities().z[n] = u(rng);
  s->evaluate_state();
  return s;
}

}  // namespace

TEST(Solids, AutomaticStepIsStableAndTenPercentAboveTheTrueLimitBlowsUp) {
  const double h = 0.5;
  BlockMesh tiny;
  tiny.add_brick({0, 0, 0}, {2 * h, 2 * h, 2 * h}, {2, 2, 2}, 0);
  const double dt_true = true_stable_step(tiny, h);
  const double unit = h / kCd;
  {
    auto s = jittered_block(h);
    const StableStep g = s->stable_step();
    if (rank() == 0) {
      std::printf("[stability, free 2x2x2] true 2/w_max = %.4f h/c_d; Gershgorin bound %.4f h/c_d (ratio %.3f)\n",
                  dt_true / unit, g.dt / unit, g.dt / dt_true);
      EXPECT_LE(g.dt, dt_true);
      EXPECT_EQ(g.who, "lagrange.gershgorin");
      EXPECT_NE(g.where.find("(block 0) at ("), std::string::npos) << g.where;
    }
  }
  const double cfl = 0.9;
  // Automatic step, and just below the true limit: bounded for 2·10⁴ steps.
  for (double forced : {0.0, 0.98}) {
    auto s = jittered_block(h);
    const double E0 = total_energy(s->summary());
    auto probe = std::make_shared<Probe>(s);
    if (forced > 0) probe->forced_bound = forced * dt_true / cfl;
    // Ek(n) + Es(n) of a mode oscillates (by up to a factor 1/(1 − (ωΔt)²/4) near the limit)
    // but must not grow: compare its maximum over the first and the second 10⁴ steps.
    double e_max[2] = {0, 0};
    long k = 0;
    probe->after = [&](const Solids& so, const StepContext&) {
      double& m = e_max[k++ < 10000 ? 0 : 1];
      m = std::max(m, total_energy(so.summary()));
    };
    RunResult r;
    EXPECT_NO_THROW(r = run(config("stable", 1e9, 20000), probe));
    EXPECT_EQ(r.summary.steps, 20000);
    if (rank() == 0) {
      std::printf("[stability] dt = %s: max E / E0 = %.4f in steps 1-1e4, %.4f in steps 1e4-2e4\n",
                  forced > 0 ? "0.98 x true limit" : "0.9 x Gershgorin", e_max[0] / E0, e_max[1] / E0);
      EXPECT_LT(e_max[1], 1.2 * e_max[0]);
      EXPECT_LT(e_max[1], 100 * E0);
    }
  }
  // 10 % above the true limit: the highest mode grows by ≈ 2.4 per step until an element inverts.
  auto s = jittered_block(h);
  auto probe = std::make_shared<Probe>(s);
  probe->forced_bound = 1.1 * dt_true / cfl;
  long steps = 0;
  probe->after = [&](const Solids&, const StepContext&) { ++steps; };
  try {
    run(config("unstable", 1e9, 20000), probe);
    FAIL() << "the run 10 % above the stability limit was not stopped";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    if (rank() == 0) std::printf("[stability] 1.1 x true limit stopped after %ld steps: %s\n", steps, msg.c_str());
    EXPECT_NE(msg.find("lagrange: "), std::string::npos) << msg;
    EXPECT_LT(steps, 2000);
  }
}

// ---- health checks ----------------------------------------------------------------------------------

TEST(Solids, InvertedElementIsReportedWithItsIdBlockAndCentroid) {
  BlockMesh mesh;
  if (rank() == 0) {
    mesh.add_brick({0, 0, 0}, {1, 1, 1}, {1, 1, 1}, 0);   // block 0: element 0
    mesh.add_brick({3, 0, 0}, {5, 1, 1}, {2, 1, 1}, 0);   // block 1: elements 1, 2
  }
  Solids s(MPI_COMM_WORLD, mesh, {rock()}, no_gravity(false));
  EXPECT_FALSE(s.check_health().has_value());
  if (rank() == 0) {
    // Element 2 (x in [4, 5]): push its top edge at X = 5 (nodes shared with no other element)
    // through its bottom face.
    for (std::size_t n = 0; n < std::size_t(s.n_nodes()); ++n)
      if (s.mesh().X[n] == 5.0 && s.mesh().Z[n] == 1.0) s.positions().z[n] = -0.5;
    s.evaluate_state();
    const auto fault = s.check_health();
    ASSERT_TRUE(fault.has_value());
    EXPECT_NE(fault->quantity.find("inverted element"), std::string::npos) << fault->quantity;
    EXPECT_NE(fault->where.find("element 2 (block 1"), std::string::npos) << fault->where;
    EXPECT_NE(fault->where.find("1 inverted element)"), std::string::npos) << fault->where;
    // Centroid of the deformed element: x = 4.5, y = 0.5, z = (4 × 0 + 2 × 1 + 2 × (−0.5)) / 8.
    EXPECT_NEAR(fault->position[0], 4.5, 1e-14);
    EXPECT_NEAR(fault->position[1], 0.5, 1e-14);
    EXPECT_NEAR(fault->position[2], 0.125, 1e-14);
    // The map is x = X, y = Y, z = Z (1 − 1.5 (X − 4)): det F = 1 − 1.5 (X − 4), smallest at the
    // Gauss points X − 4 = ½ + ½/√3.
    EXPECT_NEAR(fault->value, 0.25 - 0.75 / std::sqrt(3.0), 1e-14);
  }
}

TEST(Solids, ElementInvertedDuringARunStopsTheDriverNamingTheElement) {
  // One corner of a unit cube shot inward at 2·10⁴ m/s: it crosses the element within a few steps.
  BlockMesh mesh = brick({0, 0, 0}, {1, 1, 1}, {1, 1, 1});
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, mesh, std::vector{rock()}, no_gravity(false));
  if (rank() == 0) {
    s->velocities().x[6] = 2e4, s->velocities().y[6] = -2e4, s->velocities().z[6] = -2e4;  // node 6 = (0, 1, 1)
    s->evaluate_state();
  }
  try {
    run(config("inverted", 1e9, 1000), std::make_shared<Probe>(s));
    FAIL() << "the inverted element was not reported";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    if (rank() == 0) std::printf("[inverted in a run] %s\n", msg.c_str());
    EXPECT_NE(msg.find("lagrange: inverted element"), std::string::npos) << msg;
    EXPECT_NE(msg.find("element 0 (block 0"), std::string::npos) << msg;
  }
}

TEST(Solids, NaNVelocityIsReportedWithTheNode) {
  Solids s(MPI_COMM_WORLD, brick({0, 0, 0}, {1, 1, 1}, {1, 1, 1}), {rock()});
  if (rank() != 0) return;
  s.velocities().y[5] = NAN;
  const auto fault = s.check_health();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->quantity, "NaN/Inf in node velocity");
  EXPECT_NE(fault->where.find("node 5 (block 0), component y"), std::string::npos) << fault->where;
  EXPECT_EQ(fault->position[0], 1.0);  // node 5 = (1, 0, 1)
  EXPECT_EQ(fault->position[2], 1.0);
}

// ---- step bound ---------------------------------------------------------------------------------------

TEST(Solids, CaseSourceRockRunsFromTheConfigAndTheCheckEstimateIsItsFirstBound) {
  // The constructor from the case: a rotated 10 m source cube, k = 1 (8 blocks), m = 2, on rank 0.
  LagrangeConfig cfg;
  cfg.materials.push_back({"rock", kE, kNu, kRho});
  SourceRockConfig src;
  src.name = "source";
  src.material = 0;
  src.size = {10, 10, 10};
  src.center = {20, -5, 40};
  src.rotation_deg = {10, 45, -30};
  src.k = 1;
  src.m = 2;
  cfg.source_rocks.push_back(src);
  Solids s(MPI_COMM_WORLD, cfg);
  EXPECT_TRUE(s.has_dynamics());  // on every rank, also those without blocks
  const StableStep est = estimate_stable_step(cfg);
  const StableStep first = s.stable_step();
  if (rank() != 0) return;
  EXPECT_EQ(s.mesh().blocks(), 8u);
  double m = 0;
  for (double mi : s.nodal_mass()) m += mi;
  EXPECT_NEAR(m, kRho * 1000.0, 1e-9 * kRho * 1000.0);
  // Same bound: the block Gershgorin form is invariant under the body's rotation.
  EXPECT_NEAR(first.dt, est.dt, 1e-12 * est.dt);
  // Rest state of the case: no strain, no stress.
  EXPECT_LT(s.summary().strain, 1e-20 * kE);
}

TEST(Solids, BulkViscosityLowersTheStepByTheDampedFactorAndFixedNodesDoNotLimitIt) {
  const BlockMesh mesh = brick({0, 0, 0}, {1, 1, 1}, {2, 2, 2});
  Solids on(MPI_COMM_WORLD, mesh, {rock()}, no_gravity(true));
  Solids off(MPI_COMM_WORLD, mesh, {rock()}, no_gravity(false));
  if (rank() != 0) return;
  const double xi = 0.06;  // at rest: the linear coefficient alone
  EXPECT_NEAR(on.stable_step().dt / off.stable_step().dt, std::sqrt(1 + xi * xi) - xi, 1e-14);
  // Fixing every node but the centre leaves the centre node's own bound: 2 √(m_c / g_c).
  Index centre = -1;
  for (Index n = 0; n < off.n_nodes(); ++n) {
    const auto i = std::size_t(n);
    if (mesh.X[i] == 0.5 && mesh.Y[i] == 0.5 && mesh.Z[i] == 0.5) centre = n;
    else off.constrain(n, kFixAll);
  }
  const auto c = std::size_t(centre);
  EXPECT_NEAR(off.stable_step().dt, 2 * std::sqrt(off.nodal_mass()[c] / off.gershgorin_elements()[c]), 1e-18);
  EXPECT_NE(off.stable_step().where.find("node " + std::to_string(centre) + " "), std::string::npos);
}
