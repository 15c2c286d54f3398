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
