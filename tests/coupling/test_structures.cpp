// riverblock tests — deformable structures held at supports (lagrange.structures, DESIGN.md §2.2:
// the elastic glass tank of the dam break, issue #6 item 4): the supports' reaction and the
// structure's deformation against statics, alone and loaded by still water through the coupling.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "core/driver.hpp"
#include "core/history.hpp"
#include "coupling/fsi.hpp"
#include "euler/water_grid.hpp"
#include "lagrange/solids.hpp"
#include "../support/test_helpers.hpp"
#include "../support/water_test_helpers.hpp"

using namespace rb;
using rb::lagrange::Solids;
using rb::lagrange::SolidsOptions;
using rb::test::column;
using rb::test::rank;

namespace {

constexpr double kG = 9.81;

LagrangeConfig one_structure(const StructureConfig& st, const SolidMaterial& mat) {
  LagrangeConfig l;
  l.materials.push_back(mat);
  l.structures.push_back(st);
  l.structures.back().material = 0;
  return l;
}

}  // namespace

// A column 0.02 × 0.04 × 0.584 m (the glass wall's shape, E lowered to 1e7 Pa so that its
// shortening is visible) clamped at its foot, gravity ramped in with kinetic damping (the
// equilibrium stage), then free for 0.3 s (≈ 10 periods of its axial mode, whose small residual
// oscillation the time means average out). Statics: the support carries the weight ρ g V, and the
// top shortens by ρ g L² / (2 E) (a bar under its own weight; linear elements with the lumped load
// are nodally exact in 1-D; the clamped foot's lateral restraint and the Poisson effect are small
// for this slender column).
TEST(Structures, AClampedColumnCarriesItsWeightAndShortensByRhoGLSquaredOverTwoE) {
  const double E = 1e7, rho = 1800, L = 0.584, a = 0.02, b = 0.04;
  StructureConfig st;
  st.name = "column";
  st.min = {0, 0, 0}, st.max = {a, b, L};
  st.cells = {1, 2, 29};
  st.fixed_faces[4] = true;  // z_min
  const LagrangeConfig l = one_structure(st, {"soft_glass", E, 0.3, rho});
  SolidsOptions o;
  o.gravity_m_s2 = {0, 0, -kG};
  // Axial frequency c / (4 L) ≈ 32 Hz: c = 2 ω ≈ 400 1/s damps it critically; ramp over 10 periods.
  o.gravity_ramp_s = 0.3;
  o.equilibrium_damping_1_s = 400;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, l, o);
  rb::test::MemoryOutputs out;
  CaseConfig cfg = rb::test::run_config("rb_test_structures_", "column", 0.6);
  cfg.output.history_interval = 0;  // every step: time means
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(s);
  d.run();
  ASSERT_FALSE(out.rows.empty());
  double R[3] = {0, 0, 0}, u = 0, t_sum = 0;
  for (const auto& r : out.rows) {
    const double dt = column(r, "dt_s");
    if (column(r, "t_s") <= 0.3) continue;
    R[0] += column(r, "reaction_column_x_N") * dt, R[1] += column(r, "reaction_column_y_N") * dt;
    R[2] += column(r, "reaction_column_z_N") * dt, u += column(r, "displacement_max_column_m") * dt, t_sum += dt;
  }
  for (double& v : R) v /= t_sum;
  u /= t_sum;
  const double W = rho * a * b * L * kG, shortening = rho * kG * L * L / (2 * E);
  if (rank() == 0)
    std::printf("[column] mean reaction over 0.3-0.6 s (%.3g, %.3g, %.6f) N vs weight %.6f N (%.3f %%); largest "
                "displacement %.6g m vs rho g L^2/(2E) = %.6g m (%.2f %%)\n",
                R[0], R[1], R[2], W, 100 * (R[2] / W - 1), u, shortening, 100 * (u / shortening - 1));
  EXPECT_NEAR(R[2], W, 2e-3 * W);
  EXPECT_NEAR(R[0], 0.0, 1e-6 * W);
  EXPECT_NEAR(R[1], 0.0, 1e-6 * W);
  EXPECT_NEAR(u, shortening, 0.03 * shortening);
  const HistoryRow& r = out.rows.back();
  // A structure is not a block of the block metrics.
  EXPECT_EQ(column(r, "blocks"), 0.0);
  EXPECT_EQ(column(r, "blocks_mass_kg"), 0.0);
  // The held nodes have not moved.
  if (rank() == 0)
    for (Index n = 0; n < s->n_nodes(); ++n)
      if (s->mesh().Z[std::size_t(n)] == 0.0) {
        EXPECT_EQ(s->constraints()[std::size_t(n)], rb::lagrange::kFixAll);
        EXPECT_EQ(s->positions().z[std::size_t(n)], 0.0);
        EXPECT_EQ(s->positions().x[std::size_t(n)], s->mesh().X[std::size_t(n)]);
      }
}

// A wall 0.05 m thick (E = 1e9 Pa, ρ = 7800 kg/m³: it bends by 0.3 mm), clamped at its foot, holds a pool 0.4 m deep and 0.1 m wide (h = 2.5 cm,
// c0 = 50 m/s: Mach ≤ 0.1 for the pool's settling; the coupling stiffness scales with ρ0 c0², so
// the force balance does not depend on it). Statics: the water pushes the wall with the
// hydrostatic thrust ½ ρ g H² b = 78.48 N, which its support carries; the support also carries
// the wall's weight (the coupling is free slip: no vertical water force on a vertical face).
TEST(Structures, AWallHoldingStillWaterCarriesTheHydrostaticThrustToItsSupport) {
  const double h = 0.025, H = 0.4, b = 0.1, rho_w = 1000;
  auto e = rb::test::water_grid_config({20, 4, 20}, h, 50, 4);
  e.water.push_back({rb::WaterRegion::Type::Box, {0.075, 0, 0}, {0.5, b, H}, 0});
  const Vec3 g{0, 0, -kG};
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, e, g);
  StructureConfig st;
  st.name = "wall";
  st.min = {0.025, 0, 0}, st.max = {0.075, b, 0.45};
  st.cells = {1, 2, 9};
  st.fixed_faces[4] = true;
  const double rho_s = 7800, E = 1e9;  // steel's density: the wall's step is 2x the glass density's
  SolidsOptions o;
  o.gravity_m_s2 = g;
  auto s = std::make_shared<Solids>(MPI_COMM_WORLD, one_structure(st, {"stiff", E, 0.3, rho_s}), o);
  auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, s);
  rb::test::MemoryOutputs out;
  CaseConfig cfg = rb::test::run_config("rb_test_structures_", "wall", 0.8);
  cfg.output.history_interval = 0;  // every step: the means below are time averages
  Driver d(MPI_COMM_WORLD, cfg, out);
  d.add(water), d.add(s), d.add(fsi);
  const RunSummary sum = d.run();
  double rx = 0, rz = 0, fx = 0, t_sum = 0;
  for (const auto& r : out.rows) {
    const double t = column(r, "t_s"), dt = column(r, "dt_s");
    if (t < 0.4) continue;
    rx += column(r, "reaction_wall_x_N") * dt, rz += column(r, "reaction_wall_z_N") * dt;
    fx += column(r, "fsi_force_x_N") * dt, t_sum += dt;
  }
  rx /= t_sum, rz /= t_sum, fx /= t_sum;
  const double thrust = 0.5 * rho_w * kG * H * H * b, W = rho_s * 0.05 * b * 0.45 * kG;
  if (rank() == 0)
    std::printf("[wall] %ld steps; means over 0.4-0.8 s: support reaction x %.3f N vs 1/2 rho g H^2 b = %.3f N (%.2f %%), "
                "z %.4f N vs weight %.4f N; water force on the wall x %.3f N\n",
                sum.steps, rx, thrust, 100 * (rx / thrust - 1), rz, W, fx);
  EXPECT_NEAR(rx, thrust, 0.02 * thrust);
  EXPECT_NEAR(fx, -thrust, 0.02 * thrust);
  EXPECT_NEAR(rz, W, 0.01 * W);
}
