// riverblock — Euler water: Lagrange-plus-remap kernels on a staggered (MAC) grid.
//
// Unknowns (DESIGN.md §2.1). Cell c (side h, volume V = h³): water mass m_c [kg], water volume
// W_c [m³] (α_c = W_c / V ∈ [0, 1]), water internal energy E_c [J]. Face f: the velocity component
// normal to it, u_f [m/s], stored at the cell above the face (the "lower face" of cell c); the
// upper boundary face of the grid sits in the first ghost cell. Face mass M_f = ½ (m_L + m_R).
// One step Δt (CloverLeaf's order: EOS, PdV predictor, accelerate, PdV, advect):
//  1. EOS and stress at t(n) + Δt/2, predicted with the velocities of t(n) (below, W and E
//     advanced half a step): ρ_c = m_c / W_c, p_c = p(ρ_c, E_c/m_c), artificial bulk viscosity
//       q_c = ρ_c (c2 h² (∇·u)² − c1 h a_c ∇·u)   for ∇·u < 0, else 0,
//     and the cell's stress pressure P_c = α_c (p_c + q_c) (void carries no stress).
//  2. Accelerate with that stress: M_f (u_f' − u_f) = Δt [ h² (P_L − P_R) + F_visc + M_f g_d ];
//     F_visc from τ = μ (∇u + ∇uᵀ) at t(n), normal stresses at cell centres, shear at edges;
//     ū_f = ½ (u_f + u_f'). (Without the predictor, stress of t(n) with the PdV of ū, the
//     acoustic mode grows by √(1 + λ²/2) per step at every Δt: unconditionally unstable.)
//  3. Lagrangian volume change ΔV_c = Δt h² Σ_d (ū_upper − ū_lower). Mixed-cell closure
//     "void first": compression closes the cell's void before it compresses its water;
//     expansion grows the water only down to the density ρ_min where p(ρ_min) = p_min, and
//     beyond that opens void (cavitation). Internal energy: E_c −= P_c ΔV_c, which makes the
//     Lagrange phase conserve kinetic + internal energy exactly (Σ_f h²(P_L − P_R) ū_f Δt =
//     Σ_c P_c ΔV_c).
//     Free-surface faces (a surface cell against an empty one) take the velocity of the surface
//     cell's opposite face (Harlow & Welch's zero-gradient free-surface condition): the surface
//     moves with the water behind it, instead of being driven by the pressure of the sliver of
//     water in the surface cell acting on half that sliver's mass.
//  4. Remap back to the fixed grid, dimensionally split, the sweep order alternating
//     (x y z, then z y x). In a sweep along d, the volume through face f is δV_f = h² ū_f Δt;
//     the water volume in it comes from a PLIC reconstruction of the donor cell (one plane with
//     the centred-columns normal, euler/plic.hpp; docs/euler.md) or, as an option, THINC/SW
//     (Xiao et al. 2005, 2011: α(X) = ½(1 + γ tanh(β (X − X0))) along the sweep),
//     clipped so that 0 ≤ α ≤ 1 after the sweep; the mass in it takes the donor's water density
//     (van Leer-limited in full-water regions: second order in smooth flow); the energy the donor's
//     specific energy. Face momentum M_f u_f is remapped with the mass fluxes averaged to the
//     face's control volume (consistent: the new face mass is exactly ½ (m_L' + m_R')),
//     upwind velocity with a van Leer limiter. Mass, momentum and energy fluxes are antisymmetric
//     across every face, so the remap conserves them to round-off; the kinetic energy it loses
//     is the "remap dissipation" of the energy ledger.
// References: D. J. Benson, CMAME 99 (1992); CloverLeaf (UK-MAC) documentation; F. Xiao, Y. Honma,
// T. Kono, "A simple algebraic interface capturing scheme using hyperbolic tangent function",
// IJNMF 48 (2005); J. E. Pilliod, E. G. Puckett, JCP 199 (2004) (centred columns); B. van Leer,
// JCP 23 (1977).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

#include "euler/eos.hpp"

namespace rb::euler {

/// A block of cells [lo, hi) of the ghosted local box (global cell indices): the unit of the
/// active-tile bookkeeping (euler/water_grid.hpp).
struct TileBox {
  std::array<long, 3> lo{}, hi{};
};

/// Index space of one rank's ghosted local arrays (global cell indices).
struct LocalBox {
  std::array<long, 3> gs{}, gm{};  ///< ghosted start, ghosted size per axis
  std::array<long, 3> os{}, oe{};  ///< owned cells [os, oe)
  std::array<long, 3> n{};         ///< global cells per axis
  std::size_t idx(long i, long j, long k) const {
    return std::size_t(((k - gs[2]) * gm[1] + (j - gs[1])) * gm[0] + (i - gs[0]));
  }
  long stride(int d) const { return d == 0 ? 1 : d == 1 ? gm[0] : gm[0] * gm[1]; }
  std::size_t size() const { return std::size_t(gm[0] * gm[1] * gm[2]); }
  /// Active tiles: when `tiled`, the kernels visit only the cells of these tiles (the rest of the
  /// box holds no water and every field there is zero); otherwise the whole box.
  bool tiled = false;
  const TileBox* tiles = nullptr;
  std::size_t n_tiles = 0;
  /// Every tile's active flag (tile_count tiles of tile_size cells, x fastest, from gs): whether a
  /// cell lies in an active tile.
  const unsigned char* tile_on = nullptr;
  std::array<long, 3> tile_size{1, 1, 1}, tile_count{};
  bool in_active_tile(long i, long j, long k) const {
    const long ti = (i - gs[0]) / tile_size[0], tj = (j - gs[1]) / tile_size[1], tk = (k - gs[2]) / tile_size[2];
    return tile_on[std::size_t((tk * tile_count[1] + tj) * tile_count[0] + ti)] != 0;
  }
};

/// Calls fn(j, k, i0, i1) for every row of cells of [lo, hi) that lies in the active tiles (the
/// whole range when the box is not tiled); rows of different tiles are disjoint.
template <class Fn>
inline void for_rows(const LocalBox& b, const std::array<long, 3>& lo, const std::array<long, 3>& hi, Fn&& fn) {
  if (!b.tiled) {
    if (lo[0] >= hi[0]) return;
    for (long k = lo[2]; k < hi[2]; ++k)
      for (long j = lo[1]; j < hi[1]; ++j) fn(j, k, lo[0], hi[0]);
    return;
  }
  for (std::size_t t = 0; t < b.n_tiles; ++t) {
    const TileBox& tb = b.tiles[t];
    const long i0 = std::max(lo[0], tb.lo[0]), i1 = std::min(hi[0], tb.hi[0]);
    if (i0 >= i1) continue;
    const long j0 = std::max(lo[1], tb.lo[1]), j1 = std::min(hi[1], tb.hi[1]);
    const long k0 = std::max(lo[2], tb.lo[2]), k1 = std::min(hi[2], tb.hi[2]);
    for (long k = k0; k < k1; ++k)
      for (long j = j0; j < j1; ++j) fn(j, k, i0, i1);
  }
}

enum class Face : int { Wall = 0, Open = 1 };

/// Interface reconstruction of the remap: PLIC (Youngs' normal, one plane per mixed cell) or
/// THINC/SW (a tanh profile along each sweep).
enum class Interface : int { Plic = 0, Thinc = 1 };
/// Normal estimate of the PLIC reconstruction.
enum class Normal : int { Youngs = 0, CentredColumns = 1 };

/// Pointers into the ghosted local arrays of one rank.
struct FieldPtrs {
  double *m, *W, *E, *P;  ///< cell: mass [kg], water volume [m³], internal energy [J], stress pressure [Pa]
  std::array<double*, 3> u;   ///< face velocity at t(n) → t(n+1) [m/s]
  std::array<double*, 3> ub;  ///< time-centred face velocity ½(u(n) + u(n+1)) [m/s]
  // Static solid (cut cells, euler/static_solid.hpp; all null when the grid has none): the open
  // volume fraction θ_c = 1 − φs of every cell of the ghosted box, and the effective aperture of
  // every face (stored like u), ã_f = min(a_f, θ_L, θ_R) with a_f the open fraction of its area.
  // The open volume of a cell is V_c = θ_c V; the water in it W ≤ V_c.
  const double* theta = nullptr;
  std::array<const double*, 3> ap{nullptr, nullptr, nullptr};
  /// Per cell: the fill W/(θV) of the open part and the submerged share of the rock (the part of
  /// φs below the water) in the initial state: the knot of the rock share r(fill) (remap.cpp).
  const double* fill0 = nullptr;
  const double* share0 = nullptr;
  /// Moving solids (coupling/fsi.hpp; null without them): the fraction of each cell's volume V
  /// that the blocks occupy, φ_c (sampled each step). Void there is solid, not air: a face against
  /// it is not a free surface (the coupling's force holds the water there). The solid is a further
  /// material of the cell (DESIGN.md §2.4, docs/coupling.md "Session 6"): the water's open volume is
  /// V_o = (θ − φ) V. The Lagrange phase closes only the air V_o − W ("void first") and caps the
  /// water at the open Lagrangian volume V_o + ΔV (the rest compresses the water); the remap gives a
  /// full open part's water at the full swept rate and limits the inflow into a cell to its room.
  const double* phi = nullptr;
};

struct SolverParams {
  double h = 0;                        ///< m
  std::array<double, 3> g{};           ///< m/s²
  double bulk_c1 = 0.06, bulk_c2 = 1.2;
  double rho_min = 0;                  ///< kg/m³, density at p = p_min: bulk water cavitates below it
  double rho_free = 0;                 ///< kg/m³, density at p = 0: water in a cell with void (a free
                                       ///< surface against air at 0 gauge) cannot hold tension
  std::array<Face, 6> faces{};         ///< x_min, x_max, y_min, y_max, z_min, z_max
  Interface interface = Interface::Plic;
  Normal normal = Normal::CentredColumns;
  double thinc_beta = 3.5;             ///< THINC steepness (Interface::Thinc only)
  double dims = 3;                     ///< D, the number of axes with more than one cell
  double mu = 0;                       ///< Pa s, dynamic viscosity (Newtonian)
  double alpha_eps = 1e-9;             ///< α below this: empty for the interface reconstruction
  double alpha_full = 1e-6;            ///< α ≥ 1 − alpha_full: a full cell (it carries the EOS stress)
  double M_film = 0;                   ///< kg; a face lighter than this after a sweep whose momentum update
                                       ///< overshoots the velocities it mixes by more than their span is
                                       ///< bounded by them (remap_sweep; 0: off)
  double M_min = 0;                    ///< kg; faces lighter than this feel no force (water films
                                       ///< of < 1e-6 of a cell, left by round-off, do not fly off)
  double open_min = 0.1;               ///< moving solids (FieldPtrs::phi): a cell whose open fraction
                                       ///< θ − φ is below this is not constrained to it in the Lagrange
                                       ///< phase (its water would make it stiff: ω ~ c/(h √(θ − φ)));
                                       ///< the remap still keeps water out of it beyond its room
};

/// What the EOS/stress kernel found (kernels count failures, the caller reports).
struct StressResult {
  std::size_t n_bad = 0;     ///< cells outside the EOS domain or with non-finite state
  std::size_t first_bad = 0; ///< local index of the first
  double dt_min = 1e300;     ///< stable-step bound over the owned cells [s]
  std::size_t dt_cell = 0;   ///< local index of the cell that set it
};

/// 1. p, c, q and P over the owned cells. Needs u with valid ghosts. dt_predict = 0: the
///    state of t(n); dt_predict = Δt: the predictor, the stress of the Lagrangian state at
///    t(n) + Δt/2 reached with the velocities of t(n) (CloverLeaf's PdV predictor), which makes
///    the acoustic coupling stable up to c Δt / h = 1 and second order in time.
///    p_out = c_out = null: only P (the predictor needs no p, c or stable step; the result then
///    counts the bad cells only).
StressResult eos_and_stress(const LocalBox& b, const FieldPtrs& f, const Eos& eos, const SolverParams& s,
                            double* p_out, double* c_out, double dt_predict = 0.0);
/// Newtonian viscosity: the force on every owned face from τ = μ (∇u + ∇uᵀ) of the velocities of
/// t(n), on the staggered grid (normal stresses at cell centres, shear stresses at cell edges),
/// weighted by the water fraction (μ α_c at a centre, μ min α of the four cells at an edge: no
/// stress in void). Written into visc[d] (one array per axis, local size) [N]; needs u with valid
/// ghosts (walls: free slip through the mirrored ghosts). Returns the power −Σ F·u [W] (≥ 0
/// in the mean; the ledger integrates it as viscous dissipation).
/// alpha_c: scratch of b.size().
double viscous_forces(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, std::array<double*, 3> visc,
                      double* alpha_c);
/// 2. Accelerate the owned faces (and the grid's upper boundary faces this rank owns); needs P
///    and m with valid ghosts. Adds the viscous forces if `visc` is given. Writes u (new) and ub.
///    With a static solid: the pressure force is ã h² (P_L − P_R) and the gravity force
///    ã M*_f g with M*_f = ½ Σ_(L,R) (m_c + σ_c (1 − θ_c) V ρ_c), the solid of the two cells counted
///    as water of their density (share σ = min(1, fill/0.05) of the fill W/(θV): none for a film).
///    It is M_f where nothing is cut and makes the discrete hydrostatic state of cut columns the
///    same as of uncut ones, to round-off (well balanced); the rest of the weight is carried by
///    the solid. The stress P_c = (W/V)(p + q) + σ (1 − θ) p counts the solid the same way.
///    A closed face (ã = 0) is a wall. (The remap moves mass through the face in proportion to
///    ã as well, so the potential energy follows the reduced weight: the support does no work.)
void accelerate(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, double dt,
                std::array<const double*, 3> visc = {nullptr, nullptr, nullptr});
/// 2b. Free-surface faces (after accelerate and a ghost exchange of u, ub): a face between a
///     mixed (surface) cell and an empty one takes the velocity of the surface cell's opposite
///     face (zero-gradient extrapolation, Harlow & Welch 1965); a face with no water on either
///     side is at rest. Returns the kinetic energy the condition gives the faces it sets,
///     Σ ½ M_f (u_new² − u_old²) [J] (over this rank's faces; a work term of the ledger).
double free_surface_faces(const LocalBox& b, const FieldPtrs& f, const SolverParams& s);
/// 3. Lagrangian volume change and PdV over the owned cells; needs ub with valid ghosts.
void lagrange_phase(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, double dt);
/// 4. One remap sweep along axis d. `remaining`: mask of the axes not yet swept in this step
///    (including d). Needs every field with 3 valid ghost layers; updates owned cells and faces.
///    Scratch arrays: size b.size() each (flux of mass, water volume, energy; old masses; pre-sweep
///    volumes; the pre-sweep α = W / pre_vol, ρ = m / W and e = E / m of every cell).
void remap_sweep(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, double dt, int d,
                 const std::array<bool, 3>& remaining, double* fm, double* fw, double* fe, double* m_old,
                 double* pre_vol, double* a_c, double* rho_c, double* e_c);

/// Fill the ghost cells outside the physical domain from the boundary conditions: walls mirror
/// the cell fields and the tangential velocities and reflect the normal one (the wall face itself
/// has u = 0); open faces see void (m = W = E = P = 0).
/// `fields`: which arrays to fill (bits kGhostM … kGhostUb0 << axis); default all of them.
inline constexpr unsigned kGhostM = 1, kGhostW = 2, kGhostE = 4, kGhostP = 8, kGhostU0 = 16, kGhostUb0 = 128;
inline constexpr unsigned kGhostAll = 1023;
void fill_physical_ghosts(const LocalBox& b, const FieldPtrs& f, const SolverParams& s, unsigned fields = kGhostAll);

/// THINC water volume fraction in the swept part [1 − ν, 1] of a donor cell (X along the flow,
/// the face at X = 1), as a fraction of the donor's volume. γ = +1 if α grows toward the face.
double thinc_swept_fraction(double alpha, double nu, double gamma, double beta);

}  // namespace rb::euler
