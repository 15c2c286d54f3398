// The Euler water solver (Lagrange + remap, euler/remap.hpp) against independent truths:
// a still pool stays still (well balanced), mass to round-off, momentum to round-off away from
// walls, the acoustic speed, mirror symmetry, and decomposition invariance (ctest runs this
// binary under mpirun too).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/case.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"
#include "euler/water_grid.hpp"
#include "../support/water_test_helpers.hpp"

namespace {

rb::EulerConfig grid(rb::Int3 cells, double h, double c0, int samples = 4) {
  return rb::test::water_grid_config(cells, h, c0, samples);
}
double sum(double v) { return rb::test::sum_all(v); }
double max(double v) { return rb::test::max_all(v); }
using Runner = rb::test::WaterRunner;

// Advance a one-rank grid and this run's (decomposed) grid side by side for `steps` steps with one
// step size for both (the parallel global minimum equals the serial one); `after` runs after each.
void in_lockstep(rb::euler::WaterGrid& serial, rb::euler::WaterGrid& parallel, long steps,
                 const std::function<void()>& after = [] {}) {
  double t = 0, dt_prev = 0;
  for (long n = 0; n < steps; ++n) {
    const double dt = 0.9 * std::min(serial.stable_step().dt, max(-parallel.stable_step().dt) * -1.0);
    rb::StepContext s;
    s.step = n, s.t = t, s.dt_prev = dt_prev, s.dt = dt;
    serial.advance(s);
    parallel.advance(s);
    t += dt, dt_prev = dt;
    after();
  }
}

// How many owned values (α, and u on every axis) differ between two grids of one layout, over
// all ranks: 0 when they are the same bit for bit.
double differing_values(const rb::euler::WaterGrid& a, const rb::euler::WaterGrid& b) {
  const auto x = a.alpha(), y = b.alpha();
  EXPECT_EQ(x.size(), y.size());
  long differ = 0;
  for (std::size_t c = 0; c < std::min(x.size(), y.size()); ++c) differ += x[c] != y[c];
  for (int d = 0; d < 3; ++d) {
    const auto u = a.face_velocity(d), v = b.face_velocity(d);
    for (std::size_t c = 0; c < std::min(u.size(), v.size()); ++c) differ += u[c] != v[c];
  }
  return sum(double(differ));
}

}  // namespace

TEST(WaterSolver, StillPoolStaysStill) {
  // 0.305 m of water (the surface cell half full) in a 0.05 m x 0.03 m x 0.32 m tank, h = 1 cm:
  // after 0.5 s the largest speed must stay below 1e-6 sqrt(g d). Weakly compressible c0 = 50 m/s
  // (Mach <= sqrt(2 g d)/c0 = 0.05) for 0.5 s, and the physical c0 = 1500 m/s for 0.05 s
  // (8000 steps), both well balanced.
  for (double c0 : {50.0, 1500.0}) {
    auto e = grid({5, 3, 32}, 0.01, c0);
    e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.305});
    rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81});
    Runner r{w};
    r.until(c0 < 100 ? 0.5 : 0.05);
    const double umax = max(w.local_max_speed());
    EXPECT_LT(umax, 1e-6 * std::sqrt(9.81 * 0.305)) << "c0 " << c0 << " after " << r.steps << " steps";
  }
}

TEST(WaterSolver, SloshingTankConservesMassToRoundOff) {
  // Two water levels side by side: the step collapses and sloshes; walls all round, open nowhere.
  auto e = grid({24, 3, 16}, 0.01, 40);  // weakly compressible (Mach <= sqrt(2 g H)/c0 ~ 0.04)
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.03, 0.12}, 0});
  e.water.push_back({rb::WaterRegion::Type::Box, {0.1, 0, 0}, {0.24, 0.03, 0.05}, 0});
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81});
  const double m0 = sum(w.local_mass());
  Runner r{w};
  for (int n = 0; n < 1000 && !HasFatalFailure(); ++n) r.step();
  const double m1 = sum(w.local_mass());
  EXPECT_NEAR(m1, m0, 1e-12 * m0);
  EXPECT_GT(max(w.local_max_speed()), 0.05);  // it did move
  for (double a : w.alpha()) {
    EXPECT_GE(a, -1e-12);
    EXPECT_LE(a, 1 + 1e-12);
  }
}

TEST(WaterSolver, MomentumIsConservedAwayFromWallsWithoutGravity) {
  // A block of water moving diagonally through void in a closed box, not reaching the walls.
  auto e = grid({20, 20, 20}, 0.01, 50);
  e.water.push_back({rb::WaterRegion::Type::Box, {0.06, 0.06, 0.06}, {0.12, 0.11, 0.1}, 0});
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, 0});
  w.set_face_velocity([](const rb::Vec3&, int d) { return d == 0 ? 0.5 : d == 1 ? 0.3 : -0.2; });
  auto momentum = [&] {
    const rb::Vec3 p = w.local_momentum();
    return rb::Vec3{sum(p[0]), sum(p[1]), sum(p[2])};
  };
  const rb::Vec3 p0 = momentum();
  const double m = sum(w.local_mass());
  Runner r{w};
  r.until(0.04);  // 2 cm of travel: 2 cells away from the walls at least
  const rb::Vec3 p1 = momentum();
  const double scale = m * 0.5;
  // The Lagrange and remap phases conserve momentum to round-off (antisymmetric face forces and
  // fluxes); the free-surface condition (a surface face takes its neighbour's velocity, Harlow &
  // Welch) does not, and moves it by ~1e-9 of the total here: bound it at 1e-8.
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(p1[std::size_t(d)], p0[std::size_t(d)], 1e-8 * scale) << "axis " << d;
  EXPECT_NEAR(p0[0], 0.5 * m, 1e-9 * m);  // every face of the block carried the set velocity
}

TEST(WaterSolver, AcousticPulseTravelsAtTheSoundSpeed) {
  // A small velocity pulse in water filling a long box (no gravity, no void): it splits into two
  // acoustic waves moving at ±c, c = c0 for s = Γ0 = 0 at rho0. Track the right-going pressure peak.
  const double h = 0.01, c0 = 1500;
  auto e = grid({400, 1, 1}, h, c0);
  e.material.p_min = -1e6;  // linear acoustics: the rarefaction half of the pulse must not cavitate
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {4.0, 0.01, 0.01}, 0});
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, 0});
  const double x0 = 1.0, width = 0.1;
  w.set_face_velocity([&](const rb::Vec3& x, int d) {
    return d == 0 ? 1e-3 * std::exp(-std::pow((x[0] - x0) / width, 2)) : 0.0;
  });
  auto peak = [&] {
    // Parabolic fit through the largest pressure of the right half (x > x0) and its neighbours.
    const auto p = w.pressure();
    double best = -1, xb = 0;
    const long i0 = w.begin()[0];
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      const double x = (double(i0 + long(i)) + 0.5) * h;
      if (x <= x0 || p[i] < best) continue;
      best = p[i];
      const double d = 0.5 * (p[i - 1] - p[i + 1]) / (p[i - 1] - 2 * p[i] + p[i + 1]);
      xb = x + d * h;
    }
    // The rank holding the global peak reports it.
    struct {
      double v;
      int r;
    } in{best, 0}, out{};
    MPI_Comm_rank(MPI_COMM_WORLD, &in.r);
    MPI_Allreduce(&in, &out, 1, MPI_DOUBLE_INT, MPI_MAXLOC, MPI_COMM_WORLD);
    MPI_Bcast(&xb, 1, MPI_DOUBLE, out.r, MPI_COMM_WORLD);
    return xb;
  };
  Runner r{w};
  r.until(2.0e-4);
  const double t1 = r.t, x1 = peak();
  r.until(1.2e-3);
  const double t2 = r.t, x2 = peak();
  const double speed = (x2 - x1) / (t2 - t1);
  std::printf("acoustic pulse: measured %.2f m/s, c0 = %.0f m/s (%.3f %%)\n", speed, c0, 100 * (speed - c0) / c0);
  EXPECT_NEAR(speed, c0, 0.01 * c0) << "measured " << speed << " m/s";
}

TEST(WaterSolver, SymmetricColumnCollapseStaysMirrorSymmetric) {
  auto e = grid({24, 2, 16}, 0.01, 30);
  e.water.push_back({rb::WaterRegion::Type::Box, {0.08, 0, 0}, {0.16, 0.02, 0.1}, 0});
  rb::euler::WaterGrid w(MPI_COMM_SELF, e, {0, 0, -9.81});
  Runner r{w};
  for (int n = 0; n < 400 && !HasFatalFailure(); ++n) r.step();
  const auto a = w.alpha();
  double asym = 0;
  for (long k = 0; k < 16; ++k)
    for (long j = 0; j < 2; ++j)
      for (long i = 0; i < 12; ++i) {
        const auto at = [&](long ii) { return std::size_t((k * 2 + j) * 24 + ii); };
        asym = std::max(asym, std::abs(a[at(i)] - a[at(23 - i)]));
      }
  EXPECT_LT(asym, 1e-10);
  EXPECT_GT(max(w.local_max_speed()), 0.1);  // it collapsed
}

TEST(WaterSolver, ViscousCellularFlowDecaysAtTheStokesRate) {
  // A box full of water, no gravity, free-slip walls: the cellular flow
  //   u = U sin(kx x) cos(kz z),  w = −U (kx/kz) cos(kx x) sin(kz z),  kx = π/Lx, kz = π/Lz,
  // is divergence free, meets every wall condition and is a Stokes eigenmode: its kinetic energy
  // decays as exp(−2 ν (kx² + kz²) t). μ = 10 Pa s (test value) so that it decays in 500 steps.
  const double h = 0.005, L = 0.1, U = 1e-3, mu = 10.0, rho = 1000.0;
  auto e = grid({20, 1, 20}, h, 30);
  e.material.viscosity = mu;
  e.material.p_min = -1e6;
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {L, h, L}, 0});
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, 0});
  const double k = M_PI / L;
  w.set_face_velocity([&](const rb::Vec3& x, int d) {
    if (d == 0) return U * std::sin(k * x[0]) * std::cos(k * x[2]);
    if (d == 2) return -U * std::cos(k * x[0]) * std::sin(k * x[2]);
    return 0.0;
  });
  const double ek0 = sum(w.local_kinetic_energy());
  Runner r{w};
  r.until(0.05);
  const double ek = sum(w.local_kinetic_energy());
  const double expected = ek0 * std::exp(-2.0 * (mu / rho) * 2.0 * k * k * r.t);
  std::printf("viscous decay: Ek/Ek0 = %.5f, Stokes %.5f (%.2f %%)\n", ek / ek0, expected / ek0,
              100 * (ek - expected) / expected);
  EXPECT_NEAR(ek, expected, 0.03 * expected);
}


TEST(WaterSolver, DamBreakIsTheSameOnEveryRankCount) {
  // The same short dam break on this run's ranks and on one rank: the water mass to 1e-12
  // relative and the surge front (history column) to round-off.
  auto e = grid({30, 4, 30}, 0.01, 30);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.04, 0.2}, 0});
  rb::euler::WaterGrid serial(MPI_COMM_SELF, e, {0, 0, -9.81});
  rb::euler::WaterGrid parallel(MPI_COMM_WORLD, e, {0, 0, -9.81});
  in_lockstep(serial, parallel, 300);
  const double m1 = serial.local_mass(), mp = sum(parallel.local_mass());
  EXPECT_NEAR(mp, m1, 1e-12 * m1);
  auto front = [](const rb::euler::WaterGrid& w) {
    rb::HistoryRow row;
    w.history(row);
    for (const auto& c : row.columns())
      if (c.name == "water_front_x_m") return c.value;
    return -1.0;
  };
  const double f1 = front(serial), fp = max(front(parallel));
  EXPECT_GT(f1, 0.105);  // it ran out (the column stood on x < 0.1)
  EXPECT_NEAR(fp, f1, 1e-12);
}

TEST(WaterSolver, AColumnToTheOpenTopIsTheSameOnEveryRankCount) {
  // A column standing to the open top of the box across the ranks' split (x = 0.15 m on 2 ranks)
  // collapses; its top row empties while water flows across the split (hardly any leaves: the top
  // face velocities point down). The faces of the open top
  // are stored one cell above the grid; the ghost exchange must carry those of the neighbour's
  // columns too, or the two ranks compute different fluxes through their shared faces there and
  // water appears (session 19: 2.7e-10 of the river's water in the k = 0 run on 2 ranks, none on
  // one; here 4.4e-8 of the column before the fix). Mass + outflow is conserved on every rank count and equals the one-rank run's.
  auto e = grid({30, 4, 20}, 0.01, 30);
  e.boundaries[5] = rb::BoundaryKind::Open;
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.2, 0.04, 0.2}, 0});
  rb::euler::WaterGrid serial(MPI_COMM_SELF, e, {0, 0, -9.81});
  rb::euler::WaterGrid parallel(MPI_COMM_WORLD, e, {0, 0, -9.81});
  const double m0 = serial.local_mass();
  double worst = 0, worst_serial = 0;
  in_lockstep(serial, parallel, 400, [&] {
    worst = std::max(worst, std::abs(sum(parallel.local_mass()) + sum(parallel.local_outflow_mass()) - m0));
    worst_serial = std::max(worst_serial, std::abs(serial.local_mass() + serial.local_outflow_mass() - m0));
  });
  const double m1 = serial.local_mass(), mp = sum(parallel.local_mass());
  const double o1 = serial.local_outflow_mass(), op = sum(parallel.local_outflow_mass());
  std::printf("open top: outflow %.6g kg of %.6g kg; |m + out - m0| <= %.3g (this run) and %.3g (one rank) of m0; "
              "mass vs one rank %.3g\n", op, m0, worst / m0, worst_serial / m0, std::abs(mp - m1) / m1);
  EXPECT_LT(worst, 1e-12 * m0);
  EXPECT_LT(worst_serial, 1e-12 * m0);
  EXPECT_NEAR(mp, m1, 1e-12 * m1);
  EXPECT_NEAR(op, o1, 1e-12 * m1);
}

// A sphere of water carried along the grid diagonal by a uniform velocity, no gravity, no
// pressure (c0 small, the sphere unloaded): the exact solution is the same sphere shifted by
// u t. L1 error of α relative to the sphere's volume at R/h = 4 and 8, and its order; an
// axis-aligned block would pass trivially, a sphere tests the interface reconstruction in
// every orientation. Measured (docs/euler.md): 0.038 and 0.0099 (order 1.9); 0.0029 at R/h = 16.
double sphere_advection_error(long n) {
  const double R = 0.08, L = 0.4, h = L / double(n), u = 1.0, t_end = 0.1;
  auto e = grid({n, n, n}, h, 10);
  e.samples = 8;
  e.material.viscosity = 0;
  e.water.push_back({rb::WaterRegion::Type::Sphere, {0.15, 0.15, 0.15}, {0, 0, 0}, R});
  // The two grids are compared cell by cell on each rank: the same layout for both (equal boxes),
  // not one balanced on each grid's own water.
  e.decomposition = rb::EulerConfig::Decomposition::Box;
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, 0});
  w.set_face_velocity([&](const rb::Vec3&, int) { return u; });
  Runner r{w};
  r.until(t_end);
  EXPECT_LT(r.t, t_end + 0.1 * h);  // the shift is (nearly) a whole number of cells
  auto e2 = e;
  e2.water[0].min = {0.15 + u * r.t, 0.15 + u * r.t, 0.15 + u * r.t};
  rb::euler::WaterGrid exact(MPI_COMM_WORLD, e2, {0, 0, 0});
  const auto a = w.alpha(), b = exact.alpha();
  double l1 = 0;
  for (std::size_t c = 0; c < a.size(); ++c) l1 += std::abs(a[c] - b[c]);
  return sum(l1) * h * h * h / (4.0 / 3.0 * M_PI * R * R * R);
}

TEST(WaterSolver, SphereCarriedDiagonallyKeepsItsShape) {
  const double e1 = sphere_advection_error(20), e2 = sphere_advection_error(40);
  const double order = std::log2(e1 / e2);
  std::printf("sphere advection: L1/V = %.4f (R/h = 4), %.4f (R/h = 8), order %.2f\n", e1, e2, order);
  EXPECT_GE(order, 1.0);
  EXPECT_LT(e2, 0.02);
}

TEST(WaterSolver, ActiveTilesGiveBitwiseTheSameState) {
  // Skipping the tiles of void at rest must not change a bit of the state (the ledger sums run in
  // another order and may differ in the last digits): a dam break in a box mostly of void.
  auto e = grid({48, 4, 40}, 0.01, 30);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.04, 0.2}, 0});
  // Compared cell by cell on each rank: the same layout for both (without active tiles the
  // layout is equal boxes).
  e.decomposition = rb::EulerConfig::Decomposition::Box;
  auto e_dense = e;
  e_dense.active_tiles = false;
  rb::euler::WaterGrid tiled(MPI_COMM_WORLD, e, {0, 0, -9.81});
  rb::euler::WaterGrid dense(MPI_COMM_WORLD, e_dense, {0, 0, -9.81});
  const double active0 = sum(double(tiled.active_cells())), all = sum(double(dense.active_cells()));
  EXPECT_LT(active0, 0.6 * all);  // the tiles do skip most of the box at the start
  double t = 0, dt_prev = 0;
  for (long n = 0; n < 400; ++n) {
    const double dt = 0.9 * max(-dense.stable_step().dt) * -1.0;
    EXPECT_EQ(max(-tiled.stable_step().dt), max(-dense.stable_step().dt));
    rb::StepContext s;
    s.step = n, s.t = t, s.dt_prev = dt_prev, s.dt = dt;
    tiled.advance(s);
    dense.advance(s);
    t += dt, dt_prev = dt;
  }
  EXPECT_GT(max(tiled.local_max_speed()), 0.5);  // it collapsed and ran out
  long differ_p = 0;
  const auto p = tiled.pressure(), q = dense.pressure();
  for (std::size_t c = 0; c < p.size(); ++c) differ_p += p[c] != q[c];
  EXPECT_EQ(differing_values(tiled, dense) + sum(double(differ_p)), 0.0);
  std::printf("active tiles: %.0f of %.0f cells at the start, %.0f after %d steps\n", active0, all,
              sum(double(tiled.active_cells())), 400);
}

TEST(WaterSolver, EnergyLedgerClosesThroughRunUpAndOutflow) {
  // A column collapsing in a low box with an open top: the surge climbs the far wall and leaves
  // through the top. Stored + dissipated − work (kinetic, potential, internal; remap and viscous
  // dissipation, the energy carried out, the free-surface condition's work) must stay at its
  // initial value to within 1 % of the initial potential energy above the floor.
  auto e = grid({30, 4, 20}, 0.01, 30);
  e.boundaries[5] = rb::BoundaryKind::Open;
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.04, 0.19}, 0});
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81});
  const auto total = [&] { return rb::test::ledger_sums(w).total; };
  const double m = sum(w.local_mass()), ep0 = m * 9.81 * 0.095, e0 = total();
  Runner r{w};
  double worst = 0;
  while (r.t < 0.6 && !HasFatalFailure()) {
    for (int n = 0; n < 50; ++n) r.step();
    worst = std::max(worst, std::abs(total() - e0));
  }
  const double out = sum(w.local_outflow_mass());
  std::printf("energy ledger: worst |E - E0| = %.3g J = %.3f %% of Ep0; %.2f %% of the mass left through the top\n", worst,
              100 * worst / ep0, 100 * out / m);
  EXPECT_GT(out, 1e-3 * m);  // the surge did leave through the top
  EXPECT_LT(worst, 0.01 * ep0);
}

// Trace removal (euler.trace_cutoff, docs/euler.md "Traces"). A pool 3 cells deep, one cell above
// it holding a trace of water (one sample of 10³: α = 1e-3) that touches the pool's top layer,
// and one isolated trace of the same size high above. With a cutoff of 2e-3 the isolated trace
// (and whatever it passes to the cell below in its first step) is emptied, the one at the pool's
// edge is not; the mass removed is the isolated trace's, the energy ledger closes with the
// removed energy booked, and the grid's mass plus the removed mass is conserved to round-off.
TEST(WaterSolver, AnIsolatedTraceIsRemovedAndBookedButTheEdgeOfThePoolIsNot) {
  const double h = 0.01;
  auto e = grid({16, 4, 12}, h, 30.0, 10);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.03});
  e.water.push_back({rb::WaterRegion::Type::Box, {0.040, 0.020, 0.030}, {0.041, 0.021, 0.031}, 0});  // edge
  auto without_isolated = e;
  e.water.push_back({rb::WaterRegion::Type::Box, {0.100, 0.020, 0.090}, {0.101, 0.021, 0.091}, 0});  // isolated
  e.trace_cutoff = 2e-3;
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81});
  rb::euler::WaterGrid ref(MPI_COMM_WORLD, without_isolated, {0, 0, -9.81});
  const double m0 = sum(w.local_mass()), trace = m0 - sum(ref.local_mass());
  // ρ α V, ρ = ρ0 (1 + p/(ρ0 c0²)) at its hydrostatic pressure (c0 = 30 m/s: 5e-5 above ρ0)
  EXPECT_NEAR(trace, 1000.0 * 1e-3 * h * h * h, 1e-4 * trace);
  const auto l0 = rb::test::ledger_sums(w);
  // The isolated trace's energy at rest: its potential energy m g z (cell centre at z = 0.095 m).
  const double e_trace = trace * 9.81 * 0.095;
  Runner r{w};
  for (int n = 0; n < 20; ++n) r.step();
  const double removed = sum(w.local_trace_mass()), m1 = sum(w.local_mass());
  const auto l1 = rb::test::ledger_sums(w);
  std::printf("traces: removed %.6g kg (the isolated trace %.6g kg); |m + removed - m0| = %.3g of m0; ledger "
              "|E - E0| = %.3g J, Etrace %.6g J (its energy at rest %.6g J)\n",
              removed, trace, std::abs(m1 + removed - m0) / m0, std::abs(l1.total - l0.total),
              l1.terms.at("Etrace_water"), e_trace);
  EXPECT_NEAR(m1 + removed, m0, 1e-13 * m0);
  EXPECT_NEAR(removed, trace, 1e-9 * trace);  // the isolated one only: the edge trace is kept
  EXPECT_NEAR(l1.terms.at("Etrace_water"), e_trace, 0.02 * e_trace);  // plus the little kinetic energy it gained
  EXPECT_LT(std::abs(l1.total - l0.total), 1e-3 * e_trace);  // booked: the ledger closes
}

TEST(WaterSolver, TraceRemovalLeavesAStillPoolBitwiseAlone) {
  // A still pool has no isolated traces: with or without the cutoff the state is the same, bit for
  // bit, and nothing is removed.
  auto e = grid({12, 4, 10}, 0.01, 30.0, 4);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.0537});
  auto ec = e;
  ec.trace_cutoff = 1e-4;
  rb::euler::WaterGrid a(MPI_COMM_WORLD, e, {0, 0, -9.81}), b(MPI_COMM_WORLD, ec, {0, 0, -9.81});
  Runner ra{a}, rb_{b};
  for (int n = 0; n < 200; ++n) ra.step(), rb_.step();
  EXPECT_EQ(sum(b.local_trace_mass()), 0.0);
  EXPECT_EQ(differing_values(a, b), 0.0);
}

TEST(WaterSolver, TraceRemovalInADamBreakKeepsMassAndLedger) {
  // The dam break of ActiveTilesGiveBitwiseTheSameState with a cutoff of 1e-6: the grid's mass plus
  // the removed mass stays m0 to round-off, the removed mass is below 1e-6 of m0, the ledger (the
  // removed energy booked) closes as well as without the cutoff, and the active part of the grid
  // is no larger. (Over these 400 steps it removes next to nothing; the river case's spray is
  // where it matters: docs/performance.md, session 21.)
  auto e = grid({48, 4, 40}, 0.01, 30);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.04, 0.2}, 0});
  auto ec = e;
  ec.trace_cutoff = 1e-6;
  rb::euler::WaterGrid a(MPI_COMM_WORLD, e, {0, 0, -9.81}), b(MPI_COMM_WORLD, ec, {0, 0, -9.81});
  const double m0 = sum(b.local_mass()), ep0 = m0 * 9.81 * 0.1;
  const double e0a = rb::test::ledger_sums(a).total, e0b = rb::test::ledger_sums(b).total;
  Runner ra{a}, rb_{b};
  double worst_a = 0, worst_b = 0, worst_m = 0;
  for (int n = 0; n < 400; ++n) {
    ra.step(), rb_.step();
    worst_m = std::max(worst_m, std::abs(sum(b.local_mass()) + sum(b.local_trace_mass()) - m0));
    if (n % 20 == 19) {
      worst_a = std::max(worst_a, std::abs(rb::test::ledger_sums(a).total - e0a));
      worst_b = std::max(worst_b, std::abs(rb::test::ledger_sums(b).total - e0b));
    }
  }
  const double removed = sum(b.local_trace_mass());
  const double cells_a = sum(double(a.active_cells())), cells_b = sum(double(b.active_cells()));
  std::printf("dam break with traces removed: %.3g of the mass removed; |m + removed - m0| <= %.3g m0; ledger %.4f "
              "%% (without: %.4f %%) of Ep0; active cells %.0f (without: %.0f)\n",
              removed / m0, worst_m / m0, 100 * worst_b / ep0, 100 * worst_a / ep0, cells_b, cells_a);
  EXPECT_LT(worst_m, 1e-12 * m0);
  EXPECT_LT(removed, 1e-6 * m0);
  EXPECT_LT(worst_b, worst_a + 1e-4 * ep0);
  EXPECT_LE(cells_b, cells_a);
}
