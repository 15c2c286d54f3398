// Tests of the cohesive damage interfaces (src/lagrange/cohesive.*, the hand-over to contact in
// src/coupling/cohesive_contact.hpp), run through the real driver with the real solids. Every
// expected value is an independent truth:
//  * the bilinear law written out by hand (t = K δ to t0, linear softening to 0 over δ_d) at every
//    step of a prescribed separation in mode I, mode II and mixed mode (45°), and the fracture
//    energy G_c = ½ t0 (t0/K + δ_d) (pure modes) or ½ K δm0 δmf (mixed) as the area under it;
//  * unloading after partial damage on the secant (1 − D*) K, compression undamaged;
//  * a rigid rotation changes no local traction (objectivity);
//  * statics: a bonded cube slides as one body at g (sin θ − μ cos θ); a column hanging from a
//    fixed block breaks at its top when ρ g L_below = tn0;
//  * the stable step: with the cohesive stiffness in the Gershgorin sums a stiff bond is stable,
//    without it the run blows up;
//  * no double counting: while bonded, the force between the faces is the interface's alone.
// Meshes live on rank 0, every rank runs.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>

#include "core/driver.hpp"
#include "core/history.hpp"
#include "coupling/cohesive_contact.hpp"
#include "coupling/contact.hpp"
#include "io/checkpoint.hpp"
#include "lagrange/cohesive.hpp"
#include "lagrange/solids.hpp"
#include "lagrange/terrain.hpp"
#include "../support/test_helpers.hpp"

namespace fs = std::filesystem;
using namespace rb;
using namespace rb::lagrange;

namespace {

constexpr double kRho = 2500, kNu = 0.25, kG = 9.81;
StVenantKirchhoff rock(double E = 10e9) { return StVenantKirchhoff::from_young_poisson(E, kNu, kRho); }

using rb::test::rank;
using rb::test::Watch;

CaseConfig config(const std::string& name, double end_time) { return rb::test::run_config("rb_test_cohesive_", name, end_time); }

using rb::test::MemoryOutputs;

// A module with hooks in the compute_forces phase (after the modules added before it: it sees
// x(n) and their forces) and after advance (x(n+1), v(n+½)).
SolidsOptions no_gravity() {
  SolidsOptions o;
  o.gravity_m_s2 = {0, 0, 0};
  o.bulk_viscosity.reset();
  return o;
}

// Two unit cubes, A = [0,1]² × [0,1] and B on top of it, joined across z = 1 (one face, m = 1).
BlockMesh bonded_pair() {
  BlockMesh m;
  if (rank() != 0) return m;
  m.add_brick({0, 0, 0}, {1, 1, 1}, {1, 1, 1}, 0);
  m.add_brick({0, 0, 1}, {1, 1, 2}, {1, 1, 1}, 0);
  // Lattice ids i + 2 (j + 2 k): A's top (k = 1) 4, 5, 7, 6 counter-clockwise from +z; B's bottom 8 + (0, 1, 3, 2).
  m.add_interface_face({4, 5, 7, 6}, {8, 9, 11, 10}, 0, 1, 0);
  return m;
}

CohesiveLaw law(double delta_d = 1e-6) {
  CohesiveLaw L;
  L.K_Pa_m = 10e9 / 2.5;
  L.delta_d_m = delta_d;
  return L;
}

// The law by hand along a proportional path: the magnitude of the traction at effective
// separation δm, with initiation at δm0 and failure at δmf.
double law_by_hand(double K, double dm, double dm0, double dmf) {
  if (dm <= dm0) return K * dm;
  if (dm >= dmf) return 0.0;
  return K * dm0 * (dmf - dm) / (dmf - dm0);
}

// Sum of the external forces on the nodes of block b [N].
Vec3 block_force(const Solids& s, std::int32_t b) {
  Vec3 F{0, 0, 0};
  const auto f = s.external_force();
  for (std::size_t n = 0; n < std::size_t(s.n_nodes()); ++n)
    if (s.node_block()[n] == b) F[0] += f.x[n], F[1] += f.y[n], F[2] += f.z[n];
  return F;
}

// Prescribe every node of the pair: A held, B moving at v [m/s].
void drive(Solids& s, Vec3 v) {
  for (Index n = 0; n < s.n_nodes(); ++n) s.constrain(n, kFixAll, s.node_block()[std::size_t(n)] == 1 ? v : Vec3{0, 0, 0});
}
void set_velocity_of(Solids& s, std::int32_t b, Vec3 v) {
  for (std::size_t n = 0; n < std::size_t(s.n_nodes()); ++n)
    if (s.node_block()[n] == b) s.velocities().x[n] = v[0], s.velocities().y[n] = v[1], s.velocities().z[n] = v[2];
}

struct PathResult {
  double max_error_rel = 0;  // max |t − t_by_hand| / t_peak over the steps
  double dissipated_J = 0, area_J = 0, peak_Pa = 0, energy_error_rel = 0;
  long steps = 0;
};

// Separate B from A along the unit direction u at a constant rate to 1.5 δmf (about 3000 steps),
// compare the traction with the law at every step.
PathResult separate(Vec3 u, const CohesiveLaw& L) {
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, bonded_pair(), std::vector{rock()}, no_gravity());
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{L});
  const double K = L.K_Pa_m, d0 = L.tn0_Pa / K;
  // Initiation where the larger of ⟨δn⟩, δs reaches δ0 (tn0 = ts0): δm0 = δ0 |u| / max(⟨u_z⟩, |u_xy|).
  const double un = std::max(u[2], 0.0), us = std::hypot(u[0], u[1]);
  const double dm0 = d0 / std::max(un, us), dmf = dm0 + L.delta_d_m;
  const double end = 1.5 * dmf, steps = 3000, dt = 1e-3;
  const double speed = end / (steps * dt);
  if (rank() == 0) drive(*s, {speed * u[0], speed * u[1], speed * u[2]});
  PathResult r;
  auto w = std::make_shared<Watch>();
  w->forces = [&](const StepContext&) {
    if (rank() != 0) return;
    // x(n) and the interface force on B at x(n) (no gravity: f_ext is the cohesive force alone).
    const std::size_t n = 8;  // a node of B; every node of B has the same displacement
    const double dx = s->positions().x[n] - s->mesh().X[n], dy = s->positions().y[n] - s->mesh().Y[n],
                 dz = s->positions().z[n] - s->mesh().Z[n];
    const double dm = std::sqrt(std::pow(std::max(dz, 0.0), 2) + dx * dx + dy * dy);
    const Vec3 F = block_force(*s, 1);
    const double t = std::sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);  // area 1 m²
    const double truth = law_by_hand(K, dm, dm0, dmf);
    r.peak_Pa = std::max(r.peak_Pa, t);
    r.max_error_rel = std::max(r.max_error_rel, std::abs(t - truth) / (K * dm0));
    // The force opposes the separation.
    if (t > 0) {
      EXPECT_LT(F[0] * u[0] + F[1] * u[1] + F[2] * u[2], 0.0);
    }
  };
  MemoryOutputs out;
  CaseConfig cfg = config("path", steps * dt);
  cfg.time.dt_max = dt;
  cfg.output.history_interval = 0;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  r.steps = sum.steps;
  r.energy_error_rel = sum.energy_error_rel;
  double D = c->stats().damage_J;
  MPI_Allreduce(MPI_IN_PLACE, &D, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  r.dissipated_J = D;
  r.area_J = 0.5 * K * dm0 * dmf * 1.0;  // area under the curve × 1 m²
  if (rank() == 0) {
    EXPECT_EQ(c->stats().points_failed, 4);
    EXPECT_DOUBLE_EQ(c->stats().max_damage, 1.0);
  }
  return r;
}

}  // namespace

// ---- the generator -----------------------------------------------------------------------------

TEST(Cohesive, SourceRockGeneratorJoinsEveryTouchingFacePairOnce) {
  SourceRockConfig sr;
  sr.material = 0, sr.size = {2, 3, 4}, sr.center = {1, 2, 3}, sr.rotation_deg = {10, 20, 30}, sr.k = 2, sr.m = 2;
  BlockMesh m;
  m.add_source_rock(sr);
  // 3 k (k+1)² block faces of m² element faces each.
  ASSERT_EQ(m.iface_faces(), std::size_t(3 * 2 * 9 * 4));
  EXPECT_EQ(std::int64_t(m.iface_faces()), m.interface_faces);
  auto centroid = [&](std::int32_t b) {
    Vec3 c{0, 0, 0};
    double n = 0;
    for (auto e = m.block_first_elem[std::size_t(b)]; e < m.block_first_elem[std::size_t(b) + 1]; ++e)
      for (int a = 0; a < 8; ++a) {
        const auto id = std::size_t(m.hex[std::size_t(8 * e + a)]);
        c[0] += m.X[id], c[1] += m.Y[id], c[2] += m.Z[id], n += 1;
      }
    return Vec3{c[0] / n, c[1] / n, c[2] / n};
  };
  double area = 0;
  for (std::size_t f = 0; f < m.iface_faces(); ++f) {
    Vec3 X[4];
    for (std::size_t i = 0; i < 4; ++i) {
      const auto a = std::size_t(m.iface_node_a[4 * f + i]), b = std::size_t(m.iface_node_b[4 * f + i]);
      EXPECT_LT(std::hypot(m.X[a] - m.X[b], m.Y[a] - m.Y[b], m.Z[a] - m.Z[b]), 1e-12);  // coincident
      X[i] = {m.X[a], m.Y[a], m.Z[a]};
    }
    const Vec3 d1{X[2][0] - X[0][0], X[2][1] - X[0][1], X[2][2] - X[0][2]};
    const Vec3 d2{X[3][0] - X[1][0], X[3][1] - X[1][1], X[3][2] - X[1][2]};
    const Vec3 n{d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]};
    area += 0.5 * std::hypot(n[0], n[1], n[2]);
    const Vec3 ca = centroid(m.iface_block_a[f]), cb = centroid(m.iface_block_b[f]);
    EXPECT_GT(n[0] * (cb[0] - ca[0]) + n[1] * (cb[1] - ca[1]) + n[2] * (cb[2] - ca[2]), 0.0) << "face " << f;
  }
  // Two internal planes per axis: 2 (2·3·4)(1/2 + 1/3 + 1/4) m² = 52 m².
  EXPECT_NEAR(area, 2 * (3 * 4 + 2 * 4 + 2 * 3), 1e-9);
  sr.cohesion = false;
  BlockMesh loose;
  loose.add_source_rock(sr);
  EXPECT_EQ(loose.iface_faces(), 0u);
}

// ---- the law -------------------------------------------------------------------------------------

TEST(Cohesive, ModeOneModeTwoAndMixedFollowTheBilinearLawAndDissipateTheAreaUnderIt) {
  const double s2 = std::sqrt(0.5);
  struct Mode {
    const char* name;
    Vec3 u;
  };
  const Mode modes[] = {{"mode I", {0, 0, 1}}, {"mode II", {1, 0, 0}}, {"mode II (oblique)", {0.6, 0.8, 0}},
                        {"mixed 45 deg", {s2, 0, s2}}};
  // The study's brittle planes (δ_d = 1e-6 m, 0.5 % of δ0 = 2e-4 m) and a ductile law (δ_d = 4e-4 m)
  // whose softening branch spans 2/3 of the path.
  for (const double dd : {1e-6, 4e-4}) {
    const CohesiveLaw L = law(dd);
    for (const auto& m : modes) {
      const PathResult r = separate(m.u, L);
      if (rank() != 0) continue;
      std::printf("[law] %s, delta_d %.0e m: %ld steps, peak %.6g Pa, max |t - law| / t_peak %.2e; dissipated %.6g J, "
                  "area under the curve %.6g J (%+.4f %%), ledger error %.2e\n",
                  m.name, dd, r.steps, r.peak_Pa, r.max_error_rel, r.dissipated_J, r.area_J,
                  100 * (r.dissipated_J / r.area_J - 1), r.energy_error_rel);
      // To round-off of the positions: a node's x accumulates ~1e-13 m of rounding over 3000
      // increments, which the brittle branch's slope K δ0 / δ_d = 8e11 Pa/m turns into 0.1 Pa.
      EXPECT_LT(r.max_error_rel, dd < 1e-5 ? 1e-6 : 1e-9) << m.name;
      EXPECT_NEAR(r.dissipated_J, r.area_J, 0.005 * r.area_J) << m.name;
      EXPECT_LT(r.energy_error_rel, 0.005) << m.name;
    }
  }
  // G_c of the defaults (docs/cohesive.md): ½ 0.8e6 (2e-4 + 1e-6) = 80.4 J/m².
  EXPECT_NEAR(law().fracture_energy_mode_I(), 80.4, 1e-9);
}

TEST(Cohesive, UnloadingAfterPartialDamageFollowsTheSecantAndCompressionIsUndamaged) {
  const CohesiveLaw L = law(4e-4);
  const double K = L.K_Pa_m, d0 = L.tn0_Pa / K, df = d0 + L.delta_d_m;
  const double d_turn = d0 + 0.5 * L.delta_d_m;  // halfway down the softening branch
  const double D_turn = df * (d_turn - d0) / (d_turn * (df - d0));
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, bonded_pair(), std::vector{rock()}, no_gravity());
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{L});
  const double dt = 1e-3, v = d_turn / 1000 / dt;  // 1000 steps to the turning point
  if (rank() == 0) drive(*s, {0, 0, v});
  // Path: open to d_turn, close to −½ δ0 (compression), open again to 1.2 df.
  int phase = 0;
  double err_load = 0, err_unload = 0, err_comp = 0, err_reload = 0, D_seen = 0;
  auto w = std::make_shared<Watch>();
  w->forces = [&](const StepContext&) {
    if (rank() != 0) return;
    const double dn = s->positions().z[8] - s->mesh().Z[8];
    const double t = -block_force(*s, 1)[2];
    double truth;
    if (phase == 0) {
      truth = law_by_hand(K, dn, d0, df);
      err_load = std::max(err_load, std::abs(t - truth) / L.tn0_Pa);
    } else if (dn < 0) {
      truth = K * dn;  // compression: undamaged
      err_comp = std::max(err_comp, std::abs(t - truth) / L.tn0_Pa);
    } else if (phase == 1 || dn <= d_turn) {
      truth = (1 - D_turn) * K * dn;  // the damaged secant, unloading and reloading
      (phase == 1 ? err_unload : err_reload) = std::max(phase == 1 ? err_unload : err_reload, std::abs(t - truth) / L.tn0_Pa);
    } else {
      truth = law_by_hand(K, dn, d0, df);  // back on the softening branch
      err_reload = std::max(err_reload, std::abs(t - truth) / L.tn0_Pa);
    }
  };
  w->after = [&](const StepContext&) {
    if (rank() != 0) return;
    const double dn = s->positions().z[8] - s->mesh().Z[8];
    if (phase == 0 && dn >= d_turn - 1e-15) {
      phase = 1, D_seen = c->damage()[0];
      set_velocity_of(*s, 1, {0, 0, -v});
    } else if (phase == 1 && dn <= -0.5 * d0) {
      phase = 2;
      set_velocity_of(*s, 1, {0, 0, v});
    }
  };
  MemoryOutputs out;
  CaseConfig cfg = config("unload", (1000 + 1000 + 500 + 500 + 1.2 * df / (v * dt) + 10) * dt);
  cfg.time.dt_max = dt;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  if (rank() != 0) return;
  std::printf("[unload] D at the turn %.6f (by hand %.6f); max |t - truth| / t0: loading %.1e, unloading %.1e, "
              "compression %.1e, reloading %.1e; failed points %lld; ledger error %.2e\n",
              D_seen, D_turn, err_load, err_unload, err_comp, err_reload, (long long)c->stats().points_failed,
              sum.energy_error_rel);
  EXPECT_EQ(phase, 2);
  EXPECT_NEAR(D_seen, D_turn, 2e-3);  // the turn is within one increment of d_turn
  for (const double e : {err_load, err_unload, err_comp, err_reload}) EXPECT_LT(e, 3e-3);
  EXPECT_EQ(c->stats().points_failed, 4);
  EXPECT_NEAR(c->stats().damage_J, L.fracture_energy_mode_I(), 0.005 * L.fracture_energy_mode_I());
}

// ---- objectivity -------------------------------------------------------------------------------------

TEST(Cohesive, RigidRotationChangesNoLocalTraction) {
  const CohesiveLaw L = law();
  const double d0 = L.tn0_Pa / L.K_Pa_m;
  // Rotation by 130° about an oblique axis, about the point p.
  const Vec3 axis{0.3, -0.5, 0.81};
  const double an = std::hypot(axis[0], axis[1], axis[2]), th = 130 * std::numbers::pi / 180;
  const double ux = axis[0] / an, uy = axis[1] / an, uz = axis[2] / an, c = std::cos(th), s = std::sin(th);
  const double R[9] = {c + ux * ux * (1 - c),      ux * uy * (1 - c) - uz * s, ux * uz * (1 - c) + uy * s,
                       uy * ux * (1 - c) + uz * s, c + uy * uy * (1 - c),      uy * uz * (1 - c) - ux * s,
                       uz * ux * (1 - c) - uy * s, uz * uy * (1 - c) + ux * s, c + uz * uz * (1 - c)};
  const Vec3 p{5, -3, 2};
  struct Eval {
    std::vector<double> tn, ts;
    Vec3 F{};
  };
  auto evaluate = [&](bool rotate, Vec3 gap) {
    auto sol = std::make_shared<Solids>(MPI_COMM_WORLD, bonded_pair(), std::vector{rock()}, no_gravity());
    if (rank() == 0) {
      auto x = sol->positions();
      for (std::size_t n = 0; n < std::size_t(sol->n_nodes()); ++n) {
        double q[3] = {x.x[n], x.y[n], x.z[n]};
        if (sol->node_block()[n] == 1) q[0] += gap[0], q[1] += gap[1], q[2] += gap[2];
        if (rotate) {
          const double r[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
          for (int i = 0; i < 3; ++i) q[i] = p[std::size_t(i)] + R[3 * i] * r[0] + R[3 * i + 1] * r[1] + R[3 * i + 2] * r[2];
        }
        x.x[n] = q[0], x.y[n] = q[1], x.z[n] = q[2];
      }
    }
    auto coh = std::make_shared<Cohesive>(MPI_COMM_WORLD, sol, std::vector{L});
    StepContext ctx;
    ctx.dt = 1e-4;
    sol->compute_forces(ctx);
    coh->compute_forces(ctx);
    Eval e;
    for (std::size_t q = 0; q < coh->traction_n().size(); ++q) {
      e.tn.push_back(coh->traction_n()[q]);
      e.ts.push_back(std::hypot(coh->traction_1()[q], coh->traction_2()[q]));
    }
    if (rank() == 0) e.F = block_force(*sol, 1);
    return e;
  };
  if (rank() != 0) {
    evaluate(false, {}), evaluate(true, {}), evaluate(false, {}), evaluate(true, {});
    return;
  }
  // A bonded pair moved rigidly carries no traction.
  const Eval zero = evaluate(true, {0, 0, 0});
  for (std::size_t q = 0; q < 4; ++q) {
    EXPECT_LT(std::abs(zero.tn[q]), 1e-9 * L.tn0_Pa);
    EXPECT_LT(std::abs(zero.ts[q]), 1e-9 * L.tn0_Pa);
  }
  (void)evaluate(false, {0, 0, 0});
  // An opened pair (½ δ0 normal, 0.6 δ0 shear: below initiation) rotated rigidly: the same local
  // tractions, and the global force rotated with it.
  const Vec3 gap{0.36 * d0, 0.48 * d0, 0.5 * d0};
  const Eval a = evaluate(false, gap), b = evaluate(true, gap);
  double worst = 0;
  for (std::size_t q = 0; q < 4; ++q) {
    EXPECT_NEAR(a.tn[q], 0.5 * L.tn0_Pa, 1e-9 * L.tn0_Pa);
    EXPECT_NEAR(a.ts[q], 0.6 * L.tn0_Pa, 1e-9 * L.tn0_Pa);
    worst = std::max({worst, std::abs(a.tn[q] - b.tn[q]), std::abs(a.ts[q] - b.ts[q])});
  }
  Vec3 RF{0, 0, 0};
  for (int i = 0; i < 3; ++i)
    RF[std::size_t(i)] = R[3 * i] * a.F[0] + R[3 * i + 1] * a.F[1] + R[3 * i + 2] * a.F[2];
  const double dF = std::hypot(RF[0] - b.F[0], RF[1] - b.F[1], RF[2] - b.F[2]);
  std::printf("[objectivity] rigid motion of a bonded pair: |t| <= %.2e Pa; opened pair rotated 130 deg: local "
              "tractions differ by %.2e Pa (of %.3g Pa), global force R F vs F_rot %.2e N\n",
              std::max(std::abs(zero.tn[0]), zero.ts[0]), worst, L.tn0_Pa, dF);
  EXPECT_LT(worst, 1e-7 * L.tn0_Pa);
  EXPECT_LT(dF, 1e-7 * L.tn0_Pa);
}

// ---- stable step ----------------------------------------------------------------------------------------

namespace {

// Two free bonded unit cubes with a stiff bond (K = 50 E / 1 m) vibrating from a small random
// velocity field, no gravity, 4000 steps. Returns the largest total energy over the first and over
// the last 1000 steps relative to E(0) (bounded and not growing: stable), or blew = true.
struct StiffRun {
  bool blew = false;
  double first = 0, last = 0, dt = 0;
};
StiffRun stiff_bond_run(bool stiffness_in_step) {
  CohesiveLaw L;
  L.K_Pa_m = 50 * 10e9;
  L.tn0_Pa = L.ts0_Pa = 1e15;  // never damages: the test is about the step alone
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, bonded_pair(), std::vector{rock()}, no_gravity());
  if (rank() == 0) {
    for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) {
      s->velocities().x[n] = 1e-3 * std::sin(1.7 * double(n) + 0.3);
      s->velocities().y[n] = 1e-3 * std::cos(2.3 * double(n));
      s->velocities().z[n] = 1e-3 * std::sin(0.9 * double(n) * double(n));
    }
    s->evaluate_state();
  }
  CohesiveOptions o;
  o.stiffness_in_stable_step = stiffness_in_step;
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{L}, o);
  MemoryOutputs out;
  CaseConfig cfg = config("stiff", 1.0);
  cfg.time.max_steps = 4000;
  cfg.output.history_interval = 0;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  StiffRun r;
  r.dt = d.global_stable_step().dt;
  try {
    d.run();
  } catch (const NumericalError& e) {
    if (rank() == 0) std::printf("[stable step] without the cohesive stiffness: %s\n", e.what());
    r.blew = true;
    return r;
  }
  const double e0 = rb::test::column(out.rows.front(), "E_total_J");
  for (std::size_t i = 0; i < out.rows.size(); ++i) {
    const double e = rb::test::column(out.rows[i], "E_total_J") / e0;
    if (i < 1000) r.first = std::max(r.first, e);
    if (i + 1000 >= out.rows.size()) r.last = std::max(r.last, e);
  }
  return r;
}

}  // namespace

TEST(Cohesive, StableStepCountsTheCohesiveStiffnessAndBlowsUpWithoutIt) {
  const StiffRun with = stiff_bond_run(true), without = stiff_bond_run(false);
  if (rank() == 0)
    std::printf("[stable step] K = 50 E / 1 m: bound %.4g s with the cohesive stiffness (max E_total / E0 %.4f over "
                "the first 1000 steps, %.4f over the last 1000 of 4000), %.4g s without it (%s)\n",
                with.dt, with.first, with.last, without.dt, without.blew ? "blew up" : "did not blow up");
  EXPECT_LT(with.dt, 0.5 * without.dt);
  EXPECT_FALSE(with.blew);
  // The full-step energy of a mode at ω Δt ≈ 1.8 oscillates by (ω Δt)²/4 (docs/lagrange.md), but
  // a stable run does not grow.
  EXPECT_LT(with.last, 1.05 * with.first);
  EXPECT_LT(with.first, 2.0);
  EXPECT_TRUE(without.blew);  // a NumericalError: NaN or an inverted element
}

// ---- statics ---------------------------------------------------------------------------------------------

TEST(Cohesive, ColumnHangingFromAFixedBlockBreaksAtItsTopWhenRhoGLReachesTheStrength) {
  // A fixed top block and N = 4 unit cubes bonded below it; gravity ramped from 0 at 100 m/s² per
  // second. The top interface carries the weight of the 4 m below: it breaks when ρ g 4 m = tn0,
  // g = 80 m/s² (t = 0.8 s: the ramp is slow against the column's axial period of ≈ 10 ms).
  const int N = 4;
  const CohesiveLaw L = law();
  BlockMesh mesh;
  if (rank() == 0) {
    for (int b = 0; b <= N; ++b) mesh.add_brick({0, 0, -double(b)}, {1, 1, 1.0 - double(b)}, {1, 1, 1}, 0);
    // Block b's bottom (lattice k = 0: 0, 1, 3, 2 counter-clockwise from +z) over block b+1's top.
    // Side A must be the lower block id: A = b (above), B = b + 1 (below), the normal from A to B is −z:
    // A's nodes counter-clockwise seen from below: 0, 2, 3, 1.
    for (int b = 0; b < N; ++b) {
      const std::int64_t a0 = 8 * b, b0 = 8 * (b + 1);
      mesh.add_interface_face({a0 + 0, a0 + 2, a0 + 3, a0 + 1}, {b0 + 4, b0 + 6, b0 + 7, b0 + 5}, b, b + 1, 0);
    }
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock()}, no_gravity());
  if (rank() == 0)
    for (Index n = 0; n < 8; ++n) s->constrain(n, kFixAll);
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{L});
  const double rate = 100;  // m/s³
  double g_break = NAN;
  int first_broken = -1;
  auto ramp = std::make_shared<Watch>();
  ramp->forces = [&](const StepContext& ctx) {
    // Gravity g(t) = rate t along −z, added to f_ext after the solids reset it.
    auto f = s->external_force();
    const double g = rate * ctx.t;
    for (std::size_t n = 0; n < std::size_t(s->n_nodes()); ++n) f.z[n] -= s->nodal_mass()[n] * g;
  };
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    if (rank() != 0 || !std::isnan(g_break)) return;
    for (std::size_t q = 0; q < c->damage().size(); ++q)
      if (c->damage()[q] >= 1) {
        g_break = rate * ctx.t, first_broken = int(q / 4);
        break;
      }
  };
  MemoryOutputs out;
  CaseConfig cfg = config("column", 0.85);
  cfg.output.history_interval = 0.05;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(ramp), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  // History columns of the module exist and count the break.
  const HistoryRow& last = out.rows.back();
  const double broken = rb::test::column(last, "interfaces_broken");
  if (rank() != 0) return;
  const double g_true = L.tn0_Pa / (kRho * N * 1.0);
  std::printf("[column] %ld steps; first failure at g = %.4f m/s^2 (rho g L = tn0: %.4f, %+.3f %%) in interface %d "
              "(0 = the top); %g faces broken at the end; damage dissipation %.4g J\n",
              sum.steps, g_break, g_true, 100 * (g_break / g_true - 1), first_broken, broken, c->stats().damage_J);
  EXPECT_EQ(first_broken, 0);
  EXPECT_NEAR(g_break, g_true, 0.02 * g_true);
  EXPECT_GE(broken, 1.0);
  // The breaking sequence in the history: the first break is the top interface (the plane z = 0
  // between the fixed block and the column, centre (0.5, 0.5)), at the time the damage reached 1.
  EXPECT_DOUBLE_EQ(rb::test::column(last, "interface_first_break_t_s"), g_break / rate);
  EXPECT_NEAR(rb::test::column(last, "interface_first_break_x_m"), 0.5, 1e-9);
  EXPECT_NEAR(rb::test::column(last, "interface_first_break_y_m"), 0.5, 1e-9);
  EXPECT_NEAR(rb::test::column(last, "interface_first_break_z_m"), 0.0, 1e-3);
  EXPECT_GE(rb::test::column(last, "interface_last_break_t_s"), g_break / rate);
  EXPECT_TRUE(std::isnan(rb::test::column(out.rows.front(), "interface_first_break_t_s")));
}

// ---- with contact -----------------------------------------------------------------------------------------

namespace {

struct SlideResult {
  double a_cm = 0;         // m/s², least-squares acceleration of the cube's centre along the slope
  double spread = 0;       // m, largest relative displacement between two blocks' centres (from t = 0)
  double max_damage = 0;
  std::int64_t released = 0;
  double energy_error_rel = 0;
};

// A 2 m cube of 2 × 2 × 2 blocks on a 45° slope (μ = 0.6 on the terrain, 0.2 between blocks), 0.5 s.
// Separate blocks would come apart: the lower layer is held by the terrain (a = g (sin θ + μbb cos θ
// − 2 μt cos θ) = 0), the upper slides on it at g (sin θ − μbb cos θ) = 5.55 m/s². Bonded, the cube
// slides as one body at g (sin θ − μt cos θ) = 2.775 m/s², with ρ h (g sin θ − a) ≈ 10 kPa of
// shear in its middle plane (≪ 0.8 MPa).
SlideResult slide_cube(bool cohesion) {
  const double EC = 1e9, theta = std::numbers::pi / 4;
  const Vec3 n{std::sin(theta), 0, std::cos(theta)};
  BlockMesh mesh;
  if (rank() == 0) {
    SourceRockConfig sr;
    sr.material = 0, sr.size = {2, 2, 2}, sr.k = 1, sr.m = 1, sr.cohesion = cohesion;
    sr.center = {1.0 * n[0], 0, 1.0 * n[2]};
    sr.rotation_deg = {0, 45, 0};
    mesh.add_source_rock(sr);
  }
  SolidsOptions so = no_gravity();
  so.gravity_m_s2 = {0, 0, -kG};
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock(EC)}, so);
  CohesiveLaw L;
  L.K_Pa_m = EC / 2.5;
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{L});
  coupling::ContactOptions o;
  o.friction_block_block = 0.2, o.friction_block_terrain = 0.6;
  o.restitution_block_block = o.restitution_block_terrain = 0.5;
  lagrange::PlaneParams pp;
  pp.normal = n, pp.half_size = {30, 30};
  auto k = std::make_shared<coupling::Contact>(MPI_COMM_WORLD, s, std::vector{rock(EC)}, make_plane(pp), o);
  coupling::link_cohesive_contact(*c, k);
  const Vec3 down{n[2], 0, -n[0]};  // along the slope, downhill
  std::vector<Vec3> x0;
  auto centre = [&](std::int32_t b) {
    Vec3 p{0, 0, 0};
    double M = 0;
    for (std::size_t q = 0; q < std::size_t(s->n_nodes()); ++q)
      if (s->node_block()[q] == b) {
        const double m = s->nodal_mass()[q];
        M += m, p[0] += m * s->positions().x[q], p[1] += m * s->positions().y[q], p[2] += m * s->positions().z[q];
      }
    return Vec3{p[0] / M, p[1] / M, p[2] / M};
  };
  if (rank() == 0)
    for (std::int32_t b = 0; b < 8; ++b) x0.push_back(centre(b));
  double st = 0, sx = 0, stt = 0, stx = 0, cnt = 0;
  SlideResult r;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    if (rank() != 0) return;
    const double t = ctx.t + ctx.dt;
    Vec3 cm{0, 0, 0};
    for (std::int32_t b = 0; b < 8; ++b) {
      const Vec3 xb = centre(b);
      for (int a = 0; a < 3; ++a) cm[std::size_t(a)] += xb[std::size_t(a)] / 8;
    }
    // Along-slope position: fit x(t) = x0 + v0 t + ½ a t² over t > 0.1 s via the second moment — use a
    // quadratic fit through the accumulated sums of t² (x − x0 linear in t² once sliding from rest).
    const double xs = (cm[0] - 0) * down[0] + cm[2] * down[2];
    if (t > 0.1) st += t * t, sx += xs, stt += t * t * t * t, stx += t * t * xs, cnt += 1;
  };
  MemoryOutputs out;
  const CaseConfig cfg = config(cohesion ? "cube_bonded" : "cube_loose", 0.5);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(k), d.add(w);
  const RunSummary sum = d.run();
  r.energy_error_rel = sum.energy_error_rel;
  if (rank() != 0) return r;
  // x = x0' + ½ a t² (least squares in u = t²): slope = ½ a.
  r.a_cm = 2 * (cnt * stx - st * sx) / (cnt * stt - st * st);
  for (std::int32_t a = 0; a < 8; ++a)
    for (std::int32_t b = a + 1; b < 8; ++b) {
      const Vec3 xa = centre(a), xb = centre(b);
      double dd = 0;
      for (std::size_t i = 0; i < 3; ++i) {
        const double rel = (xa[i] - x0[std::size_t(a)][i]) - (xb[i] - x0[std::size_t(b)][i]);
        dd += rel * rel;
      }
      r.spread = std::max(r.spread, std::sqrt(dd));
    }
  r.max_damage = c->stats().max_damage;
  r.released = c->stats().pairs_released;
  return r;
}

}  // namespace

TEST(Cohesive, BondedCubeSlidesIntactDownA45DegreeSlopeAndComesApartWithoutCohesion) {
  const SlideResult bonded = slide_cube(true), loose = slide_cube(false);
  if (rank() != 0) return;
  const double theta = std::numbers::pi / 4, a_true = kG * (std::sin(theta) - 0.6 * std::cos(theta));
  std::printf("[slope] bonded: a = %.4f m/s^2 (g (sin - mu cos) = %.4f, %+.2f %%), blocks moved apart by %.2e m, max "
              "damage %.3g, %lld pairs released, ledger error %.2e\n",
              bonded.a_cm, a_true, 100 * (bonded.a_cm / a_true - 1), bonded.spread, bonded.max_damage,
              (long long)bonded.released, bonded.energy_error_rel);
  std::printf("[slope] no cohesion: blocks moved apart by %.3f m (upper layer over the lower: 1/2 5.55 t^2 = %.3f m "
              "at 0.5 s)\n",
              loose.spread, 0.5 * kG * (std::sin(theta) - 0.2 * std::cos(theta)) * 0.25);
  EXPECT_NEAR(bonded.a_cm, a_true, 0.03 * a_true);
  EXPECT_LT(bonded.spread, 1e-3);
  EXPECT_EQ(bonded.released, 0);
  EXPECT_LT(bonded.max_damage, 1e-12);
  EXPECT_GT(loose.spread, 0.3);
}

TEST(Cohesive, WhileBondedContactAddsNothingAndTheForceIsContinuousAtTheHandOver) {
  // A held, B prescribed: pressed into A by ½ δ0 (compression, the interface alone carries it:
  // t = K δn exactly although the faces overlap), sheared to failure (the shear drops to μ |tn|),
  // then pulled off: the normal force falls continuously to 0, the pair is released when no point
  // is compressed, and pressing it back in is contact's (now non-zero) job.
  const CohesiveLaw L = law();
  const double K = L.K_Pa_m, d0 = L.tn0_Pa / K, dt = 1e-3;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, bonded_pair(), std::vector{rock()}, no_gravity());
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{L});
  auto k = std::make_shared<coupling::Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, TerrainMesh{},
                                               coupling::ContactOptions{});
  coupling::link_cohesive_contact(*c, k);
  const double v = d0 / 500 / dt;  // δ0 in 500 steps
  if (rank() == 0) drive(*s, {0, 0, -v});
  int phase = 0;
  double err_compression = 0, max_jump = 0, F_prev = NAN, shear_after = NAN, F_at_release = NAN;
  double F_contact_back = 0;
  long release_step = -1;
  auto w = std::make_shared<Watch>();
  w->forces = [&](const StepContext& ctx) {  // after contact: the total force on B at x(n)
    if (rank() != 0) return;
    const double dn = s->positions().z[8] - s->mesh().Z[8];
    const Vec3 F = block_force(*s, 1);
    if (phase <= 1) err_compression = std::max(err_compression, std::abs(F[2] + K * dn) / L.tn0_Pa);
    if (phase == 2 && std::isnan(shear_after) && c->stats().points_failed == 4) shear_after = std::abs(F[0]);
    if (phase == 3) {
      if (!std::isnan(F_prev)) max_jump = std::max(max_jump, std::abs(F[2] - F_prev));
      if (release_step < 0 && c->stats().pairs_released == 1) release_step = ctx.step, F_at_release = F[2];
    }
    if (phase == 4) F_contact_back = std::max(F_contact_back, F[2]);
    F_prev = F[2];
  };
  w->after = [&](const StepContext&) {
    if (rank() != 0) return;
    const double dn = s->positions().z[8] - s->mesh().Z[8], ds = s->positions().x[8] - s->mesh().X[8];
    if (phase == 0 && dn <= -0.5 * d0) phase = 1, set_velocity_of(*s, 1, {v, 0, 0});
    else if (phase == 1 && ds >= 1.5 * d0) phase = 2;  // failed in shear at δs = δ0 on the way
    if (phase == 2 && ds >= 2.0 * d0) phase = 3, set_velocity_of(*s, 1, {0, 0, v});
    else if (phase == 3 && dn >= 0.5 * d0) phase = 4, set_velocity_of(*s, 1, {0, 0, -v});
  };
  MemoryOutputs out;
  CaseConfig cfg = config("handover", (250 + 1000 + 500 + 500 + 1000) * dt);
  cfg.time.dt_max = dt;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(k), d.add(w);
  d.run();
  if (rank() != 0) return;
  const double step_force = K * 1.0 * v * dt;  // the change of K δn A in one step
  std::printf("[hand-over] while bonded |F - K dn A| / t0 A <= %.1e (contact excluded); shear after failure %.5g N "
              "(mu |tn| A = %.5g N); released at step %ld with F_n = %.3g N; largest change of F_n per step while "
              "opening %.4g N (K A v dt = %.4g N); pressed back: contact pushes with %.4g N\n",
              err_compression, shear_after, L.friction * 0.5 * L.tn0_Pa, release_step, F_at_release, max_jump,
              step_force, F_contact_back);
  EXPECT_EQ(phase, 4);
  EXPECT_LT(err_compression, 1e-9);
  EXPECT_NEAR(shear_after, L.friction * 0.5 * L.tn0_Pa, 0.01 * L.friction * 0.5 * L.tn0_Pa);
  EXPECT_GE(release_step, 0);
  EXPECT_LT(std::abs(F_at_release), step_force);
  EXPECT_LT(max_jump, 1.01 * step_force);
  EXPECT_GT(F_contact_back, 0.1 * L.tn0_Pa);
  EXPECT_FALSE(k->excluded_block_pair(0, 1));
}

TEST(Cohesive, EdgeAndCornerNeighboursOfABondedBodyReturnToContactAtItsFirstRelease) {
  // Two bonded 2 m cubes of 2 × 2 × 2 blocks side by side on a plane, 5 cm apart: A with the default
  // planes (0.8 MPa, far above its own weight's 25 kPa), B with planes of 100 Pa, dropped from 0.2 m
  // so that it breaks on landing. Inside each body the 12 face pairs are the interfaces'; the other
  // 16 pairs (blocks that touch at an edge or a corner) carry no force while the body is whole and
  // are excluded from contact too (coupling/cohesive_contact.hpp), but pairs of different bodies
  // are not. At B's first release B's 16 return to contact; A's stay out while A is whole.
  BlockMesh mesh;
  if (rank() == 0)
    for (const double x : {1.0, 3.05}) {
      SourceRockConfig sr;
      sr.material = 0, sr.size = {2, 2, 2}, sr.k = 1, sr.m = 1;
      sr.center = {x, 0, x < 2 ? 1.0 : 1.2};
      mesh.add_source_rock(sr);
    }
  SolidsOptions so = no_gravity();
  so.gravity_m_s2 = {0, 0, -kG};
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock()}, so);
  CohesiveLaw weak = law();
  weak.tn0_Pa = weak.ts0_Pa = 100;
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{law(), weak});
  coupling::ContactOptions o;
  o.restitution_block_block = o.restitution_block_terrain = 0.5;
  lagrange::PlaneParams pp;
  pp.half_size = {20, 20};
  auto k = std::make_shared<coupling::Contact>(MPI_COMM_WORLD, s, std::vector{rock()}, make_plane(pp), o);
  coupling::link_cohesive_contact(*c, k);
  // Pairs by kind: within A (blocks 0–7) or B (8–15), face pairs (interfaces) or not; between.
  auto body = [](std::int32_t b) { return b < 8 ? 0 : 1; };
  auto is_face = [&](std::int32_t a, std::int32_t b) {
    for (const auto& [p, q] : c->block_pairs())
      if ((p == a && q == b) || (p == b && q == a)) return true;
    return false;
  };
  auto count = [&](int which, bool excluded) {  // which: 0 A's touching, 1 B's touching, 2 between
    int n = 0;
    for (std::int32_t a = 0; a < 16; ++a)
      for (std::int32_t b = a + 1; b < 16; ++b) {
        const int w = body(a) != body(b) ? 2 : body(a);
        if (w == which && (w == 2 || !is_face(a, b)) && k->excluded_block_pair(a, b) == excluded) ++n;
      }
    return n;
  };
  if (rank() == 0) {
    ASSERT_EQ(c->block_pairs().size(), 24u);
    EXPECT_EQ(count(0, true), 16);  // every edge/corner pair of A
    EXPECT_EQ(count(1, true), 16);
    EXPECT_EQ(count(2, true), 0);  // nothing between the bodies
    int between = 0;
    for (const auto& [a, b] : k->block_pairs()) between += body(a) != body(b);
    EXPECT_GT(between, 0);  // A and B are Verlet neighbours: their pairs are contact's
  }
  MemoryOutputs out;
  const CaseConfig cfg = config("bodies", 0.4);
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(k);
  const RunSummary sum = d.run();
  if (rank() != 0) return;
  std::printf("[bodies] %ld steps; %lld pairs released; A's edge/corner pairs excluded %d of 16, B's %d of 16; "
              "ledger error %.2e\n",
              sum.steps, (long long)c->stats().pairs_released, count(0, true), count(1, true), sum.energy_error_rel);
  EXPECT_GT(c->stats().pairs_released, 0);
  EXPECT_EQ(count(0, true), 16);
  EXPECT_EQ(count(1, true), 0);
}

TEST(Cohesive, AReleaseHandsBackOnlyTheEdgeAndCornerPairsItsInterfaceHolds) {
  // A 4 × 4 × 4 lattice of blocks (the source rock of k = 3): interfaces join face neighbours; the
  // Verlet pairs are all 26-neighbours. The touching pairs (edge and corner neighbours) are, by
  // counting, 3 planes × 2 diagonals × 3² × 4 = 216 edge pairs and 4 diagonals × 3³ = 108 corner
  // pairs. Releasing one interface must hand back every touching pair that the interface helps to
  // hold (a bond path of length 2 for an edge pair, 3 for a corner pair, inside the pair's 2×2×2
  // box, runs through it) and no pair far from it; over all releases each pair comes back once.
  const int n = 4;
  const auto id = [&](int i, int j, int k) { return std::int32_t((k * n + j) * n + i); };
  std::vector<std::pair<std::int32_t, std::int32_t>> joined, verlet;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (int dk = -1; dk <= 1; ++dk)
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int I = i + di, J = j + dj, K = k + dk;
              if (I < 0 || J < 0 || K < 0 || I >= n || J >= n || K >= n || id(I, J, K) <= id(i, j, k)) continue;
              verlet.push_back({id(i, j, k), id(I, J, K)});
              if (std::abs(di) + std::abs(dj) + std::abs(dk) == 1) joined.push_back({id(i, j, k), id(I, J, K)});
            }
  coupling::TouchingPairs tp(joined, verlet);
  ASSERT_EQ(tp.pairs().size(), 216u + 108u);
  const auto ijk = [&](std::int32_t b) { return std::array<int, 3>{b % n, (b / n) % n, b / (n * n)}; };
  // Does the bond (p, q) lie inside the 2×2×2 box of the pair (a, b)?
  const auto in_box = [&](std::pair<std::int32_t, std::int32_t> pr, std::int32_t p, std::int32_t q) {
    const auto A = ijk(pr.first), B = ijk(pr.second), P = ijk(p), Q = ijk(q);
    for (int d = 0; d < 3; ++d) {
      const int lo = std::min(A[d], B[d]), hi = std::max(A[d], B[d]);
      if (P[d] < lo || P[d] > hi || Q[d] < lo || Q[d] > hi) return false;
    }
    return true;
  };
  const auto dist = [&](std::int32_t a, std::int32_t b) {  // lattice (Chebyshev) distance
    const auto A = ijk(a), B = ijk(b);
    return std::max({std::abs(A[0] - B[0]), std::abs(A[1] - B[1]), std::abs(A[2] - B[2])});
  };
  // The first release: an interior bond (1,1,1)–(2,1,1).
  const std::int32_t p = id(1, 1, 1), q = id(2, 1, 1);
  const auto back = tp.release(p, q);
  std::printf("[touching] %zu touching pairs; the release of one interior interface hands back %zu\n",
              tp.pairs().size(), back.size());
  const auto handed = [&](std::pair<std::int32_t, std::int32_t> pr) {
    return std::find(back.begin(), back.end(), pr) != back.end();
  };
  int held = 0;
  for (const auto& pr : tp.pairs()) {
    if (in_box(pr, p, q)) {
      ++held;
      EXPECT_TRUE(handed(pr)) << pr.first << "-" << pr.second;
    }
    if (std::min({dist(pr.first, p), dist(pr.first, q), dist(pr.second, p), dist(pr.second, q)}) >= 3) {
      EXPECT_FALSE(handed(pr)) << pr.first << "-" << pr.second;
    }
  }
  // The bond lies in 2 squares of each of the 2 planes through it (2 edge pairs each) and in 4
  // cubes of 2×2×2 (4 corner pairs each; every edge of a cube lies on a shortest path between
  // opposite corners): 8 + 16.
  EXPECT_EQ(held, 8 + 16);
  EXPECT_LT(back.size(), tp.pairs().size() / 2);
  EXPECT_TRUE(tp.release(p, q).empty());  // each pair comes back once
  std::size_t total = back.size();
  for (const auto& [a, b] : joined) total += tp.release(a, b).size();
  EXPECT_EQ(total, tp.pairs().size());
}

TEST(Cohesive, TheCheckEstimateOfTheStepIsTheBondedRunsFirstBound) {
  // `riverblock check` estimates the step from one bonded interior block (all 6 faces joined);
  // the first bound of the real body (k = 2: the centre block is such a block) must be the same.
  LagrangeConfig cfg;
  cfg.materials.push_back({"rock", 10e9, kNu, kRho});
  SourceRockConfig src;
  src.material = 0, src.size = {6, 6, 6}, src.center = {1, 2, 3}, src.rotation_deg = {15, 0, 40}, src.k = 2, src.m = 2;
  cfg.source_rocks.push_back(src);
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, cfg);
  const double dt_free = s->stable_step().dt;
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s,
                                      std::vector{cohesive_law(src, cfg.materials[0], 0.2)});
  const StableStep est = estimate_bonded_stable_step(cfg), first = s->stable_step();
  const StableStep loose = estimate_stable_step(cfg);
  if (rank() != 0) return;
  std::printf("[estimate] 2 m blocks, m = 2, K = E / 2.5 m: bound %.6g s bonded (estimate %.6g s), %.6g s free; %s\n",
              first.dt, est.dt, dt_free, est.where.c_str());
  EXPECT_NEAR(first.dt, est.dt, 1e-12 * est.dt);
  EXPECT_NEAR(loose.dt, dt_free, 1e-12 * dt_free);
  EXPECT_LT(est.dt, dt_free);
}

// ---- checkpoint ------------------------------------------------------------------------------------------

TEST(Cohesive, ARunContinuesBitwiseFromACheckpointThroughDamageFailureAndRelease) {
  // B pulled off A in mixed mode, 10 µm per step: damage starts at step ≈ 28, the pair fails and is
  // released at step ≈ 57 (δm0 = 2.83e-4 m, δmf = 5.83e-4 m). Checkpoints every 25 steps; the run
  // continued from step 50 in new modules must end bitwise where the uninterrupted one ends.
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  struct Run {
    std::shared_ptr<Solids> s;
    std::shared_ptr<Cohesive> c;
    MemoryOutputs out;
    CaseConfig cfg;
    std::unique_ptr<Driver> d;
    std::unique_ptr<io::CheckpointFiles> store;
    std::int32_t released_a = -1;
  };
  auto make = [&](const std::string& name) {
    auto r = std::make_unique<Run>();
    r->s = std::make_shared<Solids>(MPI_COMM_WORLD, bonded_pair(), std::vector{rock()}, no_gravity());
    const double u = 1e-5 / 1e-3 * std::sqrt(0.5);
    if (rank() == 0) drive(*r->s, {u, 0, u});
    r->c = std::make_shared<Cohesive>(MPI_COMM_WORLD, r->s, std::vector{law(3e-4)});
    r->c->set_release_hook([p = r.get()](std::int32_t a, std::int32_t) { p->released_a = a; });
    r->cfg = config(name + "_np" + std::to_string(size), 1.0);
    r->cfg.time.dt_max = 1e-3;
    r->cfg.time.max_steps = 80;
    r->cfg.output.checkpoint_step_interval = 25;
    r->cfg.output.checkpoint_at_end = false;
    if (rank() == 0) fs::remove_all(r->cfg.output.dir), fs::create_directories(r->cfg.output.dir);
    MPI_Barrier(MPI_COMM_WORLD);
    r->d = std::make_unique<Driver>(MPI_COMM_WORLD, r->cfg, r->out);
    r->d->add(r->s), r->d->add(r->c);
    r->store = std::make_unique<io::CheckpointFiles>(MPI_COMM_WORLD, r->cfg, "riverblock run --restart");
    r->d->set_checkpoints(r->store.get());
    return r;
  };
  auto a = make("ckpt_a");
  a->d->run();
  // checkpoint.prev.h5 of step 50 (damaged, bonded), checkpoint.h5 of step 75 (released at ≈ 57).
  auto b = make("ckpt_b");
  {
    io::CheckpointReader reader(MPI_COMM_WORLD, a->store->prev_path());
    b->d->restart(reader, a->store->prev_path());
  }
  EXPECT_EQ(b->released_a, -1);  // still bonded at step 50: B releases the pair itself
  auto c = make("ckpt_c");
  {
    io::CheckpointReader reader(MPI_COMM_WORLD, a->store->path());
    c->d->restart(reader, a->store->path());
  }
  if (rank() == 0) {
    EXPECT_EQ(c->released_a, 0);  // released before step 75: the restart hands it back (to contact)
  }
  b->d->run();
  c->d->run();
  if (rank() != 0) return;
  std::printf("[checkpoint] A: %lld points failed, %lld pairs released, damage %.6g J; B from step 50: %.6g J\n",
              (long long)a->c->stats().points_failed, (long long)a->c->stats().pairs_released, a->c->stats().damage_J,
              b->c->stats().damage_J);
  EXPECT_EQ(a->c->stats().pairs_released, 1);
  EXPECT_EQ(b->c->stats().pairs_released, 1);
  EXPECT_EQ(b->released_a, 0);
  EXPECT_EQ(a->c->stats().damage_J, b->c->stats().damage_J);
  EXPECT_EQ(a->c->stats().stored_J, b->c->stats().stored_J);
  EXPECT_EQ(a->c->stats().damage_J, c->c->stats().damage_J);
  for (std::size_t q = 0; q < a->c->damage().size(); ++q) EXPECT_EQ(a->c->damage()[q], b->c->damage()[q]);
  for (std::size_t n = 0; n < std::size_t(a->s->n_nodes()); ++n) {
    EXPECT_EQ(a->s->positions().z[n], b->s->positions().z[n]);
    EXPECT_EQ(a->s->external_force().z[n], b->s->external_force().z[n]);
    EXPECT_EQ(a->s->positions().z[n], c->s->positions().z[n]);
  }
}

// ---- initial equilibrium ---------------------------------------------------------------------------------

namespace {

struct HangResult {
  double max_damage = 0, first_damage_t = NAN, energy_error_rel = 0, ek_end = 0;
  std::int64_t failed = 0;
};

// The column of the test above under a constant g = 52 m/s²: static traction at the top
// ρ g 4 m = 0.65 tn0, below the strength, but gravity applied at once overshoots it ~2×.
HangResult hang(double ramp_s, double damping_1_s) {
  const int N = 4;
  BlockMesh mesh;
  if (rank() == 0) {
    for (int b = 0; b <= N; ++b) mesh.add_brick({0, 0, -double(b)}, {1, 1, 1.0 - double(b)}, {1, 1, 1}, 0);
    for (int b = 0; b < N; ++b) {
      const std::int64_t a0 = 8 * b, b0 = 8 * (b + 1);
      mesh.add_interface_face({a0 + 0, a0 + 2, a0 + 3, a0 + 1}, {b0 + 4, b0 + 6, b0 + 7, b0 + 5}, b, b + 1, 0);
    }
  }
  SolidsOptions o = no_gravity();
  o.gravity_m_s2 = {0, 0, -0.65 * 0.8e6 / (kRho * N)};
  o.gravity_ramp_s = ramp_s;
  o.equilibrium_damping_1_s = damping_1_s;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock()}, o);
  if (rank() == 0)
    for (Index n = 0; n < 8; ++n) s->constrain(n, kFixAll);
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{law()});
  HangResult r;
  auto w = std::make_shared<Watch>();
  w->after = [&](const StepContext& ctx) {
    if (rank() == 0 && std::isnan(r.first_damage_t) && c->stats().max_damage > 0) r.first_damage_t = ctx.t;
  };
  MemoryOutputs out;
  CaseConfig cfg = config("hang", std::max(0.1, 2 * ramp_s));
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c), d.add(w);
  const RunSummary sum = d.run();
  r.energy_error_rel = sum.energy_error_rel;
  r.max_damage = c->stats().max_damage;
  r.failed = c->stats().points_failed;
  r.ek_end = s->summary().kinetic;
  return r;
}

}  // namespace

TEST(Cohesive, WithoutAnEquilibriumStageBondsBreakAtTheStartAndWithOneTheyDoNot) {
  const HangResult sudden = hang(0, 0), ramped = hang(0.1, 0), damped = hang(0.1, 300);
  if (rank() != 0) return;
  std::printf("[equilibrium] static top traction 0.65 tn0: gravity at once: damage from t = %.4g s, %lld points "
              "failed; ramped over 0.1 s: max damage %.3g, ledger error %.2e (with the ramp's work); ramped + "
              "damped (c = 300 1/s): max damage %.3g, Ek at the end %.3g J (undamped %.3g J), ledger error %.2e\n",
              sudden.first_damage_t, (long long)sudden.failed, ramped.max_damage, ramped.energy_error_rel,
              damped.max_damage, damped.ek_end, ramped.ek_end, damped.energy_error_rel);
  EXPECT_GT(sudden.failed, 0);
  EXPECT_LT(sudden.first_damage_t, 0.01);  // within the first overshoot (axial period ≈ 10 ms)
  EXPECT_EQ(ramped.max_damage, 0.0);
  EXPECT_EQ(damped.max_damage, 0.0);
  EXPECT_LT(ramped.energy_error_rel, 1e-3);
  EXPECT_LT(damped.energy_error_rel, 1e-3);
  EXPECT_LT(damped.ek_end, ramped.ek_end);
}

// ---- fields -----------------------------------------------------------------------------------------------

namespace {

class RecordingSink final : public FieldSink {
 public:
  struct Piece {
    std::string name;
    MeshPiece::CellType type;
    std::size_t cells = 0;
    std::vector<std::pair<std::string, std::vector<double>>> cell_data;
  };
  std::vector<Piece> pieces;
  void image(const ImagePiece&) override {}
  void mesh(const MeshPiece& p) override {
    Piece q{p.name, p.cell_type, p.connectivity.size() / (p.cell_type == MeshPiece::CellType::Triangle ? 3 : 8), {}};
    for (const auto& a : p.cell_data) q.cell_data.emplace_back(a.name, std::vector<double>(a.components[0].begin(), a.components[0].end()));
    pieces.push_back(std::move(q));
  }
  const std::vector<double>* cell(const std::string& piece, const std::string& array) const {
    for (const auto& p : pieces)
      if (p.name == piece)
        for (const auto& [n, v] : p.cell_data)
          if (n == array) return &v;
    return nullptr;
  }
};

}  // namespace

TEST(Cohesive, FieldsShowTheDamagePerInterfaceFaceAndPerBlock) {
  // Three cubes in a column, A (0) – B (1) – C (2); only the top interface (1–2) is pulled to failure
  // (C moves up, A and B are held): per block the area-weighted mean D of its interface points is
  // 0 for A, ½ for B (one face failed of two), 1 for C.
  BlockMesh mesh;
  if (rank() == 0) {
    for (int b = 0; b < 3; ++b) mesh.add_brick({0, 0, double(b)}, {1, 1, double(b) + 1}, {1, 1, 1}, 0);
    for (int b = 0; b < 2; ++b) {
      const std::int64_t a0 = 8 * b, b0 = 8 * (b + 1);
      mesh.add_interface_face({a0 + 4, a0 + 5, a0 + 7, a0 + 6}, {b0 + 0, b0 + 1, b0 + 3, b0 + 2}, b, b + 1, 0);
    }
  }
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, std::move(mesh), std::vector{rock()}, no_gravity());
  if (rank() == 0)
    for (Index n = 0; n < s->n_nodes(); ++n)
      s->constrain(n, kFixAll, s->node_block()[std::size_t(n)] == 2 ? Vec3{0, 0, 1e-6 / 1e-3} : Vec3{0, 0, 0});
  auto c = std::make_shared<Cohesive>(MPI_COMM_WORLD, s, std::vector{law()});
  MemoryOutputs out;
  CaseConfig cfg = config("fields", 0.3);  // 300 µm of opening: past δmf = 201 µm
  cfg.time.dt_max = 1e-3;
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s), d.add(c);
  d.run();
  RecordingSink sink;
  s->write_fields(sink);
  c->write_fields(sink);
  if (rank() != 0) return;
  const auto* per_block = sink.cell("blocks", "interface_damage");
  const auto* face = sink.cell("interfaces", "damage");
  const auto* released = sink.cell("interfaces", "released");
  ASSERT_TRUE(per_block && face && released);
  ASSERT_EQ(per_block->size(), 3u);
  EXPECT_DOUBLE_EQ((*per_block)[0], 0.0);
  EXPECT_DOUBLE_EQ((*per_block)[1], 0.5);
  EXPECT_DOUBLE_EQ((*per_block)[2], 1.0);
  ASSERT_EQ(face->size(), 4u);  // 2 triangles per face
  EXPECT_EQ(sink.pieces.back().type, MeshPiece::CellType::Triangle);
  EXPECT_DOUBLE_EQ((*face)[0], 0.0);
  EXPECT_DOUBLE_EQ((*face)[2], 1.0);
  EXPECT_DOUBLE_EQ((*released)[1], 0.0);
  EXPECT_DOUBLE_EQ((*released)[3], 1.0);
  EXPECT_EQ(c->stats().faces_failed, 1);
  EXPECT_EQ(c->stats().pairs_released, 1);
}
