#include "euler/remap.hpp"

#include "euler/plic.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <variant>

namespace rb::euler {

namespace {

inline double log_cosh(double x) {
  x = std::abs(x);
  return x + std::log1p(std::exp(-2.0 * x)) - 0.69314718055994530942;
}

// Van Leer's harmonic slope of the two one-sided differences (0 at an extremum).
inline double van_leer(double d1, double d2) { return d1 * d2 > 0 ? 2.0 * d1 * d2 / (d1 + d2) : 0.0; }
// The same value, the quotient formed unconditionally and selected (no branch on the sign).
inline double van_leer_select(double d1, double d2) {
  const double r = 2.0 * d1 * d2 / (d1 + d2);
  return d1 * d2 > 0 ? r : 0.0;
}

// Open volume fraction of cell c and effective aperture of face (d, c): 1 without a static solid.
inline double theta_of(const FieldPtrs& f, std::size_t c) { return f.theta ? f.theta[c] : 1.0; }

inline double ap_of(const FieldPtrs& f, int d, std::size_t c) {
  const double* a = f.ap[std::size_t(d)];
  return a ? a[c] : 1.0;
}

// The volume the water of cell c may take in the Lagrange phase: θ V, less the moving solids'
// φ V (they are a further material of the cell, remap.hpp) unless the open fraction θ − φ is below
// s.open_min (a sliver left unconstrained: its water would make the cell's faces too stiff).
inline double open_volume(const FieldPtrs& f, const SolverParams& s, std::size_t c, double V) {
  const double th = theta_of(f, c);
  if (!f.phi || !(f.phi[c] > 0)) return th * V;
  return th - f.phi[c] >= s.open_min ? (th - f.phi[c]) * V : th * V;
}

// The open volume the closure of one Lagrangian volume change dV works with: open_volume(), unless
// the change would leave less than s.open_min V of it (a cell beside a block whose faces close its
// open part within the step); then θ V, as for a sliver: the water closes the solid's share like
// void and is not capped. Without this the closure inverted such a cell (W < 0, or ρ < 0 in the
// predictor and P = NaN: a 58 g film in a cell 90 % block, 5 m above the river, stopped the river
// case at 8.14 s). The water it lets into the solid's share is leakage, measured (fsi_leak_m3),
// and the remap's room limit keeps further water out.
inline double step_open_volume(const FieldPtrs& f, const SolverParams& s, std::size_t c, double V, double dV) {
  const double Vo = open_volume(f, s, c, V), Vt = theta_of(f, c) * V;
  return Vo < Vt && Vo + dV < s.open_min * V ? Vt : Vo;
}

// The share of a cut cell's solid volume that counts as water in its stress weight and in the
// weight of its faces (remap.hpp, accelerate), as a function of the fill F = W / (θ V) of its open
// part. The share is there for hydrostatics: its weight is carried by the pressure it adds to the
// cell's stress, σ (1 − θ) p. A film (water over void, p ≈ 0) has no such pressure, so a share
// there is a weight nobody carries: gravity accelerates the film faster than g along the bed and
// its work is not the water's potential energy (measured: films on the river case's slopes at
// 31–45 m/s, the ledger error growing by 1.8e8 J/s; docs/euler.md, "Films on the terrain").
// Piecewise linear through (0, 0), (F0, σ0), (1, 1) for a cell that starts with a water line in
// it (F0, σ0: its initial fill and submerged rock fraction, so that the initial state is exact);
// for a cell that starts dry or full, zero up to kSolidShareFilm and linear to 1 at F = 1.
constexpr double kSolidShareFilm = 0.8;
inline double solid_share(double fill, double f0, double r0) {
  if (!(f0 > 0) || !(f0 < 1)) return std::clamp((fill - kSolidShareFilm) / (1.0 - kSolidShareFilm), 0.0, 1.0);
  if (fill <= f0) return r0 * fill / f0;
  return std::min(1.0, r0 + (1.0 - r0) * (fill - f0) / (1.0 - f0));
}

// The mass of the solid's share of cut cell q (V = h³) that counts in the weight of its faces: the
// solid counted as water of the cell's density (accelerate).
inline double solid_mass(const FieldPtrs& f, std::size_t q, double V) {
  if (!f.theta || !(f.W[q] > 0)) return 0.0;
  const double Vo = f.theta[q] * V;
  return (V - Vo) * solid_share(f.W[q] / Vo, f.fill0[q], f.share0[q]) * f.m[q] / f.W[q];
}

inline bool in_domain(const LocalBox& b, long i, long j, long k) {
  return i >= 0 && i < b.n[0] && j >= 0 && j < b.n[1] && k >= 0 && k < b.n[2];
}

// Mixed-cell closure: the change of the water volume W when the cell volume changes by dV.
inline double water_volume_change(double W, double m, double V, double dV, const SolverParams& s) {
  if (!(m > 0)) return 0.0;
  if (dV < 0) return std::min(0.0, dV + std::max(0.0, V - W));  // void closes first
  const double rho_min = V - W > s.alpha_full * V ? s.rho_free : s.rho_min;
  const double W_max = rho_min > 0 ? m / rho_min : INFINITY;
  return std::max(0.0, std::min(dV, W_max - W));   // water expands to p_min, then void opens
}

// Stable step of a cell of a grid with a static solid: the same Gershgorin bound as above, with
// the couplings written out. In the symmetric form of the acoustic system (variables √M_f u_f and
// √(V_s/K) p_c) cell c and face f couple by κ_cf = ã_f h² √(K / (V_s,c M_f)), where V_s = W / (α_w +
// α_s) is the volume over which the cell's stress weight spreads its water's stiffness (V_c for a
// full cut cell, V for a full uncut one; a cell with void has none: it closes its void first); ω_max² ≤ max_c Σ_f κ_cf · max_f Σ_c κ_cf (‖B‖² ≤ ‖B‖₁‖B‖∞).
// Without cuts it is 2 c √D / h again; a cut cell with small faces and little water beside it
// can be stiffer (measured: a still river bank at the uncut bound grew unstable, at half of it not).
// Δt = 1 / ((ω/2) √(1 + 2q/(ρc²)) + u_max/h) [s].
double cut_cell_step(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, std::size_t c, double K,
                     double q_factor, double umax) {
  const double h = s.h, A = h * h, V = h * A;
  const auto v_stiff = [&](std::size_t n) {
    const double Vo = open_volume(f, s, n, V), W = f.W[n];
    // A cell with void has no acoustic stiffness: compression closes its void first.
    if (!(W > 0) || !(Vo > 0) || W < (1.0 - s.alpha_full) * Vo) return 0.0;
    const double Vt = theta_of(f, n) * V;  // the static solid's share counts in the stress weight
    const double aw = W / V,
                 as = f.theta ? std::min(1.0 - aw, (V - Vt) * solid_share(W / Vt, f.fill0[n], f.share0[n]) / V) : 0.0;
    return W / (aw + as);
  };
  const double vc = v_stiff(c);
  if (!(vc > 0)) return INFINITY;
  double row = 0, face_max = 0;
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(b.stride(d));
    for (int side = 0; side < 2; ++side) {
      const std::size_t fc = side ? c + sd : c, n = side ? c + sd : c - sd;
      const double a = ap_of(f, d, fc);
      const double M = 0.5 * (f.m[c] + f.m[n]);
      if (a == 0 || !(M > s.M_min)) continue;
      const double kc = a * A * std::sqrt(K / (vc * M));
      const double vn = v_stiff(n);
      const double kn = vn > 0 ? a * A * std::sqrt(K / (vn * M)) : 0.0;
      row += kc;
      face_max = std::max(face_max, kc + kn);
    }
  }
  const double omega = std::sqrt(row * face_max);
  return omega > 0 ? 1.0 / (0.5 * omega * std::sqrt(q_factor) + umax / h) : INFINITY;
}

template <class M>
StressResult eos_and_stress_t(const LocalBox& b, const FieldPtrs& f, const M& eos, const SolverParams& s,
                              double* p_out, double* c_out, double dt_predict) {
  StressResult r;
  const double h = s.h, V = h * h * h;
  const double sqrt_dims = std::sqrt(s.dims);  // once, not per cell (s may alias the outputs)
  const long sy = b.stride(1), sz = b.stride(2);
  for_rows(b, {b.os[0], b.os[1], b.os[2]}, {b.oe[0], b.oe[1], b.oe[2]}, [&](long j, long k, long i0, long i1) {
    for (long i = i0; i < i1; ++i) {
        const std::size_t c = b.idx(i, j, k);
        const double W = f.W[c], m = f.m[c];
        // With moving solids, a round-off trace (m < 2 M_min, e.g. left in a block by the initial
        // exclusion) carries no stress: its faces may be lighter than M_min and take no force, so
        // its pressure would act on one face only and break the momentum balance (measured 1e-9 of
        // the block's momentum per step).
        if (!(W > 0) || !(m > 0) || (f.phi && m < 2.0 * s.M_min)) {
          if (!std::isfinite(W) || !std::isfinite(m)) {
            if (r.n_bad++ == 0) r.first_bad = c;
          }
          f.P[c] = 0;
          if (p_out) p_out[c] = 0, c_out[c] = 0;
          continue;
        }
        double div;  // ∇·u of the cell's open volume [1/s]
        double Vc = V;
        if (!f.theta)
          div = (f.u[0][c + 1] - f.u[0][c] + f.u[1][c + std::size_t(sy)] - f.u[1][c] + f.u[2][c + std::size_t(sz)] -
                 f.u[2][c]) /
                h;
        else {
          Vc = f.theta[c] * V;
          div = h * h *
                (ap_of(f, 0, c + 1) * f.u[0][c + 1] - ap_of(f, 0, c) * f.u[0][c] +
                 ap_of(f, 1, c + std::size_t(sy)) * f.u[1][c + std::size_t(sy)] - ap_of(f, 1, c) * f.u[1][c] +
                 ap_of(f, 2, c + std::size_t(sz)) * f.u[2][c + std::size_t(sz)] - ap_of(f, 2, c) * f.u[2][c]) /
                Vc;
        }
        // Predictor (dt_predict > 0): the state half a step ahead with the velocities of t(n).
        const double dVh = 0.5 * dt_predict * Vc * div;
        // The water's own volume: less the moving solids' (a further material), capped at the open
        // Lagrangian volume (the excess compresses the water).
        const double Vo = step_open_volume(f, s, c, V, dVh);
        double Wh = W + water_volume_change(W, m, Vo, dVh, s);
        if (Vo < Vc && Vo + dVh > 0) Wh = std::min(Wh, Vo + dVh);
        // Fullness of the open volume, and the stress weight α: the fraction of the cell that is
        // water or solid (a static solid counts as water here, as in the weight of accelerate(), so
        // that the cut cells of a still pool carry the same stress as their uncut neighbours).
        const double fill = std::min(1.0, Wh / (Vc + dVh));
        const double alpha = f.theta ? Wh / (V + dVh) : fill;
        const double alpha_s =
            f.theta ? std::min(1.0 - alpha, (V - Vc) * solid_share(fill, f.fill0[c], f.share0[c]) / (V + dVh)) : 0.0;
        const double rho = m / Wh, e = (f.E[c] - f.P[c] * dVh) / m;
        if (!eos.in_domain(rho, e)) {
          if (r.n_bad++ == 0) r.first_bad = c;
          f.P[c] = NAN;
          if (p_out) p_out[c] = NAN, c_out[c] = NAN;
          continue;
        }
        const EosPoint pt = eos.evaluate_unchecked(rho, e);
        const double a = std::sqrt(pt.c2);
        const double q = div < 0 ? rho * (s.bulk_c2 * h * h * div * div - s.bulk_c1 * h * a * div) : 0.0;
        // Volume-fraction weighted (the void carries no stress); water at a free surface (a cell with
        // void) holds no tension.
        const double fill_o = Vo < Vc ? std::min(1.0, Wh / (Vo + dVh)) : fill;  // of the open volume
        const double p_eff = fill_o < 1.0 - s.alpha_full ? std::max(pt.p, 0.0) : pt.p;
        f.P[c] = f.theta ? alpha * (p_eff + q) + alpha_s * p_eff : alpha * (p_eff + q);
        if (!p_out) continue;  // the predictor: only the stress
        p_out[c] = pt.p;
        c_out[c] = a;
        if (alpha > s.alpha_eps) {
          double umax = 0;
          for (int d = 0; d < 3; ++d)
            umax = std::max({umax, std::abs(f.u[d][c]), std::abs(f.u[d][c + std::size_t(b.stride(d))])});
          // Gershgorin bound of the staggered acoustic system: a face couples to its two cells and
          // each cell to its 2D faces, so ω_max ≤ 2 c √D / h and Δt ≤ h / (c √D) (D: axes with more
          // than one cell; 1/√3 of h/c in 3-D, as for Yee's scheme), plus the transport speed.
          double dt = h / (std::sqrt(s.dims * (pt.c2 + 2.0 * q / rho)) + umax);
          // Moving solids: a full cell beside a cut one has light faces (ω ~ c / (h √(θ − φ))).
          bool near_phi = false;
          if (f.phi)
            for (int d = 0; d < 3 && !near_phi; ++d) {
              const std::size_t sd = std::size_t(b.stride(d));
              near_phi = f.phi[c] > 0 || f.phi[c - sd] > 0 || f.phi[c + sd] > 0;
            }
          if (f.theta || near_phi)
            dt = std::min(dt, cut_cell_step(b, f, s, c, rho * pt.c2, 1.0 + 2.0 * q / (rho * pt.c2), umax));
          if (s.mu > 0) {
            // Explicit viscosity damps the highest acoustic mode (ω = 2 a √D / h) with the ratio
            // ζ = 2 √D ν / (h a): a damped explicit oscillator is stable to (2/ω)(√(1+ζ²) − ζ)
            // (Belytschko, Liu & Moran §6.2); and ν Δt / h² ≤ 1/(4D). Both negligible for water.
            const double nu = s.mu / rho, zeta = 2.0 * sqrt_dims * nu / (h * a);
            dt *= std::sqrt(1.0 + zeta * zeta) - zeta;
            dt = std::min(dt, h * h / (4.0 * s.dims * nu));
          }
          if (dt < r.dt_min) r.dt_min = dt, r.dt_cell = c;
        }
      }
  });
  return r;
}

}  // namespace

double thinc_swept_fraction(double alpha, double nu, double gamma, double beta) {
  // H(X) = ½ (1 + γ tanh(β (X − X0))) on X ∈ [0, 1] with ∫0^1 H = α fixes X0:
  //   cosh(β(1 − X0)) / cosh(β X0) = exp(2 β γ (α − ½))  ⇔  tanh(β X0) = (cosh β − R) / sinh β.
  const double R = std::exp(2.0 * beta * gamma * (alpha - 0.5));
  double t = (std::cosh(beta) - R) / std::sinh(beta);
  t = std::clamp(t, -1.0 + 1e-15, 1.0 - 1e-15);
  const double x0 = std::atanh(t) / beta;
  // ∫_{1−ν}^{1} H dX
  return 0.5 * nu + gamma / (2.0 * beta) * (log_cosh(beta * (1.0 - x0)) - log_cosh(beta * (1.0 - nu - x0)));
}

StressResult eos_and_stress(const LocalBox& b, const FieldPtrs& f, const Eos& eos, const SolverParams& s,
                            double* p_out, double* c_out, double dt_predict) {
  return std::visit([&](const auto& m) { return eos_and_stress_t(b, f, m, s, p_out, c_out, dt_predict); }, eos);
}

double viscous_forces(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, std::array<double*, 3> visc,
                      double* alpha_c) {
  const double h = s.h, A = h * h, V = h * h * h, mu = s.mu;
  // The water fraction of every cell once (each face reads up to 18 of them).
  for_rows(b, b.gs, {b.gs[0] + b.gm[0], b.gs[1] + b.gm[1], b.gs[2] + b.gm[2]}, [&](long j, long k, long i0, long i1) {
    const std::size_t r0 = b.idx(i0, j, k), r1 = r0 + std::size_t(i1 - i0);
    for (std::size_t c = r0; c < r1; ++c) alpha_c[c] = std::clamp(f.W[c] / V, 0.0, 1.0);
  });
  const auto alpha = [&](std::size_t c) { return alpha_c[c]; };
  double power = 0;
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(b.stride(d));
    const double* ud = f.u[std::size_t(d)];
    double* F = visc[std::size_t(d)];
    std::array<long, 3> hi = b.oe;
    if (b.oe[std::size_t(d)] == b.n[std::size_t(d)]) hi[std::size_t(d)] += 1;
    for_rows(b, {b.os[0], b.os[1], b.os[2]}, {hi[0], hi[1], hi[2]}, [&](long j, long k, long i0, long i1) {
      for (long i = i0; i < i1; ++i) {
          const std::size_t c = b.idx(i, j, k), L = c - sd;  // face between cells L and c along d
          const long id = d == 0 ? i : d == 1 ? j : k;
          if (id == 0 || id == b.n[std::size_t(d)] || !(0.5 * (f.m[L] + f.m[c]) > s.M_min)) {
            F[c] = 0.0;  // boundary faces keep their condition; accelerate leaves (nearly) empty faces alone
            continue;
          }
          // Normal stress τ_dd = 2 μ ∂u_d/∂x_d at the two cell centres.
          const double tau_R = 2.0 * mu * alpha(c) * (ud[c + sd] - ud[c]) / h;
          const double tau_L = 2.0 * mu * alpha(L) * (ud[c] - ud[L]) / h;
          double force = A * (tau_R - tau_L);
          // Shear stresses τ_de = μ (∂u_d/∂x_e + ∂u_e/∂x_d) at the edges above and below along e.
          for (int e = 0; e < 3; ++e) {
            if (e == d) continue;
            const std::size_t se = std::size_t(b.stride(e));
            const double* ue = f.u[std::size_t(e)];
            // Edge between this face and its neighbour at +e: cells L, c, L+se, c+se.
            const double a_up = std::min({alpha(L), alpha(c), alpha(L + se), alpha(c + se)});
            const double t_up = mu * a_up * ((ud[c + se] - ud[c]) / h + (ue[c + se] - ue[L + se]) / h);
            const double a_dn = std::min({alpha(L), alpha(c), alpha(L - se), alpha(c - se)});
            const double t_dn = mu * a_dn * ((ud[c] - ud[c - se]) / h + (ue[c] - ue[L]) / h);
            force += A * (t_up - t_dn);
          }
          F[c] = force;
          power -= force * ud[c];
        }
    });
  }
  return power;
}

void accelerate(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, double dt,
                std::array<const double*, 3> visc) {
  const double A = s.h * s.h;
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(b.stride(d));
    // Faces along d: lower faces of owned cells, plus the grid's upper boundary face if owned.
    std::array<long, 3> lo = b.os, hi = b.oe;
    if (b.oe[d] == b.n[d]) hi[d] = b.n[d] + 1;
    for_rows(b, {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, [&](long j, long k, long i0, long i1) {
      for (long i = i0; i < i1; ++i) {
          const long id = d == 0 ? i : d == 1 ? j : k;
          const std::size_t c = b.idx(i, j, k);
          const bool boundary = id == 0 || id == b.n[d];
          if (boundary && s.faces[std::size_t(2 * d + (id == 0 ? 0 : 1))] == Face::Wall) {
            f.u[d][c] = f.ub[d][c] = 0.0;
            continue;
          }
          const double M = 0.5 * (f.m[c - sd] + f.m[c]);
          if (!(M > s.M_min)) {
            f.ub[d][c] = f.u[d][c];  // no force on a (nearly) empty face: it keeps its momentum
            continue;
          }
          const double fv = visc[std::size_t(d)] ? visc[std::size_t(d)][c] : 0.0;
          if (!f.theta) {
            const double u_new = f.u[d][c] + dt * (A * (f.P[c - sd] - f.P[c]) + fv + M * s.g[std::size_t(d)]) / M;
            f.ub[d][c] = 0.5 * (f.u[d][c] + u_new);
            f.u[d][c] = u_new;
            continue;
          }
          const double a = f.ap[std::size_t(d)][c];
          if (a == 0) {
            f.u[d][c] = f.ub[d][c] = 0.0;  // closed by the solid: a wall
            continue;
          }
          // Weight: the solid in the two cells counts as water of their density (see the header).
          const std::size_t L = c - sd;
          const double V = s.h * A;
          const double Mg = a * 0.5 * ((f.m[L] + solid_mass(f, L, V)) + (f.m[c] + solid_mass(f, c, V)));
          const double u_new =
              f.u[d][c] + dt * (a * A * (f.P[c - sd] - f.P[c]) + fv + Mg * s.g[std::size_t(d)]) / M;
          f.ub[d][c] = 0.5 * (f.u[d][c] + u_new);
          f.u[d][c] = u_new;
        }
    });
  }
}

double free_surface_faces(const LocalBox& b, const FieldPtrs& f, const SolverParams& s) {
  double work = 0;
  const double V = s.h * s.h * s.h;
  // Empty: no water and (with moving solids) not mostly solid either — the void of a block is no air.
  const auto empty = [&](std::size_t c) {
    return !(f.W[c] > s.alpha_eps * V) && !(f.phi && f.phi[c] > 0.5 * theta_of(f, c));
  };
  const auto full = [&](std::size_t c) {
    return f.W[c] >= (1.0 - s.alpha_full) * V * std::max(0.0, theta_of(f, c) - (f.phi ? f.phi[c] : 0.0));
  };
  // Set face R's velocity u(n+1) from accelerate's u' to v = 0, for a face that moves no water (the
  // film clamp below). Its kinetic energy changes by −½ M u(n)²; of that, the pressure part of
  // accelerate's force will be booked as F_p ū Δt with the new ū = ½ (u(n) + v) by the Lagrange
  // phase (E −= P ΔV), and the gravity part nowhere (no mass moves), so the free-surface work is
  // M (v − u') ū, exact but for the gravity term ½ u(n) F_g Δt. Booked as ½ M (v² − u'²), the
  // clamp left F Δt (u' − v) / 2 per face unbooked (validation/block_into_water's ledger error at
  // 1.4 s: 1.19 % of the released energy, 1.02 % with this; 0.39 % before the clamp). The
  // Harlow–Welch extrapolation below moves water, whose potential energy the remap books with a
  // first-order splitting error; there ½ M (v² − u'²) is kept: with M (v − u') ū the open-grid
  // ledger test closes to 1.06 % instead of 0.79 %, block_into_water to 0.35 % instead of 1.02 %
  // (docs/euler.md, "Films on the terrain": an open question).
  const auto set_face = [&](int d, std::size_t R, double M, double v) {
    const double u1 = f.u[d][R], u0 = 2.0 * f.ub[d][R] - u1;  // accelerate left ū = ½ (u(n) + u')
    f.ub[d][R] = 0.5 * (u0 + v);
    f.u[d][R] = v;
    return M * (v - u1) * f.ub[d][R];
  };
  for (int d = 0; d < 3; ++d) {
    const std::size_t sd = std::size_t(b.stride(d));
    for_rows(b, {b.os[0], b.os[1], b.os[2]}, {b.oe[0] + (d == 0 && b.oe[0] == b.n[0] ? 1 : 0), b.oe[1] + (d == 1 && b.oe[1] == b.n[1] ? 1 : 0), b.oe[2] + (d == 2 && b.oe[2] == b.n[2] ? 1 : 0)}, [&](long j, long k, long i0, long i1) {
      for (long i = i0; i < i1; ++i) {
          const long id = d == 0 ? i : d == 1 ? j : k;
          if (id == 0 || id == b.n[std::size_t(d)]) continue;  // boundary faces keep their condition
          const std::size_t R = b.idx(i, j, k), L = R - sd;
          if (f.theta && f.ap[std::size_t(d)][R] == 0) continue;  // closed by the solid
          const bool eL = empty(L), eR = empty(R);
          if (eL && eR) {
            f.u[d][R] = f.ub[d][R] = 0.0;  // no water on either side
            continue;
          }
          if (eL == eR) continue;
          // Between a surface cell s and an empty cell: zero-gradient extrapolation of the velocity
          // from the face on the far side of s, if that face is wet (Harlow & Welch's free-surface
          // condition); an isolated surface cell (a droplet) keeps its ballistic motion.
          const std::size_t sc = eL ? R : L;
          if (full(sc)) continue;  // a full cell against void: its pressure drives the face (p = 0 beyond)
          const std::size_t far_face = eL ? R + sd : L;             // face of s away from the void
          const std::size_t far_cell = eL ? R + sd : L - sd;        // the cell beyond it
          const double M = 0.5 * (f.m[L] + f.m[R]);
          if (empty(far_cell)) {
            // A film on the terrain (a cut surface cell with nothing wet beyond it): its water lies
            // on the rock and cannot fall through it, so the face may carry it out into the void
            // (ballistic) but not drive the void into it. Left ballistic, gravity accelerated the
            // face above a film on a slope without limit while it moved no water (its donor is
            // empty): kinetic energy from no potential energy, 81 % of the water's at 30 s in the
            // river case (docs/euler.md, "Films on the terrain"). A film on a grid wall gets u = 0
            // from the wall's face below.
            const bool inward = eL ? f.u[d][R] > 0 : f.u[d][R] < 0;
            if (!inward || !(theta_of(f, sc) < 1)) continue;
            // Unsupported: the cell's pressure carries less than 90 % of the face's weight (½ of the
            // cell's water and rock share); a surface cell of a still pool carries all of it.
            const double weight = 0.5 * (f.m[sc] + solid_mass(f, sc, V)) * std::abs(s.g[std::size_t(d)]);
            if (s.h * s.h * f.P[sc] < 0.9 * weight) work += set_face(d, R, M, 0.0);
            continue;
          }
          f.ub[d][R] += 0.5 * (f.u[d][far_face] - f.u[d][R]);  // ub = ½ (u(n) + u(n+1))
          work += 0.5 * M * (f.u[d][far_face] * f.u[d][far_face] - f.u[d][R] * f.u[d][R]);
          f.u[d][R] = f.u[d][far_face];
        }
    });
  }
  return work;
}

void lagrange_phase(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, double dt) {
  const double A = s.h * s.h, V = s.h * s.h * s.h;
  const std::size_t sy = std::size_t(b.stride(1)), sz = std::size_t(b.stride(2));
  for_rows(b, {b.os[0], b.os[1], b.os[2]}, {b.oe[0], b.oe[1], b.oe[2]}, [&](long j, long k, long i0, long i1) {
    for (long i = i0; i < i1; ++i) {
        const std::size_t c = b.idx(i, j, k);
        const double dV =
            f.theta ? dt * A *
                          (ap_of(f, 0, c + 1) * f.ub[0][c + 1] - ap_of(f, 0, c) * f.ub[0][c] +
                           ap_of(f, 1, c + sy) * f.ub[1][c + sy] - ap_of(f, 1, c) * f.ub[1][c] +
                           ap_of(f, 2, c + sz) * f.ub[2][c + sz] - ap_of(f, 2, c) * f.ub[2][c])
                    : dt * A *
                          (f.ub[0][c + 1] - f.ub[0][c] + f.ub[1][c + sy] - f.ub[1][c] + f.ub[2][c + sz] - f.ub[2][c]);
        const double Vo = step_open_volume(f, s, c, V, dV), Wc_old = f.W[c];
        if (dV != 0) {
          f.E[c] -= f.P[c] * dV;  // work of the cell's (time-centred) stress on its faces: exact exchange
          f.W[c] += water_volume_change(f.W[c], f.m[c], Vo, dV, s);
        }
        // Moving solids: the water takes at most the open Lagrangian volume; the rest of it is
        // compressed (its density rises, and its pressure pushes it out of the solid's share).
        if (Vo < V * theta_of(f, c) && Vo + dV > 0 && f.W[c] > Vo + dV) f.W[c] = Vo + dV;
        // A stress-free trace (m < 2 M_min beside moving solids, eos_and_stress) has no pressure to
        // resist its faces: faces of a few milligrams take any velocity from the momentum remap
        // (measured: 639 m/s on a 1e-10 kg trace in a cell 88 % block, 17 m above the river), and
        // a compression beyond its open volume drove W < 0 and stopped the river case at 8.2 s.
        // Its volume is bookkeeping only: it keeps at least the volume of its mass at rest density.
        if (f.phi && f.m[c] < 2.0 * s.M_min && !(f.W[c] > 0) && f.m[c] > 0)
          f.W[c] = std::min(std::max(Wc_old, 0.0), f.m[c] / s.rho_free);
      }
  });
}

// The water volume swept through a face from a mixed donor cell (eps ≤ α_d ≤ 1 − eps): PLIC or
// THINC/SW in the donor. Out of line: the full and empty donors of the flux loop stay a short loop.
[[gnu::noinline]] static double mixed_swept_water(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, int d,
                                           std::size_t donor, bool pos, double pd, double ad, double nu, double adv,
                                           double au, double an) {
  const double V = s.h * s.h * s.h;
  double dW;
  if (s.interface == Interface::Plic) {
    // PLIC: the plane with Youngs' normal (−∇α from the 3×3×3 neighbourhood, weights 1-2-1
    // across the difference) holding the donor's α; the water in the swept slab.
    double g[3] = {0.0, 0.0, 0.0};
    const long st[3] = {b.stride(0), b.stride(1), b.stride(2)};
    // The water volume seen by the normal estimates: a static solid counts as water, so that
    // water lying on it is reconstructed against it, not against a void.
    const auto Wn = [&](std::size_t q) { return f.theta ? f.W[q] + (1.0 - f.theta[q]) * V : f.W[q]; };
    for (int e = 0; e < 3; ++e) {
      const int e1 = (e + 1) % 3, e2 = (e + 2) % 3;
      double acc = 0;
      // Differences along e, summed in mirror-symmetric pairs across e1 and e2 (a mirrored
      // state then gives exactly the mirrored normal).
      const auto diff = [&](long off) {
        return Wn(std::size_t(long(donor) + off + st[e])) - Wn(std::size_t(long(donor) + off - st[e]));
      };
      const auto row = [&](long o1) {
        return (diff(o1 - st[e2]) + diff(o1 + st[e2])) + 2.0 * diff(o1);
      };
      acc = (row(-st[e1]) + row(st[e1])) + 2.0 * row(0);
      g[e] = acc;
    }
    if (g[0] == 0 && g[1] == 0 && g[2] == 0) dW = ad * adv;
    else {
      std::array<double, 3> nrm{-g[0], -g[1], -g[2]};
      if (s.normal == Normal::CentredColumns) {
        // Centred columns (Pilliod & Puckett 2004; the CC half of Aulisa et al.'s mixed
        // scheme): along each axis z', the water heights H of the 3-cell columns around the
        // donor; the slopes of H by central differences give the other components, exact for
        // a plane that the columns capture; n_z' = −sign g_z'. Of the three, the one most
        // aligned with its own column (largest |n_z'| / |n|₁: its columns cross the interface
        // most steeply, so they capture it). Youngs' normal where no column applies.
        const auto l1 = [](const std::array<double, 3>& v) { return std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]); };
        double best = -1;
        std::array<double, 3> cc_best{};
        for (int z = 0; z < 3; ++z) {
          if (b.n[std::size_t(z)] < 3) continue;  // no column along a one-cell axis
          const long sz3 = st[z];
          const auto H = [&](long off) {
            const long c0 = long(donor) + off;
            return Wn(std::size_t(c0)) + (Wn(std::size_t(c0 - sz3)) + Wn(std::size_t(c0 + sz3)));
          };
          std::array<double, 3> cc{};
          for (int e = 0; e < 3; ++e)
            if (e != z) cc[std::size_t(e)] = -(H(st[e]) - H(-st[e])) / (2.0 * V);
          cc[std::size_t(z)] = g[z] > 0 ? -1.0 : g[z] < 0 ? 1.0 : 0.0;
          if (cc[std::size_t(z)] == 0) continue;
          const double align = 1.0 / l1(cc);
          if (align > best) best = align, cc_best = cc;
        }
        if (best > 0) nrm = cc_best;
      }
      dW = pd * plic_slab_fraction(nrm, ad, d, nu, pos);
    }
  } else if (an == au) dW = ad * adv;
  else {
    // THINC/SW (Xiao, Ii & Chen 2011): the steepness along the sweep scales with the interface
    // normal's component on it, n = ∇α / |∇α| (central differences in the donor), so an
    // interface oblique to the sweep is not squared off into a staircase.
    double g[3];
    for (int e = 0; e < 3; ++e) {
      const std::size_t se = std::size_t(b.stride(e));
      g[e] = (f.W[donor + se] - f.W[donor - se]) / V;
    }
    const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    const double beta = gn > 0 ? std::max(0.5, s.thinc_beta * std::abs(g[d]) / gn) : s.thinc_beta;
    dW = pd * thinc_swept_fraction(ad, nu, an > au ? 1.0 : -1.0, beta);
  }
  return dW;
}

void remap_sweep(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, double dt, int d,
                 const std::array<bool, 3>& remaining, double* fm, double* fw, double* fe, double* m_old,
                 double* pre, double* a_c, double* rho_c, double* e_c) {
  const double A = s.h * s.h, V = s.h * s.h * s.h;
  const long sd_l = b.stride(d);
  const std::size_t sd = std::size_t(sd_l);
  const double eps = s.alpha_eps;

  // Pre-sweep cell volumes (CloverLeaf's pre_vol): the fixed volume plus the Lagrangian change of
  // the axes not yet swept, over every cell whose upper faces are in the local arrays.
  // In the same pass, the per-cell values of the pre-sweep state that the faces read three times
  // (as donor, upstream and downstream cell): α = W / pre_vol, ρ = m / W and e = E / m (0 where
  // undefined) — the same quotients the flux loop formed per face (bitwise the same fluxes).
  for_rows(b, {b.gs[0], b.gs[1], b.gs[2]}, {b.gs[0] + b.gm[0] - 1, b.gs[1] + b.gm[1] - 1, b.gs[2] + b.gm[2] - 1}, [&](long j, long k, long i0, long i1) {
    for (long i = i0; i < i1; ++i) {
        const std::size_t c = b.idx(i, j, k);
        double v = V * theta_of(f, c);
        for (int e = 0; e < 3; ++e)
          if (remaining[std::size_t(e)]) {
            const std::size_t up_face = c + std::size_t(b.stride(e));
            v += f.theta ? dt * A * (ap_of(f, e, up_face) * f.ub[e][up_face] - ap_of(f, e, c) * f.ub[e][c])
                         : dt * A * (f.ub[e][up_face] - f.ub[e][c]);
          }
        pre[c] = v;
        const double W = f.W[c], m = f.m[c];
        a_c[c] = v > 0 ? W / v : 0.0;
        rho_c[c] = W > 0 ? m / W : 0.0;
        e_c[c] = m > 0 ? f.E[c] / m : 0.0;
      }
  });

  // Fluxes through the faces along d: face index [os_d − 1, oe_d], other axes [os − 1, oe).
  // Every flux read later lies in this range; outside the active tiles the fluxes are zero.
  std::array<long, 3> lo, hi;
  for (int e = 0; e < 3; ++e) lo[std::size_t(e)] = b.os[std::size_t(e)] - 1, hi[std::size_t(e)] = b.oe[std::size_t(e)];
  hi[std::size_t(d)] = b.oe[std::size_t(d)] + 1;
  // Moving solids: one face more on each side, for the outflow of the acceptors at the ends of the
  // range (their room, below); only where the donor is the cell inside.
  if (f.phi) lo[std::size_t(d)] -= 1, hi[std::size_t(d)] += 1;
  const auto du = std::size_t(d);
  const bool wall_lo = s.faces[2 * du] == Face::Wall, wall_hi = s.faces[2 * du + 1] == Face::Wall;
  for_rows(b, {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, [&](long j, long k, long i0, long i1) {
    const std::size_t r0 = b.idx(i0, j, k), len = std::size_t(i1 - i0);
    std::fill_n(fm + r0, len, 0.0);
    std::fill_n(fw + r0, len, 0.0);
    std::fill_n(fe + r0, len, 0.0);
    // The faces of this row that carry a flux: face index along d in [0, n_d] (without a wall
    // boundary face), the other axes in the domain. Along a row only i varies.
    long ia = std::max(i0, 0L), ib, id_row = 0;  // id_row: the row's face index along d (d ≠ 0)
    if (d == 0) {
      if (j < 0 || j >= b.n[1] || k < 0 || k >= b.n[2]) return;
      ib = std::min(i1, b.n[0] + 1);
      if (wall_lo && ia == 0) ia = 1;
      if (wall_hi && ib == b.n[0] + 1) ib = b.n[0];
    } else {
      const long id = d == 1 ? j : k, io = d == 1 ? k : j;
      if (id < 0 || id > b.n[du] || io < 0 || io >= b.n[d == 1 ? 2 : 1]) return;
      if ((id == 0 && wall_lo) || (id == b.n[du] && wall_hi)) return;
      ib = std::min(i1, b.n[0]);
      id_row = id;
    }
    const double* ub = f.ub[du];
    const double* apd = f.theta ? f.ap[du] : nullptr;
    for (long i = ia; i < ib; ++i) {
        const std::size_t R = b.idx(i, j, k), L = R - sd;
        const double dv = apd ? dt * A * apd[R] * ub[R] : dt * A * ub[R];
        if (dv == 0) continue;
        const bool pos = dv > 0;
        const long id = d == 0 ? i : id_row;
        if (f.phi && ((id == b.os[std::size_t(d)] - 2 && pos) || (id == b.oe[std::size_t(d)] + 1 && !pos))) continue;
        const std::size_t donor = pos ? L : R, down = pos ? R : L, up = pos ? L - sd : R + sd;
        const double Wd = f.W[donor], pd = pre[donor], adv = std::abs(dv);
        if (!(Wd > 0) || !(pd > 0)) continue;
        const double nu = std::min(1.0, adv / pd);
        const double ad = std::clamp(a_c[donor], 0.0, 1.0);  // W_d / pd
        const double au = a_c[up], an = a_c[down];
        double dW;
        if (ad < eps) dW = 0.0;
        else if (ad > 1.0 - eps) dW = adv;
        else dW = mixed_swept_water(b, f, s, d, donor, pos, pd, ad, nu, adv, au, an);
        // Moving solids: a donor whose open part (less the solid φ V) is full gives water at the full
        // swept rate (its solid is not an interface with air).
        if (f.phi && f.phi[donor] > 0) {
          const double po = pd - f.phi[donor] * V;  // the donor's open Lagrangian volume
          if (po > s.open_min * V && Wd >= (1.0 - eps) * po) {
            // Never more than the donor keeps after its outflow through its other face along d.
            const std::size_t of = pos ? L : R + sd;  // the donor's other face
            const double vo = dt * A * (f.theta ? f.ap[std::size_t(d)][of] : 1.0) * f.ub[d][of];
            const double out_o = pos ? std::max(0.0, -vo) : std::max(0.0, vo);
            dW = std::min(adv * std::min(1.0, Wd / po), std::max(0.0, Wd - out_o));
          }
        }
        dW = std::clamp(dW, std::max(0.0, adv - (pd - Wd)), std::min(adv, Wd));
        // Density and specific energy of the water carried: donor values, van Leer-limited where the
        // three cells along the flow are full of water (smooth flow, second order).
        const double md = f.m[donor];
        double rho = rho_c[donor], en = e_c[donor];
        if (ad > 1.0 - eps && au > 1.0 - eps && an > 1.0 - eps && f.W[up] > 0 && f.W[down] > 0) {
          const double ru = rho_c[up], rn = rho_c[down];
          rho += 0.5 * (1.0 - nu) * van_leer(rho - ru, rn - rho);
          const double eu = e_c[up], eN = e_c[down];
          en += 0.5 * (1.0 - nu) * van_leer(en - eu, eN - en);
        }
        const double dm = std::min(rho * dW, md);
        const double sign = pos ? 1.0 : -1.0;
        fw[R] = sign * dW;
        fm[R] = sign * dm;
        fe[R] = sign * dm * en;
      }
  });

  // Moving solids: the inflow into a cell is limited to its room after the sweep, the open volume
  // min(V_post, θ V) − φ V less its water, W − (its outflow through its other face along d); if both its
  // faces along d bring water, each gets the share of the room of its swept volume. The donor keeps
  // the rest (with its mass and energy): where that is more than the donor's own volume after the
  // sweep, its water is compressed into it (the cell update below) — the solid takes no water, the
  // water's pressure pushes back. The fluxes stay antisymmetric: mass, momentum and energy are
  // conserved. New water fluxes into m_old (free until the cell update), then applied with the
  // mass and energy of the water carried scaled alike.
  const double* apd = f.ap[std::size_t(d)];
  const auto vflux = [&](std::size_t q) { return dt * A * (apd ? apd[q] : 1.0) * f.ub[d][q]; };
  if (f.phi) {
    std::array<long, 3> lo2 = lo, hi2 = hi;
    lo2[std::size_t(d)] = b.os[std::size_t(d)] - 1, hi2[std::size_t(d)] = b.oe[std::size_t(d)] + 1;
    for (int pass = 0; pass < 2; ++pass)
      for_rows(b, {lo2[0], lo2[1], lo2[2]}, {hi2[0], hi2[1], hi2[2]}, [&](long j, long k, long i0, long i1) {
        for (long i = i0; i < i1; ++i) {
          const std::size_t R = b.idx(i, j, k), L = R - sd;
          if (pass == 1) {
            if (fw[R] != m_old[R]) {
              const double r = fw[R] != 0 ? m_old[R] / fw[R] : 0.0;
              fw[R] = m_old[R], fm[R] *= r, fe[R] *= r;
            }
            continue;
          }
          m_old[R] = fw[R];
          if (fw[R] == 0) continue;
          const bool pos = fw[R] > 0;
          const std::size_t Acc = pos ? R : L, o = pos ? R + sd : L;
          if (!(f.phi[Acc] > 0)) continue;
          const double post = pre[Acc] - (vflux(Acc + sd) - vflux(Acc));
          // (the fixed open volume at most: the Lagrangian volume of a cell inside a block grows with
          // faces that no water holds, and its growth is no room)
          // and none in a cell all but full of solid, θ − φ < 1e-3: the sampled φ of a block's interior
          // is 1 − 1e-6 where its elements deform, and the traces that room let in drained over faces
          // too light for their momentum, 2e-9 of the test's block momentum)
          const double cap = theta_of(f, Acc) - f.phi[Acc] < 1e-3
                                 ? 0.0
                                 : std::max(0.0, std::min(post, theta_of(f, Acc) * V) - f.phi[Acc] * V);
          const double in = std::abs(fw[R]), adv = std::abs(vflux(R)), vo = vflux(o);
          double room = cap - f.W[Acc];
          // The other face's direction from its swept volume (known on every rank), its water flux
          // only where Acc is its donor (computed on every rank that holds this face).
          if (pos ? vo < 0 : vo > 0) room *= adv / (adv + std::abs(vo));
          else room += std::max(0.0, pos ? fw[o] : -fw[o]);  // the water leaving Acc through it
          room = std::max(0.0, room);
          if (in <= room) continue;
          m_old[R] = (pos ? 1.0 : -1.0) * room;
        }
      });
  }

  // Cell update over [os − 1, oe) (one ghost layer below, for the face masses of the momentum remap).
  for_rows(b, {b.os[0] - 1, b.os[1] - 1, b.os[2] - 1}, {b.oe[0], b.oe[1], b.oe[2]}, [&](long j, long k, long i0, long i1) {
    const std::size_t r0 = b.idx(i0, j, k);
    std::copy_n(f.m + r0, std::size_t(i1 - i0), m_old + r0);  // the masses before the sweep (face masses)
    if (j < 0 || j >= b.n[1] || k < 0 || k >= b.n[2]) return;  // cells outside the domain keep their values
    const std::size_t c0 = b.idx(std::max(i0, 0L), j, k), c1 = b.idx(std::min(i1, b.n[0]), j, k);
    for (std::size_t c = c0; c < c1; ++c) {
        f.m[c] += fm[c] - fm[c + sd];
        f.W[c] += fw[c] - fw[c + sd];
        f.E[c] += fe[c] - fe[c + sd];
        if (f.phi) {  // the water a donor kept, compressed into its volume after the sweep
          const double post = pre[c] - (vflux(c + sd) - vflux(c));
          if (post > 0 && f.W[c] > post) f.W[c] = post;
        }
      }
  });

  // Face momentum, each component c, owned faces (the grid boundary faces keep their condition).
  // The three components row by row in one pass (the rows of fm, m_old and m are read once for
  // all three), into three free scratch arrays; copied back once every row is done.
  double* const u_new_of[3] = {fw, fe, a_c};  // no longer needed: fluxes of W and E, the pre-sweep α
  for_rows(b, {b.os[0], b.os[1], b.os[2]}, {b.oe[0], b.oe[1], b.oe[2]}, [&](long j, long k, long i0, long i1) {
    for (int cc = 0; cc < 3; ++cc) {
      const std::size_t sc = std::size_t(b.stride(cc));
      const double* u = f.u[cc];
      double* u_new = u_new_of[cc];
      long ia = i0;
      if (cc == 0 && i0 == 0) u_new[b.idx(0, j, k)] = u[b.idx(0, j, k)], ia = 1;  // the boundary face keeps its condition
      if ((cc == 1 && j == 0) || (cc == 2 && k == 0)) {
        std::copy_n(u + b.idx(i0, j, k), std::size_t(i1 - i0), u_new + b.idx(i0, j, k));
        continue;
      }
      // The control volume of face c: its boundaries along d lie at faces c − sd | c | c + sd (cc = d,
      // the mass fluxes averaged from the cells) or at the mass faces c − sc, c (+ sd) of its two cells.
      const std::size_t olo = cc == d ? sd : sc, ohi = cc == d ? 0 : sd - sc;  // (mod 2⁶⁴)
      const std::size_t c0 = b.idx(ia, j, k), c1 = b.idx(i1, j, k);
      for (std::size_t c = c0; c < c1; ++c) {
          const double F_lo = 0.5 * (fm[c - olo] + fm[c]);
          const double F_hi = 0.5 * (fm[c + ohi] + fm[c + sd]);
          const double M_new = 0.5 * (f.m[c - sc] + f.m[c]);
          if (M_new == 0 && F_lo == 0 && F_hi == 0) {
            u_new[c] = std::clamp(0.0, u[c], u[c]);  // a face in void: what the general case below gives
            continue;
          }
          // Upwind face velocity at each boundary, van Leer-limited: faces c − sd | c | c + sd along d.
          // Without branches on the sign of F (random in water at rest): both are evaluated, then
          // selected (every index lies within the ghost layers).
          auto boundary_u = [&](double F, std::size_t below, std::size_t above) {
            const bool up = F > 0;
            const std::size_t U = up ? below : above;
            const std::size_t UU = up ? below - sd : above + sd;
            const std::size_t D = up ? above : below;
            const double uU = u[U];
            return uU + 0.5 * van_leer_select(uU - u[UU], u[D] - uU);
          };
          const double uc = u[c], b_lo = boundary_u(F_lo, c - sd, c), b_hi = boundary_u(F_hi, c, c + sd);
          const double u_lo = F_lo != 0 ? b_lo : uc;
          const double u_hi = F_hi != 0 ? b_hi : uc;
          const double flux_lo = F_lo * u_lo, flux_hi = F_hi * u_hi;
          const double M_old = 0.5 * (m_old[c - sc] + m_old[c]);
          // (flux_lo − flux_hi) first: the update is then exactly mirror-symmetric in floating point.
          u_new[c] = M_new > 0 ? (M_old * uc + (flux_lo - flux_hi)) / M_new : 0.0;
          if (M_new < std::max(s.M_min, s.M_film)) {
            // A light face's update is bounded by the velocities it mixes, [vmin, vmax]:
            // * a (nearly) empty face (M_new < M_min): the quotient of two round-off-sized numbers
            //   is no velocity; always bounded (moves at most M_min |Δu| of momentum);
            // * a film face (M_new < M_film = 1e-3 ρ0 h³): its control volume can pass on more mass
            //   than it held within the sweep (its fluxes are the averages of its two cells'), and
            //   the update is then no convex combination — spray at the top of the river case's grid
            //   reached 6e4 m/s and set Δt = 3e-5 s. Only a gross overshoot, beyond the span of those
            //   velocities on either side, is bounded; the momentum this takes is at most M_film
            //   times the overshoot (mild overshoots, as in the conservation tests, are left alone:
            //   the remap stays exactly conservative there).
            const double vmin = std::min({uc, u_lo, u_hi}), vmax = std::max({uc, u_lo, u_hi}), span = vmax - vmin;
            if (M_new < s.M_min || u_new[c] < vmin - span || u_new[c] > vmax + span)
              u_new[c] = std::clamp(u_new[c], vmin, vmax);
          }
        }
    }
  });
  for_rows(b, {b.os[0], b.os[1], b.os[2]}, {b.oe[0], b.oe[1], b.oe[2]}, [&](long j, long k, long i0, long i1) {
    const std::size_t c0 = b.idx(i0, j, k), c1 = b.idx(i1, j, k);
    for (int cc = 0; cc < 3; ++cc) {
      const double* apc = f.ap[std::size_t(cc)];
      const double* u_new = u_new_of[cc];
      double* u = f.u[cc];
      if (!apc) std::copy(u_new + c0, u_new + c1, u + c0);
      else
        for (std::size_t c = c0; c < c1; ++c) u[c] = apc[c] == 0 ? 0.0 : u_new[c];  // a face closed by the solid stays at rest
    }
  });
}

void fill_physical_ghosts(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, unsigned fields) {
  double* cell_all[4] = {f.m, f.W, f.E, f.P};
  double* cell[4];
  int n_cell = 0;
  for (int q = 0; q < 4; ++q)
    if (fields & (1u << q)) cell[n_cell++] = cell_all[q];
  const auto has_u = [&](int cc) { return (fields & (kGhostU0 << cc)) != 0; };
  const auto has_ub = [&](int cc) { return (fields & (kGhostUb0 << cc)) != 0; };
  for (int d = 0; d < 3; ++d) {
    const auto du = std::size_t(d);
    const long nd = b.n[du], sd = b.stride(d);
    const long g_lo = b.gs[du], g_hi = b.gs[du] + b.gm[du];
    for (int side = 0; side < 2; ++side) {
      if (side == 0 && b.os[du] != 0) continue;
      if (side == 1 && b.oe[du] != nd) continue;
      const bool wall = s.faces[std::size_t(2 * d + side)] == Face::Wall;
      // The ghost layers along d on this side, over the whole box across.
      std::array<long, 3> lo = b.gs, hi{b.gs[0] + b.gm[0], b.gs[1] + b.gm[1], b.gs[2] + b.gm[2]};
      lo[du] = side == 0 ? g_lo : nd;
      hi[du] = side == 0 ? 0 : g_hi;
      // A run of `len` ghost cells along x with the same index gi along d (any run when d = y or z,
      // single cells when d = x): the cell fields and tangential velocities from the cells mirrored
      // across the face, the normal velocity (stored at a cell's lower face) reflected from the
      // mirrored face, the boundary face itself 0 at a wall; open faces see void. Array by array.
      const auto fill_run = [&](std::size_t gc, std::size_t len, long gi) {
        const long mirror = side == 0 ? -1 - gi : 2 * nd - 1 - gi;
        const bool copy = wall && mirror >= g_lo && mirror < g_hi;
        const long off = (mirror - gi) * sd;
        const auto run = [&](double* a, long o, double sign, bool from) {
          if (from)
            for (std::size_t t = 0; t < len; ++t) a[gc + t] = sign * a[std::size_t(long(gc + t) + o)];
          else
            std::fill_n(a + gc, len, 0.0);
        };
        for (int q = 0; q < n_cell; ++q) run(cell[q], off, 1.0, copy);
        for (int cc = 0; cc < 3; ++cc) {
          if (cc == d) continue;
          if (has_u(cc)) run(f.u[cc], off, 1.0, copy);
          if (has_ub(cc)) run(f.ub[cc], off, 1.0, copy);
        }
        if (side == 1 && gi == nd) {
          if (wall && has_u(d)) std::fill_n(f.u[d] + gc, len, 0.0);
          if (wall && has_ub(d)) std::fill_n(f.ub[d] + gc, len, 0.0);
          return;
        }
        const long fmirror = side == 0 ? -gi : 2 * nd - gi;
        const bool fcopy = wall && fmirror >= g_lo && fmirror < g_hi;
        if (has_u(d)) run(f.u[d], (fmirror - gi) * sd, -1.0, fcopy);
        if (has_ub(d)) run(f.ub[d], (fmirror - gi) * sd, -1.0, fcopy);
      };
      const auto ghost_rows = [&](long j, long k, long i0, long i1) {
        if (d == 0)
          for (long i = i0; i < i1; ++i) fill_run(b.idx(i, j, k), 1, i);
        else
          fill_run(b.idx(i0, j, k), std::size_t(i1 - i0), d == 1 ? j : k);
      };
      for_rows(b, lo, hi, ghost_rows);
      if (b.tiled) {
        // Ghost cells of inactive tiles whose mirror image (within 4 cells of the face) lies in an
        // active tile: visit the mirror band of the active tiles and fill its mirror images (those
        // in active tiles were filled above: filling them again would write the same values).
        std::array<long, 3> mlo = lo, mhi = hi;
        mlo[du] = side == 0 ? 0 : std::max(nd - 4, 0L);
        mhi[du] = side == 0 ? std::min(4L, nd) : nd;
        for_rows(b, mlo, mhi, [&](long j, long k, long i0, long i1) {
          if (d == 0) {
            for (long i = i0; i < i1; ++i) {
              const long gi = side == 0 ? -1 - i : 2 * nd - 1 - i;
              if (gi < lo[du] || gi >= hi[du] || b.in_active_tile(gi, j, k)) continue;
              fill_run(b.idx(gi, j, k), 1, gi);
            }
            return;
          }
          // Along y or z: the ghost row lies in one tile (the row [i0, i1) does).
          std::array<long, 3> g{i0, j, k};
          const long gi = side == 0 ? -1 - g[du] : 2 * nd - 1 - g[du];
          if (gi < lo[du] || gi >= hi[du]) return;
          g[du] = gi;
          if (b.in_active_tile(g[0], g[1], g[2])) return;
          fill_run(b.idx(g[0], g[1], g[2]), std::size_t(i1 - i0), gi);
        });
      }
      if (side == 0 && wall && (has_u(d) || has_ub(d))) {
        // The lower boundary face itself (stored at cell 0): no normal flow.
        std::array<long, 3> flo = lo, fhi = hi;
        flo[du] = 0, fhi[du] = 1;
        for_rows(b, flo, fhi, [&](long j, long k, long i0, long i1) {
          for (long i = i0; i < i1; ++i) {
            const std::size_t gc = b.idx(i, j, k);
            if (has_u(d)) f.u[d][gc] = 0.0;
            if (has_ub(d)) f.ub[d][gc] = 0.0;
          }
        });
      }
    }
  }
}

}  // namespace rb::euler
