// Static cut cells of the fixed terrain in the Euler water (DESIGN.md §2.4; euler/static_solid.hpp,
// coupling/terrain_solid.hpp, docs/euler.md "Static solid") against independent truths: the
// analytic volume of a half-space cut of the grid, a still pool over a sloping bed stays still,
// mass to round-off and no water in the solid while a column collapses onto a slope, a solid
// aligned with the grid acts as a wall, and the triangulated terrain gives the same cut cells as
// the analytic half-space it describes. ctest runs it on 1 and 2 ranks.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <numbers>

#include "app/terrain_setup.hpp"
#include "core/case.hpp"
#include "core/ledger.hpp"
#include "coupling/terrain_solid.hpp"
#include "euler/water_grid.hpp"
#include "../support/water_test_helpers.hpp"
#include "lagrange/terrain.hpp"

namespace {

rb::EulerConfig grid(rb::Int3 cells, double h, double c0, int samples = 4) {
  return rb::test::water_grid_config(cells, h, c0, samples);
}
double sum(double v) { return rb::test::sum_all(v); }
double max(double v) { return rb::test::max_all(v); }
using Runner = rb::test::WaterRunner;

// The solid half-space n·x < c (n need not be unit).
class HalfSpace final : public rb::euler::StaticSolid {
 public:
  HalfSpace(rb::Vec3 n, double c) : n_(n), c_(c) {}
  Box classify(const rb::Vec3& lo, const rb::Vec3& hi) const override {
    double vmin = 0, vmax = 0;
    for (int a = 0; a < 3; ++a) {
      const double p = n_[a] * lo[a], q = n_[a] * hi[a];
      vmin += std::min(p, q), vmax += std::max(p, q);
    }
    return vmax < c_ ? Box::Solid : vmin > c_ ? Box::Free : Box::Cut;
  }
  bool inside(const rb::Vec3& x) const override { return n_[0] * x[0] + n_[1] * x[1] + n_[2] * x[2] < c_; }

 private:
  rb::Vec3 n_;
  double c_;
};

double water_volume(const rb::euler::WaterGrid& w, double h) {
  double v = 0;
  for (double a : w.alpha()) v += a;
  return sum(v) * h * h * h;
}

const double deg = std::numbers::pi / 180.0;

}  // namespace

TEST(TerrainCells, StillPoolOverASlopingBedStaysStill) {
  // Beds z = 0.03 + x tan θ (θ = 20° and 45°) in a 0.4 m x 0.03 m x 0.2 m tank (h = 1 cm), water
  // to 0.155 m (the surface cells half full): the bed cuts cells at every height from the floor to
  // above the water line, and at 45° the shoreline cells hold rock above the water line (the case
  // that needs the submerged share of the rock, remap.cpp solid_share; with the rock counted
  // by the fill alone the 45° pool reached 8e-3 m/s in 2000 steps). Weakly compressible,
  // c0 = 50 m/s. After 0.5 s the largest speed must stay below 1e-6 sqrt(g d).
  for (double angle : {20.0, 45.0}) {
    auto e = grid({40, 3, 20}, 0.01, 50);
    e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.155});
    const double t = std::tan(angle * deg);
    HalfSpace bed({-t, 0, 1}, 0.03);  // solid where z − x tan θ < 0.03
    rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &bed);
    Runner r{w};
    r.until(0.5);
    const double umax = max(w.local_max_speed());
    std::printf("still pool over a %.0f deg bed: max speed %.3e m/s after %ld steps (sqrt(g d) = %.3f)\n", angle, umax,
                r.steps, std::sqrt(9.81 * 0.125));
    EXPECT_LT(umax, 1e-6 * std::sqrt(9.81 * 0.125)) << angle << " deg";
  }
}

TEST(TerrainCells, APuddleThinnerThanACellOnACutBedStaysStill) {
  // A puddle 4 mm deep on a flat bed at z = 13 mm (h = 1 cm): every wet cell is a cut cell whose
  // lower face is closed by the rock and whose upper face borders the air, so the free surface's
  // face has no wet face beyond its cell to take a velocity from (remap.cpp free_surface_faces,
  // the film case); the discrete hydrostatic start must hold it. The puddle must stay still.
  auto e = grid({20, 3, 6}, 0.01, 50);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.017});
  HalfSpace bed({0, 0, 1}, 0.013);
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &bed);
  Runner r{w};
  r.until(0.5);
  const double umax = max(w.local_max_speed());
  std::printf("puddle 4 mm deep on a cut bed: max speed %.3e m/s after %ld steps\n", umax, r.steps);
  EXPECT_LT(umax, 1e-6 * std::sqrt(9.81 * 0.004));
}

TEST(TerrainCells, OpenFractionsAndAperturesMatchTheAnalyticCut) {
  // The plane z = 0.05 + 0.37 x − 0.23 y through a 0.3 x 0.2 x 0.3 m box (h = 1 cm): the open
  // volume is the analytic volume above the plane; with 8 samples per axis the sampling error of a
  // cut cell is below 1/8 of its volume and of either sign, so the total is far closer.
  auto e = grid({30, 20, 30}, 0.01, 50, 8);
  HalfSpace bed({-0.37, 0.23, 1}, 0.05);
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &bed);
  // Open volume = ∫∫ (0.3 − max(0, min(0.3, z_b(x, y)))) dx dy; z_b stays inside [0, 0.3] here.
  const double zb_mean = 0.05 + 0.37 * 0.15 - 0.23 * 0.1;
  const double exact = 0.3 * 0.2 * (0.3 - zb_mean);
  const double open = w.open_volume();
  std::printf("open volume %.8f m3, exact %.8f m3 (rel. error %.2e)\n", open, exact, open / exact - 1);
  EXPECT_NEAR(open / exact, 1.0, 1e-4);
  double theta_sum = 0;
  for (double t : w.open_fraction()) {
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 1.0);
    theta_sum += t;
  }
  EXPECT_NEAR(sum(theta_sum) * 1e-6, open, 1e-12);
  // Horizontal faces (z): the open area of the face plane z = z_f is the part of the box's
  // footprint where the bed lies below z_f; summed over a whole layer of faces it is analytic.
  // Effective apertures are ≤ the geometric ones, so the sum is bounded above by it; at most one
  // cell per column lies on the bed, so it is close.
  const auto az = w.face_aperture(2);
  double az_sum = 0;
  for (double a : az) az_sum += a;
  az_sum = sum(az_sum) * 1e-4;  // m²
  double exact_area = 0;  // Σ over face layers z_f = 0 … 0.3 of the area with z_b < z_f
  for (int k = 0; k <= 30; ++k) {
    const double zf = 0.01 * k;
    // Fraction of the footprint with 0.031 + 0.37 x − 0.23 y < zf, by fine quadrature.
    int n_in = 0, n = 600;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n / 3 * 2; ++b) {
        const double x = 0.3 * (a + 0.5) / n, y = 0.2 * (b + 0.5) / (n / 3 * 2);
        n_in += 0.05 + 0.37 * x - 0.23 * y < zf;
      }
    exact_area += 0.06 * double(n_in) / double(n * (n / 3 * 2));
  }
  std::printf("horizontal open face area %.6f m2, geometric %.6f m2\n", az_sum, exact_area);
  EXPECT_LE(az_sum, exact_area * (1 + 2e-3));
  EXPECT_GT(az_sum, 0.9 * exact_area);
}

TEST(TerrainCells, ColumnCollapsingOntoASlopeKeepsItsMassAndStaysOutOfTheSolid) {
  // A 0.1 m x 0.2 m column at the left wall of a tank whose right part is a 30° ramp; it collapses,
  // runs up the ramp and falls back. Mass to round-off over every step; no water in the solid
  // (check_health: α ≤ θ); the energy ledger (with the ramp's reaction work) closes.
  auto e = grid({40, 3, 25}, 0.01, 40);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.03, 0.2}, 0});
  HalfSpace ramp({-std::tan(30 * deg), 0, 1}, -0.15 * std::tan(30 * deg));  // z < (x − 0.15) tan 30°
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &ramp);
  const auto l0 = rb::test::ledger_sums(w);
  const double m0 = sum(w.local_mass()), e0 = l0.total, ep0 = l0["Ep_water"];
  Runner r{w};
  double worst = 0, worst_e = 0, ep_min = ep0;
  while (r.t < 0.6 && !HasFatalFailure()) {
    r.step();
    worst = std::max(worst, std::abs(sum(w.local_mass()) / m0 - 1));
    if (r.steps % 20 == 0) {
      const auto l = rb::test::ledger_sums(w);
      worst_e = std::max(worst_e, std::abs(l.total - e0)), ep_min = std::min(ep_min, l["Ep_water"]);
    }
  }
  ASSERT_FALSE(HasFatalFailure());
  const double released = ep0 - ep_min;
  std::printf("mass drift max %.2e over %ld steps; ledger: worst |E - E0| %.3e J = %.2f %% of the largest "
              "potential-energy drop %.4e J\n",
              worst, r.steps, worst_e, 100 * worst_e / released, released);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_e, 0.02 * released);
}

TEST(TerrainCells, WaterSloshingOnASlopeLeavesFilmsThatGainNoEnergy) {
  // A wedge of water released at the top of a 45° bed that passes through the cell diagonals (as
  // the river case's source slope) runs down, sloshes in the tank and back up the bed, and leaves
  // films on it: cut cells half open, a fraction full, the rock below them and air above. The
  // face between such a film and the air used to fall freely under gravity while moving no water
  // (remap.cpp free_surface_faces), and the rock's share in the weight of films made it fall
  // faster (solid_share): kinetic energy from no potential energy. Ledger error over 2 s, of the
  // potential energy released, in h = 2 cm cells: 52 % before both fixes (the water's kinetic
  // energy growing from 1.5 s on), 3.0 % after (made in the splash at 0.5–1 s, flat afterwards);
  // in 1 cm cells 21 %, 6.8 % with the share fix alone, 2.0 % with both.
  auto e = grid({40, 3, 18}, 0.02, 40);
  e.water.push_back({rb::WaterRegion::Type::Box, {0.0, 0, 0.2}, {0.12, 0.06, 0.36}, 0});
  rb::lagrange::PlaneParams pp;
  pp.point = {0.0, 0.03, 0.3};
  pp.normal = {1, 0, 1};  // the bed z = 0.3 − x reaches the floor at x = 0.3 m
  pp.half_size = {2.0, 1.0};
  const rb::coupling::TerrainSolid bed(rb::lagrange::make_plane(pp), 0.02);
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &bed);
  const auto s0 = rb::test::ledger_sums(w);
  Runner r{w};
  double worst = 0, ep_min = s0["Ep_water"], ek_late = 0, ek_mid = 0;
  while (r.t < 2.0 && !HasFatalFailure()) {
    r.step();
    if (r.steps % 20) continue;
    const auto s = rb::test::ledger_sums(w);
    ep_min = std::min(ep_min, s["Ep_water"]);
    worst = std::max(worst, std::abs(s.total - s0.total));
    if (r.t > 1.0 && r.t < 1.5) ek_mid = std::max(ek_mid, s["Ek_water"]);
    if (r.t > 1.5) ek_late = std::max(ek_late, s["Ek_water"]);
  }
  ASSERT_FALSE(HasFatalFailure());
  const double released = s0["Ep_water"] - ep_min;
  std::printf("sloshing on a 45 deg bed, %ld steps: potential energy released %.4e J; ledger worst |E - E0| = %.2f %% "
              "of it; largest kinetic energy over 1-1.5 s %.2f %%, after 1.5 s %.2f %% of it\n",
              r.steps, released, 100 * worst / released, 100 * ek_mid / released, 100 * ek_late / released);
  EXPECT_LT(worst, 0.05 * released);
  EXPECT_LT(ek_late, ek_mid);  // the sloshing decays
}

TEST(TerrainCells, InitialWaterFillsOnlyTheOpenPart) {
  // Water below z = 0.155 over the 20° bed z = 0.03 + x tan 20° (the still-pool tank): the water
  // volume is the analytic area between the two lines times the tank's depth; sampled with 8
  // points per axis. Nowhere does a cell hold more water than its open volume.
  auto e = grid({40, 3, 20}, 0.01, 50, 8);
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.155});
  const double t = std::tan(20 * deg);
  HalfSpace bed({-t, 0, 1}, 0.03);
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &bed);
  const double x_shore = (0.155 - 0.03) / t;  // where the bed meets the water line (< 0.4 m)
  const double exact = 0.5 * x_shore * (0.155 - 0.03) * 0.03;
  const double vol = water_volume(w, 0.01);
  std::printf("initial water %.8f m3, exact %.8f m3 (rel. error %.2e)\n", vol, exact, vol / exact - 1);
  EXPECT_NEAR(vol / exact, 1.0, 2e-3);
  const auto a = w.alpha(), th = w.open_fraction();
  for (std::size_t c = 0; c < a.size(); ++c) ASSERT_LE(a[c], th[c] + 1e-15) << "cell " << c;
}

TEST(TerrainCells, TriangulatedPlaneGivesTheCutCellsOfItsHalfSpace) {
  // The terrain generator's inclined plane (two triangles, normal up the slope's free side) and
  // the analytic half-space it bounds must give the same open fractions and apertures: both are
  // sampled at the same points, and a point is inside exactly when it is below the plane.
  auto e = grid({24, 6, 20}, 0.01, 50, 4);
  const double t = std::tan(25 * deg);
  rb::lagrange::PlaneParams pp;
  pp.point = {0.12, 0.03, 0.03 + 0.12 * t};
  pp.normal = {-t, 0, 1};
  pp.half_size = {1.0, 1.0};
  const rb::lagrange::TerrainMesh plane = rb::lagrange::make_plane(pp);
  const rb::coupling::TerrainSolid solid(plane, 0.01);
  HalfSpace half({-t, 0, 1}, 0.03);
  rb::euler::WaterGrid a(MPI_COMM_WORLD, e, {0, 0, -9.81}, &solid), b(MPI_COMM_WORLD, e, {0, 0, -9.81}, &half);
  const auto ta = a.open_fraction(), tb = b.open_fraction();
  ASSERT_EQ(ta.size(), tb.size());
  double worst = 0, cut = 0;
  for (std::size_t c = 0; c < ta.size(); ++c) {
    worst = std::max(worst, std::abs(ta[c] - tb[c]));
    cut += ta[c] > 0 && ta[c] < 1;
  }
  EXPECT_GT(sum(cut), 100);  // the plane does cut the grid
  EXPECT_LE(worst, 1.0 / 64 + 1e-12);  // at most one sample point of 64 decided differently (on the plane)
  for (int d = 0; d < 3; ++d) {
    const auto fa = a.face_aperture(d), fb = b.face_aperture(d);
    double wf = 0;
    for (std::size_t q = 0; q < fa.size(); ++q) wf = std::max(wf, std::abs(fa[q] - fb[q]));
    EXPECT_LE(wf, 1.0 / 16 + 1e-12) << "axis " << d;
  }
  // Points of the valley generator's cross-section: above the slopes and the bed free, below solid.
  rb::lagrange::ValleyParams vp;
  vp.bed_width = 3, vp.river_length = 20, vp.source_height = 20, vp.opposite_height = 15;
  const rb::coupling::TerrainSolid valley(rb::lagrange::make_valley(vp), 1.0);
  EXPECT_FALSE(valley.inside({1.5, 10, 0.5}));    // above the bed
  EXPECT_TRUE(valley.inside({1.5, 10, -0.5}));    // under it
  EXPECT_FALSE(valley.inside({-5, 10, 5.5}));     // above the 45° source slope (z = 5 at x = −5)
  EXPECT_TRUE(valley.inside({-5, 10, 4.5}));
  EXPECT_FALSE(valley.inside({3 + 8, 10, 8 * std::tan(30 * deg) + 0.2}));  // above the 30° slope
  EXPECT_TRUE(valley.inside({3 + 8, 10, 8 * std::tan(30 * deg) - 0.2}));
  EXPECT_TRUE(valley.inside({1.5, 10, -50}));     // deep below: found by the growing search
  EXPECT_FALSE(valley.inside({1.5, 10, 60}));     // far above
  EXPECT_NEAR(valley.distance({1.5, 10, 2.0}), 2.0, 1e-12);
}

TEST(TerrainCells, APlaneThroughSamplePointsCutsEveryCellAlike) {
  // A 45° plane through the cells' diagonals passes exactly through ns sample points of each
  // row (and through face sample points): counted as half solid they give θ = ½ exactly in every
  // cut cell; decided by round-off they made θ vary by ±4 % between cells that are the same by
  // translation along the slope's strike, which drove flow along a still river's banks.
  auto e = grid({12, 5, 12}, 1.0, 50, 8);
  e.origin = {-6, 0, -6};
  rb::lagrange::ValleyParams vp;
  vp.bed_width = 0, vp.river_length = 40, vp.source_height = 20, vp.opposite_height = 20;
  vp.source_angle_deg = 45, vp.opposite_angle_deg = 45, vp.max_edge = 7;  // triangle diagonals at odd places
  vp.origin = {0, -10, 0};
  const rb::coupling::TerrainSolid solid(rb::lagrange::make_valley(vp), 1.0);
  rb::euler::WaterGrid w(MPI_COMM_WORLD, e, {0, 0, -9.81}, &solid);
  const auto th = w.open_fraction();
  double worst = 0, cut = 0;
  for (const double t : th)
    if (t > 0 && t < 1) worst = std::max(worst, std::abs(t - 0.5)), ++cut;
  EXPECT_GT(sum(cut), 20);
  EXPECT_LE(max(worst), 1e-12) << "a cut cell of the 45° V valley is not half open";
}

TEST(TerrainCells, ASolidAlignedWithTheGridIsAWall) {
  // A column collapsing in a 0.2 m tank, once with the tank's right wall at x = 0.2 m as the grid
  // boundary, once in a 0.3 m grid whose part x > 0.2 m is a solid (the half-space −x < −0.2,
  // aligned with the cell faces): same water, same total mass, the same front to within a cell.
  auto e1 = grid({20, 3, 20}, 0.01, 40), e2 = grid({30, 3, 20}, 0.01, 40);
  for (auto* e : {&e1, &e2}) e->water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.08, 0.03, 0.16}, 0});
  HalfSpace wall({-1, 0, 0}, -0.2);
  rb::euler::WaterGrid a(MPI_COMM_WORLD, e1, {0, 0, -9.81}), b(MPI_COMM_WORLD, e2, {0, 0, -9.81}, &wall);
  EXPECT_NEAR(b.open_volume(), 0.2 * 0.03 * 0.2, 1e-15);
  EXPECT_NEAR(sum(b.local_mass()) / sum(a.local_mass()), 1.0, 1e-14);
  Runner ra{a}, rb_{b};
  // Both to t = 0.25 s (the surge hits the wall at ≈ 0.12 s and climbs it).
  while (ra.t < 0.25 && !HasFatalFailure()) ra.step();
  while (rb_.t < 0.25 && !HasFatalFailure()) rb_.step();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_NEAR(sum(b.local_mass()) / sum(a.local_mass()), 1.0, 1e-12);
  // Water depth over x (columns of the middle row): the same profile to within a few percent of
  // the column height; nothing enters the solid part.
  const auto aa = a.alpha(), ab = b.alpha();
  double worst = 0, in_solid = 0;
  if (aa.size() == 20 * 3 * 20 && ab.size() == 30 * 3 * 20) {  // one rank: the whole grid here
    for (long i = 0; i < 30; ++i) {
      double da = 0, db = 0;
      for (long k = 0; k < 20; ++k) {
        if (i < 20) da += aa[std::size_t((k * 3 + 1) * 20 + i)];
        db += ab[std::size_t((k * 3 + 1) * 30 + i)];
      }
      if (i < 20) worst = std::max(worst, std::abs(da - db) * 0.01);
      else in_solid += db;
    }
    std::printf("aligned solid vs wall: largest column-depth difference %.4f m (column 0.16 m)\n", worst);
    EXPECT_LT(worst, 0.01);
    EXPECT_EQ(in_solid, 0.0);
  }
}

TEST(TerrainCells, CollapseOntoASlopeIsTheSameOnEveryRankCount) {
  // The column-on-a-ramp case on this run's ranks and on one rank, 400 steps of the same size:
  // every rank samples the cut cells of its own ghosted box, which must give the same faces the
  // same apertures — the water state then agrees to round-off (kinetic energy, mass).
  auto e = grid({40, 3, 25}, 0.01, 40);
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.1, 0.03, 0.2}, 0});
  HalfSpace ramp({-std::tan(30 * deg), 0, 1}, -0.15 * std::tan(30 * deg));
  rb::euler::WaterGrid serial(MPI_COMM_SELF, e, {0, 0, -9.81}, &ramp);
  rb::euler::WaterGrid parallel(MPI_COMM_WORLD, e, {0, 0, -9.81}, &ramp);
  double t = 0, dt_prev = 0;
  for (long n = 0; n < 1000; ++n) {
    const double dt = 0.9 * std::min(serial.stable_step().dt, -max(-parallel.stable_step().dt));
    rb::StepContext s;
    s.step = n, s.t = t, s.dt_prev = dt_prev, s.dt = dt;
    serial.advance(s);
    parallel.advance(s);
    t += dt, dt_prev = dt;
  }
  const double k1 = serial.local_kinetic_energy(), kp = sum(parallel.local_kinetic_energy());
  std::printf("after t = %.3f s: Ek %.10e J (1 rank) vs %.10e J\n", t, k1, kp);
  EXPECT_GT(k1, 0.01);  // it is moving (the surge is on the ramp)
  EXPECT_NEAR(kp, k1, 1e-10 * k1);
  EXPECT_NEAR(sum(parallel.local_mass()), serial.local_mass(), 1e-13 * serial.local_mass());
}

// terrain[i].water_solid: false keeps a surface out of the water's static solid. The cut cells take
// the side of the nearest surface, so the river's end wall, a plane standing on the grid's own
// boundary y = 0 and reaching down into the valley's rock, would make the rock next to it free:
// a point 15 m inside the source slope and 0.5 m from the wall is on the wall's free side. The
// blocks' contact, which takes every surface piece by piece, keeps the wall.
TEST(TerrainCells, AWallForTheBlocksOnlyIsNotPartOfTheWatersSolid) {
  const char* yaml = R"(
case: {name: walls}
time: {end_time: 1}
euler: {origin: [-30, 0, -2], cells: [60, 10, 30], h: 1.0, water: [{type: below, level: 10.0}]}
terrain:
  - {type: valley, max_edge: 10}
  - {type: plane, point: [21.6, 0, 75], normal: [0, 1, 0], half_length_u: 172, half_length_v: 75, max_edge: 10,
     water_solid: false}
)";
  const rb::CaseConfig cfg = rb::parse_case(yaml, "<test>");
  ASSERT_EQ(cfg.terrain.size(), 2u);
  EXPECT_TRUE(cfg.terrain[0].water_solid);
  EXPECT_FALSE(cfg.terrain[1].water_solid);
  const rb::lagrange::TerrainMesh contact = rb::build_terrain(cfg, rb::TerrainUse::contact);
  const rb::lagrange::TerrainMesh water = rb::build_terrain(cfg, rb::TerrainUse::water_solid);
  rb::CaseConfig valley_only = cfg;
  valley_only.terrain.pop_back();
  const rb::lagrange::TerrainMesh valley = rb::build_terrain(valley_only);
  EXPECT_EQ(water.triangles(), valley.triangles());
  EXPECT_GT(contact.triangles(), valley.triangles());
  EXPECT_TRUE(rb::has_water_solid(cfg));
  // Inside the source slope (surface z = -x = 20 m at x = -20 m), 0.5 m from the wall.
  const rb::Vec3 rock{-20.0, 0.5, 5.0};
  EXPECT_TRUE(rb::coupling::TerrainSolid(water, 1.0).inside(rock));
  EXPECT_FALSE(rb::coupling::TerrainSolid(contact, 1.0).inside(rock)) << "the reason for the key";
  // Above the slope, in the air over the river: free either way.
  EXPECT_FALSE(rb::coupling::TerrainSolid(water, 1.0).inside(rb::Vec3{-5.0, 0.5, 30.0}));
}
