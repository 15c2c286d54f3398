#include "euler/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace rb::euler {

std::string RankLayout::describe() const {
  std::string s = fmt::format("{} x {} x {} ranks", ranks[0], ranks[1], ranks[2]);
  for (std::size_t a = 0; a < 3; ++a) {
    if (ranks[a] <= 1) continue;
    s += fmt::format(", {} cells", "xyz"[a]);
    for (long c : cells[a]) s += fmt::format(" {}", c);
  }
  return s;
}

std::vector<long> balanced_split(const std::vector<double>& marginal, long p, long width) {
  const long n = long(marginal.size());
  if (p < 1 || n < p * width) return {};
  std::vector<double> cum(std::size_t(n) + 1, 0.0);
  for (long i = 0; i < n; ++i) cum[std::size_t(i) + 1] = cum[std::size_t(i)] + marginal[std::size_t(i)];
  const double total = cum[std::size_t(n)];
  std::vector<long> parts;
  long prev = 0;
  for (long q = 1; q < p; ++q) {
    const long lo = prev + width, hi = n - (p - q) * width;  // the boundary's admissible range
    long b;
    if (!(total > 0)) {
      b = (q * n) / p;  // equal cells
    } else {
      const double target = double(q) * total / double(p);
      // First index whose cumulative sum reaches the target, then the nearer of it and the one before.
      b = long(std::lower_bound(cum.begin(), cum.end(), target) - cum.begin());
      if (b > 0 && target - cum[std::size_t(b - 1)] <= cum[std::size_t(std::min(b, n))] - target) --b;
    }
    b = std::clamp(b, lo, hi);
    parts.push_back(b - prev);
    prev = b;
  }
  parts.push_back(n - prev);
  return parts;
}

namespace {

// The cost summed over boxes of cells: a summed-volume table (S(i, j, k) = the cost of the cells
// below (i, j, k)) and the marginal along each axis; a uniform cost (1 per cell) needs neither.
struct CostTable {
  std::array<long, 3> n;
  bool uniform;
  std::vector<double> S;
  std::array<std::vector<double>, 3> marginal;

  CostTable(const std::array<long, 3>& n_, const std::vector<float>& cost) : n(n_), uniform(cost.empty()) {
    const std::size_t nx = std::size_t(n[0]), ny = std::size_t(n[1]), nz = std::size_t(n[2]);
    for (std::size_t a = 0; a < 3; ++a) marginal[a].assign(std::size_t(n[a]), uniform ? 1.0 : 0.0);
    if (uniform) return;
    S.assign((nx + 1) * (ny + 1) * (nz + 1), 0.0);
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < ny; ++j) {
        double row = 0;
        for (std::size_t i = 0; i < nx; ++i) {
          const double c = double(cost[(k * ny + j) * nx + i]);
          marginal[0][i] += c, marginal[1][j] += c, marginal[2][k] += c;
          row += c;
          S[idx(i + 1, j + 1, k + 1)] = row + S[idx(i + 1, j, k + 1)] + S[idx(i + 1, j + 1, k)] - S[idx(i + 1, j, k)];
        }
      }
  }
  std::size_t idx(std::size_t i, std::size_t j, std::size_t k) const {
    return (k * (std::size_t(n[1]) + 1) + j) * (std::size_t(n[0]) + 1) + i;
  }
  double box(const std::array<long, 3>& lo, const std::array<long, 3>& hi) const {
    if (uniform) return double(hi[0] - lo[0]) * double(hi[1] - lo[1]) * double(hi[2] - lo[2]);
    const std::size_t i0 = std::size_t(lo[0]), j0 = std::size_t(lo[1]), k0 = std::size_t(lo[2]);
    const std::size_t i1 = std::size_t(hi[0]), j1 = std::size_t(hi[1]), k1 = std::size_t(hi[2]);
    return S[idx(i1, j1, k1)] - S[idx(i0, j1, k1)] - S[idx(i1, j0, k1)] - S[idx(i1, j1, k0)] + S[idx(i0, j0, k1)] +
           S[idx(i0, j1, k0)] + S[idx(i1, j0, k0)] - S[idx(i0, j0, k0)];
  }
};

// Fills l.max_cost and l.mean_cost: each rank box's cells plus its ghost slabs along the split
// axes. Returns the total ghost-slab cells (the exchanged surface).
double score(RankLayout& l, const CostTable& t, long width, double per_ghost) {
  const std::array<long, 3>& p = l.ranks;
  double max_cost = 0, sum_cost = 0, surface = 0;
  std::array<long, 3> lo{}, hi{};
  for (long rk = 0; rk < p[2]; ++rk, lo[2] = hi[2]) {
    hi[2] = lo[2] + l.cells[2][std::size_t(rk)];
    lo[1] = 0;
    for (long rj = 0; rj < p[1]; ++rj, lo[1] = hi[1]) {
      hi[1] = lo[1] + l.cells[1][std::size_t(rj)];
      lo[0] = 0;
      for (long ri = 0; ri < p[0]; ++ri, lo[0] = hi[0]) {
        hi[0] = lo[0] + l.cells[0][std::size_t(ri)];
        const std::array<long, 3> r{ri, rj, rk};
        double ghost = 0;
        for (std::size_t a = 0; a < 3; ++a) {
          const int sides = (r[a] > 0) + (r[a] + 1 < p[a]);
          const std::size_t b = (a + 1) % 3, c = (a + 2) % 3;
          ghost += double(sides) * double(width) * double(hi[b] - lo[b]) * double(hi[c] - lo[c]);
        }
        const double rank_cost = t.box(lo, hi) + per_ghost * ghost;
        max_cost = std::max(max_cost, rank_cost);
        sum_cost += rank_cost;
        surface += ghost;
      }
    }
  }
  l.max_cost = max_cost;
  l.mean_cost = sum_cost / double(p[0] * p[1] * p[2]);
  return surface;
}

}  // namespace

RankLayout choose_rank_layout(const std::array<long, 3>& n, int size, long width, const std::vector<float>& cost,
                              double per_ghost, const std::array<long, 3>& fixed) {
  const CostTable table(n, cost);
  RankLayout best;
  best.ranks = {0, 0, 0};
  double best_surface = INFINITY;
  for (long px = 1; px <= size; ++px)
    for (long py = 1; px * py <= size; ++py) {
      if (size % (px * py) != 0) continue;
      if (fixed[0] > 0 && (px != fixed[0] || py != fixed[1] || size / (px * py) != fixed[2])) continue;
      RankLayout cand;
      cand.ranks = {px, py, size / (px * py)};
      bool ok = true;
      for (std::size_t a = 0; a < 3 && ok; ++a) {
        cand.cells[a] = balanced_split(table.marginal[a], cand.ranks[a], cand.ranks[a] == 1 ? 1 : width);
        ok = !cand.cells[a].empty();
      }
      if (!ok) continue;
      const double surface = score(cand, table, width, per_ghost);
      const double tol = 1e-9 * std::max(1.0, best.max_cost);
      if (best.ranks[0] == 0 || cand.max_cost < best.max_cost - tol ||
          (cand.max_cost <= best.max_cost + tol && surface < best_surface)) {
        best = cand;
        best_surface = surface;
      }
    }
  return best;
}

void score_rank_layout(RankLayout& layout, const std::array<long, 3>& n, long width, const std::vector<float>& cost,
                       double per_ghost) {
  score(layout, CostTable(n, cost), width, per_ghost);
}

}  // namespace rb::euler
