// riverblock — 8-node hexahedron, total Lagrangian St Venant–Kirchhoff, full 2×2×2 Gauss.
//
// Kinematics (reference X, current x, trilinear shape functions N_a, a = 0..7):
//     F   = Σ_a x_a ⊗ ∇0N_a                 deformation gradient, J = det F
//     E   = ½ (Fᵀ F − I)                    Green–Lagrange strain
//     S   = λ tr(E) I + 2 μ E               second Piola–Kirchhoff stress [Pa]
//     P   = F S,  σ = F S Fᵀ / J            first Piola–Kirchhoff, Cauchy stress [Pa]
//     ψ   = λ/2 (tr E)² + μ E:E             strain energy per reference volume [J/m³]
//     f_a = ∫Ω0 P ∇0N_a dV0 ≈ Σ_g P_g ∇0N_a(ξ_g) w_g det J0_g     internal force [N]
//  λ = E ν / ((1+ν)(1−2ν)), μ = E / (2(1+ν)), c_d = √((λ+2μ)/ρ0).
//  E is computed from FᵀF, so a rigid rotation gives E = 0 exactly up to round-off (objective
//  for arbitrarily large rotations: blocks tumble). Full 2×2×2 integration has no spurious
//  zero-energy (hourglass) modes, so single-element blocks hit at a corner need no hourglass
//  control (DESIGN.md §2.2).
//
// Artificial bulk viscosity (optional; von Neumann–Richtmyer, linear + quadratic), per element:
//     V  = Σ_g J_g w_g det J0_g,   ∂V/∂x_a = Σ_g cof(F_g) ∇0N_a w_g det J0_g,   cof F = J F⁻ᵀ
//     V̇  = Σ_a v_a · ∂V/∂x_a,      ε̇_vol = V̇ / V,   L = V^(1/3),   ρ = ρ0 V0 / V
//     q  = ρ L (c2 L ε̇_vol² − c1 c_d ε̇_vol)   if ε̇_vol < 0 (compression), else 0
//  added to the stress as a pressure (σ → σ − q I), i.e. f_a += −q ∂V/∂x_a; it dissipates
//  exactly −q V̇ ≥ 0 [W]. Its damping ratio in the highest mode is ξ = c1 + c2 L |ε̇_vol| / c_d,
//  which lowers the stable step by the factor √(1+ξ²) − ξ (the driver applies it).
//
// Lumped mass (row sum of the consistent mass, exact with 2×2×2 Gauss for any trilinear hex):
//     m_a = Σ_b ∫Ω0 ρ0 N_a N_b dV0 = ∫Ω0 ρ0 N_a dV0
//
// Stable step (DESIGN.md §2.5). Central differences are stable for Δt ≤ 2/ω_max, and
// ω_max² = λ_max(M⁻¹K) is bounded per node by Gershgorin. Two forms are provided:
//   row_sum: g_a = Σ_e max_i Σ_(b,j) |K^e_(ai)(bj)|                (scalar, frame-dependent)
//   block:   g_a = Σ_e [ λ_max(K^e_aa) + Σ_(b≠a) ‖K^e_ab‖₂ ]        (3×3 blocks, rotation-invariant)
//   ω_max² ≤ max_a g_a / m_a,    Δt_stable = min_a 2 √(m_a / g_a)
// with K^e = ∫Ω0 Bᵀ C B dV0 the small-strain (reference-state) element stiffness. Contact,
// cohesive and coupling springs add their own g_a to the same per-node array. Geometric
// stiffness and the strain dependence of the St VK tangent are neglected (docs/hex8.md).
//
// Node order: 0-3 bottom face (ζ = −1) counter-clockwise seen from +z, 4-7 above 0-3.
//
// References: T. Belytschko, W. K. Liu, B. Moran, "Nonlinear Finite Elements for Continua and
// Structures", Wiley 2000 (ch. 4 total Lagrangian formulation; ch. 6 central difference and its
// stable step); D. P. Flanagan, T. Belytschko, "A uniform strain hexahedron and quadrilateral
// with orthogonal hourglass control", IJNME 17 (1981) 679–706 (hex shape-function algebra,
// volume gradient); J. von Neumann, R. D. Richtmyer, J. Appl. Phys. 21 (1950) 232; D. G. Feingold,
// R. S. Varga, Pacific J. Math. 12 (1962) 1241 (block Gershgorin theorem).
// Theory page with the same symbols: docs/hex8.md.
#pragma once

#include <Eigen/Dense>

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "core/types.hpp"

namespace rb::lagrange {

inline constexpr int kHex8Nodes = 8;  ///< nodes per element
inline constexpr int kHex8Gauss = 8;  ///< Gauss points per element (2×2×2)

/// Three components of a nodal field, one contiguous array each (struct of arrays).
struct ConstVec3Spans {
  std::span<const double> x, y, z;
};
struct Vec3Spans {
  std::span<double> x, y, z;
};
/// Symmetric tensor per element, Voigt order xx, yy, zz, xy, yz, zx (one array per component).
struct Sym6Spans {
  std::span<double> xx, yy, zz, xy, yz, zx;
};
/// Half-open element range [begin, end).
struct ElementRange {
  Index begin = 0, end = 0;
};

/// Linear isotropic St Venant–Kirchhoff material (Hooke's law between S and E).
struct StVenantKirchhoff {
  double lambda_Pa = 0.0;   ///< first Lamé parameter λ [Pa]
  double mu_Pa = 0.0;       ///< shear modulus μ [Pa]
  double rho0_kg_m3 = 0.0;  ///< reference density ρ0 [kg/m³]

  /// From Young's modulus E [Pa], Poisson's ratio ν [-] and density ρ0 [kg/m³].
  /// Throws rb::Error unless E > 0, −1 < ν < 0.5, ρ0 > 0.
  static StVenantKirchhoff from_young_poisson(double young_Pa, double nu, double rho0_kg_m3);
  /// Dilatational (P-wave) speed c_d = √((λ+2μ)/ρ0) [m/s].
  double dilatational_wave_speed_m_s() const;
};

/// Coefficients of the artificial bulk viscosity q (dimensionless).
struct BulkViscosity {
  double c1 = 0.06;  ///< linear coefficient
  double c2 = 1.2;   ///< quadratic coefficient
};

/// Reference-configuration data per element and Gauss point, built once from the reference
/// mesh: ∇0N_a (8×3) and w_g det J0_g, in struct-of-arrays layout. Immutable afterwards.
class Hex8Reference {
 public:
  Hex8Reference() = default;
  /// X: reference node positions [m]; connectivity: 8 node ids per element (node order above).
  /// Throws rb::Error, naming the element and Gauss point, if det J0 ≤ 0 anywhere, and on a
  /// node id outside [0, X.x.size()).
  Hex8Reference(ConstVec3Spans X, std::span<const Index> connectivity);

  Index n_elements() const { return n_elements_; }
  /// Smallest node-array length the kernels may be given (max node id + 1).
  Index n_nodes_required() const { return n_nodes_required_; }

  /// ∂N_a/∂X, ∂N_a/∂Y, ∂N_a/∂Z at Gauss point g of element e, a = 0..7 [1/m].
  std::span<const double, kHex8Nodes> dN_dX(Index e, int g) const { return grad(dN_dX_, e, g); }
  std::span<const double, kHex8Nodes> dN_dY(Index e, int g) const { return grad(dN_dY_, e, g); }
  std::span<const double, kHex8Nodes> dN_dZ(Index e, int g) const { return grad(dN_dZ_, e, g); }
  /// Gauss weight × det J0 at Gauss point g of element e [m³].
  double w_detJ0(Index e, int g) const { return w_detJ0_[static_cast<std::size_t>(e * kHex8Gauss + g)]; }
  /// Reference volume V0 of element e [m³] (exact for the trilinear element).
  double volume0(Index e) const { return volume0_[static_cast<std::size_t>(e)]; }

 private:
  static std::span<const double, kHex8Nodes> grad(const std::vector<double>& v, Index e, int g) {
    return std::span<const double, kHex8Nodes>(v.data() + (e * kHex8Gauss + g) * kHex8Nodes, kHex8Nodes);
  }
  Index n_elements_ = 0;
  Index n_nodes_required_ = 0;
  std::vector<double> dN_dX_, dN_dY_, dN_dZ_;  // [(e·8 + g)·8 + a]
  std::vector<double> grad_jag_;               // the same, Gauss point fastest: [((e·3 + j)·8 + a)·8 + g]

 public:
  /// The 192 gradients of element e, Gauss point fastest: ∂N_a/∂X_j (ξ_g) at [(j·8 + a)·8 + g]
  /// (the force kernel's layout: its loops over the 8 Gauss points vectorise).
  const double* gradients_jag(Index e) const { return grad_jag_.data() + static_cast<std::size_t>(e) * 192; }
  /// Gauss weight × det J0 of the 8 Gauss points of element e [m³].
  const double* w_detJ0_all(Index e) const { return w_detJ0_.data() + static_cast<std::size_t>(e) * kHex8Gauss; }

 private:
  std::vector<double> w_detJ0_;                // [e·8 + g]
  std::vector<double> volume0_;                // [e]
};

/// Instruction set of the internal-force kernel. The kernel is compiled three times (baseline
/// x86-64 SSE2, AVX2, AVX-512F) without FMA contraction and without reassociation, so every
/// variant performs the same IEEE operations in the same order: the results are bitwise the same
/// whichever runs (tested), only the vector width differs. `automatic` picks the widest the CPU
/// running the program supports (so a binary built on a login node runs on any compute node).
enum class Hex8Isa { automatic, baseline, avx2, avx512 };
/// Whether the CPU running the program has the instructions of `isa` (baseline and automatic: always).
bool hex8_isa_available(Hex8Isa isa);
/// The variant `automatic` resolves to on this CPU.
Hex8Isa hex8_best_isa();
/// "baseline (SSE2)", "AVX2" or "AVX-512F".
const char* hex8_isa_name(Hex8Isa isa);

/// Optional parts of the internal-force kernel.
struct Hex8ForceOptions {
  Hex8Isa isa = Hex8Isa::automatic;  ///< a variant the CPU lacks is an rb::Error
  std::optional<BulkViscosity> bulk_viscosity;  ///< on if set; needs `v`
  ConstVec3Spans v;   ///< nodal velocities [m/s] (only read with bulk viscosity)
  Sym6Spans cauchy;   ///< if non-empty: per-element elastic Cauchy stress [Pa], written at index e
};

/// What the kernel found over its element range. Kernels count failures; the caller reports.
struct Hex8ForceResult {
  double strain_energy_J = 0.0;            ///< Σ_e ∫Ω0 ψ dV0 [J]
  double bulk_viscosity_power_W = 0.0;     ///< Σ_e (−q V̇) ≥ 0 [W]
  double max_damping_ratio = 0.0;          ///< max_e ξ of the bulk viscosity [-]
  Index n_inverted = 0;                    ///< elements with det F ≤ 0 at some Gauss point
  Index first_inverted = -1;               ///< smallest such element id, −1 if none
  void merge(const Hex8ForceResult& other);  ///< combine results of two ranges
};

/// Internal forces of the elements in `range`, scatter-ADDED into f (f_int: the force the
/// elements exert on the nodes is −f; a = M⁻¹(f_ext − f_int)). x: current node positions [m].
/// No allocation, I/O or virtual call. Inverted elements still contribute their (finite) elastic
/// forces and energy; they get no bulk viscosity and a NaN Cauchy stress.
Hex8ForceResult internal_forces(const Hex8Reference& ref, std::span<const Index> connectivity,
                                const StVenantKirchhoff& material, ElementRange range,
                                ConstVec3Spans x, Vec3Spans f, const Hex8ForceOptions& options = {});

/// Lumped (row-sum) nodal masses of the elements in `range`, ADDED into mass [kg].
void lumped_mass(const Hex8Reference& ref, std::span<const Index> connectivity,
                 const StVenantKirchhoff& material, ElementRange range, std::span<double> mass);

/// Small-strain element stiffness K^e = ∫Ω0 Bᵀ C B dV0 [N/m], dof order 3a + i (i = x, y, z).
/// It is also the St VK tangent at any stress-free (rigidly moved) state, up to the rotation.
Eigen::Matrix<double, 24, 24> element_stiffness(const Hex8Reference& ref, const StVenantKirchhoff& material,
                                                Index e);

/// Per-node Gershgorin form (see header comment). `block` is the default: it is invariant
/// under the block's rotation, so it stays a valid bound when springs computed in the current
/// frame are added to the same array; `row_sum` is the plain scalar row sum.
enum class GershgorinForm { block, row_sum };

/// ADD the per-node Gershgorin stiffness g_a [N/m] of the elements in `range` into g.
/// Depends only on the reference state: compute it once and copy it before adding springs.
void accumulate_gershgorin(const Hex8Reference& ref, std::span<const Index> connectivity,
                           const StVenantKirchhoff& material, ElementRange range, std::span<double> g,
                           GershgorinForm form = GershgorinForm::block);

/// Δt bound min_a 2 √(m_a / g_a) [s] over nodes with g_a > 0, and (if node_id is non-null) the
/// node that set it. +∞ and node −1 if no node has stiffness; 0 if a stiff node has m_a ≤ 0.
/// Apply the safety factor (default 0.9) to the result.
double stable_step_from_gershgorin(std::span<const double> mass_kg, std::span<const double> g_N_m,
                                   Index* node_id = nullptr);

/// Full state at one Gauss point (not for the hot loop: output, checks and tests).
struct Hex8PointState {
  Eigen::Matrix3d F, E, S, sigma;  ///< deformation gradient, Green–Lagrange strain, S [Pa], σ [Pa]
  double J = 0.0;                  ///< det F
  double psi_J_m3 = 0.0;           ///< strain energy density per reference volume [J/m³]
};
Hex8PointState point_state(const Hex8Reference& ref, std::span<const Index> connectivity,
                           const StVenantKirchhoff& material, ConstVec3Spans x, Index e, int g);

}  // namespace rb::lagrange
