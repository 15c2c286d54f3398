// riverblock — how a module hands its fields to the writers (VTK XML, HDF5) without seeing them.
//
// A module describes this rank's piece of a structured grid (the Euler water) or of an
// unstructured hexahedral mesh (blocks, terrain); the sink writes it (io/field_output.hpp).
// Arrays are structure-of-arrays spans owned by the module; nothing is copied until writing.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace rb {

struct FieldArray {
  std::string name;               ///< with unit where useful, e.g. "pressure_Pa"
  std::vector<std::span<const double>> components;  ///< one span per component (1 or 3 or 6)
};

/// This rank's block of a global cell-centred Cartesian grid.
struct ImagePiece {
  std::string name;            ///< e.g. "water"
  Int3 global_cells{};         ///< whole grid
  Int3 begin{}, end{};         ///< this rank's owned cells [begin, end) per axis
  Vec3 origin{};               ///< m, lower corner of the whole grid
  double h = 0;                ///< m, cell side
  std::vector<FieldArray> cell_data;  ///< each span: (end-begin) cells, x fastest
};

/// This rank's part of an unstructured mesh (hexahedra or triangles).
struct MeshPiece {
  std::string name;  ///< e.g. "blocks", "terrain"
  enum class CellType { Hexahedron, Triangle } cell_type = CellType::Hexahedron;
  std::span<const double> x, y, z;                  ///< m, point coordinates
  std::span<const std::int64_t> connectivity;       ///< 8 (or 3) local point ids per cell
  std::vector<FieldArray> point_data, cell_data;
};

class FieldSink {
 public:
  virtual ~FieldSink() = default;
  virtual void image(const ImagePiece&) = 0;
  virtual void mesh(const MeshPiece&) = 0;
};

}  // namespace rb
