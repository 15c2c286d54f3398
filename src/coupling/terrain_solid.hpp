// riverblock — the fixed terrain as the Euler grid's static solid (DESIGN.md §2.4: static cut
// cells for the fixed terrain; theory: docs/euler.md "Static solid").
//
// The terrain is a triangle soup whose normals point to the free side (lagrange/terrain.hpp). A
// point is inside the solid when it lies behind the surface: the closest point q of the terrain to
// x is found (triangles binned in a hashed grid, coupling/broad_phase.hpp, searched in a growing
// box), and the side is the sign of n·(x − q) for the triangle, among those at the smallest
// distance, whose normal is most aligned with x − q (at an edge or vertex shared by several
// triangles this picks the face that x actually sees; for a point on the surface, "free").
// A box is Free or Solid when no triangle whose bounding box overlaps it has its plane crossing
// the box; then its centre decides. Otherwise it is Cut and the Euler grid samples it.
//
// The terrain should cover the footprint of the Euler grid: beyond the terrain's edge the nearest
// feature is a boundary edge and the side is that of its triangle's plane, extended.
#pragma once

#include <cstdint>
#include <vector>

#include "coupling/broad_phase.hpp"
#include "euler/static_solid.hpp"
#include "lagrange/terrain.hpp"

namespace rb::coupling {

class TerrainSolid final : public euler::StaticSolid {
 public:
  /// `bin_size_m`: side of the triangle bins (e.g. the Euler cell size; raised to the terrain's
  /// longest edge / 4 when that is larger). Throws rb::Error on an empty terrain.
  TerrainSolid(const lagrange::TerrainMesh& terrain, double bin_size_m);
  Box classify(const Vec3& lo, const Vec3& hi) const override;
  bool inside(const Vec3& x) const override;
  /// ½ within 1e-10 bin sizes of the surface (round-off of the sample coordinates), else 0 or 1.
  double occupancy(const Vec3& x) const override;
  /// Distance from x to the terrain [m] (the search inside() does).
  double distance(const Vec3& x) const;

 private:
  /// The closest distance and the side (+1 free, −1 solid) of x.
  double closest(const Vec3& x, int& side) const;

  lagrange::TerrainMesh mesh_;
  TriangleGrid grid_;
  std::vector<double> nx_, ny_, nz_;  // unit normals per triangle
  double bin_ = 1, reach_ = 1;        // m; reach_: the largest search half-width needed
  lagrange::BoundingBox bounds_;      // of the terrain (mesh_.bounds() is O(vertices))
  mutable std::vector<std::int32_t> cand_;
};

}  // namespace rb::coupling
