// riverblock — a fixed solid that the Euler water cannot enter (DESIGN.md §2.4: "fixed terrain:
// static cut cells, computed once").
//
// The Euler grid asks two geometric questions of it, once, at set-up (never in the time loop):
//   classify(lo, hi)  is the axis-aligned box [lo, hi] surely free of solid (Free), surely inside
//                     it (Solid), or possibly cut by its surface (Cut)?
//   inside(x)         is the point x inside the solid?
//   occupancy(x)      1 inside, 0 outside, ½ for a point on the surface (within round-off): the
//                     weight of a sample point. A plane through sample points (a 45° bed through
//                     the cell diagonals) would otherwise be counted on one side or the other by
//                     round-off, different from cell to cell.
// From them WaterGrid (euler/water_grid.hpp) samples, per cell, the open volume fraction
// θ = 1 − φs, and per face the aperture a (the open fraction of its area), with `euler.samples`
// points per axis, then the initial water in the open part only. The implementation for the
// triangulated terrain is coupling/terrain_solid.hpp; tests use analytic half-spaces.
#pragma once

#include "core/types.hpp"

namespace rb::euler {

class StaticSolid {
 public:
  enum class Box { Free, Solid, Cut };
  virtual ~StaticSolid() = default;
  /// What the box [lo, hi] [m] holds (Cut whenever in doubt: it is then sampled).
  virtual Box classify(const Vec3& lo, const Vec3& hi) const = 0;
  /// True if the point x [m] lies inside the solid.
  virtual bool inside(const Vec3& x) const = 0;
  /// 1 if x [m] is inside, 0 if outside, ½ if it lies on the surface to round-off.
  virtual double occupancy(const Vec3& x) const { return inside(x) ? 1.0 : 0.0; }
};

}  // namespace rb::euler
