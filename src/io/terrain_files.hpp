// riverblock — terrain surfaces from files: STL (ASCII or binary) and OBJ through VTK's readers
// (vtkSTLReader, vtkOBJReader from the IOGeometry module, which links no HDF5), and the ESRI
// ASCII grid (lagrange/terrain.hpp). docs/terrain.md lists the formats and their checks.
//
// Before VTK sees an STL file, lagrange::check_stl_file decides its format and enforces the binary
// size rule 84 + 50 n; after reading, every mesh passes lagrange::validate_terrain (≥ 1 triangle,
// finite coordinates, no zero-area triangle). Polygons with more than three vertices (OBJ) are
// split into a fan from their first vertex (they must be convex); points and lines are ignored.
// The vertex order decides the free side (counter-clockwise seen from it); an STL file's stored
// facet normals are ignored. Errors: rb::InputError(path, 0, "<key>.file", "<one-line reason>").
#pragma once

#include <string>

#include "core/types.hpp"
#include "lagrange/terrain.hpp"

namespace rb::io {

enum class TerrainFileFormat { Auto, Stl, Obj, EsriAscii };

struct TerrainFileOptions {
  TerrainFileFormat format = TerrainFileFormat::Auto;  ///< Auto: from the extension .stl .obj .asc
  double scale = 1;         ///< file units → m (e.g. 0.001 for mm), > 0
  Vec3 translate{0, 0, 0};  ///< m, added after scaling
  bool flip = false;        ///< reverse every triangle (the file's normals point into the ground)
};

/// STL, ASCII or binary. Surface id 0.
lagrange::TerrainMesh read_stl(const std::string& path, const std::string& key = "terrain.file");
/// Wavefront OBJ (v and f records; texture and normal indices ignored). Surface id 0.
lagrange::TerrainMesh read_obj(const std::string& path, const std::string& key = "terrain.file");
/// Read by format (or extension), then scale, translate and flip. `key` is the case entry, e.g.
/// "terrain[2]": file errors name "<key>.file", option errors "<key>.scale" (reported against
/// `case_file`).
lagrange::TerrainMesh read_terrain_file(const std::string& path, const TerrainFileOptions& opt = {},
                                        const std::string& key = "terrain", const std::string& case_file = "");

}  // namespace rb::io
