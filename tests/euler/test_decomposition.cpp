// The rank layout of the Euler grid (euler/decomposition.hpp, DESIGN.md §5: balanced on the water,
// not on the box). Checked against direct sums over the cells (not the summed-volume table the
// code uses) and against the exchanged surface computed by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "euler/decomposition.hpp"

namespace {

using rb::euler::RankLayout;

// Cost of every rank box of `l` by a plain loop over the cells, plus per_ghost × its ghost slabs.
std::vector<double> rank_costs(const RankLayout& l, const std::array<long, 3>& n, const std::vector<float>& cost,
                               long width, double per_ghost) {
  std::array<std::vector<long>, 3> part;  // rank index of each cell along each axis
  for (std::size_t a = 0; a < 3; ++a)
    for (long r = 0; r < long(l.cells[a].size()); ++r) part[a].insert(part[a].end(), std::size_t(l.cells[a][std::size_t(r)]), r);
  const long px = l.ranks[0], py = l.ranks[1], pz = l.ranks[2];
  std::vector<double> c(std::size_t(px * py * pz), 0.0);
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i)
        c[std::size_t((part[2][std::size_t(k)] * py + part[1][std::size_t(j)]) * px + part[0][std::size_t(i)])] +=
            cost.empty() ? 1.0 : double(cost[std::size_t((k * n[1] + j) * n[0] + i)]);
  for (long rk = 0; rk < pz; ++rk)
    for (long rj = 0; rj < py; ++rj)
      for (long ri = 0; ri < px; ++ri) {
        const long e[3] = {l.cells[0][std::size_t(ri)], l.cells[1][std::size_t(rj)], l.cells[2][std::size_t(rk)]};
        const long r[3] = {ri, rj, rk}, p[3] = {px, py, pz};
        double ghost = 0;
        for (int a = 0; a < 3; ++a)
          ghost += double((r[a] > 0) + (r[a] + 1 < p[a])) * double(width) * double(e[(a + 1) % 3] * e[(a + 2) % 3]);
        c[std::size_t((rk * py + rj) * px + ri)] += per_ghost * ghost;
      }
  return c;
}

// A river-like cost: a trough along y (x in [x0, x1), z < z1) costs 1 per cell, the rest `rest`.
std::vector<float> trough(const std::array<long, 3>& n, long x0, long x1, long z1, float rest) {
  std::vector<float> c(std::size_t(n[0] * n[1] * n[2]), rest);
  for (long k = 0; k < z1; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = x0; i < x1; ++i) c[std::size_t((k * n[1] + j) * n[0] + i)] = 1.0f;
  return c;
}

}  // namespace

TEST(Decomposition, BalancedSplitOfAUniformLineGivesEqualParts) {
  for (long n : {9L, 10L, 75L, 154L})
    for (long p : {1L, 2L, 3L}) {
      const std::vector<long> parts = rb::euler::balanced_split(std::vector<double>(std::size_t(n), 1.0), p, 3);
      ASSERT_EQ(long(parts.size()), p);
      EXPECT_EQ(std::accumulate(parts.begin(), parts.end(), 0L), n);
      EXPECT_LE(*std::max_element(parts.begin(), parts.end()) - *std::min_element(parts.begin(), parts.end()), 1)
          << "n " << n << " p " << p;
    }
}

TEST(Decomposition, BalancedSplitKeepsTheStencilWidthAndRefusesTooFewCells) {
  // All the weight in the first cell: every part still gets at least `width` cells.
  std::vector<double> m(20, 0.0);
  m[0] = 1.0;
  const std::vector<long> parts = rb::euler::balanced_split(m, 4, 3);
  ASSERT_EQ(parts.size(), 4u);
  for (long c : parts) EXPECT_GE(c, 3);
  EXPECT_EQ(std::accumulate(parts.begin(), parts.end(), 0L), 20);
  // No weight at all: equal cells.
  EXPECT_EQ(rb::euler::balanced_split(std::vector<double>(12, 0.0), 3, 3), (std::vector<long>{4, 4, 4}));
  // 8 cells cannot give 3 ranks 3 cells each.
  EXPECT_TRUE(rb::euler::balanced_split(std::vector<double>(8, 1.0), 3, 3).empty());
}

TEST(Decomposition, BalancedSplitPutsTheBoundaryAtHalfTheWeight) {
  // Weight 1 in cells 10..29 of 100: two parts meet at cell 20.
  std::vector<double> m(100, 0.0);
  for (int i = 10; i < 30; ++i) m[std::size_t(i)] = 1.0;
  EXPECT_EQ(rb::euler::balanced_split(m, 2, 3), (std::vector<long>{20, 80}));
}

TEST(Decomposition, AUniformCostSplitsTheAxisOfSmallestExchangedSurface) {
  // 154 x 75 x 59 cells on 2 ranks: the cut across x exchanges 75·59 cells per layer, across y
  // 154·59, across z 154·75; the old rule (and any sane one) cuts x into 77 + 77.
  const std::array<long, 3> n{154, 75, 59};
  const RankLayout l = rb::euler::choose_rank_layout(n, 2, 3, {}, 0.1);
  EXPECT_EQ(l.ranks, (std::array<long, 3>{2, 1, 1}));
  EXPECT_EQ(l.cells[0], (std::vector<long>{77, 77}));
  // 4 ranks on a cube: 2 x 2 x 1 has a smaller surface than 4 x 1 x 1 (two cuts of n² vs three).
  const RankLayout c = rb::euler::choose_rank_layout({40, 40, 40}, 4, 3, {}, 0.1);
  EXPECT_EQ(c.ranks[0] * c.ranks[1] * c.ranks[2], 4);
  EXPECT_EQ(std::max({c.ranks[0], c.ranks[1], c.ranks[2]}), 2);
  EXPECT_NEAR(c.imbalance(), 1.0, 1e-12);
}

TEST(Decomposition, ATroughOfWaterIsSharedByTheRanks) {
  // The river of the study at h = 2 m: water (and its active halo) in x of 35..81 of 154 cells,
  // the rest costs 5 %. Equal boxes leave the trough on one rank; the balanced layout shares it.
  const std::array<long, 3> n{154, 75, 59};
  const std::vector<float> cost = trough(n, 35, 81, 13, 0.05f);
  for (int size : {2, 3, 4}) {
    const RankLayout l = rb::euler::choose_rank_layout(n, size, 3, cost, 0.1);
    ASSERT_GT(l.ranks[0], 0) << size;
    const std::vector<double> direct = rank_costs(l, n, cost, 3, 0.1);
    const double max = *std::max_element(direct.begin(), direct.end());
    const double mean = std::accumulate(direct.begin(), direct.end(), 0.0) / double(size);
    EXPECT_NEAR(l.max_cost, max, 1e-9 * max) << size;  // the summed-volume table against the loop
    EXPECT_NEAR(l.mean_cost, mean, 1e-9 * mean) << size;
    EXPECT_LT(max / mean, 1.05) << size << " ranks: " << l.describe();
    // Equal boxes of the same factorisation, scored on the same cost, are worse.
    RankLayout equal = rb::euler::choose_rank_layout(n, size, 3, {}, 0.1, l.ranks);
    rb::euler::score_rank_layout(equal, n, 3, cost, 0.1);
    const std::vector<double> eq = rank_costs(equal, n, cost, 3, 0.1);
    EXPECT_NEAR(equal.max_cost, *std::max_element(eq.begin(), eq.end()), 1e-9 * equal.max_cost);
    if (size == 2) {
      EXPECT_GT(equal.imbalance(), 1.3) << equal.describe();
    }
  }
}

TEST(Decomposition, AGivenFactorisationIsKeptOrRefused) {
  const std::array<long, 3> n{154, 75, 59};
  const std::vector<float> cost = trough(n, 35, 81, 13, 0.05f);
  const RankLayout y = rb::euler::choose_rank_layout(n, 2, 3, cost, 0.1, {1, 2, 1});
  EXPECT_EQ(y.ranks, (std::array<long, 3>{1, 2, 1}));
  EXPECT_EQ(y.cells[1], (std::vector<long>{37, 38}));  // the trough runs along y: half each
  // 8 cells along z cannot hold 4 ranks of 3 cells.
  EXPECT_EQ(rb::euler::choose_rank_layout({20, 20, 8}, 4, 3, {}, 0.1, {1, 1, 4}).ranks,
            (std::array<long, 3>{0, 0, 0}));
}
