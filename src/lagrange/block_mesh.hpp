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
// face pairs; the body has 3 k (k+1)² block faces on its planes.
//
// This version builds and writes the mesh; the elastic solver, contact and cohesive laws are
// the later issues' work, so has_dynamics() is false.
#pragma once

#include <mpi.h>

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

  std::size_t nodes() const { return X.size(); }
  std::size_t elements() const { return elem_block.size(); }
  std::size_t blocks() const { return block_first_elem.empty() ? 0 : block_first_elem.size() - 1; }

  /// Append the blocks of one source-rock body.
  void add_source_rock(const SourceRockConfig& cfg);
};

/// Counts of a case's solids without building them (for `riverblock check`).
struct SolidCounts {
  double blocks = 0, nodes = 0, elements = 0, interface_faces = 0;
  double smallest_edge_m = 0;  ///< smallest element edge length
};
SolidCounts count_solids(const LagrangeConfig& cfg);

/// Stable-step bound of the case's blocks as free bodies: 2/ω_max from the per-node Gershgorin
/// sums of one m×m×m block per body (lagrange/hex8.hpp). Cohesive, contact and coupling springs
/// lower it further once they exist; the driver recomputes it every step.
StableStep estimate_stable_step(const LagrangeConfig& cfg);

/// Storage per node (reference and current position, velocity, force, mass, Gershgorin sum)
/// and per element (connectivity, ids, Gauss-point gradients and weights), for the memory estimate.
inline constexpr double bytes_per_node = 14 * sizeof(double);
inline constexpr double bytes_per_element = 8 * 8 + 8 + 8 * (24 + 1) * sizeof(double);

/// The Lagrangian module: owns the mesh (all of it on rank 0 in this version).
class Solids final : public Module {
 public:
  Solids(MPI_Comm comm, const LagrangeConfig& cfg);
  std::string name() const override { return "lagrange"; }
  bool has_dynamics() const override { return false; }
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  void history(HistoryRow& row) const override;
  void write_fields(FieldSink& sink) const override;
  const BlockMesh& mesh() const { return mesh_; }

 private:
  LagrangeConfig cfg_;
  BlockMesh mesh_;
  std::vector<double> zero_;  ///< zero displacement / velocity components for output
  std::vector<double> block_id_, material_id_;
};

}  // namespace rb::lagrange
