// riverblock — broad phase: hashed uniform grids. Method: broad_phase.hpp.
#include "coupling/broad_phase.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace rb::coupling {

namespace {

std::uint32_t pow2_at_least(std::size_t n) {
  std::uint32_t p = 1;
  while (p < n && p < (1u << 30)) p <<= 1;
  return p;
}

std::int64_t cell_of(double x, double inv_cell) { return std::int64_t(std::floor(x * inv_cell)); }

}  // namespace

void Boxes::resize(std::size_t n) {
  for (auto* v : {&lo_x, &lo_y, &lo_z, &hi_x, &hi_y, &hi_z}) v->resize(n);
}

void BoxGrid::find_pairs(const Boxes& b, std::vector<std::pair<std::int32_t, std::int32_t>>& pairs) {
  pairs.clear();
  tests_ = 0;
  const std::size_t n = b.size();
  if (n < 2) return;
  double ext = 0;
  for (std::size_t i = 0; i < n; ++i)
    ext = std::max({ext, b.hi_x[i] - b.lo_x[i], b.hi_y[i] - b.lo_y[i], b.hi_z[i] - b.lo_z[i]});
  cell_ = ext > 0 ? ext : 1.0;
  const double inv = 1.0 / cell_;
  // Entries: one per (box, overlapped cell), at most 8 per box.
  ci_.clear(), cj_.clear(), ck_.clear(), box_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t i0 = cell_of(b.lo_x[i], inv), i1 = cell_of(b.hi_x[i], inv);
    const std::int64_t j0 = cell_of(b.lo_y[i], inv), j1 = cell_of(b.hi_y[i], inv);
    const std::int64_t k0 = cell_of(b.lo_z[i], inv), k1 = cell_of(b.hi_z[i], inv);
    for (std::int64_t k = k0; k <= k1; ++k)
      for (std::int64_t j = j0; j <= j1; ++j)
        for (std::int64_t c = i0; c <= i1; ++c) {
          ci_.push_back(c), cj_.push_back(j), ck_.push_back(k);
          box_.push_back(std::int32_t(i));
        }
  }
  const std::size_t ne = box_.size();
  const std::uint32_t nb = pow2_at_least(2 * ne), mask = nb - 1;
  // Counting sort of the entries by bucket: O(n).
  start_.assign(std::size_t(nb) + 1, 0);
  bucket_of_.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    bucket_of_[e] = cell_hash(ci_[e], cj_[e], ck_[e], mask);
    ++start_[bucket_of_[e] + 1];
  }
  for (std::uint32_t k = 0; k < nb; ++k) start_[k + 1] += start_[k];
  order_.resize(ne);
  {
    // Fill using the start array as cursor, then restore it.
    for (std::size_t e = 0; e < ne; ++e) order_[start_[bucket_of_[e]]++] = std::uint32_t(e);
    for (std::uint32_t k = nb; k > 0; --k) start_[k] = start_[k - 1];
    start_[0] = 0;
  }
  for (std::uint32_t k = 0; k < nb; ++k) {
    const std::uint32_t s0 = start_[k], s1 = start_[k + 1];
    for (std::uint32_t p = s0; p < s1; ++p) {
      const std::uint32_t ep = order_[p];
      for (std::uint32_t q = p + 1; q < s1; ++q) {
        const std::uint32_t eq = order_[q];
        if (ci_[ep] != ci_[eq] || cj_[ep] != cj_[eq] || ck_[ep] != ck_[eq]) continue;  // hash collision
        const auto a = std::size_t(box_[ep]), c = std::size_t(box_[eq]);
        if (a == c) continue;
        ++tests_;
        if (!b.overlap(a, c)) continue;
        // Report the pair in the cell of the lower corner of the intersection only.
        if (cell_of(std::max(b.lo_x[a], b.lo_x[c]), inv) != ci_[ep] ||
            cell_of(std::max(b.lo_y[a], b.lo_y[c]), inv) != cj_[ep] ||
            cell_of(std::max(b.lo_z[a], b.lo_z[c]), inv) != ck_[ep])
          continue;
        pairs.emplace_back(std::int32_t(std::min(a, c)), std::int32_t(std::max(a, c)));
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
}

TriangleGrid::TriangleGrid(const lagrange::TerrainMesh& m, double cell) : cell_(cell), n_triangles_(m.triangles()) {
  RB_CHECK(cell > 0 && std::isfinite(cell), "terrain grid: cell side " << cell << " m must be > 0");
  tri_box_.resize(n_triangles_);
  stamp_.assign(n_triangles_, 0);
  const double inv = 1.0 / cell_;
  std::vector<std::int64_t> ci, cj, ck;
  std::vector<std::int32_t> tri;
  for (std::size_t t = 0; t < n_triangles_; ++t) {
    double p[3][3];
    for (int v = 0; v < 3; ++v) {
      const auto id = std::size_t(m.tri[3 * t + std::size_t(v)]);
      p[v][0] = m.x[id], p[v][1] = m.y[id], p[v][2] = m.z[id];
    }
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min({p[0][a], p[1][a], p[2][a]});
      hi[a] = std::max({p[0][a], p[1][a], p[2][a]});
    }
    tri_box_.lo_x[t] = lo[0], tri_box_.lo_y[t] = lo[1], tri_box_.lo_z[t] = lo[2];
    tri_box_.hi_x[t] = hi[0], tri_box_.hi_y[t] = hi[1], tri_box_.hi_z[t] = hi[2];
    const Vec3 n = m.normal(t);
    const double off = n[0] * p[0][0] + n[1] * p[0][1] + n[2] * p[0][2];
    // Plane–box test: |n·c − off| ≤ ½ cell Σ|n_i| (Ericson §5.2.3).
    const double r = 0.5 * cell_ * (std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]));
    for (std::int64_t k = cell_of(lo[2], inv); k <= cell_of(hi[2], inv); ++k)
      for (std::int64_t j = cell_of(lo[1], inv); j <= cell_of(hi[1], inv); ++j)
        for (std::int64_t i = cell_of(lo[0], inv); i <= cell_of(hi[0], inv); ++i) {
          const double c[3] = {(double(i) + 0.5) * cell_, (double(j) + 0.5) * cell_, (double(k) + 0.5) * cell_};
          if (std::abs(n[0] * c[0] + n[1] * c[1] + n[2] * c[2] - off) > r) continue;
          ci.push_back(i), cj.push_back(j), ck.push_back(k), tri.push_back(std::int32_t(t));
        }
  }
  const std::size_t ne = tri.size();
  const std::uint32_t nb = pow2_at_least(std::max<std::size_t>(2 * ne, 1));
  mask_ = nb - 1;
  start_.assign(std::size_t(nb) + 1, 0);
  std::vector<std::uint32_t> bk(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    bk[e] = cell_hash(ci[e], cj[e], ck[e], mask_);
    ++start_[bk[e] + 1];
  }
  for (std::uint32_t k = 0; k < nb; ++k) start_[k + 1] += start_[k];
  ci_.resize(ne), cj_.resize(ne), ck_.resize(ne), tri_.resize(ne);
  std::vector<std::uint32_t> cursor(start_.begin(), start_.end() - 1);
  for (std::size_t e = 0; e < ne; ++e) {
    const std::uint32_t at = cursor[bk[e]]++;
    ci_[at] = ci[e], cj_[at] = cj[e], ck_[at] = ck[e], tri_[at] = tri[e];
  }
}

std::uint32_t TriangleGrid::bucket(std::int64_t i, std::int64_t j, std::int64_t k) const {
  return cell_hash(i, j, k, mask_);
}

void TriangleGrid::query(const double lo[3], const double hi[3], std::vector<std::int32_t>& out) const {
  if (n_triangles_ == 0) return;
  if (++query_ == 0) {  // stamp wrap-around: reset
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    query_ = 1;
  }
  const double inv = 1.0 / cell_;
  // A box of more cells than triangles (a point far from the terrain: TerrainSolid's
  // search box grows to its distance) is cheaper to answer by a scan of every triangle's box: the
  // Euler set-up of a 5-million-cell grid spent minutes visiting empty cells. The scan returns
  // every triangle whose box overlaps, a superset of the grid's answer (which also drops triangles
  // whose plane misses the cells of the query), in triangle order.
  double cells = 1;
  for (int a = 0; a < 3; ++a) cells *= double(cell_of(hi[a], inv) - cell_of(lo[a], inv) + 1);
  if (cells > double(n_triangles_)) {
    for (std::size_t t = 0; t < n_triangles_; ++t)
      if (tri_box_.lo_x[t] <= hi[0] && lo[0] <= tri_box_.hi_x[t] && tri_box_.lo_y[t] <= hi[1] &&
          lo[1] <= tri_box_.hi_y[t] && tri_box_.lo_z[t] <= hi[2] && lo[2] <= tri_box_.hi_z[t])
        out.push_back(std::int32_t(t));
    return;
  }
  for (std::int64_t k = cell_of(lo[2], inv); k <= cell_of(hi[2], inv); ++k)
    for (std::int64_t j = cell_of(lo[1], inv); j <= cell_of(hi[1], inv); ++j)
      for (std::int64_t i = cell_of(lo[0], inv); i <= cell_of(hi[0], inv); ++i) {
        const std::uint32_t b = bucket(i, j, k);
        for (std::uint32_t e = start_[b]; e < start_[b + 1]; ++e) {
          if (ci_[e] != i || cj_[e] != j || ck_[e] != k) continue;
          const auto t = std::size_t(tri_[e]);
          if (stamp_[t] == query_) continue;
          stamp_[t] = query_;
          if (tri_box_.lo_x[t] <= hi[0] && lo[0] <= tri_box_.hi_x[t] && tri_box_.lo_y[t] <= hi[1] &&
              lo[1] <= tri_box_.hi_y[t] && tri_box_.lo_z[t] <= hi[2] && lo[2] <= tri_box_.hi_z[t])
            out.push_back(std::int32_t(t));
        }
      }
}

}  // namespace rb::coupling
