// Tests of the Mie–Grüneisen equation of state (src/euler/eos.hpp, docs/eos.md).
//
// Every expected value is an independent truth: a hand computation (exact fractions written out
// below, evaluated from the UNSIMPLIFIED definitions eta = 1 − rho0/rho, pH = rho0 c0² eta/(1 − s eta)²,
// p = pH (1 − Γ0 eta/2) + Γ0 rho0 Em, and dp/deta by the product rule on pH and (1 − Γ0 eta/2)),
// a central finite difference of the pressure, or an analytic identity.
#include "euler/eos.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace rb::euler {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Parameter sets used throughout. rho0 [kg/m³], c0 [m/s], s, gamma0, p_min [Pa].
MieGruneisen study_water() { return MieGruneisen{.rho0 = 1000.0, .c0 = 1500.0, .s = 0.0, .gamma0 = 0.0, .p_min = 0.0}; }
MieGruneisen shock_water() { return MieGruneisen{.rho0 = 1000.0, .c0 = 1500.0, .s = 1.79, .gamma0 = 1.65, .p_min = 0.0}; }
MieGruneisen hugoniot_only() { return MieGruneisen{.rho0 = 1000.0, .c0 = 1500.0, .s = 1.79, .gamma0 = 0.0, .p_min = 0.0}; }
MieGruneisen gruneisen_only() { return MieGruneisen{.rho0 = 1000.0, .c0 = 1500.0, .s = 0.0, .gamma0 = 1.65, .p_min = 0.0}; }
MieGruneisen odd_values() { return MieGruneisen{.rho0 = 998.2, .c0 = 1482.3, .s = 1.2, .gamma0 = 0.5, .p_min = -1e5}; }

std::vector<MieGruneisen> all_sets() { return {study_water(), shock_water(), hugoniot_only(), gruneisen_only(), odd_values()}; }

double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

// The floor of the returned c² as documented (docs/eos.md): c0² min(1, (rho0/rho)²).
double documented_floor(const MieGruneisen& m, double rho) {
  const double x = m.rho0 / rho;
  return m.c0 * m.c0 * std::min(1.0, x * x);
}

// c² = ∂p/∂rho|e + (p/rho²) ∂p/∂e|rho, both partials by central differences of the unclipped pressure.
// Steps: h_rho = 1e-5 rho min(1, 1 − s eta) — relative to the distance to the singularity, since the
// derivatives of (1 − s eta)^-2 grow like (1 − s eta)^-n: truncation ~(1e-5)² ≪ 1e-6; round-off
// ~1e-16 p/(h ∂p/∂rho) ~1e-11 — and h_e = 10 J/kg (p is linear in e: exact up to round-off).
double c2_by_finite_difference(const MieGruneisen& m, double rho, double e) {
  const double h_rho = 1e-5 * rho * std::min(1.0, 1.0 - m.s * m.eta(rho));
  const double h_e = 10.0;
  const double dp_drho = (m.pressure_unclipped(rho + h_rho, e) - m.pressure_unclipped(rho - h_rho, e)) / (2.0 * h_rho);
  const double dp_de = (m.pressure_unclipped(rho, e + h_e) - m.pressure_unclipped(rho, e - h_e)) / (2.0 * h_e);
  const double p = m.pressure_unclipped(rho, e);
  return dp_drho + p / (rho * rho) * dp_de;
}

// ---------------------------------------------------------------------------------------------
// Hand-computed states.

TEST(MieGruneisen, HandValueStudyWaterAt1001) {
  // rho0 = 1000, c0 = 1500, s = 0, Γ0 = 0, rho = 1001, Em = 1e4 (Em has no effect when Γ0 = 0).
  //   eta = 1 − 1000/1001 = 1/1001
  //   p   = 1000 · 1500² · (1/1001) / 1² · 1 = 2.25e9/1001 = 2247752.247752248 Pa
  //   dp/deta = 2.25e9, dp/drho = 2.25e9 · 1000/1001² = 2.25e12/1002001 = 2245506.7410112363 m²/s²
  //   c² = dp/drho + 0 = 2245506.7410112363 m²/s² (the floor c0² (1000/1001)² is the same value)
  // Tolerance 1e-12: eta = 1 − rho0/rho carries an absolute round-off ~1e-16, i.e. ~1e-13 of eta here.
  const MieGruneisen m = study_water();
  const EosPoint pt = m.evaluate(1001.0, 1e4);
  EXPECT_LT(rel_err(pt.p, 2.25e9 / 1001.0), 1e-12);
  EXPECT_LT(rel_err(pt.c2, 2.25e12 / 1002001.0), 1e-12);
  EXPECT_FALSE(pt.cut_off);
  EXPECT_LT(rel_err(m.evaluate(1001.0, 0.0).p, 2.25e9 / 1001.0), 1e-12);
}

TEST(MieGruneisen, HandValueShockWaterAt1100) {
  // rho0 = 1000, c0 = 1500, s = 1.79, Γ0 = 1.65, rho = 1100, Em = 1e4 J/kg.
  //   eta = 1 − 1000/1100 = 1/11;  1 − s eta = 1 − 1.79/11 = 921/1100
  //   pH  = 2.25e9 · (1/11) / (921/1100)² = 27500000000000/94249 = 291780284.1409458 Pa
  //   1 − Γ0 eta/2 = 1 − 1.65/22 = 0.925;  Γ0 rho0 Em = 1.65 · 1000 · 1e4 = 1.65e7 Pa
  //   p   = 291780284.1409458 · 0.925 + 1.65e7 = 26992608500000/94249 = 286396762.83037484 Pa
  //   dpH/deta = 2.25e9 [1/(921/1100)² + 2 · 1.79 · (1/11)/(921/1100)³]
  //   dp/deta  = dpH/deta · 0.925 − pH · 1.65/2 = 336985000000000000/86803329 = 3882166777.2672634 Pa
  //   dp/drho  = dp/deta · 1000/1100² = 278500000000000/86803329 = 3208402.295262201 m²/s²
  //   c² = dp/drho + p/1100² · 1.65 · 1000 = 312400262402500/86803329 = 3598943.3354854397 m²/s²
  //   (above the floor c0² (1000/1100)² = 1859504.13...)
  const EosPoint pt = shock_water().evaluate(1100.0, 1e4);
  EXPECT_LT(rel_err(pt.p, 26992608500000.0 / 94249.0), 1e-13);
  EXPECT_LT(rel_err(pt.c2, 312400262402500.0 / 86803329.0), 1e-13);
  EXPECT_FALSE(pt.cut_off);
}

TEST(MieGruneisen, HandValueShockWaterAt2000) {
  // rho0 = 1000, c0 = 1500, s = 1.79, Γ0 = 1.65, rho = 2000 (eta = 0.5 exactly in binary), Em = 0.
  //   1 − s eta = 1 − 0.895 = 0.105 = 21/200
  //   pH = 2.25e9 · 0.5 / 0.105² = 5000000000000/49 = 102040816326.53061 Pa
  //   p  = pH (1 − 1.65 · 0.25) = pH · 0.5875 = 2937500000000/49 = 59948979591.83673 Pa
  //   dp/deta = 2140000000000000/1029, dp/drho = dp/deta · 1000/2000² = 535000000000/1029 m²/s²
  //   c² = 535000000000/1029 + p/2000² · 1650 = 560446093750/1029 = 544651208.6977649 m²/s²
  const EosPoint pt = shock_water().evaluate(2000.0, 0.0);
  EXPECT_LT(rel_err(pt.p, 2937500000000.0 / 49.0), 1e-14);
  EXPECT_LT(rel_err(pt.c2, 560446093750.0 / 1029.0), 1e-14);
}

TEST(MieGruneisen, HandValueHugoniotOnlyAt1250) {
  // rho0 = 1000, c0 = 1500, s = 1.79, Γ0 = 0, rho = 1250, Em = 1e6 (no effect: Γ0 = 0).
  //   eta = 0.2, 1 − s eta = 0.642
  //   p  = 2.25e9 · 0.2 / 0.642² = 12500000000000/11449 = 1091798410.3415146 Pa
  //   dp/deta = 2.25e9 (1/0.642² + 2 · 1.79 · 0.2/0.642³) = 42437500000000000/3675129
  //   c² = dp/deta · 1000/1250² = 27160000000000/3675129 = 7390216.77878518 m²/s²
  // Tolerance 1e-13: 1000/1250 = 0.8 is not exact in binary.
  const EosPoint pt = hugoniot_only().evaluate(1250.0, 1e6);
  EXPECT_LT(rel_err(pt.p, 12500000000000.0 / 11449.0), 1e-13);
  EXPECT_LT(rel_err(pt.c2, 27160000000000.0 / 3675129.0), 1e-13);
}

TEST(MieGruneisen, HandValueCutOffKeepsUnclippedSoundSpeed) {
  // rho0 = 1000, c0 = 1500, s = 0, Γ0 = 1.65, p_min = 0, rho = 800 (eta = −0.25 exactly), Em = 1e5.
  //   pH = 2.25e9 · (−0.25) = −562500000 Pa;  1 − Γ0 eta/2 = 1.20625;  Γ0 rho0 Em = 1.65e8 Pa
  //   p_formula = −562500000 · 1.20625 + 1.65e8 = −513515625 Pa < p_min  ->  p = 0, cut off
  //   dp/deta = 2.25e9 · 1.20625 + 562500000 · 0.825 = 3178125000 Pa
  //   dp/drho = 3178125000 · 1000/800² = 79453125/16 = 4965820.3125 m²/s²
  //   c² (documented: unclipped p in the energy term) = 4965820.3125 − 513515625/800² · 1650
  //      = 1864659375/512 = 3641912.841796875 m²/s² (> floor c0² = 2.25e6)
  const EosPoint pt = gruneisen_only().evaluate(800.0, 1e5);
  EXPECT_EQ(pt.p, 0.0);
  EXPECT_TRUE(pt.cut_off);
  EXPECT_LT(rel_err(pt.c2, 1864659375.0 / 512.0), 1e-14);
  EXPECT_LT(rel_err(gruneisen_only().pressure_unclipped(800.0, 1e5), -513515625.0), 1e-14);
}

// ---------------------------------------------------------------------------------------------
// Identities and properties.

TEST(MieGruneisen, ReferenceStateHasZeroPressureAndSoundSpeedC0Exactly) {
  // At rho = rho0, Em = 0: eta = 0, pH = 0, p = 0, dp/drho = c0², energy term 0  ->  c = c0.
  for (const MieGruneisen& m : all_sets()) {
    EXPECT_EQ(m.pressure(m.rho0, 0.0), 0.0);
    EXPECT_EQ(m.sound_speed(m.rho0, 0.0), m.c0) << "rho0 " << m.rho0 << " c0 " << m.c0;
    EXPECT_FALSE(m.is_cut_off(m.rho0, 0.0));
  }
}

TEST(MieGruneisen, SoundSpeedMatchesFiniteDifferenceOfPressure) {
  // c² returned = max(c²_FD, documented floor); relative agreement 1e-6.
  const std::array<double, 10> rhos = {600.0, 800.0, 900.0, 990.0, 999.0, 1001.0, 1100.0, 1300.0, 1600.0, 2000.0};
  const std::array<double, 5> energies = {-1e4, 0.0, 1e4, 1e5, 1e6};  // Em [J/kg]
  int n_formula = 0;                                                  // states where the formula, not the floor, is returned
  for (const MieGruneisen& m : all_sets()) {
    for (double rho : rhos) {
      if (!m.in_domain(rho * (1.0 + 1e-5), 0.0)) continue;
      for (double e : energies) {
        const double c2_fd = c2_by_finite_difference(m, rho, e);
        const double floor = documented_floor(m, rho);
        const double want = std::max(c2_fd, floor);
        if (c2_fd > floor * (1.0 + 1e-5)) ++n_formula;
        EXPECT_LT(rel_err(m.sound_speed_sq(rho, e), want), 1e-6)
            << "s " << m.s << " gamma0 " << m.gamma0 << " rho " << rho << " e " << e << " c2_fd " << c2_fd;
      }
    }
  }
  EXPECT_GT(n_formula, 100);  // the check exercises the formula, not only the floor
}

TEST(MieGruneisen, SoundSpeedIsPositiveFiniteAndNeverBelowUnclippedFormula) {
  for (const MieGruneisen& m : all_sets()) {
    for (double rho = 0.2 * m.rho0; m.in_domain(rho * (1.0 + 1e-5), 0.0) && rho < 5.0 * m.rho0; rho *= 1.01) {
      for (double e : {-1e5, 0.0, 1e5, 1e6}) {
        const EosPoint pt = m.evaluate(rho, e);
        ASSERT_TRUE(std::isfinite(pt.c2) && pt.c2 > 0.0) << rho << " " << e;
        ASSERT_TRUE(std::isfinite(pt.p) && pt.p >= m.p_min) << rho << " " << e;
        const double c2_fd = c2_by_finite_difference(m, rho, e);
        ASSERT_GE(pt.c2, c2_fd - 1e-6 * std::abs(c2_fd)) << rho << " " << e;
        // the cut-off flag says exactly whether the formula's pressure was below p_min
        ASSERT_EQ(pt.cut_off, m.pressure_unclipped(rho, e) < m.p_min) << rho << " " << e;
      }
    }
  }
}

TEST(MieGruneisen, StudyWaterSoundSpeedIsTheFormulaEverywhere) {
  // s = Γ0 = 0: p = rho0 c0² eta exactly, so c² = dp/drho = c0² (rho0/rho)² (analytic), floor inactive.
  const MieGruneisen m = study_water();
  for (double rho : {300.0, 700.0, 990.0, 1000.0, 1010.0, 1500.0, 5000.0}) {
    const double x = 1000.0 / rho;
    EXPECT_LT(rel_err(m.sound_speed_sq(rho, 123.0), 2.25e6 * x * x), 4 * kEps) << rho;
  }
}

TEST(MieGruneisen, TensionCutOffClipsToPminAndKeepsSoundSpeedSafe) {
  {  // s = Γ0 = 0, p_min = 0, rho = 990: p_formula = 2.25e9 (1 − 1000/990) = −2.25e9/99 Pa
    const MieGruneisen m = study_water();
    const EosPoint pt = m.evaluate(990.0, 0.0);
    EXPECT_EQ(pt.p, 0.0);
    EXPECT_TRUE(pt.cut_off);
    EXPECT_LT(rel_err(m.pressure_unclipped(990.0, 0.0), -2.25e9 / 99.0), 1e-12);
    // c² = c0² (1000/990)² (the unclipped formula), positive and finite
    EXPECT_LT(rel_err(pt.c2, 2.25e6 * (1000.0 / 990.0) * (1000.0 / 990.0)), 1e-14);
  }
  {  // s = 1.79, Γ0 = 1.65, rho = 500, Em = 0 (eta = −1, 1 − s eta = 2.79):
     //   p_formula = −2.5e12/8649 · 1.825 = −4562500000000/8649 = −527517632.1 Pa -> clipped to 0
     //   c²_formula = 860000000000/2413071 + p_formula/500² · 1650 = −7541387500000/2413071 < 0
     //   -> the floor c0² min(1, 2²) = c0²: c = c0 = 1500 m/s
    const MieGruneisen m = shock_water();
    const EosPoint pt = m.evaluate(500.0, 0.0);
    EXPECT_EQ(pt.p, 0.0);
    EXPECT_TRUE(pt.cut_off);
    EXPECT_LT(c2_by_finite_difference(m, 500.0, 0.0), 0.0);  // the formula alone would give c² < 0
    EXPECT_EQ(m.sound_speed(500.0, 0.0), 1500.0);
  }
  {  // p_min = −1e5 Pa, s = Γ0 = 0: rho = 999.9 -> p_formula = −2.25e9 · 0.1/999.9 = −225022.5 Pa (clipped);
     // rho = 999.99 -> p_formula = −2.25e9 · 0.01/999.99 = −22500.225 Pa (not clipped)
    MieGruneisen m = study_water();
    m.p_min = -1e5;
    EXPECT_EQ(m.pressure(999.9, 0.0), -1e5);
    EXPECT_TRUE(m.is_cut_off(999.9, 0.0));
    EXPECT_LT(rel_err(m.pressure(999.99, 0.0), -2.25e9 * 0.01 / 999.99), 1e-9);  // eta ~ 1e-5: round-off ~1e-11
    EXPECT_FALSE(m.is_cut_off(999.99, 0.0));
  }
  {  // p_min = −inf: no cut-off at all
    MieGruneisen m = study_water();
    m.p_min = -std::numeric_limits<double>::infinity();
    EXPECT_NO_THROW(m.validate());
    EXPECT_LT(rel_err(m.pressure(990.0, 0.0), -2.25e9 / 99.0), 1e-12);
    EXPECT_FALSE(m.is_cut_off(990.0, 0.0));
  }
}

// ---------------------------------------------------------------------------------------------
// Singularity guard.

std::string numerical_error_message(const MieGruneisen& m, double rho, double e) {
  try {
    (void)m.pressure(rho, e);
  } catch (const NumericalError& err) {
    return err.what();
  }
  return "";
}

TEST(MieGruneisen, GuardThrowsNumericalErrorNamingDensityEtaAndS) {
  const MieGruneisen m = shock_water();
  // Beyond the singularity: rho = 2300, eta = 1 − 1000/2300 = 0.5652173913, 1 − s eta = −0.01173913043
  const std::string msg = numerical_error_message(m, 2300.0, 0.0);
  ASSERT_FALSE(msg.empty());
  EXPECT_NE(msg.find("rho = 2300"), std::string::npos) << msg;
  EXPECT_NE(msg.find("eta = 1 - rho0/rho = 0.5652173913"), std::string::npos) << msg;
  EXPECT_NE(msg.find("s = 1.79"), std::string::npos) << msg;
  EXPECT_THROW((void)m.sound_speed_sq(2300.0, 0.0), NumericalError);

  // Between the singularity and the margin: 1 − s eta = 5e-4, i.e. eta = (1 − 5e-4)/1.79.
  const double rho_inside_margin = 1000.0 / (1.0 - (1.0 - 5e-4) / 1.79);
  EXPECT_THROW((void)m.pressure(rho_inside_margin, 0.0), NumericalError);
  // Just outside the margin: 1 − s eta = 2e-3 is still a (very high pressure) valid state.
  const double rho_outside_margin = 1000.0 / (1.0 - (1.0 - 2e-3) / 1.79);
  EXPECT_NO_THROW((void)m.pressure(rho_outside_margin, 0.0));
  EXPECT_GT(m.pressure(rho_outside_margin, 0.0), 1e14);

  // Non-physical inputs are outside the domain too.
  for (double bad_rho : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    EXPECT_THROW((void)m.pressure(bad_rho, 0.0), NumericalError) << bad_rho;
  EXPECT_THROW((void)m.pressure(1000.0, std::numeric_limits<double>::quiet_NaN()), NumericalError);

  // s = 0 has no singularity: any finite compression is valid.
  EXPECT_NO_THROW((void)study_water().pressure(1e6, 0.0));
}

// ---------------------------------------------------------------------------------------------
// Kernel.

TEST(EosKernel, MatchesScalarCountsGuardAndCutOff) {
  const MieGruneisen m = shock_water();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  //                            ok      ok(cut) guard   ok      rho<=0  guard   e NaN
  const std::vector<double> rho = {1100.0, 500.0, 2300.0, 1000.0, 0.0, 2500.0, 1000.0};
  const std::vector<double> e = {1e4, 0.0, 0.0, 0.0, 0.0, 1e5, nan};
  std::vector<double> p(rho.size(), -7.0), c(rho.size(), -7.0);
  const EosKernelResult r = eos_kernel(m, rho, e, p, c);
  EXPECT_EQ(r.n_outside, 4u);
  EXPECT_EQ(r.first_outside, 2u);
  EXPECT_EQ(r.n_cut_off, 1u);
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{3}}) {
    EXPECT_DOUBLE_EQ(p[i], m.pressure(rho[i], e[i])) << i;
    EXPECT_DOUBLE_EQ(c[i], m.sound_speed(rho[i], e[i])) << i;
  }
  EXPECT_LT(rel_err(p[0], 26992608500000.0 / 94249.0), 1e-13);  // hand value (test above)
  EXPECT_EQ(c[3], 1500.0);
  for (std::size_t i : {std::size_t{2}, std::size_t{4}, std::size_t{5}, std::size_t{6}}) {
    EXPECT_TRUE(std::isnan(p[i]) && std::isnan(c[i])) << i;
  }
  // The caller reports the first failure from the message (adding the cell id).
  EXPECT_NE(m.domain_message(rho[r.first_outside], e[r.first_outside]).find("rho = 2300"), std::string::npos);
}

TEST(EosKernel, AllGoodCellsReportNothingAndEmptySpansAreFine) {
  const MieGruneisen m = study_water();
  const std::vector<double> rho = {1000.0, 1001.0, 1010.0};
  const std::vector<double> e = {0.0, 0.0, 0.0};
  std::vector<double> p(3), c(3);
  const EosKernelResult r = eos_kernel(m, rho, e, p, c);
  EXPECT_EQ(r.n_outside, 0u);
  EXPECT_EQ(r.first_outside, EosKernelResult::npos);
  EXPECT_EQ(r.n_cut_off, 0u);
  const EosKernelResult r0 = eos_kernel(m, std::span<const double>{}, std::span<const double>{},
                                        std::span<double>{}, std::span<double>{});
  EXPECT_EQ(r0.n_outside, 0u);
}

TEST(EosKernel, SpanSizeMismatchIsACheckFailure) {
  const MieGruneisen m = study_water();
  const std::vector<double> rho = {1000.0, 1001.0};
  const std::vector<double> e = {0.0};
  std::vector<double> p(2), c(2);
  EXPECT_THROW((void)eos_kernel(m, rho, e, p, c), Error);
}

TEST(EosKernel, VariantDispatchGivesTheSameResult) {
  const Eos eos = shock_water();
  EXPECT_EQ(eos_name(eos), "mie_gruneisen");
  EXPECT_NO_THROW(validate(eos));
  const std::vector<double> rho = {900.0, 1000.0, 1100.0, 2300.0};
  const std::vector<double> e = {1e5, 0.0, 1e4, 0.0};
  std::vector<double> p1(4), c1(4), p2(4), c2(4);
  const EosKernelResult r1 = eos_kernel(shock_water(), rho, e, p1, c1);
  const EosKernelResult r2 = eos_kernel(eos, rho, e, p2, c2);
  EXPECT_EQ(r1.n_outside, r2.n_outside);
  EXPECT_EQ(r1.first_outside, r2.first_outside);
  EXPECT_EQ(r1.n_cut_off, r2.n_cut_off);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(p1[i], p2[i]);
    EXPECT_EQ(c1[i], c2[i]);
  }
  EXPECT_EQ(density_for_pressure(eos, 0.0), 1000.0);
  EXPECT_NE(domain_message(eos, 2300.0, 0.0).find("s = 1.79"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Inverse at Em = 0 (hydrostatic initial state).

std::vector<double> test_pressures() {
  std::vector<double> ps = {0.0, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 3e7, 1e8};
  for (double depth : {0.005, 0.292, 1.0, 10.0, 100.0}) ps.push_back(1000.0 * 9.81 * depth);  // rho0 g d [Pa]
  return ps;
}

TEST(DensityForPressure, RoundTripPressureDensityPressure) {
  // p -> rho -> p(rho, 0). Tolerance 1e-12 |p| plus 4 eps rho0 c0²: one ulp of rho moves p by about
  // rho0 c0² eps (p is ill-conditioned in rho at small eta), so no inverse can do better than that.
  for (const MieGruneisen& m : all_sets()) {
    const double k = m.rho0 * m.c0 * m.c0;
    for (double p : test_pressures()) {
      if (p < m.p_min) continue;
      const double rho = m.density_for_pressure(p);
      EXPECT_NEAR(m.pressure(rho, 0.0), p, 1e-12 * p + 4.0 * kEps * k)
          << "s " << m.s << " gamma0 " << m.gamma0 << " p " << p;
    }
  }
  // Tension (p_min = −1e5 in odd_values): p < 0 inverts too.
  const MieGruneisen m = odd_values();
  for (double p : {-1e5, -5e4, -1.0}) {
    const double rho = m.density_for_pressure(p);
    EXPECT_LT(rho, m.rho0);
    EXPECT_NEAR(m.pressure_unclipped(rho, 0.0), p, 1e-12 * std::abs(p) + 4.0 * kEps * m.rho0 * m.c0 * m.c0);
  }
}

TEST(DensityForPressure, RoundTripDensityPressureDensity) {
  // rho -> p(rho, 0) -> rho, well conditioned: 1e-12 relative on the density, up to 1e8 Pa.
  for (const MieGruneisen& m : all_sets()) {
    const double rho_max = m.density_for_pressure(1e8);
    for (int i = 0; i <= 50; ++i) {
      const double rho = m.rho0 + (rho_max - m.rho0) * i / 50.0;
      const double p = m.pressure(rho, 0.0);
      EXPECT_LT(rel_err(m.density_for_pressure(p), rho), 1e-12) << "s " << m.s << " gamma0 " << m.gamma0 << " rho " << rho;
    }
  }
}

TEST(DensityForPressure, ClosedFormTruths) {
  // s = Γ0 = 0: p = rho0 c0² (1 − rho0/rho)  =>  rho = rho0 / (1 − p/(rho0 c0²)).
  const MieGruneisen m = study_water();
  for (double p : test_pressures()) {
    EXPECT_LT(rel_err(m.density_for_pressure(p), 1000.0 / (1.0 - p / 2.25e9)), 4 * kEps) << p;
  }
  // s = 1.79, Γ0 = 0, p = 1e8: eta solves 2.25e9 eta = 1e8 (1 − 1.79 eta)²; with q = 1/22.5,
  // eta = ((1 + 2qs) − sqrt(1 + 4qs)) / (2 q s²) in the textbook form (q s = 0.0795..., no cancellation
  // problem at this pressure) = 0.04143876...; check the defining relation directly.
  const MieGruneisen h = hugoniot_only();
  const double q = 1e8 / 2.25e9, s = 1.79;
  const double eta_textbook = ((1.0 + 2.0 * q * s) - std::sqrt(1.0 + 4.0 * q * s)) / (2.0 * q * s * s);
  EXPECT_LT(rel_err(h.density_for_pressure(1e8), 1000.0 / (1.0 - eta_textbook)), 1e-13);
  EXPECT_LT(rel_err(2.25e9 * eta_textbook, 1e8 * (1.0 - s * eta_textbook) * (1.0 - s * eta_textbook)), 1e-13);
}

TEST(DensityForPressure, RejectsPressuresItCannotInvert) {
  EXPECT_THROW((void)study_water().density_for_pressure(-1.0), Error);  // below p_min = 0
  EXPECT_THROW((void)study_water().density_for_pressure(std::numeric_limits<double>::quiet_NaN()), Error);
  // s = 0, Γ0 = 1.65: p(eta, 0) = rho0 c0² eta (1 − Γ0 eta/2) peaks at eta = 1/Γ0 with
  // p = rho0 c0²/(2 Γ0) = 2.25e9/3.3 = 681818181.8 Pa; above it there is no density on the branch.
  EXPECT_THROW((void)gruneisen_only().density_for_pressure(7e8), Error);
  EXPECT_NO_THROW((void)gruneisen_only().density_for_pressure(6.8e8));
  // s = 1.79, Γ0 = 0, no cut-off: the fit's tension minimum is −rho0 c0²/(4 s) = −2.25e9/7.16 = −314245810 Pa.
  MieGruneisen h = hugoniot_only();
  h.p_min = -std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)h.density_for_pressure(-3.2e8), Error);
  EXPECT_NO_THROW((void)h.density_for_pressure(-3.1e8));
}

// ---------------------------------------------------------------------------------------------
// Parameter validation.

void expect_rejected(MieGruneisen m, const std::string& key) {
  try {
    m.validate();
    ADD_FAILURE() << "validate() accepted a bad " << key;
  } catch (const InputError& err) {
    EXPECT_EQ(err.key(), key);
    EXPECT_NE(std::string(err.what()).find(key), std::string::npos) << err.what();
  }
}

TEST(MieGruneisen, ValidateAcceptsPhysicalParameters) {
  for (const MieGruneisen& m : all_sets()) EXPECT_NO_THROW(m.validate());
  EXPECT_NO_THROW(MieGruneisen{}.validate());
}

TEST(MieGruneisen, ValidateRejectsEachNonPhysicalParameterNamingTheKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -1000.0, nan, inf}) {
    MieGruneisen m = shock_water();
    m.rho0 = v;
    expect_rejected(m, "euler.material.rho0");
  }
  for (double v : {0.0, -1500.0, nan, inf}) {
    MieGruneisen m = shock_water();
    m.c0 = v;
    expect_rejected(m, "euler.material.c0");
  }
  for (double v : {-0.1, nan, inf}) {
    MieGruneisen m = shock_water();
    m.s = v;
    expect_rejected(m, "euler.material.s");
  }
  for (double v : {-0.1, nan, inf}) {
    MieGruneisen m = shock_water();
    m.gamma0 = v;
    expect_rejected(m, "euler.material.gamma0");
  }
  for (double v : {1.0, 1e5, nan, inf}) {
    MieGruneisen m = shock_water();
    m.p_min = v;
    expect_rejected(m, "euler.material.p_min");
  }
  // A caller-chosen key prefix (e.g. a second material block).
  MieGruneisen m = shock_water();
  m.c0 = -1.0;
  try {
    m.validate("materials.river_water");
    ADD_FAILURE();
  } catch (const InputError& err) {
    EXPECT_EQ(err.key(), "materials.river_water.c0");
  }
}

}  // namespace
}  // namespace rb::euler
