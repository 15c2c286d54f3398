// riverblock — 8-node hexahedron kernels. Equations: hex8.hpp and docs/hex8.md.
#include "lagrange/hex8.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace rb::lagrange {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

// Natural coordinates of the nodes (±1). Gauss point g sits at kNodeSign[g] / √3, i.e. next
// to node g, with weight 1.
constexpr int kNodeSign[kHex8Nodes][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                          {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

/// Shape-function values and natural derivatives at the 8 Gauss points (same for all elements).
struct ParentTables {
  double N[kHex8Gauss][kHex8Nodes];             // N_a(ξ_g)
  double dN[kHex8Gauss][kHex8Nodes][3];         // ∂N_a/∂ξ_j (ξ_g)
  ParentTables() {
    const double r = 1.0 / std::sqrt(3.0);
    for (int g = 0; g < kHex8Gauss; ++g) {
      const double xi[3] = {kNodeSign[g][0] * r, kNodeSign[g][1] * r, kNodeSign[g][2] * r};
      for (int a = 0; a < kHex8Nodes; ++a) {
        double f[3];  // the three linear factors 1 + s_aj ξ_j
        for (int j = 0; j < 3; ++j) f[j] = 1.0 + kNodeSign[a][j] * xi[j];
        N[g][a] = 0.125 * f[0] * f[1] * f[2];
        dN[g][a][0] = 0.125 * kNodeSign[a][0] * f[1] * f[2];
        dN[g][a][1] = 0.125 * kNodeSign[a][1] * f[0] * f[2];
        dN[g][a][2] = 0.125 * kNodeSign[a][2] * f[0] * f[1];
      }
    }
  }
};

const ParentTables& parent() {
  static const ParentTables t;
  return t;
}

/// out[a][i] = Σ_g Σ_j T_ij(ξ_g) ∂N_a/∂X_j(ξ_g) for a tensor T given per Gauss point ([3i + j][g],
/// weights included) and the gradients in the kernel's layout [(j·8 + a)·8 + g]: the nodal forces
/// of P w and the volume gradient of cof F w. The products vectorise over g; the sum over g keeps
/// the order g = 0…7.
// (Forced inline: as a call it cost up to a third of the kernel's rate in bench_kernels.)
inline __attribute__((always_inline)) void integrate_against_gradients(const double (*T)[kHex8Gauss], const double* grad,
                                                                       double out[kHex8Nodes][3]) {
  for (int a = 0; a < kHex8Nodes; ++a) {
    const double* g0 = grad + (0 * 8 + a) * 8;
    const double* g1 = grad + (1 * 8 + a) * 8;
    const double* g2 = grad + (2 * 8 + a) * 8;
    for (int i = 0; i < 3; ++i) {
      alignas(64) double t[kHex8Gauss];
      for (int g = 0; g < kHex8Gauss; ++g) t[g] = T[3 * i][g] * g0[g] + T[3 * i + 1][g] * g1[g] + T[3 * i + 2][g] * g2[g];
      double acc = 0.0;
      for (int g = 0; g < kHex8Gauss; ++g) acc += t[g];
      out[a][i] = acc;
    }
  }
}


/// Node positions of element e relative to its node 0 (translation-free: keeps F accurate for
/// blocks far from the origin, since Σ_a ∇0N_a = 0 only up to round-off).
void gather_relative(const Index* nodes, ConstVec3Spans p, double out[kHex8Nodes][3]) {
  const auto n0 = static_cast<std::size_t>(nodes[0]);
  const double p0[3] = {p.x[n0], p.y[n0], p.z[n0]};
  for (int a = 0; a < kHex8Nodes; ++a) {
    const auto n = static_cast<std::size_t>(nodes[a]);
    out[a][0] = p.x[n] - p0[0];
    out[a][1] = p.y[n] - p0[1];
    out[a][2] = p.z[n] - p0[2];
  }
}

Mat3 deformation_gradient(const double xr[kHex8Nodes][3], std::span<const double, kHex8Nodes> gx,
                          std::span<const double, kHex8Nodes> gy, std::span<const double, kHex8Nodes> gz) {
  Mat3 F = Mat3::Zero();
  for (int a = 0; a < kHex8Nodes; ++a) {
    for (int i = 0; i < 3; ++i) {
      F(i, 0) += xr[a][i] * gx[a];
      F(i, 1) += xr[a][i] * gy[a];
      F(i, 2) += xr[a][i] * gz[a];
    }
  }
  return F;
}

struct Constitutive {
  Mat3 E, S;
  double psi;  // J/m³
};

Constitutive st_venant_kirchhoff(const Mat3& F, double lambda, double mu) {
  Constitutive c;
  c.E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const double trE = c.E.trace();
  c.S = 2.0 * mu * c.E;
  c.S.diagonal().array() += lambda * trE;
  c.psi = 0.5 * lambda * trE * trE + mu * c.E.squaredNorm();
  return c;
}

void check_sizes(const Hex8Reference& ref, std::span<const Index> conn, ElementRange range,
                 std::size_t n_nodes, const char* what) {
  RB_CHECK(conn.size() == static_cast<std::size_t>(ref.n_elements() * kHex8Nodes),
           what << ": connectivity has " << conn.size() << " entries, the reference store "
                << ref.n_elements() << " elements (need 8 each)");
  RB_CHECK(range.begin >= 0 && range.begin <= range.end && range.end <= ref.n_elements(),
           what << ": element range [" << range.begin << ", " << range.end << ") outside [0, "
                << ref.n_elements() << "]");
  RB_CHECK(n_nodes >= static_cast<std::size_t>(ref.n_nodes_required()),
           what << ": node arrays have " << n_nodes << " entries, the mesh needs "
                << ref.n_nodes_required());
}

std::size_t common_size(ConstVec3Spans s) {
  return std::min({s.x.size(), s.y.size(), s.z.size()});
}
std::size_t common_size(Vec3Spans s) { return std::min({s.x.size(), s.y.size(), s.z.size()}); }

}  // namespace

// ---- material --------------------------------------------------------------------------

StVenantKirchhoff StVenantKirchhoff::from_young_poisson(double young_Pa, double nu, double rho0_kg_m3) {
  RB_CHECK(young_Pa > 0.0, "Young's modulus E = " << young_Pa << " Pa must be > 0");
  RB_CHECK(nu > -1.0 && nu < 0.5, "Poisson's ratio nu = " << nu << " must be in (-1, 0.5)");
  RB_CHECK(rho0_kg_m3 > 0.0, "density rho = " << rho0_kg_m3 << " kg/m3 must be > 0");
  StVenantKirchhoff m;
  m.lambda_Pa = young_Pa * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
  m.mu_Pa = young_Pa / (2.0 * (1.0 + nu));
  m.rho0_kg_m3 = rho0_kg_m3;
  return m;
}

double StVenantKirchhoff::dilatational_wave_speed_m_s() const {
  return std::sqrt((lambda_Pa + 2.0 * mu_Pa) / rho0_kg_m3);
}

// ---- reference store --------------------------------------------------------------------

Hex8Reference::Hex8Reference(ConstVec3Spans X, std::span<const Index> conn) {
  RB_CHECK(conn.size() % kHex8Nodes == 0,
           "hex8 connectivity has " << conn.size() << " entries, not a multiple of 8");
  const std::size_t n_nodes = common_size(X);
  RB_CHECK(X.x.size() == X.y.size() && X.x.size() == X.z.size(),
           "hex8 reference coordinates have unequal lengths " << X.x.size() << ", " << X.y.size() << ", "
                                                              << X.z.size());
  n_elements_ = static_cast<Index>(conn.size() / kHex8Nodes);
  const auto ne = static_cast<std::size_t>(n_elements_);
  dN_dX_.resize(ne * kHex8Gauss * kHex8Nodes);
  dN_dY_.resize(ne * kHex8Gauss * kHex8Nodes);
  dN_dZ_.resize(ne * kHex8Gauss * kHex8Nodes);
  w_detJ0_.resize(ne * kHex8Gauss);
  volume0_.resize(ne);

  const ParentTables& pt = parent();
  for (Index e = 0; e < n_elements_; ++e) {
    const Index* nodes = conn.data() + e * kHex8Nodes;
    for (int a = 0; a < kHex8Nodes; ++a) {
      RB_CHECK(nodes[a] >= 0 && static_cast<std::size_t>(nodes[a]) < n_nodes,
               "hex8 element " << e << " node " << a << " has id " << nodes[a] << ", outside [0, " << n_nodes
                               << ")");
      n_nodes_required_ = std::max(n_nodes_required_, nodes[a] + 1);
    }
    double Xr[kHex8Nodes][3];
    gather_relative(nodes, X, Xr);
    double V0 = 0.0;
    for (int g = 0; g < kHex8Gauss; ++g) {
      Mat3 J0 = Mat3::Zero();  // J0_ij = ∂X_i/∂ξ_j
      for (int a = 0; a < kHex8Nodes; ++a)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) J0(i, j) += Xr[a][i] * pt.dN[g][a][j];
      const double detJ0 = J0.determinant();
      RB_CHECK(detJ0 > 0.0, "hex8 element " << e << ": det J0 = " << detJ0 << " m3 <= 0 at Gauss point " << g
                                            << " (inverted, degenerate or wrongly ordered reference element)");
      const Mat3 invJ0T = J0.inverse().transpose();
      const std::size_t k = static_cast<std::size_t>((e * kHex8Gauss + g) * kHex8Nodes);
      for (int a = 0; a < kHex8Nodes; ++a) {
        const Vec3d d = invJ0T * Vec3d(pt.dN[g][a][0], pt.dN[g][a][1], pt.dN[g][a][2]);
        dN_dX_[k + a] = d(0);
        dN_dY_[k + a] = d(1);
        dN_dZ_[k + a] = d(2);
      }
      w_detJ0_[static_cast<std::size_t>(e * kHex8Gauss + g)] = detJ0;  // Gauss weight is 1
      V0 += detJ0;
    }
    volume0_[static_cast<std::size_t>(e)] = V0;
  }
  grad_jag_.resize(ne * 192);
  for (std::size_t e = 0; e < ne; ++e)
    for (int g = 0; g < kHex8Gauss; ++g)
      for (int a = 0; a < kHex8Nodes; ++a) {
        const std::size_t k = (e * kHex8Gauss + std::size_t(g)) * kHex8Nodes + std::size_t(a);
        const std::size_t o = e * 192 + std::size_t(a) * 8 + std::size_t(g);
        grad_jag_[o] = dN_dX_[k], grad_jag_[o + 64] = dN_dY_[k], grad_jag_[o + 128] = dN_dZ_[k];
      }
}

// ---- internal forces --------------------------------------------------------------------

void Hex8ForceResult::merge(const Hex8ForceResult& o) {
  strain_energy_J += o.strain_energy_J;
  bulk_viscosity_power_W += o.bulk_viscosity_power_W;
  max_damping_ratio = std::max(max_damping_ratio, o.max_damping_ratio);
  if (o.n_inverted > 0 && (first_inverted < 0 || o.first_inverted < first_inverted))
    first_inverted = o.first_inverted;
  n_inverted += o.n_inverted;
}

namespace {

/// The element loop of internal_forces (arguments checked by the caller). Forced inline into the
/// three instruction-set variants below, which differ only in the vector width the compiler may
/// use: none of them may contract a·b + c into an FMA (the baseline and AVX2 targets have no FMA
/// instruction, the AVX-512 variant is compiled with contraction off) or reassociate a sum.
inline __attribute__((always_inline)) Hex8ForceResult forces_kernel(const Hex8Reference& ref, std::span<const Index> conn,
                                                                    const StVenantKirchhoff& mat, ElementRange range,
                                                                    ConstVec3Spans x, Vec3Spans f,
                                                                    const Hex8ForceOptions& opt) {
  const bool use_q = opt.bulk_viscosity.has_value();
  const bool want_sigma = !opt.cauchy.xx.empty();
  const double lambda = mat.lambda_Pa, mu = mat.mu_Pa;
  const double c_d = use_q ? mat.dilatational_wave_speed_m_s() : 0.0;
  const BulkViscosity bq = use_q ? *opt.bulk_viscosity : BulkViscosity{};

  Hex8ForceResult res;
  constexpr int G = kHex8Gauss;
  for (Index e = range.begin; e < range.end; ++e) {
    const Index* nodes = conn.data() + e * kHex8Nodes;
    double xr[kHex8Nodes][3];
    gather_relative(nodes, x, xr);
    const double* grad = ref.gradients_jag(e);  // [(j·8 + a)·8 + g]
    const double* w = ref.w_detJ0_all(e);
    // Every per-Gauss-point quantity is an array over the 8 points, so that the loops over g
    // vectorise (the points are independent); sums over the points keep the order g = 0…7.
    alignas(64) double F[9][G];  // F_ij(ξ_g) at [3i + j][g]
    for (int ij = 0; ij < 9; ++ij)
      for (int g = 0; g < G; ++g) F[ij][g] = 0.0;
    for (int a = 0; a < kHex8Nodes; ++a)
      for (int i = 0; i < 3; ++i) {
        const double xa = xr[a][i];
        for (int jj = 0; jj < 3; ++jj) {
          const double* gj = grad + (jj * 8 + a) * 8;
          double* Fij = F[3 * i + jj];
          for (int g = 0; g < G; ++g) Fij[g] += xa * gj[g];
        }
      }
    alignas(64) double Pw[9][G], J[G], psi_w[G];
    for (int g = 0; g < G; ++g) {
      const double f00 = F[0][g], f01 = F[1][g], f02 = F[2][g], f10 = F[3][g], f11 = F[4][g], f12 = F[5][g],
                   f20 = F[6][g], f21 = F[7][g], f22 = F[8][g];
      // E = ½ (FᵀF − I), S = λ tr E I + 2 μ E (St Venant–Kirchhoff), P = F S.
      const double e00 = 0.5 * ((f00 * f00 + f10 * f10 + f20 * f20) - 1.0);
      const double e11 = 0.5 * ((f01 * f01 + f11 * f11 + f21 * f21) - 1.0);
      const double e22 = 0.5 * ((f02 * f02 + f12 * f12 + f22 * f22) - 1.0);
      const double e01 = 0.5 * (f00 * f01 + f10 * f11 + f20 * f21);
      const double e02 = 0.5 * (f00 * f02 + f10 * f12 + f20 * f22);
      const double e12 = 0.5 * (f01 * f02 + f11 * f12 + f21 * f22);
      const double tr = e00 + e11 + e22;
      const double s00 = 2.0 * mu * e00 + lambda * tr, s11 = 2.0 * mu * e11 + lambda * tr,
                   s22 = 2.0 * mu * e22 + lambda * tr;
      const double s01 = 2.0 * mu * e01, s02 = 2.0 * mu * e02, s12 = 2.0 * mu * e12;
      const double wg = w[g];
      Pw[0][g] = (f00 * s00 + f01 * s01 + f02 * s02) * wg;
      Pw[1][g] = (f00 * s01 + f01 * s11 + f02 * s12) * wg;
      Pw[2][g] = (f00 * s02 + f01 * s12 + f02 * s22) * wg;
      Pw[3][g] = (f10 * s00 + f11 * s01 + f12 * s02) * wg;
      Pw[4][g] = (f10 * s01 + f11 * s11 + f12 * s12) * wg;
      Pw[5][g] = (f10 * s02 + f11 * s12 + f12 * s22) * wg;
      Pw[6][g] = (f20 * s00 + f21 * s01 + f22 * s02) * wg;
      Pw[7][g] = (f20 * s01 + f21 * s11 + f22 * s12) * wg;
      Pw[8][g] = (f20 * s02 + f21 * s12 + f22 * s22) * wg;
      psi_w[g] = (0.5 * lambda * tr * tr +
                  mu * (e00 * e00 + e11 * e11 + e22 * e22 + 2.0 * (e01 * e01 + e02 * e02 + e12 * e12))) *
                 wg;
      J[g] = f00 * (f11 * f22 - f12 * f21) - f01 * (f10 * f22 - f12 * f20) + f02 * (f10 * f21 - f11 * f20);
    }
    double energy = 0.0, V = 0.0;  // J; current volume [m³]
    bool inverted = false;
    for (int g = 0; g < G; ++g) {
      energy += psi_w[g];
      V += J[g] * w[g];
      inverted = inverted || !(J[g] > 0.0);
    }
    double fe[kHex8Nodes][3];
    integrate_against_gradients(Pw, grad, fe);

    if (use_q && !inverted && V > 0.0) {
      // ∂V/∂x_a = ∫ cof F ∇0N_a dV0, V̇ = Σ_a v_a·∂V/∂x_a.
      alignas(64) double cw[9][G];
      for (int g = 0; g < G; ++g) {
        const double f00 = F[0][g], f01 = F[1][g], f02 = F[2][g], f10 = F[3][g], f11 = F[4][g], f12 = F[5][g],
                     f20 = F[6][g], f21 = F[7][g], f22 = F[8][g], wg = w[g];
        cw[0][g] = (f11 * f22 - f12 * f21) * wg;
        cw[1][g] = (f12 * f20 - f10 * f22) * wg;
        cw[2][g] = (f10 * f21 - f11 * f20) * wg;
        cw[3][g] = (f02 * f21 - f01 * f22) * wg;
        cw[4][g] = (f00 * f22 - f02 * f20) * wg;
        cw[5][g] = (f01 * f20 - f00 * f21) * wg;
        cw[6][g] = (f01 * f12 - f02 * f11) * wg;
        cw[7][g] = (f02 * f10 - f00 * f12) * wg;
        cw[8][g] = (f00 * f11 - f01 * f10) * wg;
      }
      double dV_dx[kHex8Nodes][3];
      integrate_against_gradients(cw, grad, dV_dx);
      double V_dot = 0.0;  // m³/s
      for (int a = 0; a < kHex8Nodes; ++a) {
        const auto n = static_cast<std::size_t>(nodes[a]);
        V_dot += opt.v.x[n] * dV_dx[a][0] + opt.v.y[n] * dV_dx[a][1] + opt.v.z[n] * dV_dx[a][2];
      }
      const double rate = V_dot / V;  // ε̇_vol [1/s]
      if (rate < 0.0) {
        const double L = std::cbrt(V);
        const double rho = mat.rho0_kg_m3 * ref.volume0(e) / V;
        const double q = rho * L * (bq.c2 * L * rate * rate - bq.c1 * c_d * rate);  // Pa, > 0
        for (int a = 0; a < kHex8Nodes; ++a)
          for (int i = 0; i < 3; ++i) fe[a][i] -= q * dV_dx[a][i];
        res.bulk_viscosity_power_W += -q * V_dot;
        res.max_damping_ratio = std::max(res.max_damping_ratio, bq.c1 + bq.c2 * L * (-rate) / c_d);
      }
    }

    for (int a = 0; a < kHex8Nodes; ++a) {
      const auto n = static_cast<std::size_t>(nodes[a]);
      f.x[n] += fe[a][0];
      f.y[n] += fe[a][1];
      f.z[n] += fe[a][2];
    }
    res.strain_energy_J += energy;
    if (want_sigma) {
      // σ = (1/V) ∫ τ dV0 with τ = P Fᵀ (Kirchhoff).
      double tau[9] = {};
      for (int g = 0; g < G; ++g)
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k)
            tau[3 * i + k] += Pw[3 * i][g] * F[3 * k][g] + Pw[3 * i + 1][g] * F[3 * k + 1][g] + Pw[3 * i + 2][g] * F[3 * k + 2][g];
      const bool ok = !inverted && V > 0.0;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const auto k = static_cast<std::size_t>(e);
      opt.cauchy.xx[k] = ok ? tau[0] / V : nan;
      opt.cauchy.yy[k] = ok ? tau[4] / V : nan;
      opt.cauchy.zz[k] = ok ? tau[8] / V : nan;
      opt.cauchy.xy[k] = ok ? tau[1] / V : nan;
      opt.cauchy.yz[k] = ok ? tau[5] / V : nan;
      opt.cauchy.zx[k] = ok ? tau[6] / V : nan;
    }
    if (inverted) {
      if (res.n_inverted == 0) res.first_inverted = e;
      ++res.n_inverted;
    }
  }
  return res;
}

using KernelFn = Hex8ForceResult (*)(const Hex8Reference&, std::span<const Index>, const StVenantKirchhoff&,
                                     ElementRange, ConstVec3Spans, Vec3Spans, const Hex8ForceOptions&);

Hex8ForceResult forces_baseline(const Hex8Reference& ref, std::span<const Index> conn, const StVenantKirchhoff& mat,
                                ElementRange range, ConstVec3Spans x, Vec3Spans f, const Hex8ForceOptions& opt) {
  return forces_kernel(ref, conn, mat, range, x, f, opt);
}

__attribute__((target("avx2"))) Hex8ForceResult forces_avx2(const Hex8Reference& ref, std::span<const Index> conn,
                                                            const StVenantKirchhoff& mat, ElementRange range,
                                                            ConstVec3Spans x, Vec3Spans f,
                                                            const Hex8ForceOptions& opt) {
  return forces_kernel(ref, conn, mat, range, x, f, opt);
}

// AVX-512F implies FMA: contraction is switched off for this function.
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
__attribute__((target("avx512f"))) Hex8ForceResult forces_avx512(const Hex8Reference& ref, std::span<const Index> conn,
                                                                 const StVenantKirchhoff& mat, ElementRange range,
                                                                 ConstVec3Spans x, Vec3Spans f,
                                                                 const Hex8ForceOptions& opt) {
  return forces_kernel(ref, conn, mat, range, x, f, opt);
}
#pragma GCC pop_options

}  // namespace

bool hex8_isa_available(Hex8Isa isa) {
  switch (isa) {
    case Hex8Isa::avx512: return __builtin_cpu_supports("avx512f");
    case Hex8Isa::avx2: return __builtin_cpu_supports("avx2");
    default: return true;
  }
}

Hex8Isa hex8_best_isa() {
  static const Hex8Isa best = hex8_isa_available(Hex8Isa::avx512) ? Hex8Isa::avx512
                              : hex8_isa_available(Hex8Isa::avx2) ? Hex8Isa::avx2
                                                                  : Hex8Isa::baseline;
  return best;
}

const char* hex8_isa_name(Hex8Isa isa) {
  switch (isa) {
    case Hex8Isa::avx512: return "AVX-512F";
    case Hex8Isa::avx2: return "AVX2";
    case Hex8Isa::baseline: return "baseline (SSE2)";
    default: return hex8_isa_name(hex8_best_isa());
  }
}

Hex8ForceResult internal_forces(const Hex8Reference& ref, std::span<const Index> conn,
                                const StVenantKirchhoff& mat, ElementRange range, ConstVec3Spans x,
                                Vec3Spans f, const Hex8ForceOptions& opt) {
  check_sizes(ref, conn, range, std::min(common_size(x), common_size(f)), "hex8 internal_forces");
  if (opt.bulk_viscosity.has_value())
    RB_CHECK(common_size(opt.v) >= static_cast<std::size_t>(ref.n_nodes_required()),
             "hex8 internal_forces: bulk viscosity needs nodal velocities for " << ref.n_nodes_required()
                                                                            << " nodes, got " << common_size(opt.v));
  if (!opt.cauchy.xx.empty()) {
    const Sym6Spans& c = opt.cauchy;
    const std::size_t n = std::min({c.xx.size(), c.yy.size(), c.zz.size(), c.xy.size(), c.yz.size(), c.zx.size()});
    RB_CHECK(n >= static_cast<std::size_t>(range.end),
             "hex8 internal_forces: Cauchy output has " << n << " entries, need " << range.end);
  }
  const Hex8Isa isa = opt.isa == Hex8Isa::automatic ? hex8_best_isa() : opt.isa;
  RB_CHECK(hex8_isa_available(isa), "hex8 internal_forces: this CPU has no " << hex8_isa_name(isa) << " instructions");
  const KernelFn fn = isa == Hex8Isa::avx512 ? forces_avx512 : isa == Hex8Isa::avx2 ? forces_avx2 : forces_baseline;
  return fn(ref, conn, mat, range, x, f, opt);
}

// ---- lumped mass ------------------------------------------------------------------------

void lumped_mass(const Hex8Reference& ref, std::span<const Index> conn, const StVenantKirchhoff& mat,
                 ElementRange range, std::span<double> mass) {
  check_sizes(ref, conn, range, mass.size(), "hex8 lumped_mass");
  const ParentTables& pt = parent();
  for (Index e = range.begin; e < range.end; ++e) {
    const Index* nodes = conn.data() + e * kHex8Nodes;
    for (int a = 0; a < kHex8Nodes; ++a) {
      double m = 0.0;
      for (int g = 0; g < kHex8Gauss; ++g) m += pt.N[g][a] * ref.w_detJ0(e, g);
      mass[static_cast<std::size_t>(nodes[a])] += mat.rho0_kg_m3 * m;
    }
  }
}

// ---- stiffness and stable step ----------------------------------------------------------

Eigen::Matrix<double, 24, 24> element_stiffness(const Hex8Reference& ref, const StVenantKirchhoff& mat, Index e) {
  RB_CHECK(e >= 0 && e < ref.n_elements(), "hex8 element_stiffness: element " << e << " outside [0, "
                                                                             << ref.n_elements() << ")");
  const double lambda = mat.lambda_Pa, mu = mat.mu_Pa;
  Eigen::Matrix<double, 24, 24> K = Eigen::Matrix<double, 24, 24>::Zero();
  for (int g = 0; g < kHex8Gauss; ++g) {
    const auto gx = ref.dN_dX(e, g), gy = ref.dN_dY(e, g), gz = ref.dN_dZ(e, g);
    const double w = ref.w_detJ0(e, g);
    for (int a = 0; a < kHex8Nodes; ++a) {
      const double da[3] = {gx[a], gy[a], gz[a]};
      for (int b = 0; b < kHex8Nodes; ++b) {
        const double db[3] = {gx[b], gy[b], gz[b]};
        const double dot = da[0] * db[0] + da[1] * db[1] + da[2] * db[2];
        // K_(ai)(bj) = ∫ λ ∂_i N_a ∂_j N_b + μ ∂_j N_a ∂_i N_b + μ δ_ij ∇N_a·∇N_b
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            K(3 * a + i, 3 * b + j) += w * (lambda * da[i] * db[j] + mu * da[j] * db[i] + (i == j ? mu * dot : 0.0));
      }
    }
  }
  return K;
}

void accumulate_gershgorin(const Hex8Reference& ref, std::span<const Index> conn, const StVenantKirchhoff& mat,
                           ElementRange range, std::span<double> g, GershgorinForm form) {
  check_sizes(ref, conn, range, g.size(), "hex8 accumulate_gershgorin");
  for (Index e = range.begin; e < range.end; ++e) {
    const Eigen::Matrix<double, 24, 24> K = element_stiffness(ref, mat, e);
    const Index* nodes = conn.data() + e * kHex8Nodes;
    for (int a = 0; a < kHex8Nodes; ++a) {
      double ga = 0.0;
      if (form == GershgorinForm::row_sum) {
        ga = K.middleRows<3>(3 * a).cwiseAbs().rowwise().sum().maxCoeff();
      } else {
        // λ_max of the symmetric diagonal block plus the spectral norms of the off-diagonal blocks.
        Eigen::SelfAdjointEigenSolver<Mat3> diag(K.block<3, 3>(3 * a, 3 * a), Eigen::EigenvaluesOnly);
        ga = diag.eigenvalues().maxCoeff();
        for (int b = 0; b < kHex8Nodes; ++b) {
          if (b == a) continue;
          const Mat3 Kab = K.block<3, 3>(3 * a, 3 * b);
          Eigen::SelfAdjointEigenSolver<Mat3> sq(Kab.transpose() * Kab, Eigen::EigenvaluesOnly);
          ga += std::sqrt(std::max(0.0, sq.eigenvalues().maxCoeff()));
        }
      }
      g[static_cast<std::size_t>(nodes[a])] += ga;
    }
  }
}

double stable_step_from_gershgorin(std::span<const double> mass, std::span<const double> g, Index* node_id) {
  RB_CHECK(mass.size() == g.size(), "stable_step_from_gershgorin: " << mass.size() << " masses but " << g.size()
                                                                     << " stiffness sums");
  double dt = std::numeric_limits<double>::infinity();
  Index who = -1;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!(g[i] > 0.0)) continue;
    const double dti = mass[i] > 0.0 ? 2.0 * std::sqrt(mass[i] / g[i]) : 0.0;
    if (dti < dt) {
      dt = dti;
      who = static_cast<Index>(i);
    }
  }
  if (node_id) *node_id = who;
  return dt;
}

// ---- point state ------------------------------------------------------------------------

Hex8PointState point_state(const Hex8Reference& ref, std::span<const Index> conn, const StVenantKirchhoff& mat,
                           ConstVec3Spans x, Index e, int g) {
  check_sizes(ref, conn, ElementRange{e, e + 1}, common_size(x), "hex8 point_state");
  RB_CHECK(g >= 0 && g < kHex8Gauss, "hex8 point_state: Gauss point " << g << " outside [0, 8)");
  double xr[kHex8Nodes][3];
  gather_relative(conn.data() + e * kHex8Nodes, x, xr);
  Hex8PointState s;
  s.F = deformation_gradient(xr, ref.dN_dX(e, g), ref.dN_dY(e, g), ref.dN_dZ(e, g));
  s.J = s.F.determinant();
  const Constitutive c = st_venant_kirchhoff(s.F, mat.lambda_Pa, mat.mu_Pa);
  s.E = c.E;
  s.S = c.S;
  s.psi_J_m3 = c.psi;
  s.sigma = s.F * c.S * s.F.transpose() / s.J;
  return s;
}

}  // namespace rb::lagrange
