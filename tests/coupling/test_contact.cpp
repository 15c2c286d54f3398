// Tests of the penalty contact with Coulomb friction (src/coupling/contact.*, broad_phase.*), run
// through the real driver with the real solids. Every expected value is an independent truth:
//  * a rigid block on a slope of angle θ under gravity slides at a = g (sin θ − μ cos θ) and
//    stays put when tan θ < μ (Coulomb);
//  * a spring–dashpot with ζ = −ln e / √(π² + ln² e) rebounds with e (the block hits the plane
//    face down without gravity, so the contact is the only force);
//  * a column of 10 cubes on a base tilted to 0.8 atan μ neither slides (tan θ < μ) nor topples;
//  * forces are equal and opposite: the momentum of two colliding blocks is conserved;
//  * a block sliding to rest on a plane loses exactly its kinetic energy to friction, over
//    v0² / (2 μ g);
//  * a cube tumbling corner-, edge- or edge-on-edge-first into another at 10 m/s stays out of
//    it to 1 % of its side;
//  * the hashed grid finds the same pairs as the O(n²) search, with O(n) work.
// The rock of these tests has E = 1 GPa unless stated (the contact laws and the truths do not
// depend on E; the step is 3× longer than with 10 GPa). Meshes live on rank 0, every rank runs.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <set>

#include "core/driver.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "coupling/broad_phase.hpp"
#include "coupling/cohesive_contact.hpp"
#include "coupling/contact.hpp"
#include "lagrange/cohesive.hpp"
#include "lagrange/solids.hpp"
#include "lagrange/terrain.hpp"
#include "../support/test_helpers.hpp"

namespace fs = std::filesystem;
using namespace rb;
using namespace rb::lagrange;
using namespace rb::coupling;

namespace {

constexpr double kRho = 2500, kNu = 0.25, kG = 9.81;
StVenantKirchhoff rock(double E = 1e9) { return StVenantKirchhoff::from_young_poisson(E, kNu, kRho); }

using rb::test::rank;
using rb::test::Watch;

CaseConfig config(const std::string& name, double end_time) { return rb::test::run_config("rb_test_contact_", name, end_time); }

using rb::test::column;
using rb::test::MemoryOutputs;
using rb::test::NullSink;

// Runs after the other modules' advance: x(n+1), v(n+½) at t(n+1) = s.t + s.dt.
SolidsOptions gravity(Vec3 g) {
  SolidsOptions o;
  o.gravity_m_s2 = g;
  o.bulk_viscosity.reset();
  return o;
}

TerrainMesh ground(double z = 0, double half = 20) {
  PlaneParams p;
  p.point = {0, 0, z};
  p.half_size = {half, half};
  return make_plane(p);
}

struct Body {
  Vec3 center{}, size{1, 1, 1}, rotation_deg{};
  long m = 1;
};
BlockMesh blocks(const std::vector<Body>& bodies) {
  BlockMesh mesh;
  if (rank() != 0) return mesh;
  for (const auto& b : bodies) {
    SourceRockConfig c;
    c.material = 0;
    c.size = b.size, c.center = b.center, c.rotation_deg = b.rotation_deg, c.m = b.m;
    mesh.add_source_rock(c);
  }
  return mesh;
}

// Mass-weighted mean over the nodes of block b of a nodal vector field.
Vec3 block_mean(const Solids& s, std::int32_t b, const ConstVec3Spans& f) {
  Vec3 p{0, 0, 0};
  double M = 0;
  for (std::size_t n = 0; n < std::size_t(s.n_nodes()); ++n) {
    if (s.node_block()[n] != b) continue;
    const double m = s.nodal_mass()[n];
    M += m;
    p[0] += m * f.x[n], p[1] += m * f.y[n], p[2] += m * f.z[n];
  }
  return {p[0] / M, p[1] / M, p[2] / M};
}
// Centre-of-mass velocity of block b from v(n+½) [m/s], and its centre of mass [m].
Vec3 block_velocity(const Solids& s, std::int32_t b) { return block_mean(s, b, s.velocities()); }
Vec3 block_position(const Solids& s, std::int32_t b) { return block_mean(s, b, s.positions()); }

void set_velocity(Solids& s, Vec3 v, Vec3 omega = {0, 0, 0}, Vec3 about = {0, 0, 0}, std::int32_t only = -1) {
  for (std::size_t n = 0; n < std::size_t(s.n_nodes()); ++n) {
    if (only >= 0 && s.node_block()[n] != only) continue;
    const double r[3] = {s.positions().x[n] - about[0], s.positions().y[n] - about[1], s.positions().z[n] - about[2]};
    s.velocities().x[n] = v[0] + omega[1] * r[2] - omega[2] * r[1];
    s.velocities().y[n] = v[1] + omega[2] * r[0] - omega[0] * r[2];
    s.velocities().z[n] = v[2] + omega[0] * r[1] - omega[1] * r[0];
  }
  s.evaluate_state();
}

// Gravity tilted by θ about y: the plane z = 0 is then a slope falling towards +x.
Vec3 tilted_gravity(double theta) { return {kG * std::sin(theta), 0.0, -kG * std::cos(theta)}; }

// Lower the block so that it starts in equilibrium on its 4 corners (k_p each, load N).
void preload(Solids& s, double N, double kp) {
  for (auto& z : s.positions().z) z -= N / (4 * kp);
  s.evaluate_state();
}

}  // namespace

// ---- friction on a slope -----------------------------------------------------------------------

TEST(Contact, BlockSlidesDownASlopeAtGTimesSinMinusMuCos) {
  const double theta = 30 * std::numbers::pi / 180, mu = 0.2;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0, 0, 0.5}}}), std::vector{rock()},
                                    gravity(tilted_gravity(theta)));
  ContactOptions o;
  o.friction_block_terrain = mu;
  const double kp = o.penalty_factor * (rock().lambda_Pa + 2 * rock().mu_Pa / 3);  // V_e = 1 m³
  if (rank() == 0) preload(*s, kRho * kG * std::cos(theta), kp);
  const double dt_free = s->stable_step().dt;
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(), o);
  if (rank() == 0) {
    EXPECT_NEAR(c->block_stiffness(0), kp, 1e-6 * kp);
    // The preloaded block rests on its 4 corners: the whole base is the contact area.
    EXPECT_EQ(c->stats().points_block_terrain, 4u);
    EXPECT_NEAR(c->stats().area_block_terrain_m2, 1.0, 1e-9);
  }
  // Least-squares slope of the block's velocity over 0.1 s < t < 1 s.
  double st = 0, sv = 0, stt = 0, stv = 0, n = 0, z_min = 1e9, z_max = -1e9;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    if (rank() != 0) return;
    const double t = ctx.t + 0.5 * ctx.dt;  // v(n+½)
    const Vec3 v = block_velocity(*s, 0);
    z_min = std::min(z_min, block_position(*s, 0)[2]), z_max = std::max(z_max, block_position(*s, 0)[2]);
    if (t < 0.1) return;
    st += t, sv += v[0], stt += t * t, stv += t * v[0], n += 1;
  };
  MemoryOutputs out;
  const CaseConfig cfg = config("slide", 1.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  std::printf("[slide] %s: %ld steps, dt %.3g s (%s: %s)\n", sum.stop_reason.c_str(), sum.steps, 1.0 / double(sum.steps), sum.last_limit.who.c_str(),
              sum.last_limit.where.c_str());
  if (rank() != 0) return;
  std::printf("[slide] stable step of the block %.4g s free, %.4g s on its 4 corner contacts (factor %.3f)\n", dt_free,
              s->stable_step().dt, s->stable_step().dt / dt_free);
  const double a = (n * stv - st * sv) / (n * stt - st * st);
  const double a_true = kG * (std::sin(theta) - mu * std::cos(theta));
  std::printf("[slide] a = %.6f m/s^2, g (sin - mu cos) = %.6f, error %.2e; block z in [%.6f, %.6f] m; "
              "friction dissipation %.6g J, ledger error %.2e\n",
              a, a_true, a / a_true - 1, z_min, z_max, c->friction_dissipation(), sum.energy_error_rel);
  EXPECT_NEAR(a, a_true, 0.01 * a_true);
  EXPECT_LT(z_max - z_min, 1e-3);  // the block neither jumps nor sinks (it rocks on its corners by 0.1 mm)
  // Measured 1.5e-5 (2.0e-4 with the slip work of x(n) alone and no work of ended points).
  EXPECT_LT(sum.energy_error_rel, 1e-4);
}

TEST(Contact, BlockStaysPutWhenTanThetaIsBelowMu) {
  const double theta = 8 * std::numbers::pi / 180, mu = 0.2;  // tan θ = 0.14 < μ
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0, 0, 0.5}}}), std::vector{rock()},
                                    gravity(tilted_gravity(theta)));
  ContactOptions o;
  o.friction_block_terrain = mu;
  const double kp = o.penalty_factor * (rock().lambda_Pa + 2 * rock().mu_Pa / 3);
  if (rank() == 0) preload(*s, kRho * kG * std::cos(theta), kp);
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(), o);
  const Vec3 x0 = rank() == 0 ? block_position(*s, 0) : Vec3{};
  MemoryOutputs out;
  const CaseConfig cfg = config("stick", 1.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  d.run();
  if (rank() != 0) return;
  const Vec3 x1 = block_position(*s, 0);
  std::printf("[stick] drift %.3g m along the slope after 1 s; slip work %.3g J\n", x1[0] - x0[0],
              c->friction_dissipation());
  EXPECT_LT(std::abs(x1[0] - x0[0]), 1e-4);
}

// ---- restitution ---------------------------------------------------------------------------------

TEST(Contact, CubeDroppedOnAPlaneReboundsWithTheSetRestitution) {
  // penalty_factor 0.05: a spring–dashpot only rebounds with its e when the contact lasts many
  // steps (here about 30); at the default 0.5 a face-down impact lasts about 6 steps and the
  // rebound is off by up to 60 % (docs/contact.md).
  for (const double e : {0.8, 0.5, 0.3}) {
    auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0, 0, 0.51}}}), std::vector{rock()},
                                      gravity({0, 0, 0}));
    const double v_in = 2.0;
    if (rank() == 0) set_velocity(*s, {0, 0, -v_in});
    ContactOptions o;
    o.restitution_block_terrain = e;
    o.penalty_factor = 0.05;
    auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(), o);
    double v_out = NAN;
    bool touched = false;
    auto w = std::make_shared<Watch>();
    w->after = [&](const StepContext&) {
      if (rank() != 0) return;
      if (c->stats().points > 0) touched = true;
      if (touched && c->stats().points == 0 && std::isnan(v_out)) v_out = block_velocity(*s, 0)[2];
    };
    MemoryOutputs out;
    const CaseConfig cfg = config("rebound", 0.03);
  Driver d(MPI_COMM_WORLD, cfg, out);
    d.add(s), d.add(c), d.add(w);
    const RunSummary sum = d.run();
    if (rank() != 0) continue;
    std::printf("[rebound] e = %.2f: v_out / v_in = %.4f (error %.2f %%), damping dissipation %.4g J of %.4g J, "
                "ledger error %.2e\n",
                e, v_out / v_in, 100 * (v_out / v_in / e - 1), c->damping_dissipation(), 0.5 * kRho * v_in * v_in,
                sum.energy_error_rel);
    EXPECT_NEAR(v_out / v_in, e, 0.05 * e);
    // The penalty spring starts and ends between steps: measured 0.4–0.8 % of the impact energy
    // (2.4–2.7 % while the damping work of the step after the last contact went uncounted).
    EXPECT_LT(sum.energy_error_rel, 0.01);
  }
}

// ---- a column of cubes at rest -------------------------------------------------------------------

TEST(Contact, ColumnOfTenCubesOnATiltedBaseStandsStill) {
  // μ = 0.1: with μ = 0.2 a column of 10 unit cubes on a base tilted to 0.8 atan μ = 9.1° topples
  // (its centre of mass 5 m up overhangs the base edge by 5 tan 9.1° − 0.5 = 0.3 m); at 0.8 atan 0.1
  // = 4.6° it overhangs nothing (0.40 m < 0.5 m) and tan θ = 0.08 < μ: it must neither slide nor tip.
  const double mu = 0.1, theta = 0.8 * std::atan(mu);
  // E = 10 GPa (the study's rock): the column is an elastic chain of penalty joints whose lean under
  // the tilted load scales with 1/E; with 1 GPa its sway ratchets the unloaded corners downhill.
  const double EC = 10e9;
  std::vector<Body> column;
  const int NC = 10;
  for (int i = 0; i < NC; ++i) column.push_back({{0, 0, 0.5 + i}});
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks(column), std::vector{rock(EC)},
                                    gravity(tilted_gravity(theta)));
  ContactOptions o;
  o.friction_block_block = o.friction_block_terrain = mu;
  // e = 0.2 damps the start-up: the load is applied at once at t = 0 (an undamped column chatters).
  o.restitution_block_block = o.restitution_block_terrain = 0.2;
  // Start near static equilibrium: each joint pre-compressed by its load (4 points of k_p on the
  // terrain, 8 between two blocks: the corners of each against the other's face).
  const double kp = o.penalty_factor * (rock(EC).lambda_Pa + 2 * rock(EC).mu_Pa / 3), W = kRho * kG * std::cos(theta);
  if (rank() == 0) {
    for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
      const int b = s->node_block()[n];
      double shift = NC * W / (4 * kp);
      for (int j = 1; j <= b; ++j) shift += (NC - j) * W / (8 * kp);
      s->positions().z[n] -= shift;
    }
    s->evaluate_state();
  }
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock(EC)}, ground(), o);
  std::vector<Vec3> x0;
  if (rank() == 0)
    for (std::int32_t b = 0; b < NC; ++b) x0.push_back(block_position(*s, b));
  double drift = 0;
  auto w = std::make_shared<Watch>();
  std::vector<Vec3> x_half;
  w->after = [&](const StepContext& ctx) {
    if (rank() != 0) return;
    if (x_half.empty() && ctx.t + ctx.dt >= 0.5)
      for (std::int32_t b = 0; b < NC; ++b) x_half.push_back(block_position(*s, b));
  };
  MemoryOutputs out;
  const CaseConfig cfg = config("column", 2.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  if (rank() != 0) return;
  // Drift after the load has settled (the column first shortens elastically by ~N/k per joint):
  // tangential motion of every block between t = 0.5 s and 2 s.
  double settle = 0;
  for (std::int32_t b = 0; b < NC; ++b) {
    const Vec3 x = block_position(*s, b);
    drift = std::max({drift, std::abs(x[0] - x_half[std::size_t(b)][0]), std::abs(x[1] - x_half[std::size_t(b)][1])});
    settle = std::max(settle, std::abs(x[0] - x0[std::size_t(b)][0]));
  }
  std::printf("[column] %ld steps; tangential drift 0.5 s -> 2 s: %.3g m (of the 1 m side); from t = 0: %.3g m; "
              "%zu contact points; ledger error %.2e\n",
              sum.steps, drift, settle, c->stats().points, sum.energy_error_rel);
  EXPECT_LT(drift, 1e-3);
  EXPECT_LT(settle, 0.03);  // the start-up sway (measured 1.5 cm at the top, docs/contact.md)
}

TEST(Contact, PackedCubeOfBlocksSlidesWithoutGainingEnergy) {
  // A 12.5 m cube of 5 x 5 x 5 separate 2.5 m blocks (no cohesion) sliding frictionless down a 45°
  // plane: every block corner lies on a neighbour's face edge. Truth: the whole packed cube slides
  // at g sin θ and nothing inside it starts to spin or vibrate. With a face tolerance of 1e-3 the
  // shared corners dropped in and out of contact at finite depth and energy grew (the 1000-block
  // cube of the dry-avalanche case blew up after ≈ 1.5 s: docs/contact.md).
  // As in the river case: a real 45° slope (two triangles) and the cube rotated onto it, so that
  // the lattice corners sit on the face edges only to round-off.
  const double EC = 10e9, theta = std::numbers::pi / 4;
  const Vec3 n{std::sin(theta), 0, std::cos(theta)};  // the slope's normal; it falls towards +x
  BlockMesh mesh;
  if (rank() == 0) {
    SourceRockConfig sr;
    sr.material = 0, sr.size = {12.5, 12.5, 12.5}, sr.k = 4, sr.m = 1;
    sr.center = {6.25 * n[0], 0, 6.25 * n[2]};
    sr.rotation_deg = {0, 45, 0};
    mesh.add_source_rock(sr);
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock(EC)}, gravity({0, 0, -kG}));
  ContactOptions o;
  o.friction_block_block = o.friction_block_terrain = 0.0;
  o.restitution_block_block = o.restitution_block_terrain = 0.5;
  PlaneParams pp;
  pp.normal = n, pp.half_size = {60, 60};
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock(EC)}, make_plane(pp), o);
  MemoryOutputs out;
  const CaseConfig cfg = config("packed", 2.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  const RunSummary sum = d.run();
  if (rank() != 0) return;
  const SolidsSummary sm = s->summary();
  Vec3 x{0, 0, 0};
  for (std::int32_t b = 0; b < 125; ++b) {
    const Vec3 xb = block_position(*s, b);
    for (int a = 0; a < 3; ++a) x[std::size_t(a)] += xb[std::size_t(a)] / 125.0;
  }
  const Vec3 x0{6.25 * n[0], 0, 6.25 * n[2]};
  const double travel = std::hypot(x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]);
  const double expected = 0.5 * kG * std::sin(theta) * sum.t * sum.t;
  std::printf("[packed] %ld steps; travel %.4f m (g sin θ: %.4f); rotational %.3g J of %.3g J; ledger error %.2e\n",
              sum.steps, travel, expected, sm.rotational, sm.kinetic, sum.energy_error_rel);
  EXPECT_NEAR(travel, expected, 1e-3 * expected);
  // Measured: 0.36 J of 4.7e8 J and a balance error of 7e-9; with the old 1e-3 face tolerance
  // 197 J and 8e-6 at 2 s, growing (both limits fail then).
  EXPECT_LT(sm.rotational, 1e-8 * sm.kinetic);
  EXPECT_LT(std::abs(sum.energy_error_rel), 1e-6);
}

TEST(Contact, StackOfTwoCubesWithoutDampingOrFrictionKeepsItsEnergy) {
  // Two unit cubes of the study's rock placed on each other on a plane, released: undamped (e = 1),
  // frictionless, f_p = 0.1 (the dry avalanche's). Truth: no energy enters or leaves; the stack
  // bounces on its penalty springs for ever. The corners of the two cubes coincide, so their
  // points sit on the face edges and the faces warp by a few µm as the cubes vibrate: when the
  // corner-hull axes (not the bilinear faces) decided whether the pair touched, points appeared
  // at finite depth and the stack gained 0.54 J of its 1.2 J in 1 s (30 J in 2 s).
  const double EC = 10e9;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0, 0, 0.5}}, {{0, 0, 1.5}}}), std::vector{rock(EC)},
                                    gravity({0, 0, -kG}));
  ContactOptions o;
  o.penalty_factor = 0.1;
  o.friction_block_block = o.friction_block_terrain = 0;
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock(EC)}, ground(), o);
  MemoryOutputs out;
  CaseConfig cfg = config("stack_e1", 1.0);
  cfg.output.history_interval = 0.1;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  const RunSummary sum = d.run();
  double worst = 0, drop = 0;
  for (const auto& r : out.rows) {
    worst = std::max(worst, std::abs(column(r, "energy_error_J")));
    drop = std::max(drop, -column(r, "Ep_blocks_J"));
  }
  if (rank() != 0) return;
  std::printf("[stack e=1] %ld steps; largest |balance error| %.3g J (potential drop up to %.3g J), relative %.2e\n",
              sum.steps, worst, drop, sum.energy_error_rel);
  // Measured 0.018 J of 1.4 J; the remaining error is the penalty onset/offset of the corners that
  // lift off every bounce (docs/contact.md).
  EXPECT_LT(worst, 0.05 * drop);
}

TEST(Contact, PileOfBlocksFallingOntoASlopeKeepsItsLedger) {
  // A 7.5 m cube of 3 x 3 x 3 separate 2.5 m blocks falls 2 m onto a 30° plane (μ = 0.2, e = 0.5)
  // and breaks up on it. Truth: the ledger closes (released potential = kinetic + strain + contact
  // energy + friction + damping), and the damping ratio of a block corner touched by several
  // neighbours at once stays within the bound of one manifold (below). The blocks' contacts appear at the impact, when the step is still
  // the free-flight one: the step must shrink in the same step (measured: 12 % of the energy gained
  // in the first impact step when it did not).
  const double EC = 10e9, theta = std::numbers::pi / 6;
  const Vec3 n{std::sin(theta), 0, std::cos(theta)};
  BlockMesh mesh;
  if (rank() == 0) {
    SourceRockConfig sr;
    sr.material = 0, sr.size = {7.5, 7.5, 7.5}, sr.k = 2, sr.m = 1;
    sr.center = {5.75 * n[0], 0, 5.75 * n[2]};
    sr.rotation_deg = {0, 30, 0};
    mesh.add_source_rock(sr);
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock(EC)}, gravity({0, 0, -kG}));
  ContactOptions o;
  o.restitution_block_block = o.restitution_block_terrain = 0.5;
  PlaneParams pp;
  pp.normal = n, pp.half_size = {60, 60};
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock(EC)}, make_plane(pp), o);
  double xi_max = 0;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext&) { xi_max = std::max(xi_max, c->stats().max_node_damping_ratio); };
  MemoryOutputs out;
  const CaseConfig cfg = config("falling_pile", 1.0);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  if (rank() != 0) return;
  std::printf("[falling pile] %ld steps; friction %.3g J, damping %.3g J; ledger error %.2e; largest node damping "
              "ratio %.3f (zeta %.3f)\n",
              sum.steps, c->friction_dissipation(), c->damping_dissipation(), sum.energy_error_rel, xi_max,
              damping_ratio_from_restitution(0.5));
  EXPECT_GT(c->damping_dissipation(), 1e6);  // the impact happened
  // Measured 1.6e-2 (0.18 with the step of the free flight in the impact's first step); 8e-4
  // with the dashpots of a node shared by its manifolds.
  EXPECT_LT(sum.energy_error_rel, 0.03);
  // The node's damping ratio does not grow with the number of manifolds acting on it. With
  // c_i = 2 ζ √(k_i m_i / n) over the n manifolds on a node (Cauchy–Schwarz, Σ S k_i ≤ g + k_c):
  // ξ ≤ ζ √(Σ_i S_i m_i / (n m)) ≤ ζ √(S m_i / m) for one point of each manifold at the node; for
  // these equal single-element blocks the largest, S = 4 (a residual point) and a single-point
  // pair's m_i = M/2 = 4 m, gives 4 ζ. Each dashpot sized alone gives up to √n times more:
  // measured 1.53 (7.1 ζ; 2303 steps), and 0.69 with the shared budget (2014 steps).
  EXPECT_LT(xi_max, 4.0 * damping_ratio_from_restitution(0.5));
}

TEST(Contact, TumblingCubesOverASlopeBreakKeepTheirLedger) {
  // The laboratory rockfall of DESIGN.md §3.4 with 3³ cubes (cases/lab_rockfall_3.yaml): 27 loose
  // 0.1 m granite cubes slide, tumble and collide down the 35° chute and over its slope break for
  // 2 s. Truth: the ledger closes — the released potential energy equals the kinetic, strain and
  // contact energy plus the friction and damping. This is the case whose cubes, until session 7,
  // met at band entries and at pairs with no point at all: balance error 75–296 J of ≈ 900 J
  // released (8–32 %) over four runs with the start shifted by 0.1 mm steps; now 0.4–2.7 J.
  const auto granite = StVenantKirchhoff::from_young_poisson(5e9, 0.25, 2540);
  const double th = 35 * std::numbers::pi / 180, s_mid = 3.75, half = 0.15;
  BlockMesh mesh;
  if (rank() == 0) {
    SourceRockConfig sr;
    sr.material = 0, sr.size = {0.3, 0.3, 0.3}, sr.k = 2, sr.m = 1;
    sr.center = {-s_mid * std::cos(th) + half * std::sin(th), 0, s_mid * std::sin(th) + half * std::cos(th)};
    sr.rotation_deg = {0, 35, 0};
    mesh.add_source_rock(sr);
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{granite}, gravity({0, 0, -kG}));
  ContactOptions o;
  o.penalty_factor = 0.05;
  o.friction_block_block = o.friction_block_terrain = 0.63;
  o.restitution_block_block = 0.37, o.restitution_block_terrain = 0.40;
  ChuteParams cp;  // 35°, slope 4 m, run-out 10 m widening from 2 m to 6 m
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{granite}, make_chute(cp), o);
  MemoryOutputs out;
  CaseConfig cfg = config("lab_rockfall_3", 2.0);
  cfg.output.history_interval = 0.05;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  const RunSummary sum = d.run();
  double worst = 0, released = 0, deepest = 0;
  for (const auto& r : out.rows) {
    worst = std::max(worst, std::abs(column(r, "energy_error_J")));
    released = std::max(released, -column(r, "Ep_blocks_J"));
    deepest = std::max(deepest, column(r, "contact_max_penetration_rel"));
  }
  if (rank() != 0) return;
  std::printf("[lab 3^3] %ld steps; released %.1f J; friction %.1f J, damping %.1f J; deepest %.2f %% of a side; "
              "largest |balance error| %.3g J\n",
              sum.steps, released, c->friction_dissipation(), c->damping_dissipation(), 100 * deepest, worst);
  EXPECT_GT(c->friction_dissipation(), 0.3 * released);  // the cubes slid and tumbled down
  EXPECT_LT(worst, 0.01 * released);
  EXPECT_LT(deepest, 0.02);  // 0.5–0.7 % measured (2.3 % before session 7)
}

// ---- continuity of the contact potential ------------------------------------------------------------

namespace {
// Runs the blocks of s against each other and the terrain with frictionless, undamped (e = 1)
// contact at f_p = 0.1 for t_end s, a history row every `row` s. Returns the largest |balance
// error| over the initial kinetic energy, and the deepest penetration / side.
std::pair<double, double> undamped_energy_error(std::shared_ptr<Solids> s, const StVenantKirchhoff& law,
                                                TerrainMesh terrain, const std::string& name, double t_end,
                                                double row) {
  ContactOptions o;
  o.penalty_factor = 0.1;
  o.friction_block_block = o.friction_block_terrain = 0;
  o.restitution_block_block = o.restitution_block_terrain = 1.0;
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{law}, std::move(terrain), o);
  double deepest = 0;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext&) { deepest = std::max(deepest, c->stats().max_depth_rel); };
  MemoryOutputs out;
  CaseConfig cfg = config(name, t_end);
  cfg.output.history_interval = row;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  d.run();
  double worst = 0, ek0 = out.rows.empty() ? 0 : column(out.rows.front(), "Ek_blocks_J");
  for (const auto& r : out.rows) worst = std::max(worst, std::abs(column(r, "energy_error_J")));
  return {worst / ek0, deepest};
}

// Two packed 3 m cubes of 3 x 3 x 3 separate 1 m blocks, turned by rot_a / rot_b, driven into each
// other at a closing speed of `speed` with some spin, no gravity, no terrain, frictionless and
// undamped (e = 1), for `t_end` s. Returns the largest |balance error| over the initial kinetic
// energy, and the deepest penetration / side.
std::pair<double, double> packed_collision(Vec3 rot_a, Vec3 rot_b, double speed, double t_end) {
  const double EC = 10e9;
  BlockMesh mesh;
  if (rank() == 0) {
    for (int q = 0; q < 2; ++q) {
      SourceRockConfig sr;
      sr.material = 0, sr.size = {3, 3, 3}, sr.k = 2, sr.m = 1;
      sr.center = {q == 0 ? -2.7 : 2.7, q == 0 ? 0.3 : -0.2, q == 0 ? 0.0 : 0.4};
      sr.rotation_deg = q == 0 ? rot_a : rot_b;
      mesh.add_source_rock(sr);
    }
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock(EC)}, gravity({0, 0, 0}));
  if (rank() == 0) {
    for (std::int32_t b = 0; b < 27; ++b) set_velocity(*s, {0.5 * speed, 0, 0}, {0, 1, 2}, {-2.7, 0.3, 0}, b);
    for (std::int32_t b = 27; b < 54; ++b) set_velocity(*s, {-0.5 * speed, 0, 0}, {1, 0, -1}, {2.7, -0.2, 0.4}, b);
  }
  return undamped_energy_error(s, rock(EC), TerrainMesh{}, "packed_collision", t_end, 0.005);
}

// A packed cube of k+1 per side 1 m blocks thrown at `speed` onto a plane tilted by theta about y,
// undamped and frictionless, no gravity. Largest |balance error| / Ek0 and deepest penetration.
std::pair<double, double> packed_crush(int k, Vec3 rot, double speed, double t_end, double theta_deg) {
  const double EC = 10e9, th = theta_deg * std::numbers::pi / 180;
  const double half = 0.5 * (k + 1);
  BlockMesh mesh;
  if (rank() == 0) {
    SourceRockConfig sr;
    sr.material = 0, sr.size = {2 * half, 2 * half, 2 * half}, sr.k = k, sr.m = 1;
    sr.center = {0, 0, 1.8 * half + 0.3};
    sr.rotation_deg = rot;
    mesh.add_source_rock(sr);
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock(EC)}, gravity({0, 0, 0}));
  if (rank() == 0) set_velocity(*s, {0, 0, -speed}, {0.5, 1, 0}, {0, 0, 1.8 * half + 0.3});
  PlaneParams pp;
  pp.normal = {std::sin(th), 0, std::cos(th)}, pp.half_size = {60, 60};
  return undamped_energy_error(s, rock(EC), make_plane(pp), "packed_crush", t_end, 0.002);
}
}  // namespace

// Truth for both tests below: with no friction, no damping (e = 1) and no gravity the contact
// forces are conservative, so the total energy stays what it was (the ledger's balance error is
// the energy that entered or left without work). The impacts at 20–40 m/s drive corners 5–12 % of
// a 1 m side into the neighbouring blocks, as the source rock's 40 m/s impact on the river bed
// does (docs/contact.md, "Session 13"): across the faces' edges, from the side into a face, and
// between the face and edge axes of a pair. Wherever a point's potential jumps, ½ k (d_new² − d_old²)
// enters or leaves without work. Measured (largest |error| / Ek0, before → after session 13):
//   crush  4³ tilted 40 m/s 5.2 → 0.61 %, 5³ skew 20 m/s 2.8 → 0.86 %, 4³ skew 40 m/s 10.6 → 2.8 %
//          and 9.3 → 1.4 %; aligned lattices flat on the plane 6.5 → 7.3 % and 3.1 → 5.1 %
//   collision aligned 1.8 → 0.9 %, edge on face 2.8 → 3.3 %, corner on edge 2.0 → 1.5 %, skew
//          4.7 → 1.2 %, 3.3 → 1.5 %, 13.7 → 2.3 %.
// The aligned lattice crushed flat loses energy: corners pressed below the top faces of the layer
// beneath leave a face's band at depth as the layer spreads (an ordinary point ends with ½ k d²),
// which the old jump into a face on entry used to offset. It is bounded here, not solved.
TEST(Contact, PackedCubeCrushedOnAPlaneKeepsItsEnergy) {
  struct Case {
    const char* name;
    int k;
    Vec3 rot;
    double speed, theta;
    bool aligned;
  };
  const Case cases[] = {{"4^3 tilted 40", 3, {5, 10, 0}, 40, 30, false},  {"5^3 skew 20", 4, {10, 20, 30}, 20, 0, false},
                        {"4^3 skew 40 a", 3, {17, -8, 25}, 40, 10, false}, {"4^3 skew 40 b", 3, {-12, 31, 7}, 40, 25, false},
                        {"4^3 flat 40", 3, {0, 0, 0}, 40, 0, true},        {"5^3 flat 40", 4, {0, 0, 0}, 40, 20, true}};
  for (const auto& k : cases) {
    const auto [err, deep] = packed_crush(k.k, k.rot, k.speed, 0.15, k.theta);
    if (rank() != 0) continue;
    std::printf("[packed crush] %-15s largest |balance error| / Ek0 %.3e, deepest %.2f %% of a side\n", k.name, err,
                100 * deep);
    EXPECT_GT(deep, 0.03) << k.name;  // the impact drove corners deep
    EXPECT_LT(err, k.aligned ? 0.10 : 0.035) << k.name;
  }
}

TEST(Contact, PackedCubesCollidingUndampedAndFrictionlessKeepTheirEnergy) {
  struct Case {
    const char* name;
    Vec3 a, b;
  };
  const Case cases[] = {{"aligned", {0, 0, 0}, {0, 0, 0}},
                        {"edge on face", {0, 0, 45}, {0, 0, 0}},
                        {"corner on edge", {0, 35.264, 45}, {30, 0, 0}},
                        {"skew", {10, 20, 30}, {-25, 15, 5}},
                        {"skew b", {-20, 5, 40}, {12, -30, 18}},
                        {"skew c", {33, 12, -9}, {4, 22, -37}}};
  for (const auto& k : cases) {
    const auto [err, deep] = packed_collision(k.a, k.b, 40.0, 0.12);
    if (rank() != 0) continue;
    std::printf("[packed collision] %-15s largest |balance error| / Ek0 %.3e, deepest %.2f %% of a side\n", k.name,
                err, 100 * deep);
    EXPECT_GT(deep, 0.03) << k.name;
    EXPECT_LT(err, 0.035) << k.name;
  }
}

// ---- conservation -------------------------------------------------------------------------------------

TEST(Contact, MomentumIsConservedToRoundOffInABlockBlockCollision) {
  // A spinning, tilted cube hits a resting one off-centre, no gravity, no terrain.
  auto s = std::make_shared<Solids>(
      MPI_COMM_WORLD, blocks({{{0, 0, 0}, {1, 1, 1}, {20, 35, 10}}, {{1.45, 0.3, 0.2}, {1, 1, 1}, {0, 0, 0}, 2}}),
      std::vector{rock()}, gravity({0, 0, 0}));
  if (rank() == 0) set_velocity(*s, {5, 0.5, -0.3}, {3, -8, 5}, {0, 0, 0}, 0);
  ContactOptions o;
  o.friction_block_block = 0.4;
  o.restitution_block_block = 0.5;
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, TerrainMesh{}, o);
  auto momentum = [&] {
    Vec3 p{0, 0, 0};
    for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
      const double m = s->nodal_mass()[n];
      p[0] += m * s->velocities().x[n], p[1] += m * s->velocities().y[n], p[2] += m * s->velocities().z[n];
    }
    return p;
  };
  const Vec3 p0 = momentum();
  std::size_t max_points = 0, edge_points = 0;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext&) {
    max_points = std::max(max_points, c->stats().points);
    edge_points += c->stats().edge_points;
  };
  MemoryOutputs out;
  const CaseConfig cfg = config("momentum", 0.15);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  if (rank() != 0) return;
  const Vec3 p1 = momentum();
  const Vec3 v1 = block_velocity(*s, 1);
  const double scale = 2500 * 5.0;
  double err = 0;
  for (int a = 0; a < 3; ++a) err = std::max(err, std::abs(p1[std::size_t(a)] - p0[std::size_t(a)]) / scale);
  std::printf("[momentum] %ld steps, up to %zu contact points (%zu edge-point steps); block 1 leaves at (%.3f, %.3f, "
              "%.3f) m/s; |dp| / p0 = %.2e; friction %.4g J, damping %.4g J, ledger error %.2e\n",
              sum.steps, max_points, edge_points, v1[0], v1[1], v1[2], err, c->friction_dissipation(),
              c->damping_dissipation(), sum.energy_error_rel);
  EXPECT_GT(max_points, 0u);
  EXPECT_GT(v1[0], 0.5);  // the collision happened
  EXPECT_LT(err, 1e-13);
  // Measured 1.1e-2: the penalty onset/offset of a 6-step impact (1.8e-2 before the damping and
  // friction work of ended points was counted).
  EXPECT_LT(sum.energy_error_rel, 0.015);
}

TEST(Contact, FrictionDissipationEqualsTheLossOfKineticEnergy) {
  const double mu = 0.3, v0 = 3;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0, 0, 0.5}}}), std::vector{rock()},
                                    gravity({0, 0, -kG}));
  ContactOptions o;
  o.friction_block_terrain = mu;
  const double kp = o.penalty_factor * (rock().lambda_Pa + 2 * rock().mu_Pa / 3);
  if (rank() == 0) {
    preload(*s, kRho * kG, kp);
    set_velocity(*s, {v0, 0, 0});
  }
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(), o);
  const Vec3 x0 = rank() == 0 ? block_position(*s, 0) : Vec3{};
  MemoryOutputs out;
  CaseConfig cfg = config("friction_energy", 1.5);
  cfg.output.history_interval = 0.5;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  const RunSummary sum = d.run();
  const HistoryRow& first = out.rows.front();
  const HistoryRow& last = out.rows.back();
  const double dE = column(first, "Ek_blocks_J") + column(first, "Ep_blocks_J") + column(first, "Es_blocks_J") +
                    column(first, "Ep_contact_J") -
                    (column(last, "Ek_blocks_J") + column(last, "Ep_blocks_J") + column(last, "Es_blocks_J") +
                     column(last, "Ep_contact_J"));
  const double D = column(last, "friction_contact_J");
  if (rank() != 0) return;
  const double travel = block_position(*s, 0)[0] - x0[0], travel_true = v0 * v0 / (2 * mu * kG);
  std::printf("[friction energy] mechanical energy lost %.6g J, friction dissipation %.6g J (error %.2e; "
              "1/2 m v0^2 = %.6g J); slid %.5f m, v0^2/(2 mu g) = %.5f m; final speed %.2e m/s\n",
              dE, D, D / dE - 1, 0.5 * kRho * v0 * v0, travel, travel_true, std::abs(block_velocity(*s, 0)[0]));
  // Measured 1.3e-5 (1.3e-3 with the slip work μ F_n(n)|slip| of x(n) alone: the rocking corners'
  // normal force changes every step).
  EXPECT_NEAR(D, dE, 1e-4 * dE);
  EXPECT_NEAR(dE, 0.5 * kRho * v0 * v0, 0.01 * dE);
  EXPECT_NEAR(travel, travel_true, 0.01 * travel_true);
  EXPECT_LT(sum.energy_error_rel, 1e-4);
}

// A block that misses the terrain and falls below its lowest point has left the model: the history
// counts it (blocks_below_terrain), a block resting on the terrain does not.
TEST(Contact, BlockFallingPastTheTerrainIsCountedAsLeftTheModel) {
  // Block 0 rests on the 40 m ground; block 1 starts 30 m beside it (its top 1 m above z = 0) and
  // falls freely: its top passes z = 0 after sqrt(2 * 1 m / g) = 0.45 s.
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0, 0, 0.5}}, {{30, 0, 0.5}}}), std::vector{rock()},
                                    gravity({0, 0, -kG}));
  ContactOptions o;
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(), o);
  MemoryOutputs out;
  CaseConfig cfg = config("left_the_model", 0.6);
  cfg.output.history_interval = 0.1;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  d.run();
  ASSERT_GE(out.rows.size(), 7u);
  for (const HistoryRow& r : out.rows) {
    const double t = column(r, "t_s"), top = 1 - 0.5 * kG * t * t;  // block 1's top, free fall
    if (std::abs(top) < 0.02) continue;  // within a step or two of the crossing
    EXPECT_EQ(column(r, "blocks_below_terrain"), top < 0 ? 1.0 : 0.0) << "t = " << t;
  }
}

// ---- corners and edges --------------------------------------------------------------------------------

namespace {

// Largest penetration / side of a cube of rock (E = 10 GPa, the study's) thrown at `speed` against
// a resting one, with the given orientation and spin.
double tumbling_penetration(double speed, Vec3 rotation_deg, Vec3 target_rotation_deg, std::size_t* edge_steps) {
  const auto law = rock(10e9);
  auto s = std::make_shared<Solids>(
      MPI_COMM_WORLD, blocks({{{0, 0, 0}, {1, 1, 1}, rotation_deg}, {{1.75, 0.05, -0.04}, {1, 1, 1}, target_rotation_deg}}),
      std::vector{law}, gravity({0, 0, 0}));
  if (rank() == 0) set_velocity(*s, {speed, 0, 0}, {2, 5, -3}, {0, 0, 0}, 0);
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{law}, TerrainMesh{}, ContactOptions{});
  double worst = 0;
  std::size_t edges = 0;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext&) {
    worst = std::max(worst, c->stats().max_depth_rel);
    edges += c->stats().edge_points > 0 ? 1 : 0;
  };
  MemoryOutputs out;
  const CaseConfig cfg = config("tumble", 0.5 / speed + 0.01);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  d.run();
  if (rank() == 0) {
    EXPECT_GT(block_velocity(*s, 1)[0], 0.1 * speed) << "no collision";
  }
  if (edge_steps) *edge_steps = edges;
  return worst;
}

}  // namespace

TEST(Contact, TumblingCubeHittingCornerOrEdgeFirstStaysOutToOnePercentOfItsSide) {
  struct Case {
    const char* name;
    Vec3 rot, target;
  };
  // Corner first: the body diagonal along x; edge first: an edge across the impact; edge on edge:
  // two crossed edges (only the edge–edge axes can hold it).
  const Case cases[] = {{"corner on face", {0, 35.264, 45}, {0, 0, 0}},
                        {"edge on face", {0, 0, 45}, {0, 0, 0}},
                        {"edge on edge", {0, 0, 45}, {0, 45, 0}}};
  for (const auto& k : cases) {
    std::size_t edges = 0;
    const double p10 = tumbling_penetration(10, k.rot, k.target, &edges);
    const double p40 = tumbling_penetration(40, k.rot, k.target, nullptr);
    if (rank() == 0)
      std::printf("[tumble] %s: max penetration / side %.4f %% at 10 m/s (%zu steps with edge-edge points), "
                  "%.4f %% at 40 m/s\n",
                  k.name, 100 * p10, edges, 100 * p40);
    if (rank() != 0) continue;
    EXPECT_LT(p10, 0.01) << k.name;
    if (std::string(k.name) == "edge on edge") {
      EXPECT_GT(edges, 0u);
    }
  }
}

// Found in the laboratory rockfall (docs/validation.md, "Laboratory rockfall"): two cubes whose
// edges cross near the end of one of them — no vertex of either inside the other (the deep vertex of
// A lies 1.3 % of B's side beyond B's top face, outside its 1 % band), and the edge–edge axis only
// 2.2 % shallower than B's top-face axis. An independent 15-axis box test gives the overlap: 14.67 mm
// along the edge axis A1 × B0, 15.0 mm along B's top face normal. Such a pair must have a contact
// point; when the edge point also had to beat the face axis by Box2D's bias (2 % + 1e-4 of the side)
// it had none, and tumbling cubes sank 6 % of their side into each other unseen.
TEST(Contact, CrossedEdgesWithNoVertexInsideGetAPoint) {
  // A: a unit cube turned 2° about x, then 45° about y, its lowest edge along y across B's top face,
  // its deep end at (0.5, -0.013, 0.985) m; B: the unit cube [0, 1]^3 (centres from the box test's set-up).
  auto s = std::make_shared<Solids>(
      MPI_COMM_WORLD,
      blocks({{{0.5121234602, 0.4692456652, 1.7042302414}, {1, 1, 1}, {2.0, 45, 0}}, {{0.5, 0.5, 0.5}}}),
      std::vector{rock()}, gravity({0, 0, 0}));
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(-10), ContactOptions{});
  if (rank() != 0) return;
  std::printf("[crossed edges] %zu block-block point(s), %zu edge-edge, deepest %.5f m\n", c->stats().points_block_block,
              c->stats().edge_points, c->stats().max_depth_m);
  ASSERT_GE(c->stats().points_block_block, 1u);
  EXPECT_EQ(c->stats().edge_points, 1u);
  EXPECT_NEAR(c->stats().max_depth_m, 0.014675, 0.0005);  // the edge axis overlap of the box test
}

// ---- concave terrain folds -------------------------------------------------------------------------

namespace {
// A floor z = 0 for x ≥ 0 meeting a 45° slope z = −x for x ≤ 0 along the y axis (a concave fold,
// the foot of a slope), welded: the fold's two points are shared.
TerrainMesh fold() {
  TerrainMesh t;
  t.x = {0, 0, 10, 10, -10, -10}, t.y = {-5, 5, -5, 5, -5, 5}, t.z = {0, 0, 0, 0, 10, 10};
  t.tri = {0, 2, 3, 0, 3, 1, 4, 0, 1, 4, 1, 5};
  t.surface_id = {0, 0, 1, 1};
  return t;
}
}  // namespace

TEST(Contact, NodeBelowBothFacesOfAConcaveFoldIsPushedOutOfTheFold) {
  // A unit cube [−0.002, 0.998] × [−0.5, 0.5] × [−0.005, 0.995] m: its two corners at x = −0.002 are
  // below the floor and below the slope, but their projections fall on neither face (the slope's
  // foot of (−ε, −z0) is at x = (z0 − ε)/2 > 0). They are inside the terrain; their distance to it
  // is the distance to the fold, √(ε² + z0²), along (ε, 0, z0)/√(ε² + z0²). The two corners at
  // x = 0.998 are 5 mm below the floor. (Until session 7 the first two had no point at all.)
  const double eps = 0.002, z0 = 0.005;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{0.5 - eps, 0, 0.5 - z0}}}), std::vector{rock()},
                                    gravity({0, 0, 0}));
  ContactOptions o;
  const double kp = o.penalty_factor * (rock().lambda_Pa + 2 * rock().mu_Pa / 3);  // V_e = 1 m³
  auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, fold(), o);
  if (rank() != 0) return;
  ASSERT_NEAR(fold().normal(2)[0], std::sqrt(0.5), 1e-12);  // the slope's free side is +x, +z
  const double d_fold = std::hypot(eps, z0);
  std::printf("[fold] %zu block-terrain points, deepest %.6f m (fold distance %.6f m), penalty energy %.6g J\n",
              c->stats().points_block_terrain, c->stats().max_depth_m, d_fold, c->penalty_energy());
  EXPECT_EQ(c->stats().points_block_terrain, 4u);
  EXPECT_NEAR(c->stats().max_depth_m, d_fold, 1e-12);
  // Σ ½ k d²: two floor corners at z0, two fold corners at √(ε² + z0²) (no friction spring yet).
  EXPECT_NEAR(c->penalty_energy(), kp * (z0 * z0 + d_fold * d_fold), 1e-9 * kp * d_fold * d_fold);
}

TEST(Contact, NodeMovingPastAConcaveFoldKeepsAContinuousDepth) {
  // A corner node swept at 5 mm below the floor from x = +0.01 m through the fold to x = −0.02 m,
  // under the slope: its depth (its distance to the terrain) must change continuously — floor
  // 5 mm, the fold's √(x² + z0²) in the fold's wedge, then the slope's (|x| + z0)/√2 — with no step
  // larger than the geometry's own change between two samples.
  const double z0 = 0.005;
  double prev = -1, worst_jump = 0;
  for (int i = 0; i <= 300; ++i) {
    const double xc = 0.01 - 0.03 * i / 300.0;
    auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{xc + 0.5, 0, 0.5 - z0}}}), std::vector{rock()},
                                      gravity({0, 0, 0}));
    auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, fold(), ContactOptions{});
    if (rank() != 0) continue;
    // the deepest point is one of the two corners at x = xc (the others are 5 mm below the floor)
    const double truth = xc >= 0 ? z0 : (-xc <= z0 ? std::hypot(xc, z0) : (-xc + z0) / std::sqrt(2.0));
    const double d = std::max(c->stats().max_depth_m, 0.0);
    EXPECT_NEAR(d, std::max(truth, z0), 1e-12) << "corner at x = " << xc;
    if (prev >= 0) worst_jump = std::max(worst_jump, std::abs(d - prev));
    prev = d;
  }
  if (rank() != 0) return;
  std::printf("[fold] largest depth change between samples 1e-4 m apart: %.3g m\n", worst_jump);
  EXPECT_LT(worst_jump, 1.5e-4);
}

TEST(Contact, NodeBelowAFaceNearTheOpenRimIsOnlyAsDeepAsItIsInside) {
  // The plane [−20, 20]² ends at x = 20 (a boundary edge). A unit cube 5 mm deep whose corners at
  // x = 20 − ℓ are inside the rim by ℓ: below the face near the rim a node is as deep as
  // min(depth, ℓ), pushed out through the rim along +x, so that a node coming back under the face
  // from beyond the rim starts at depth 0. Swept from ℓ = 3 mm to −1 mm (beyond the rim).
  const double z0 = 0.005;
  double prev = -1, worst_jump = 0;
  for (int i = 0; i <= 40; ++i) {
    const double ell = 0.003 - 0.004 * i / 40.0;
    auto s = std::make_shared<Solids>(MPI_COMM_WORLD, blocks({{{19.5 - ell, 0, 0.5 - z0}}}), std::vector{rock()},
                                      gravity({0, 0, 0}));
    ContactOptions o;
    const double kp = o.penalty_factor * (rock().lambda_Pa + 2 * rock().mu_Pa / 3);
    auto c = std::make_shared<Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, ground(), o);
    if (rank() != 0) continue;
    const double d_rim = std::max(0.0, std::min(z0, ell));  // the two corners at the rim
    const double e = 0.5 * kp * (2 * z0 * z0 + 2 * d_rim * d_rim);
    EXPECT_NEAR(c->penalty_energy(), e, 1e-9 * e) << "rim distance " << ell;
    if (prev >= 0) worst_jump = std::max(worst_jump, std::abs(c->penalty_energy() - prev));
    prev = c->penalty_energy();
  }
  if (rank() != 0) return;
  std::printf("[rim] largest change of the penalty energy between positions 0.1 mm apart: %.3g J\n", worst_jump);
}

// ---- broad phase --------------------------------------------------------------------------------------------

TEST(BroadPhase, GridFindsTheBruteForcePairsWithLinearWork) {
  std::mt19937 rng(7);
  auto cloud = [&](std::size_t n) {
    // Boxes of 0.5–1.5 m at a fixed density: a cube of side ∝ n^(1/3).
    const double L = 1.6 * std::cbrt(double(n));
    std::uniform_real_distribution<double> pos(0, L), size(0.5, 1.5);
    Boxes b;
    b.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = pos(rng), y = pos(rng), z = pos(rng);
      b.lo_x[i] = x, b.lo_y[i] = y, b.lo_z[i] = z;
      b.hi_x[i] = x + size(rng), b.hi_y[i] = y + size(rng), b.hi_z[i] = z + size(rng);
    }
    return b;
  };
  BoxGrid grid;
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  std::size_t tests[2] = {0, 0}, found[2] = {0, 0};
  const std::size_t sizes[2] = {1000, 8000};
  for (int k = 0; k < 2; ++k) {
    const Boxes b = cloud(sizes[k]);
    grid.find_pairs(b, pairs);
    tests[k] = grid.tests(), found[k] = pairs.size();
    std::vector<std::pair<std::int32_t, std::int32_t>> brute;
    for (std::size_t i = 0; i < b.size(); ++i)
      for (std::size_t j = i + 1; j < b.size(); ++j)
        if (b.overlap(i, j)) brute.emplace_back(std::int32_t(i), std::int32_t(j));
    EXPECT_EQ(pairs, brute) << sizes[k] << " boxes";
  }
  std::printf("[broad phase] 1000 boxes: %zu pairs, %zu box tests; 8000: %zu pairs, %zu tests (ratio %.2f; "
              "brute force: 64x)\n",
              found[0], tests[0], found[1], tests[1], double(tests[1]) / double(tests[0]));
  EXPECT_GT(double(tests[1]) / double(tests[0]), 6.0);
  EXPECT_LT(double(tests[1]) / double(tests[0]), 10.0);
}

TEST(BroadPhase, TerrainGridReturnsEveryTriangleNearABox) {
  ValleyParams v;
  v.max_edge = 7;
  const TerrainMesh t = make_valley(v);
  TriangleGrid grid(t, 3.0);
  std::mt19937 rng(3);
  const BoundingBox bb = t.bounds();
  std::uniform_real_distribution<double> ux(bb.lo[0], bb.hi[0]), uy(bb.lo[1], bb.hi[1]), uz(bb.lo[2], bb.hi[2]);
  std::vector<std::int32_t> got;
  for (int q = 0; q < 200; ++q) {
    const double lo[3] = {ux(rng), uy(rng), uz(rng)}, hi[3] = {lo[0] + 2.5, lo[1] + 2.5, lo[2] + 2.5};
    got.clear();
    grid.query(lo, hi, got);
    std::sort(got.begin(), got.end());
    // Every triangle that truly intersects the box (by a fine sampling of the triangle) is found.
    for (std::size_t tri = 0; tri < t.triangles(); ++tri) {
      bool hit = false;
      const auto a = std::size_t(t.tri[3 * tri]), b = std::size_t(t.tri[3 * tri + 1]), c = std::size_t(t.tri[3 * tri + 2]);
      for (int i = 0; i <= 40 && !hit; ++i)
        for (int j = 0; i + j <= 40 && !hit; ++j) {
          const double u = i / 40.0, w = j / 40.0;
          const double p[3] = {t.x[a] + u * (t.x[b] - t.x[a]) + w * (t.x[c] - t.x[a]),
                               t.y[a] + u * (t.y[b] - t.y[a]) + w * (t.y[c] - t.y[a]),
                               t.z[a] + u * (t.z[b] - t.z[a]) + w * (t.z[c] - t.z[a])};
          hit = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] && p[2] <= hi[2];
        }
      if (hit) {
        EXPECT_TRUE(std::binary_search(got.begin(), got.end(), std::int32_t(tri))) << "triangle " << tri;
      }
    }
    EXPECT_TRUE(std::adjacent_find(got.begin(), got.end()) == got.end()) << "a triangle returned twice";
  }
}

// ---- blocks owned by the ranks ---------------------------------------------------------------------

class OwnedBlocks : public ::testing::TestWithParam<bool> {};

TEST_P(OwnedBlocks, FollowTheOneRankTrajectory) {
  // Issue #4 item 8: a 125-block pile (a 12.5 m cube of 5 x 5 x 5 separate 2.5 m blocks) is thrown
  // onto a 30° plane (μ = 0.2, e = 0.5) and breaks up on it, 200 steps. Run once with every block
  // on one rank (MPI_COMM_SELF on rank 0) and once with the blocks owned by all ranks
  // (SolidsOptions::distribute: each rank integrates a slab of the pile; each pair is evaluated
  // by one rank, which sends its forces on the other rank's nodes there). Truth: the ranks only
  // split the work, so the centre of mass, the step sequence and the ledger agree to round-off (the
  // issue asks ≤ 1e-9 relative). The pile is chaotic (a 1e-15 change of one initial velocity moves
  // its centre of mass by 2.6e-5 relative within the 200 steps), so this holds only because a
  // node's contact force is summed order-free (double-double, Contact::load_node) and the other
  // forces in the same order on its owner: the difference measured is ~4e-15 (1.6e-6 with the
  // contact forces summed in point order). On one rank the two runs are the same run. The bonded variant joins the blocks by
  // cohesive planes of 5 MPa, which the 8 m/s impact partly breaks (measured: 206 of the 300 pairs
  // released). Releases found on either rank reach both (Cohesive::evaluate), so the same pairs
  // are released at the same steps.
  const bool bonded = GetParam();
  const double EC = 10e9, theta = std::numbers::pi / 6;
  const Vec3 n{std::sin(theta), 0, std::cos(theta)};
  const auto pile = [&] {
    BlockMesh mesh;
    SourceRockConfig sr;
    sr.material = 0, sr.size = {12.5, 12.5, 12.5}, sr.k = 4, sr.m = 1;
    sr.center = {6.26 * n[0], 0, 6.26 * n[2]};  // 1 cm above the plane
    sr.rotation_deg = {0, 30, 0};
    sr.cohesion = bonded;
    mesh.add_source_rock(sr);
    return mesh;
  };
  struct Run {
    std::vector<std::array<double, 4>> rows;  // t, centre of mass x, y, z
    std::vector<double> released;             // released pairs per row
    long steps = 0;
    double error_rel = 0, friction = 0;
    std::size_t pairs = 0;
  };
  const auto run = [&](MPI_Comm comm, bool distribute, bool full_geometry = false) {
    SolidsOptions so = gravity({0, 0, -kG});
    so.distribute = distribute;
    auto s = std::make_shared<Solids>(comm, pile(), std::vector{rock(EC)}, so);
    // Thrown at the plane at 8 m/s, sliding 4 m/s across the slope and spinning: the impact breaks
    // the pile up within the 200 steps.
    const Vec3 c0{6.26 * n[0], 0, 6.26 * n[2]};
    set_velocity(*s, {-8 * n[0], 4.0, -8 * n[2]}, {0.3, 0.2, 0.5}, c0);
    ContactOptions o;
    o.restitution_block_block = o.restitution_block_terrain = 0.5;
    o.full_geometry = full_geometry;
    PlaneParams pp;
    pp.normal = n, pp.half_size = {60, 60};
    auto c = std::make_shared<Contact>(comm, s, std::vector{rock(EC)}, make_plane(pp), o);
    std::shared_ptr<Cohesive> coh;
    if (bonded) {
      CohesiveLaw L;
      L.tn0_Pa = L.ts0_Pa = 5e6;
      coh = std::make_shared<Cohesive>(comm, s, std::vector{L});
      link_cohesive_contact(*coh, c);
    }
    MemoryOutputs out;
    CaseConfig cfg = rb::test::run_config("rb_test_contact_", std::string(distribute ? "owned_np" : "owned_self") +
                                                                  (bonded ? "_bonded" : ""), 1.0, 200);
    cfg.output.history_interval = 1e-9;  // every step
    Driver d(comm, cfg, out);
    d.add(s);
    if (coh) d.add(coh);
    d.add(c);
    const RunSummary sum = d.run();
    Run r;
    for (const auto& row : out.rows) {
      r.rows.push_back({column(row, "t_s"), column(row, "blocks_com_x_m"), column(row, "blocks_com_y_m"),
                        column(row, "blocks_com_z_m")});
      r.released.push_back(bonded ? column(row, "interface_pairs_released") : 0.0);
    }
    if (coh) r.pairs = coh->block_pairs().size();
    double fr = c->friction_dissipation();
    MPI_Allreduce(MPI_IN_PLACE, &fr, 1, MPI_DOUBLE, MPI_SUM, comm);
    r.steps = sum.steps, r.error_rel = sum.energy_error_rel, r.friction = fr;
    if (distribute) {
      int size = 1;
      MPI_Comm_size(comm, &size);
      EXPECT_EQ(s->distributed(), size > 1);
      if (size > 1) {
        EXPECT_LT(s->owned_block_count(), std::size_t(125));  // this rank owns a part only
      }
    }
    return r;
  };
  Run self;
  if (rank() == 0) self = run(MPI_COMM_SELF, false);
  const Run all = run(MPI_COMM_WORLD, true);
  // The contact updates the geometry of the active blocks only (those of unbonded listed pairs with
  // a block of this rank's, and of this rank's blocks over terrain; docs/contact.md "Broad phase"):
  // every block's geometry every step is the reference, and must give the same run to the bit,
  // also while released pairs make blocks active.
  const Run full = run(MPI_COMM_WORLD, true, true);
  if (rank() != 0) return;
  EXPECT_EQ(full.steps, all.steps);
  EXPECT_EQ(full.rows, all.rows);
  EXPECT_EQ(full.released, all.released);
  ASSERT_EQ(self.steps, 200);
  ASSERT_EQ(all.steps, self.steps);
  ASSERT_EQ(all.rows.size(), self.rows.size());
  double worst = 0, moved = 0;
  for (std::size_t i = 0; i < self.rows.size(); ++i) {
    EXPECT_EQ(all.rows[i][0], self.rows[i][0]) << "row " << i;  // the same steps
    const double d = std::hypot(all.rows[i][1] - self.rows[i][1], all.rows[i][2] - self.rows[i][2],
                                all.rows[i][3] - self.rows[i][3]);
    worst = std::max(worst, d / std::hypot(self.rows[i][1], self.rows[i][2], self.rows[i][3]));
    moved = std::max(moved, std::hypot(self.rows[i][1] - self.rows[0][1], self.rows[i][3] - self.rows[0][3]));
  }
  std::printf("[owned blocks%s] %ld steps, centre of mass moved %.3f m; largest relative difference %.2e; friction "
              "%.6g / %.6g J; ledger error %.2e / %.2e; pairs released %g / %g of %zu\n",
              bonded ? ", bonded" : "", self.steps, moved, worst, self.friction, all.friction, self.error_rel,
              all.error_rel, self.released.back(), all.released.back(), self.pairs);
  EXPECT_EQ(all.released, self.released);  // the same pairs released at the same steps
  if (bonded) {
    EXPECT_GT(self.released.back(), 0.0);  // the impact breaks planes …
    EXPECT_LT(self.released.back(), double(self.pairs));  // … not all of them
  }
  EXPECT_GT(self.friction, 0.0);  // the pile reached the plane within the 200 steps
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(all.friction, self.friction, 1e-9 * self.friction);
  EXPECT_NEAR(all.error_rel, self.error_rel, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Contact, OwnedBlocks, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Bonded" : "Separate"; });
