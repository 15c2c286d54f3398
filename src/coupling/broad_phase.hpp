// riverblock — broad phase of the solid contact (DESIGN.md §2.4: O(n) in the number of blocks).
//
// Blocks: a uniform cell grid addressed by a hash (no grid storage over empty space). Each box
// (a block's bounding box inflated by half the Verlet skin) is entered into every cell it
// overlaps; the cell side is the largest box extent, so a box enters at most 2 × 2 × 2 cells.
// Entries are bucket-sorted by the hash of their cell (a counting sort, O(n)); within a bucket
// every two entries of the same cell are a candidate, accepted if the boxes overlap. A pair seen
// in several shared cells is reported once: in the cell that holds the lower corner of the two
// boxes' intersection (the "canonical cell" rule, no hash set needed).
//
// Terrain triangles: binned once into the same kind of hashed grid, each triangle into the cells
// its bounding box overlaps AND its plane crosses (so large inclined triangles do not fill their
// whole bounding box); a query returns the triangles whose bounding box overlaps a given box,
// each once (a per-triangle stamp, no set).
//
// Reused vectors only: after the first calls nothing is allocated (the capacity stays).
// Reference: C. Ericson, "Real-Time Collision Detection", Morgan Kaufmann 2005, §7.1–7.2
// (uniform grids, hashed storage, avoiding duplicate pair tests).
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "lagrange/terrain.hpp"

namespace rb::coupling {

/// Axis-aligned boxes, one contiguous array per bound (struct of arrays) [m].
struct Boxes {
  std::vector<double> lo_x, lo_y, lo_z, hi_x, hi_y, hi_z;
  std::size_t size() const { return lo_x.size(); }
  void resize(std::size_t n);
  bool overlap(std::size_t a, std::size_t b) const {
    return lo_x[a] <= hi_x[b] && lo_x[b] <= hi_x[a] && lo_y[a] <= hi_y[b] && lo_y[b] <= hi_y[a] &&
           lo_z[a] <= hi_z[b] && lo_z[b] <= hi_z[a];
  }
};

class BoxGrid {
 public:
  /// All pairs (i < j) of overlapping boxes, appended to `pairs` after clearing it, sorted by (i, j).
  void find_pairs(const Boxes& boxes, std::vector<std::pair<std::int32_t, std::int32_t>>& pairs);
  /// Box–box overlap tests done by the last find_pairs (for the linear-scaling check).
  std::size_t tests() const { return tests_; }
  /// Cell side of the last find_pairs [m].
  double cell() const { return cell_; }

 private:
  std::vector<std::int64_t> ci_, cj_, ck_;  // entry cell coordinates
  std::vector<std::int32_t> box_;           // entry box
  std::vector<std::uint32_t> bucket_of_;    // entry bucket
  std::vector<std::uint32_t> start_;        // bucket start (counting sort), size buckets + 1
  std::vector<std::uint32_t> order_;        // entries sorted by bucket
  std::size_t tests_ = 0;
  double cell_ = 0;
};

class TriangleGrid {
 public:
  TriangleGrid() = default;
  /// Bin the terrain's triangles in cells of side `cell` [m] (> 0).
  TriangleGrid(const lagrange::TerrainMesh& terrain, double cell);
  /// Triangles whose bounding box overlaps [lo, hi], each once, APPENDED to `out`.
  void query(const double lo[3], const double hi[3], std::vector<std::int32_t>& out) const;
  bool empty() const { return n_triangles_ == 0; }
  /// Bounding boxes of the triangles.
  const Boxes& triangle_boxes() const { return tri_box_; }

 private:
  std::uint32_t bucket(std::int64_t i, std::int64_t j, std::int64_t k) const;
  double cell_ = 1;
  std::size_t n_triangles_ = 0;
  std::uint32_t mask_ = 0;
  Boxes tri_box_;
  std::vector<std::uint32_t> start_;        // bucket → first entry
  std::vector<std::int64_t> ci_, cj_, ck_;  // per entry, sorted by bucket
  std::vector<std::int32_t> tri_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t query_ = 0;
};

/// Hash of a cell (i, j, k) (Teschner et al. 2003 primes), reduced by `mask` (buckets − 1).
inline std::uint32_t cell_hash(std::int64_t i, std::int64_t j, std::int64_t k, std::uint32_t mask) {
  const auto h = (std::uint64_t(i) * 73856093ull) ^ (std::uint64_t(j) * 19349663ull) ^ (std::uint64_t(k) * 83492791ull);
  return std::uint32_t(h ^ (h >> 29)) & mask;
}

}  // namespace rb::coupling
