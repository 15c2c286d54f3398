// riverblock tests — the moving solids' volume fraction φ as a further material of the Euler cell
// (DESIGN.md §2.4: "the solid volume fraction only caps α ≤ 1 − φs in the remap"; euler/remap.hpp,
// docs/coupling.md "Session 6"). Kernel tests on a hand-built row of cells, one rank.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "euler/remap.hpp"

using namespace rb::euler;

namespace {

constexpr double kH = 0.1, kV = kH * kH * kH, kA = kH * kH, kRho = 1000;

// A row of n × 1 × 1 cells, walls all round, with 3 ghost layers.
struct Row {
  LocalBox b;
  SolverParams s;
  std::vector<double> m, W, E, P, phi, fm, fw, fe, m_old, pre, a_c, rho_c, e_c;
  std::array<std::vector<double>, 3> u, ub;
  FieldPtrs f{};
  explicit Row(long n) {
    b.gs = {-3, -3, -3}, b.gm = {n + 6, 7, 7}, b.os = {0, 0, 0}, b.oe = {n, 1, 1}, b.n = {n, 1, 1};
    for (auto* v : {&m, &W, &E, &P, &phi, &fm, &fw, &fe, &m_old, &pre, &a_c, &rho_c, &e_c}) v->assign(b.size(), 0.0);
    for (int d = 0; d < 3; ++d) u[std::size_t(d)].assign(b.size(), 0.0), ub[std::size_t(d)].assign(b.size(), 0.0);
    s.h = kH, s.dims = 1;
    for (auto& fc : s.faces) fc = Face::Wall;
    f.m = m.data(), f.W = W.data(), f.E = E.data(), f.P = P.data(), f.phi = phi.data();
    for (int d = 0; d < 3; ++d) f.u[std::size_t(d)] = u[std::size_t(d)].data(), f.ub[std::size_t(d)] = ub[std::size_t(d)].data();
  }
  std::size_t c(long i) const { return b.idx(i, 0, 0); }
  void water(long i, double Wc) { W[c(i)] = Wc, m[c(i)] = kRho * Wc; }
  double mass() const {
    double sum = 0;
    for (long i = 0; i < b.n[0]; ++i) sum += m[c(i)];
    return sum;
  }
};

}  // namespace

TEST(MovingSolidClosure, CompressionOfACellPartlyOccupiedByASolidCompressesItsWaterNotTheSolid) {
  // A cell 40 % solid whose open 60 % is full of water. Its faces close by ΔV = −1 % of V: the
  // solid is rigid, so there is no void to close and the water takes all of ΔV (W' = W + ΔV,
  // density up by the ratio). Without the solid (the same water, 40 % air) the air closes first.
  for (const bool solid : {true, false}) {
    Row r(5);
    r.phi[r.c(2)] = solid ? 0.4 : 0.0;
    r.water(2, 0.6 * kV);
    const double dt = 1e-3, uf = 0.05;  // ΔV = −2 uf dt A = −1e-7 m³ = −0.1 % of V ... scaled below
    r.ub[0][r.c(2)] = 5 * uf, r.ub[0][r.c(3)] = -5 * uf;
    const double dV = dt * kA * (r.ub[0][r.c(3)] - r.ub[0][r.c(2)]);
    ASSERT_NEAR(dV, -0.005 * kV, 1e-18);
    lagrange_phase(r.b, r.f, r.s, dt);
    const double W2 = r.W[r.c(2)];
    if (solid) {
      EXPECT_NEAR(W2, 0.6 * kV + dV, 1e-15 * kV) << "the water must take the compression";
      EXPECT_LE(W2, (1.0 - 0.4) * kV + dV + 1e-15 * kV);
    } else {
      EXPECT_NEAR(W2, 0.6 * kV, 1e-15 * kV) << "the air closes first";
    }
  }
}

TEST(MovingSolidClosure, WaterBeyondTheOpenVolumeAfterTheSolidAdvancedIsCompressedIntoIt) {
  // The solid advanced into a cell: φ = 0.5 while the water still fills 0.7 V. With no face motion
  // the water's volume is capped at the open volume (1 − φ) V, its mass unchanged (it is compressed).
  Row r(5);
  r.phi[r.c(2)] = 0.5;
  r.water(2, 0.7 * kV);
  const double m0 = r.m[r.c(2)];
  lagrange_phase(r.b, r.f, r.s, 1e-3);
  EXPECT_NEAR(r.W[r.c(2)], 0.5 * kV, 1e-15 * kV);
  EXPECT_EQ(r.m[r.c(2)], m0);
}

TEST(MovingSolidClosure, AStressFreeTraceBesideASolidKeepsAPositiveVolumeWhateverItsFacesDo) {
  // A trace (m < 2 M_min: it carries no stress, eos_and_stress) in a cell 88 % solid, whose faces
  // close 20 times its open volume in one step (the river case's 1e-10 kg trace at 639 m/s). It has
  // no pressure to resist, so the closure alone decides its volume: W stays positive, at most its
  // previous volume, and its mass is untouched. Water that carries stress is not affected.
  for (const double m_trace : {1e-10, 1e-3}) {
    Row r(5);
    r.s.M_min = 1e-6 * kRho * kV;  // 1e-6 kg: the trace is far below 2 M_min
    r.s.rho_free = kRho;
    r.phi[r.c(2)] = 0.88;
    r.W[r.c(2)] = 0.05 * kV, r.m[r.c(2)] = m_trace;
    const double dt = 1e-3;
    const double dV = -20 * 0.12 * kV;
    r.ub[0][r.c(2)] = -0.5 * dV / (dt * kA), r.ub[0][r.c(3)] = 0.5 * dV / (dt * kA);
    lagrange_phase(r.b, r.f, r.s, dt);
    const double W2 = r.W[r.c(2)];
    if (m_trace < 2 * r.s.M_min) {
      EXPECT_GT(W2, 0.0);
      EXPECT_LE(W2, 0.05 * kV);
      EXPECT_EQ(r.m[r.c(2)], m_trace);
    } else {
      EXPECT_LT(W2, 0.0) << "water with stress that is closed beyond its volume is a blow-up the health check reports";
    }
  }
}

TEST(MovingSolidClosure, FacesClosingACutCellsOpenPartWithinAStepDoNotInvertIt) {
  // A cell 85 % solid whose open 15 % is full of water (real water: it carries stress). A mild
  // compression, ΔV = −2 % of V, leaves 13 % open (≥ open_min = 10 %): the water takes all of it,
  // W' = 0.13 V. A violent one, ΔV = −20 % of V, more than the open part: the closure would give
  // W' = 0.15 V − 0.2 V < 0 (an inverted cell, P = NaN in the predictor: the river case at 8.14 s).
  // It falls back to the sliver rule for that step — the solid's share closes like void, W' = W —
  // leaking into the solid's share at most what the faces swept, never W < 0; mass unchanged.
  for (const double frac : {-0.02, -0.2}) {
    Row r(5);
    r.phi[r.c(2)] = 0.85;
    r.water(2, 0.15 * kV);
    const double m0 = r.m[r.c(2)], dt = 1e-3, dV = frac * kV;
    r.ub[0][r.c(2)] = -0.5 * dV / (dt * kA), r.ub[0][r.c(3)] = 0.5 * dV / (dt * kA);
    lagrange_phase(r.b, r.f, r.s, dt);
    const double W2 = r.W[r.c(2)];
    EXPECT_EQ(r.m[r.c(2)], m0);
    if (frac > -0.05) EXPECT_NEAR(W2, 0.15 * kV + dV, 1e-15 * kV) << "the water takes a compression its open part holds";
    else EXPECT_NEAR(W2, 0.15 * kV, 1e-15 * kV) << "a compression beyond the open part closes the solid's share as void";
  }
}

TEST(MovingSolidClosure, WaterMovingTowardsASolidNeverEntersItAndMassIsConserved) {
  // Cells 0–3 full of water, 4–5 a solid (φ = 1, no water), 6–7 empty. The faces 1–4 move at
  // +1 m/s for Δt = 10 ms (a tenth of a cell): the water is carried towards the solid, and the
  // Lagrangian cell 3 moves into it. The solid takes no water (W = 0 there exactly); the water
  // carried into cell 3 stays in it, compressed; the mass is conserved (closed row) to round-off.
  // Then cell 3 made a cut cell (φ = 0.5, its open half a quarter full): it takes in exactly the
  // swept volume of its full neighbour, 0.1 V, within its room, and still gives none to the solid.
  for (const bool cut : {false, true}) {
    Row r(8);
    for (long i = 0; i < 4; ++i) r.water(i, kV);
    r.phi[r.c(4)] = r.phi[r.c(5)] = 1.0;
    if (cut) r.phi[r.c(3)] = 0.5, r.water(3, 0.125 * kV);
    const double dt = 0.01;
    for (long i = 1; i <= 4; ++i) r.ub[0][r.c(i)] = r.u[0][r.c(i)] = 1.0;
    const double M0 = r.mass();
    lagrange_phase(r.b, r.f, r.s, dt);
    fill_physical_ghosts(r.b, r.f, r.s);
    remap_sweep(r.b, r.f, r.s, dt, 0, {true, false, false}, r.fm.data(), r.fw.data(), r.fe.data(), r.m_old.data(),
                r.pre.data(), r.a_c.data(), r.rho_c.data(), r.e_c.data());
    EXPECT_NEAR(r.mass(), M0, 1e-12 * M0);
    EXPECT_EQ(r.W[r.c(4)], 0.0);
    EXPECT_EQ(r.m[r.c(4)], 0.0);
    EXPECT_EQ(r.W[r.c(5)], 0.0);
    for (long i = 0; i < 8; ++i) {
      EXPECT_LE(r.W[r.c(i)], std::max(0.0, 1.0 - r.phi[r.c(i)]) * kV * (1 + 1e-12)) << "cell " << i;
      EXPECT_GE(r.W[r.c(i)], 0.0) << "cell " << i;
    }
    if (cut) {
      EXPECT_NEAR(r.W[r.c(3)], 0.125 * kV + 0.1 * kV, 1e-12 * kV);
    } else {
      // Cell 3 keeps its own water and takes its neighbour's tenth: all its mass, 1.1 ρ V, in V.
      EXPECT_NEAR(r.m[r.c(3)], 1.1 * kRho * kV, 1e-12 * kRho * kV);
      EXPECT_NEAR(r.W[r.c(3)], kV, 1e-12 * kV);
    }
  }
}
