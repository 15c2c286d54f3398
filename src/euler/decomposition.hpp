// riverblock — the rank layout of the Euler grid (DESIGN.md §5: "balances the rank decomposition
// on the water, not on the box").
//
// The grid is a tensor product of px × py × pz rank boxes (a PETSc DMDA with per-rank cell counts
// lx, ly, lz). `choose_rank_layout` picks the factorisation and the split points from an estimate
// of each cell's cost per step: among every factorisation px·py·pz = size that leaves each rank at
// least `width` cells along every split axis, the split points of each axis balance the cost summed
// over the other two axes (the marginal), and the layout kept is the one whose most loaded rank
// (cost of its cells + per_ghost × the cells of its ghost slabs) is least; ties go to the smaller
// exchanged surface. With a uniform cost this is the old rule: equal boxes of the smallest surface.
// Pure function of its inputs (every rank computes the same layout); no PETSc, no MPI.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace rb::euler {

struct RankLayout {
  std::array<long, 3> ranks{1, 1, 1};      ///< px, py, pz
  std::array<std::vector<long>, 3> cells;  ///< cells of each rank along each axis (they sum to n[a])
  double max_cost = 0;                     ///< estimated cost of the most loaded rank (cost units)
  double mean_cost = 0;                    ///< the mean over the ranks
  double imbalance() const { return mean_cost > 0 ? max_cost / mean_cost : 1.0; }
  std::string describe() const;            ///< "1 x 2 x 1 ranks, y cells 38 37"
};

/// n: cells per axis; size: rank count; width: the fewest cells a rank may hold along a split axis;
/// cost: per-cell cost, global grid with x fastest (size n[0]·n[1]·n[2]), or empty for a uniform
/// cost; per_ghost: the cost of one ghost-slab cell (the width-deep layer received from a
/// neighbour along each split axis) relative to one unit of `cost`.
/// Returns ranks = {0, 0, 0} when no factorisation satisfies `width`.
/// fixed: a factorisation px, py, pz to use (its split points still chosen from the cost), or
/// all zero to choose it.
RankLayout choose_rank_layout(const std::array<long, 3>& n, int size, long width, const std::vector<float>& cost,
                              double per_ghost, const std::array<long, 3>& fixed = {0, 0, 0});

/// Fills layout.max_cost and mean_cost for the given cost (as choose_rank_layout scores a candidate).
void score_rank_layout(RankLayout& layout, const std::array<long, 3>& n, long width, const std::vector<float>& cost,
                       double per_ghost);

/// Split points of one axis: p parts of at least `width` cells whose sums of `marginal` are as
/// equal as the cells allow (each boundary at the cumulative sum nearest to q/p of the total).
/// Empty when n < p·width. A zero total splits the cells equally.
std::vector<long> balanced_split(const std::vector<double>& marginal, long p, long width);

}  // namespace rb::euler
