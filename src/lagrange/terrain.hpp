// riverblock — fixed terrain as triangulated surfaces (DESIGN.md §2.2, §3.2, §3.4; docs/terrain.md).
//
// The terrain (mountain slopes, river bed, chute, tank walls when rigid) does not move and has no
// elements: it is a triangle soup with shared points, stored as structure of arrays — point
// coordinates x, y, z [m], 3 point ids per triangle and a surface id per triangle. Every triangle
// is counter-clockwise seen from the free side (the side the solids and the water are on), so its
// right-hand normal n = (b − a) × (c − a) / |…| points into the free space; contact (penalty, the
// block nodes against the terrain triangles) and the Euler cut cells read the side from n.
//
// Built-in generators (each validates its parameters and throws rb::InputError naming the key):
//   plane   a rectangle 2 a × 2 b about a point, normal n (the free side)
//   chute   the laboratory rockfall (§3.4): a slope of angle θ and length L (along the slope) of
//           width w0, then a horizontal run-out of length Lr widening linearly from w0 to w1
//   valley  the river case (§3.2): source slope θs, flat bed of width b, opposite slope θo,
//           river length Lriv, slope heights Hs, Ho above the bed (b = 0: a V valley)
//   tank    the inside of an open-top box [lo, hi]: floor and four walls, normals inward
// Each planar part is a bilinear patch split into nu × nv quads of two triangles; the counts are
// raised until no triangle edge is longer than max_edge (0: one quad per part). Parts that meet
// share their points (the mesh is welded), so interior edges are shared by exactly two triangles.
//
// File readers: ESRI ASCII grid (here, pure C++; two triangles per square of four cell centres);
// STL (ASCII or binary) and OBJ in io/terrain_files.hpp (VTK readers, after the pre-checks here).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/field_sink.hpp"
#include "core/types.hpp"

namespace rb::lagrange {

struct BoundingBox {
  Vec3 lo{}, hi{};  ///< m
};

struct TerrainMesh {
  std::vector<double> x, y, z;            ///< m, point coordinates
  std::vector<std::int64_t> tri;          ///< 3 point ids per triangle, CCW seen from the free side
  std::vector<std::int32_t> surface_id;   ///< per triangle (generator part or file index)

  std::size_t points() const { return x.size(); }
  std::size_t triangles() const { return surface_id.size(); }

  /// Append another mesh (its point ids shifted; its surface ids plus `surface_id_offset`).
  void append(const TerrainMesh& other, std::int32_t surface_id_offset = 0);
  /// Unit normal of triangle t (pointing to the free side); {0,0,0} for a degenerate triangle.
  Vec3 normal(std::size_t t) const;
  /// Area of triangle t [m²].
  double area(std::size_t t) const;
  /// Sum of the triangle areas [m²].
  double total_area() const;
  /// Longest triangle edge [m].
  double max_edge() const;
  /// Axis-aligned box of the points [m]; throws rb::Error when empty.
  BoundingBox bounds() const;
  /// x ← scale · x + translation, for every point.
  void transform(double scale, const Vec3& translation);
  /// Reverse every triangle (swap the free side).
  void flip();
  /// Merge points with identical coordinates (bitwise), renumbering the triangles.
  void weld();
};

// ---- generators ---------------------------------------------------------------------------
// `key` prefixes the parameter names in error messages, e.g. "terrain[0]" → "terrain[0].angle_deg".
// `file` is the case file named in the errors.

struct PlaneParams {
  Vec3 point{0, 0, 0};               ///< m, centre of the rectangle
  Vec3 normal{0, 0, 1};              ///< free side; need not be unit
  std::array<double, 2> half_size{50, 50};  ///< m, half extents along u and v (see docs/terrain.md)
  double max_edge = 0;               ///< m, 0: two triangles
};

/// Laboratory rockfall chute. The slope break is at `origin`; the slope rises towards −x
/// (top edge at x = −L cos θ, z = L sin θ), the run-out is horizontal for 0 ≤ x ≤ Lr; both are
/// centred on y = origin.y. Optional ground: the run-out's level continued by `ground_margin`
/// beyond the run-out's two sides and its end, welded to it (the ground the run-out area lies on,
/// so that cubes that leave the area keep running on it instead of falling out of the model).
/// Optional hillside (needs the ground): the slope's plane continued beside the slope's two sides
/// out to the ground's half width, welded to the slope and to the ground (the hill the slope's
/// slabs lie on, so that cubes that leave the slope sideways stay in the model).
/// Surface ids: 0 slope, 1 run-out, 2 ground, 3 hillside.
struct ChuteParams {
  double angle_deg = 35;         ///< slope angle θ to the horizontal, (0, 90)
  double slope_length = 4;       ///< m, L along the slope
  double runout_length = 10;     ///< m, Lr; 0: no run-out
  double width_slope = 2;        ///< m, w0 (the slope, and the run-out at the break)
  double width_runout_end = 6;   ///< m, w1 at x = Lr
  double ground_margin = 0;      ///< m, ground beyond the run-out's sides and end, ≥ 0 (0: none; needs Lr > 0)
  bool hillside = false;         ///< the slope's plane beside the slope out to max(w0, w1)/2 + g (needs g > 0)
  Vec3 origin{0, 0, 0};          ///< m, centre of the slope break
  double max_edge = 0;           ///< m
};

/// River valley (cross-section in x–z, river along +y from origin.y to origin.y + Lriv). The bed
/// is z = origin.z for origin.x ≤ x ≤ origin.x + b; the source slope rises towards −x at θs to
/// height Hs above the bed, the opposite slope towards +x at θo to Ho. Optional horizontal
/// plateaus continue the terrain beyond the two crests (the valley's shoulders), so that blocks
/// that overtop the opposite crest run out on ground instead of leaving the model. Surface ids:
/// 0 source slope, 1 bed (absent when b = 0), 2 opposite slope, 3 opposite plateau, 4 source
/// plateau (each absent when its length is 0).
struct ValleyParams {
  double source_angle_deg = 45;    ///< θs, (0, 90)
  double opposite_angle_deg = 30;  ///< θo, (0, 90)
  double bed_width = 2.68;         ///< m, b ≥ 0 (§3.2: 30 − 10/tan 45° − 10/tan 30°)
  double river_length = 150;       ///< m, Lriv
  double source_height = 150;      ///< m, Hs above the bed
  double opposite_height = 110;    ///< m, Ho above the bed
  double opposite_plateau_length = 0;  ///< m, horizontal extent (+x) of the plateau at z = Ho beyond the opposite crest, ≥ 0
  double source_plateau_length = 0;    ///< m, horizontal extent (−x) of the plateau at z = Hs beyond the source crest, ≥ 0
  Vec3 origin{0, 0, 0};            ///< m, foot of the source slope at the upstream end
  double max_edge = 0;             ///< m
};

/// Inside of an open-top box: floor z = lo.z and walls x = lo.x, x = hi.x, y = lo.y, y = hi.y up
/// to z = hi.z, normals inward. Surface ids: 0 floor, 1 x−, 2 x+, 3 y−, 4 y+.
struct TankParams {
  Vec3 lo{0, 0, 0}, hi{1, 1, 1};  ///< m
  double max_edge = 0;            ///< m
};

TerrainMesh make_plane(const PlaneParams& p, const std::string& file = "", const std::string& key = "terrain");
TerrainMesh make_chute(const ChuteParams& p, const std::string& file = "", const std::string& key = "terrain");
TerrainMesh make_valley(const ValleyParams& p, const std::string& file = "", const std::string& key = "terrain");
TerrainMesh make_tank(const TankParams& p, const std::string& file = "", const std::string& key = "terrain");

/// Upper bound on the triangles a generator or reader may produce (memory guard).
inline constexpr std::size_t max_terrain_triangles = 50'000'000;

// ---- files (pure C++ part) ----------------------------------------------------------------
// Every reader error is rb::InputError(path, line or 0, key, "<one-line reason>").

/// ESRI ASCII grid: header ncols, nrows, xllcorner|xllcenter, yllcorner|yllcenter, cellsize,
/// optional NODATA_value (keys case-insensitive, any order), then nrows × ncols elevations [m],
/// the first row the northernmost (largest y). Points are the cell centres; each square of four
/// valid centres gives two triangles (normals up); a square touching a NODATA cell gives none.
TerrainMesh read_esri_ascii(const std::string& path, const std::string& key = "terrain.file");

enum class StlFormat { Ascii, Binary };
/// Decide the format of an STL file and check the binary size rule 84 + 50 n (n from the header).
/// Binary when the size matches; ASCII when it begins with "solid" and has "facet" (or
/// "endsolid") in its first kilobyte; otherwise an InputError saying why.
StlFormat check_stl_file(const std::string& path, const std::string& key = "terrain.file");
/// Pre-check of an OBJ file before VTK's reader sees it: every index of a face ("f v/vt/vn …",
/// positive or relative) refers to a vertex, texture coordinate and normal the file defines, and
/// no NUL byte. (VTK 9.1's vtkOBJReader dereferences a null pointer on a face whose normal or
/// texture index has no "vn"/"vt" line.) Throws rb::InputError naming the line.
void check_obj_file(const std::string& path, const std::string& key);

/// The checks every file terrain passes after reading: at least one triangle, finite
/// coordinates, point ids in range, no zero-area triangle. Throws InputError(path, 0, key, …).
void validate_terrain(const TerrainMesh& m, const std::string& path, const std::string& key = "terrain.file");

// ---- output -------------------------------------------------------------------------------
/// Hand the terrain to a field writer as a triangle mesh with cell data surface_id and normal.
void write_terrain(FieldSink& sink, const TerrainMesh& m, const std::string& name = "terrain");

}  // namespace rb::lagrange
