// riverblock — the landslide dam: the blocks' deposit over the river at the end of a run
// (DESIGN.md §4; docs/outputs.md "Landslide dam").
//
// The river region is the plan-view rectangle R = [x_min, x_max) × [y_min, y_max) of the case
// (metrics.dam: the flume between its water-line banks and its two ends), cut into square bins of
// side b (the last bin of each axis may be partial). Every hexahedron of the block mesh, in its
// current shape x(ξ) = Σ_a N_a(ξ) x_a (trilinear), is sampled with n points per edge:
//   volume  the n³ sub-cell midpoints ξ_i = −1 + (2i + 1)/n, each carrying |det ∂x/∂ξ| (2/n)³,
//           the midpoint rule of V_e = ∫ |det J| dξ (exact for a parallelepiped);
//   top     the (n + 1)³ lattice points ξ_i = (1 − 10⁻⁶)(−1 + 2i/n), faces and corners included
//           (shrunk by 10⁻⁶ so that a face on a bin edge stays in its own bin).
// Per bin (i, j) with a sample in it:
//   top_z   the highest lattice point [m]; height = top_z − bed_z (0 for an empty bin)
//   volume  the volume of the midpoint samples in it [m³]
// The longitudinal profile is per row j of bins (along the river, y): the largest height across
// the river and the equivalent thickness volume_j / (area of the row inside R). The dam:
//   length, width   the y and x extent of the bins that hold block volume (from the first such
//                   bin's lower edge to the last one's upper edge, clipped to R) [m]
//   height          the largest height [m];  volume_in_river  Σ volume over the bins [m³]
// A deposit is the whole block mesh, so a block stray from the dam inside R lengthens it: the
// height map shows where. Parallel: each rank bins its own elements; the bins are reduced onto
// rank 0 (max of the tops, sum of the volumes).
#pragma once

#include <mpi.h>

#include <vector>

#include "core/case.hpp"
#include "lagrange/block_mesh.hpp"

namespace rb::lagrange {

struct DamMap {
  DamMetricsConfig cfg;
  long nx = 0, ny = 0;           ///< bins along x, y
  std::vector<double> top_z;     ///< m, per bin (j * nx + i), −inf where empty
  std::vector<double> volume;    ///< m³, per bin
  double volume_blocks = 0;      ///< m³, every element's sampled volume, inside R or not

  double x_lo(long i) const { return cfg.x_min + cfg.bin * double(i); }
  double x_hi(long i) const { return std::min(cfg.x_max, cfg.x_min + cfg.bin * double(i + 1)); }
  double y_lo(long j) const { return cfg.y_min + cfg.bin * double(j); }
  double y_hi(long j) const { return std::min(cfg.y_max, cfg.y_min + cfg.bin * double(j + 1)); }
  double height(long i, long j) const;  ///< m, top_z − bed_z, 0 if the bin is empty
};

struct DamSummary {
  double length_m = 0, width_m = 0, height_m = 0, volume_in_river_m3 = 0;
};

/// Empty bins of the region of `cfg`.
DamMap empty_dam_map(const DamMetricsConfig& cfg);
/// Kernel: bin this rank's elements of `mesh` (current positions) into `map`.
void bin_deposit(const BlockMesh& mesh, DamMap& map);
/// The whole deposit on rank 0 (collective; the other ranks get their own part).
DamMap dam_map(MPI_Comm comm, const BlockMesh& mesh, const DamMetricsConfig& cfg);
DamSummary dam_summary(const DamMap& map);

}  // namespace rb::lagrange
