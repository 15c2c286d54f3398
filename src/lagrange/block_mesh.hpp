// riverblock — the Lagrangian block mesh (DESIGN.md §2.2, §2.3).
//
// Storage is structure of arrays: reference coordinates X, Y, Z and current coordinates x, y, z
// per node [m]; 8 node ids per hexahedron (nodes 0–3 the bottom face counter-clockwise seen from
// +z, 4–7 above them); per element its block id and material id; per block its first element.
// Blocks do not share nodes: a block's m×m×m hexahedra have their own (m+1)³ nodes, so that the
// structural planes between blocks can open (cohesive interfaces join the coincident face nodes).
//
// Source-rock generator: a box of edge lengths (Lx, Ly, Lz), centred at c and rotated about the
// global x, then y, then z axis, cut by k equally spaced, fully persistent planes per axis into
// (k+1)³ blocks. Two blocks that touch across a plane share one interface made of m² element
// face pairs; the body has 3 k (k+1)² block faces on its planes. Unless the body's `cohesion` is
// off, each of those element face pairs is also listed as a cohesive interface face (below): its 4
// node ids on side A (the block of lower index) and the 4 coincident ones on side B, in the same
// cyclic order, so that (a2 − a0) × (a3 − a1) points from A to B (lagrange/cohesive.hpp joins them).
//
// add_brick appends one block: an axis-aligned box meshed by nx × ny × nz hexahedra (bars,
// plates, tank walls, tests).
//
// The dynamics of the mesh (forces, time integration, outputs) is lagrange/solids.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/case.hpp"
#include "core/module.hpp"

namespace rb::lagrange {

struct BlockMesh {
  std::vector<double> X, Y, Z;  ///< m, reference node coordinates
  std::vector<double> x, y, z;  ///< m, current node coordinates
  std::vector<std::int64_t> hex;         ///< 8 node ids per element
  std::vector<std::int32_t> elem_block;  ///< block id per element
  std::vector<std::int32_t> elem_material;
  std::vector<std::int64_t> block_first_elem;  ///< size blocks+1
  std::int64_t interface_faces = 0;            ///< element face pairs on structural planes
  // Cohesive interface faces (struct of arrays, one entry per element face pair; 4 nodes each).
  std::vector<std::int64_t> iface_node_a, iface_node_b;  ///< 4 per face: side A, and B coincident
  std::vector<std::int32_t> iface_block_a, iface_block_b;
  std::vector<std::int32_t> iface_set;  ///< which set of planes (law) the face belongs to
  std::int32_t source_rocks = 0;        ///< add_source_rock calls so far (the set of their faces)
  /// Per block: its index in lagrange.structures (add_structure), or -1 for a rock block. May be
  /// shorter than blocks(): the missing entries are rock blocks (meshes built by add_brick alone).
  std::vector<std::int32_t> block_structure;

  std::size_t nodes() const { return X.size(); }
  std::size_t elements() const { return elem_block.size(); }
  std::size_t blocks() const { return block_first_elem.empty() ? 0 : block_first_elem.size() - 1; }
  std::size_t iface_faces() const { return iface_block_a.size(); }
  /// The structure block b is (index in lagrange.structures), or -1 for a rock block.
  std::int32_t structure_of(std::size_t b) const { return b < block_structure.size() ? block_structure[b] : -1; }
  /// Number of structures (1 + the largest index in block_structure).
  std::int32_t structures() const {
    std::int32_t n = 0;
    for (auto s : block_structure) n = std::max(n, s + 1);
    return n;
  }

  /// Append the blocks of one source-rock body, and (cfg.cohesion) the interface faces of its
  /// planes with iface_set = the body's index among the source rocks added so far.
  void add_source_rock(const SourceRockConfig& cfg);
  /// Append one interface face between blocks block_a < block_b: nodes a[i] and b[i] coincide,
  /// a counter-clockwise seen from B. Throws rb::Error on node ids outside the mesh or unless
  /// 0 <= block_a < block_b < blocks().
  void add_interface_face(const std::array<std::int64_t, 4>& a, const std::array<std::int64_t, 4>& b,
                          std::int32_t block_a, std::int32_t block_b, std::int32_t set);
  /// Append one block: the box [lo, hi] [m] meshed by cells[0] × cells[1] × cells[2] hexahedra
  /// of material `material`. Node (i, j, k) of the block's lattice is node id first + i +
  /// (nx+1) (j + (ny+1) k), with first = nodes() before the call. Throws rb::Error unless
  /// lo < hi and every cell count ≥ 1.
  void add_brick(const Vec3& lo, const Vec3& hi, const std::array<long, 3>& cells, std::int32_t material);
  /// Append structure number `index` (lagrange.structures[index]) as one brick marked in
  /// block_structure. Its supports are the dynamics' (Solids holds the nodes of its fixed faces).
  void add_structure(const StructureConfig& cfg, std::int32_t index);
};

/// Counts of a case's solids without building them (for `riverblock check`); blocks counts the
/// rock blocks, nodes and elements include the structures.
struct SolidCounts {
  double blocks = 0, nodes = 0, elements = 0, interface_faces = 0, structures = 0;
  double smallest_edge_m = 0;  ///< smallest element edge length
};
SolidCounts count_solids(const LagrangeConfig& cfg);

/// Storage per node and per element of the dynamics module (lagrange/solids.hpp), for the memory
/// estimate. Per node: reference and current position, velocity, internal and external force,
/// mass, 1/mass, the mass seen by the stable step, the element and the working Gershgorin sums,
/// the output scratch (3 doubles), block id (int32) and constraint mask (byte). Per element:
/// connectivity, block and material id, ∇0N (8 Gauss × 24) and w det J0 (8), V0, and the
/// output arrays (Cauchy stress 6, von Mises, block and material id as doubles).
inline constexpr double bytes_per_node = 23 * sizeof(double) + 4 + 1;
inline constexpr double bytes_per_element = 8 * 8 + 4 + 4 + (8 * (24 + 1) + 1 + 9) * sizeof(double);

}  // namespace rb::lagrange

// The dynamics module used to live here; main.cpp still includes this header for it.
