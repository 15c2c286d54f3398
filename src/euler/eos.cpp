// riverblock — equation of state of the Eulerian water: cold paths (validation, inverse, messages)
// and the one instantiation of the kernel. Equations in eos.hpp and docs/eos.md.
#include "euler/eos.hpp"

#include <sstream>

namespace rb::euler {

namespace {

std::string key_of(std::string_view prefix, const char* param) {
  std::string k(prefix);
  if (!k.empty()) k += '.';
  return k + param;
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// Smaller root of the gamma0 = 0 relation rho0 c0² eta = p (1 − s eta)², written
/// q s² eta² − (1 + 2 q s) eta + q = 0 with q = p / (rho0 c0²). Its discriminant is 1 + 4 q s; the root
/// on the branch through eta = 0 in the cancellation-free form 2q / ((1 + 2qs) + sqrt(1 + 4qs)).
/// Returns NaN when 1 + 4 q s < 0 (tension below the fit's minimum −rho0 c0²/(4 s), at eta = −1/s).
double eta_gamma0_zero(double q, double s) {
  const double disc = 1.0 + 4.0 * q * s;
  if (!(disc >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return 2.0 * q / ((1.0 + 2.0 * q * s) + std::sqrt(disc));
}

}  // namespace

void MieGruneisen::validate(std::string_view key_prefix) const {
  auto fail = [&](const char* param, double v, const char* reason) {
    throw InputError("", key_of(key_prefix, param), "= " + num(v) + ": " + reason);
  };
  if (!(std::isfinite(rho0) && rho0 > 0.0)) fail("rho0", rho0, "reference density must be positive and finite [kg/m3]");
  if (!(std::isfinite(c0) && c0 > 0.0)) fail("c0", c0, "sound speed must be positive and finite [m/s]");
  if (!(std::isfinite(s) && s >= 0.0))
    fail("s", s, "Us-Up slope must be >= 0 and finite (s < 0 would make shocks slower than sound)");
  if (!(std::isfinite(gamma0) && gamma0 >= 0.0))
    fail("gamma0", gamma0, "Grueneisen coefficient must be >= 0 and finite (the stable-step sound speed "
                           "assumes pressure does not fall on heating)");
  // p_min > 0 would lift every state at rest (p = 0 at rho0, Em = 0) and the free surface (void has
  // p = 0) to a positive pressure: not a tension limit but a spurious pressure source. -inf disables it.
  if (std::isnan(p_min) || p_min > 0.0)
    fail("p_min", p_min, "tension cut-off must be <= 0 Pa (0: water cavitates; -inf: no cut-off)");
}

std::string MieGruneisen::domain_message(double rho, double e) const {
  std::ostringstream os;
  os.precision(10);
  const double et = eta(rho);
  const double d = 1.0 - s * et;
  os << "Mie-Gruneisen EOS outside its valid range at rho = " << rho << " kg/m3, Em = " << e
     << " J/kg (eta = 1 - rho0/rho = " << et << ", s = " << s << ", 1 - s*eta = " << d << "): ";
  if (!(rho > 0.0 && std::isfinite(rho))) {
    os << "density must be positive and finite";
  } else if (!std::isfinite(e)) {
    os << "specific internal energy is not finite";
  } else if (!(d > kHugoniotMargin)) {
    os << "1 - s*eta <= " << kHugoniotMargin << ", the linear Us-Up Hugoniot is singular at s*eta = 1";
    if (s > 1.0) os << " (rho = rho0/(1 - 1/s) = " << rho0 / (1.0 - 1.0 / s) << " kg/m3)";
  } else {
    os << "pressure or sound speed overflows";
  }
  return os.str();
}

void MieGruneisen::throw_outside(double rho, double e) const { throw NumericalError(domain_message(rho, e)); }

double MieGruneisen::density_for_pressure(double p) const {
  auto fail = [&](const std::string& why) -> double {
    throw Error("Mie-Gruneisen density_for_pressure(p = " + num(p) + " Pa): " + why);
  };
  if (!std::isfinite(p)) return fail("pressure not finite");
  if (p < p_min) return fail("below the tension cut-off p_min = " + num(p_min) + " Pa (not invertible there)");
  if (p == 0.0) return rho0;

  const double k = rho0 * c0 * c0;  // rho0 c0² [Pa]
  const double q = p / k;            // [-]
  double et = eta_gamma0_zero(q, s);
  if (gamma0 == 0.0 && std::isnan(et))
    return fail("below the lowest pressure the EOS reaches at Em = 0, -rho0 c0^2/(4 s) = " + num(-k / (4.0 * s)) + " Pa");

  if (gamma0 != 0.0) {
    // f(eta) = p(eta, Em = 0) − p, increasing on the branch through eta = 0 where
    // 1 + (s − gamma0) eta > 0 and 1 − s eta > margin (and eta < 1, i.e. rho finite).
    auto f = [&](double x) { return pressure_at_zero_energy(x) - p; };
    double hi = 1.0;
    if (s > 0.0) hi = std::min(hi, (1.0 - kHugoniotMargin) / s);
    if (gamma0 > s) hi = std::min(hi, 1.0 / (gamma0 - s));  // peak of p(eta, 0)
    double lo = (s > gamma0) ? -1.0 / (s - gamma0) : -1e6;  // trough, or rho = rho0/(1 + 1e6)
    if (p > 0.0) lo = 0.0;
    if (p < 0.0) hi = 0.0;
    if (f(hi) < 0.0) return fail("above the largest pressure the EOS reaches at Em = 0, " + num(f(hi) + p) + " Pa");
    if (f(lo) > 0.0) return fail("below the lowest pressure the EOS reaches at Em = 0, " + num(f(lo) + p) + " Pa");
    if (!(et > lo && et < hi)) et = 0.5 * (lo + hi);  // Γ0 = 0 root as the first guess, if usable
    bool converged = false;
    for (int it = 0; it < 200 && !converged; ++it) {
      const double fx = f(et);
      if (fx == 0.0) break;
      (fx < 0.0 ? lo : hi) = et;
      double next = et - fx / (k * slope_factor(et));
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
      converged = std::abs(next - et) <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(next) ||
                  hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(next);
      et = next;
    }
    if (!converged && f(et) != 0.0) return fail("Newton iteration did not converge");
  }
  if (!(1.0 - s * et > kHugoniotMargin))
    return fail("the density would be beyond the Hugoniot singularity guard (eta = " + num(et) + ", s = " + num(s) + ")");
  const double rho = rho0 / (1.0 - et);
  if (!(std::isfinite(rho) && rho > 0.0)) return fail("no finite density (eta = " + num(et) + ")");
  return rho;
}

EosKernelResult eos_kernel(const MieGruneisen& eos, std::span<const double> rho, std::span<const double> e,
                           std::span<double> p, std::span<double> c) {
  return eos_kernel_generic(eos, rho, e, p, c);
}

}  // namespace rb::euler
