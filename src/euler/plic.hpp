// riverblock — piecewise-linear interface calculation (PLIC) in a rectangular cell.
//
// The water in a mixed cell is the part {x : m·x ≤ C} of the cell cut by one plane, its normal m
// pointing from the water to the void (m = −∇α, Youngs' estimate from the 3×3×3 neighbourhood:
// docs/euler.md). Two problems connect the plane constant C and the volume (Scardovelli &
// Zaleski 2000):
//   forward  V(m, C) in a box [0, c1]×[0, c2]×[0, c3] with m_i ≥ 0: in the unit cube with the
//            scaled normal m̂_i = m_i c_i / Σ m_j c_j and Ĉ = C / Σ m_j c_j, by inclusion–exclusion
//              V̂ = [Ĉ³ − Σ_i ⟨Ĉ − m̂_i⟩³ + Σ_{i<j} ⟨Ĉ − m̂_i − m̂_j⟩³ − ⟨Ĉ − 1⟩³] / (6 m̂1 m̂2 m̂3),
//            ⟨x⟩ = max(x, 0); components below 1e-7 are dropped (the 2-D and 1-D forms then
//            apply) and Ĉ > ½ uses V̂(Ĉ) = 1 − V̂(1 − Ĉ), which keeps round-off relative to
//            1e-16 / 1e-7 = 1e-9 at worst;
//   inverse  Ĉ(m̂, α) with V̂ = α, by Newton iteration safeguarded by bisection on [0, 1] (V̂ is
//            monotone and C¹; dV̂/dĈ is the area of the cut).
// A remap sweep along axis d asks for the water in the slab of width ν at the donor cell's
// downstream face (the volume swept through it), the cell scaled to the unit cube: slab_fraction.
// References: R. Scardovelli, S. Zaleski, "Analytical relations connecting linear interfaces and
// volume fractions in rectangular grids", JCP 164 (2000) 228–237; D. L. Youngs, "Time-dependent
// multi-material flow with large fluid distortion" (1982); W. J. Rider, D. B. Kothe, "Reconstructing
// volume tracking", JCP 141 (1998) 112–152.
#pragma once

#include <array>

namespace rb::euler {

/// Volume of {x ∈ [0, c0]×[0, c1]×[0, c2] : m·x ≤ C}, every m_i ≥ 0 (not all zero), c_i > 0.
double plic_box_volume(const std::array<double, 3>& m, double C, const std::array<double, 3>& c);
/// Plane constant C of {x ∈ [0,1]³ : m·x ≤ C} holding the volume alpha ∈ [0, 1], m_i ≥ 0.
double plic_unit_constant(const std::array<double, 3>& m, double alpha);
/// Water volume, as a fraction of the unit cell, in the slab 0 ≤ y_d ≤ ν (upper = false) or
/// 1 − ν ≤ y_d ≤ 1 (upper = true) of a unit cell whose water is {y : n·y ≤ C} with volume
/// fraction alpha; n any nonzero vector (pointing to the void). Mirror-image calls (n_d and
/// `upper` both flipped) return identical bits.
double plic_slab_fraction(const std::array<double, 3>& n, double alpha, int d, double nu, bool upper);

}  // namespace rb::euler
