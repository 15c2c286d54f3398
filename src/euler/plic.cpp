#include "euler/plic.hpp"

#include <algorithm>
#include <cmath>

namespace rb::euler {

namespace {

constexpr double kTiny = 1e-7;  // normal components (of a unit-sum normal) treated as zero

inline double pos(double x) { return x > 0 ? x : 0.0; }

struct VolumeSlope {
  double v = 0;   // volume fraction of the unit cube
  double dv = 0;  // its derivative with respect to C
};

// Volume below the plane m·y = C in the unit cube, m ≥ 0 sorted ascending, the kept components
// summing to s (≤ 1), 0 ≤ C ≤ s, C ≤ s/2 (the caller uses the symmetry for the upper half).
VolumeSlope lower_half(const std::array<double, 3>& m, double C) {
  if (m[1] < kTiny) return {C / m[2], 1.0 / m[2]};  // 1-D: only the largest component counts
  if (m[0] < kTiny) {                                // 2-D in (m1, m2)
    const double a = m[1], b = m[2];
    const double r_a = pos(C - a), r_b = pos(C - b), r_ab = pos(C - a - b);
    const double s2 = C * C - r_a * r_a - r_b * r_b + r_ab * r_ab;
    const double s1 = C - r_a - r_b + r_ab;
    return {s2 / (2.0 * a * b), s1 / (a * b)};
  }
  const double r0 = pos(C - m[0]), r1 = pos(C - m[1]), r2 = pos(C - m[2]);
  const double r01 = pos(C - m[0] - m[1]), r02 = pos(C - m[0] - m[2]), r12 = pos(C - m[1] - m[2]);
  const double r012 = pos(C - m[0] - m[1] - m[2]);
  const double s3 = C * C * C - r0 * r0 * r0 - r1 * r1 * r1 - r2 * r2 * r2 + r01 * r01 * r01 + r02 * r02 * r02 +
                    r12 * r12 * r12 - r012 * r012 * r012;
  const double s2 = C * C - r0 * r0 - r1 * r1 - r2 * r2 + r01 * r01 + r02 * r02 + r12 * r12 - r012 * r012;
  const double p = m[0] * m[1] * m[2];
  return {s3 / (6.0 * p), s2 / (2.0 * p)};
}

// m normalised to unit sum and sorted ascending; returns the span of C over which the volume
// grows (the sum of the kept components).
double prepare(std::array<double, 3>& m) {
  const double s = m[0] + m[1] + m[2];
  for (double& x : m) x /= s;
  std::sort(m.begin(), m.end());
  if (m[1] < kTiny) return m[2];
  if (m[0] < kTiny) return m[1] + m[2];
  return m[0] + m[1] + m[2];
}

VolumeSlope unit_volume(const std::array<double, 3>& m, double span, double C) {
  if (C <= 0) return {0.0, 0.0};
  if (C >= span) return {1.0, 0.0};
  if (C <= 0.5 * span) {
    VolumeSlope r = lower_half(m, C);
    r.v = std::clamp(r.v, 0.0, 1.0);
    return r;
  }
  VolumeSlope r = lower_half(m, span - C);  // the void is the same problem seen from the far corner
  r.v = std::clamp(1.0 - r.v, 0.0, 1.0);
  return r;
}

}  // namespace

double plic_box_volume(const std::array<double, 3>& m, double C, const std::array<double, 3>& c) {
  const double total = c[0] * c[1] * c[2];
  if (!(total > 0)) return 0.0;
  std::array<double, 3> mm{m[0] * c[0], m[1] * c[1], m[2] * c[2]};
  const double s = mm[0] + mm[1] + mm[2];
  if (!(s > 0)) return C >= 0 ? total : 0.0;
  const double Cn = C / s;
  const double span = prepare(mm);
  return total * unit_volume(mm, span, Cn).v;
}

double plic_unit_constant(const std::array<double, 3>& m, double alpha) {
  const double s = m[0] + m[1] + m[2];
  std::array<double, 3> mm = m;
  const double span = prepare(mm);
  if (alpha <= 0) return 0.0;
  if (alpha >= 1) return span * s;
  double lo = 0.0, hi = span, C = alpha * span;
  for (int it = 0; it < 100; ++it) {
    const VolumeSlope r = unit_volume(mm, span, C);
    const double f = r.v - alpha;
    if (std::abs(f) <= 1e-15) break;
    if (f > 0) hi = C;
    else lo = C;
    double next = r.dv > 0 ? C - f / r.dv : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    if (hi - lo <= 1e-15 * span) break;
    C = next;
  }
  return C * s;
}

double plic_slab_fraction(const std::array<double, 3>& n, double alpha, int d, double nu, bool upper) {
  if (!(nu > 0)) return 0.0;
  if (alpha <= 0) return 0.0;
  if (alpha >= 1) return nu;
  const std::array<double, 3> m{std::abs(n[0]), std::abs(n[1]), std::abs(n[2])};
  if (!(m[0] + m[1] + m[2] > 0)) return alpha * nu;
  // Reflect the axes along which n < 0, so that m ≥ 0 and the water sits at the origin corner;
  // α does not change, the slab along d changes end if that axis is reflected.
  const auto du = std::size_t(d);
  if (n[du] < 0) upper = !upper;
  const double C = plic_unit_constant(m, alpha);
  std::array<double, 3> dims{1.0, 1.0, 1.0};
  dims[du] = nu;
  if (!upper) return plic_box_volume(m, C, dims);
  // The slab at the far end: reflect every axis, the void {m·y > C} becomes {m·y' < Σ m − C} and
  // the slab [1 − ν, 1] becomes [0, ν] (no 1 − ν is formed: mirror images give identical bits).
  return nu - plic_box_volume(m, (m[0] + m[1] + m[2]) - C, dims);
}

}  // namespace rb::euler
