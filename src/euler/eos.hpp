// riverblock — equation of state of the Eulerian water (DESIGN.md §2.1).
//
// Mie–Grüneisen EOS in the linear Us–Up Hugoniot form, linear in the specific internal energy
// (the form of the Abaqus Analysis User's Guide, "Mie-Grüneisen equations of state"; the shock
// fit Us = c0 + s Up as in M. A. Meyers, "Dynamic Behavior of Materials", Wiley 1994, ch. 4):
//
//     eta = 1 − rho0/rho                                   nominal volumetric compression [-]
//     pH  = rho0 c0² eta / (1 − s eta)²                    Hugoniot pressure [Pa]
//     p   = pH (1 − gamma0 eta / 2) + gamma0 rho0 Em       pressure [Pa], Em specific energy [J/kg]
//
// Sound speed for the stable step (thermodynamic identity, e = Em held fixed in the first term):
//
//     c² = ∂p/∂rho|e + (p / rho²) ∂p/∂e|rho
//     ∂p/∂e|rho   = gamma0 rho0                            (p is linear in Em)
//     ∂p/∂eta|e   = rho0 c0² (1 + (s − gamma0) eta) / (1 − s eta)³
//     ∂p/∂rho|e   = ∂p/∂eta · rho0/rho² = c0² (rho0/rho)² (1 + (s − gamma0) eta) / (1 − s eta)³
//
// (derivation in docs/eos.md). Three rules on top of the formula, all documented there:
//  * Singularity guard: the fit is singular at s·eta = 1. A state with 1 − s·eta ≤ kHugoniotMargin
//    (or rho ≤ 0, or a non-finite input) is outside the EOS: the scalar functions throw
//    rb::NumericalError naming rho, eta and s; eos_kernel counts such cells instead.
//  * Tension cut-off: the returned pressure is max(p, p_min) (default p_min = 0: water cavitates).
//  * Sound speed returned: c² = max(c²_formula, c²_floor), c²_formula evaluated with the UNCLIPPED
//    p (the smooth EOS surface), c²_floor = c0² · min(1, (rho0/rho)²). So c is never below the
//    unclipped formula's, always positive and finite, c = c0 exactly at (rho0, 0), and for
//    s = gamma0 = 0 (the study's water) the floor never changes the formula's value.
//
// Layout (STYLE.md): MieGruneisen is a small value type with inline scalar functions; eos_kernel
// is a free function over spans (no allocation, no virtual call). Further models (e.g. Tait) plug
// in as further alternatives of the variant `Eos`; the solver calls eos_kernel(const Eos&, ...),
// which dispatches once per call, not per cell.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "core/error.hpp"

namespace rb::euler {

/// States with 1 − s·eta ≤ this are outside the EOS [-]. At the margin pH is already ≈ 1e6 rho0 c0²
/// eta (≈ 1e15 Pa for water), so it never cuts a physical state; it stops a run gone wrong before
/// the division by (1 − s eta)² → 0 and the sign change of pH beyond it.
inline constexpr double kHugoniotMargin = 1e-3;

/// One evaluated state.
struct EosPoint {
  double p = 0.0;        ///< pressure after the tension cut-off [Pa]
  double c2 = 0.0;       ///< sound speed squared for the stable step [m²/s²], > 0
  bool cut_off = false;  ///< true if the formula's pressure was below p_min and p = p_min was returned
};

/// What eos_kernel reports: kernels count failures, the caller reports them (with the cell id).
struct EosKernelResult {
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
  std::size_t n_outside = 0;         ///< cells outside the EOS domain (guard fired); their p, c are NaN
  std::size_t first_outside = npos;  ///< index (in the spans) of the first such cell
  std::size_t n_cut_off = 0;         ///< cells whose pressure was raised to p_min (cavitating)
};

/// Mie–Grüneisen, linear Us–Up Hugoniot, linear in energy. Defaults: the study's water (DESIGN.md §2.1).
struct MieGruneisen {
  static constexpr std::string_view name = "mie_gruneisen";

  double rho0 = 1000.0;   ///< reference density [kg/m³], > 0
  double c0 = 1500.0;     ///< bulk sound speed, intercept of Us = c0 + s Up [m/s], > 0
  double s = 0.0;         ///< slope of Us = c0 + s Up [-], ≥ 0
  double gamma0 = 0.0;    ///< Grüneisen coefficient Γ0 [-], ≥ 0
  double p_min = 0.0;     ///< tension cut-off [Pa], ≤ 0 (−inf: no cut-off)

  /// Throws rb::InputError("", key_prefix + ".<param>", reason) for the first non-physical parameter.
  void validate(std::string_view key_prefix = "euler.material") const;

  /// Nominal compression eta = 1 − rho0/rho [-].
  double eta(double rho) const noexcept { return 1.0 - rho0 / rho; }

  /// True if (rho [kg/m³], e [J/kg]) is inside the EOS: rho > 0 finite, e finite, 1 − s·eta > margin.
  bool in_domain(double rho, double e) const noexcept {
    return rho > 0.0 && rho < std::numeric_limits<double>::infinity() && std::isfinite(e) &&
           1.0 - s * eta(rho) > kHugoniotMargin;
  }

  /// p at Em = 0 as a function of eta: pH(eta) (1 − gamma0 eta / 2) [Pa].
  double pressure_at_zero_energy(double eta) const noexcept {
    const double d = 1.0 - s * eta;
    return rho0 * c0 * c0 * eta * (1.0 - 0.5 * gamma0 * eta) / (d * d);
  }

  /// Dimensionless slope (1 + (s − gamma0) eta) / (1 − s eta)³ = (∂p/∂eta|e) / (rho0 c0²).
  double slope_factor(double eta) const noexcept {
    const double d = 1.0 - s * eta;
    return (1.0 + (s - gamma0) * eta) / (d * d * d);
  }

  /// The formulas, no domain check: the kernel's inner body. Outside the domain the result is garbage.
  EosPoint evaluate_unchecked(double rho, double e) const noexcept {
    const double x = rho0 / rho;  // [-], eta = 1 − x
    const double eta = 1.0 - x;
    const double p_formula = pressure_at_zero_energy(eta) + gamma0 * rho0 * e;  // unclipped p [Pa]
    const double dp_drho = c0 * c0 * (x * x) * slope_factor(eta);                 // ∂p/∂rho|e [m²/s²]
    // Energy term with the UNCLIPPED p: c² is that of the smooth EOS surface (docs/eos.md §4).
    const double c2_formula = dp_drho + gamma0 * rho0 * p_formula / (rho * rho);  // [m²/s²]
    const double c2_floor = c0 * c0 * std::min(1.0, x * x);                       // [m²/s²]
    EosPoint pt;
    pt.cut_off = p_formula < p_min;
    pt.p = pt.cut_off ? p_min : p_formula;
    pt.c2 = std::max(c2_formula, c2_floor);  // NaN-propagating outside the domain (caught by the callers)
    return pt;
  }

  /// Checked evaluation: throws rb::NumericalError (message from domain_message) outside the domain.
  EosPoint evaluate(double rho, double e) const {
    if (!in_domain(rho, e)) throw_outside(rho, e);
    const EosPoint pt = evaluate_unchecked(rho, e);
    if (!(std::isfinite(pt.p) && std::isfinite(pt.c2))) throw_outside(rho, e);
    return pt;
  }

  /// Pressure after the tension cut-off [Pa]; rho [kg/m³], e = Em [J/kg].
  double pressure(double rho, double e) const { return evaluate(rho, e).p; }
  /// Pressure of the formula without the cut-off [Pa] (the smooth EOS surface).
  double pressure_unclipped(double rho, double e) const {
    (void)evaluate(rho, e);  // domain check
    return pressure_at_zero_energy(eta(rho)) + gamma0 * rho0 * e;
  }
  /// c² for the stable step [m²/s²] (rules in the file header).
  double sound_speed_sq(double rho, double e) const { return evaluate(rho, e).c2; }
  /// c [m/s].
  double sound_speed(double rho, double e) const { return std::sqrt(sound_speed_sq(rho, e)); }
  /// True if the tension cut-off is active at this state.
  bool is_cut_off(double rho, double e) const { return evaluate(rho, e).cut_off; }

  /// Density [kg/m³] with p(rho, Em = 0) = p [Pa], unclipped surface, on the branch through rho0
  /// (for the hydrostatic initial state). gamma0 = 0: closed form (root of a quadratic in eta);
  /// otherwise safeguarded Newton in eta. Requires p_min ≤ p and p within the range the EOS reaches
  /// at Em = 0; throws rb::Error otherwise. Cold path (initialisation), defined out of line.
  double density_for_pressure(double p) const;

  /// One-line description of why (rho, e) is outside the EOS: rho, eta, s, 1 − s eta, margin.
  /// For the caller of eos_kernel, to report the first failing cell with its id.
  std::string domain_message(double rho, double e) const;

  [[noreturn]] void throw_outside(double rho, double e) const;
};

/// What a model must provide to plug in beside MieGruneisen (checked at compile time).
template <class M>
concept EquationOfState = requires(const M& m, double rho, double e, std::string_view key) {
  { M::name } -> std::convertible_to<std::string_view>;
  { m.in_domain(rho, e) } noexcept -> std::same_as<bool>;
  { m.evaluate_unchecked(rho, e) } noexcept -> std::same_as<EosPoint>;
  { m.evaluate(rho, e) } -> std::same_as<EosPoint>;
  { m.density_for_pressure(rho) } -> std::same_as<double>;
  { m.domain_message(rho, e) } -> std::same_as<std::string>;
  m.validate(key);
};

/// The generic kernel: for i in [0, rho.size()): p[i] [Pa], c[i] [m/s] from rho[i] [kg/m³], e[i] [J/kg].
/// All four spans must have the same size (checked once, before the loop). Never throws in the loop:
/// cells outside the domain (or with a non-finite result) get p = c = NaN and are counted.
template <EquationOfState M>
EosKernelResult eos_kernel_generic(const M& m, std::span<const double> rho, std::span<const double> e,
                                   std::span<double> p, std::span<double> c) {
  RB_CHECK(e.size() == rho.size() && p.size() == rho.size() && c.size() == rho.size(),
           "eos_kernel: span sizes differ: rho " << rho.size() << ", e " << e.size() << ", p " << p.size()
                                                 << ", c " << c.size());
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  EosKernelResult r;
  for (std::size_t i = 0; i < rho.size(); ++i) {
    const EosPoint pt = m.evaluate_unchecked(rho[i], e[i]);
    const bool ok = m.in_domain(rho[i], e[i]) && std::isfinite(pt.p) && std::isfinite(pt.c2);
    if (ok) {
      p[i] = pt.p;
      c[i] = std::sqrt(pt.c2);
      r.n_cut_off += pt.cut_off ? 1u : 0u;
    } else {
      p[i] = nan;
      c[i] = nan;
      if (r.n_outside++ == 0) r.first_outside = i;
    }
  }
  return r;
}

/// The kernel for Mie–Grüneisen (instantiated once, in eos.cpp).
EosKernelResult eos_kernel(const MieGruneisen& eos, std::span<const double> rho, std::span<const double> e,
                           std::span<double> p, std::span<double> c);

/// The family of equations of state. Add a model here (and nothing in the solver changes).
using Eos = std::variant<MieGruneisen>;

static_assert(EquationOfState<MieGruneisen>);

/// Same kernel for any model of the family: one dispatch per call, none per cell.
inline EosKernelResult eos_kernel(const Eos& eos, std::span<const double> rho, std::span<const double> e,
                                  std::span<double> p, std::span<double> c) {
  return std::visit([&](const auto& m) { return eos_kernel_generic(m, rho, e, p, c); }, eos);
}

inline std::string_view eos_name(const Eos& eos) {
  return std::visit([](const auto& m) -> std::string_view { return std::decay_t<decltype(m)>::name; }, eos);
}
inline void validate(const Eos& eos, std::string_view key_prefix = "euler.material") {
  std::visit([&](const auto& m) { m.validate(key_prefix); }, eos);
}
inline double density_for_pressure(const Eos& eos, double p) {
  return std::visit([&](const auto& m) { return m.density_for_pressure(p); }, eos);
}
inline std::string domain_message(const Eos& eos, double rho, double e) {
  return std::visit([&](const auto& m) { return m.domain_message(rho, e); }, eos);
}

}  // namespace rb::euler
