#include "coupling/terrain_solid.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace rb::coupling {

namespace {

// Closest point on triangle (a, b, c) to p (C. Ericson, "Real-Time Collision Detection", §5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const auto sub = [](const Vec3& u, const Vec3& v) { return Vec3{u[0] - v[0], u[1] - v[1], u[2] - v[2]}; };
  const auto dot = [](const Vec3& u, const Vec3& v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  const auto lerp = [](const Vec3& u, const Vec3& e, double t) { return Vec3{u[0] + t * e[0], u[1] + t * e[1], u[2] + t * e[2]}; };
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return lerp(a, ab, d1 / (d1 - d3));
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return lerp(a, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const Vec3 bc = sub(c, b);
    return lerp(b, bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double den = 1.0 / (va + vb + vc), v = vb * den, w = vc * den;
  return {a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w};
}

}  // namespace

TerrainSolid::TerrainSolid(const lagrange::TerrainMesh& terrain, double bin_size_m) : mesh_(terrain) {
  RB_CHECK(mesh_.triangles() > 0, "the terrain of the Euler grid's static solid has no triangle");
  bin_ = std::max(bin_size_m, 0.25 * mesh_.max_edge());
  grid_ = TriangleGrid(mesh_, bin_);
  const std::size_t n = mesh_.triangles();
  nx_.resize(n), ny_.resize(n), nz_.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Vec3 nn = mesh_.normal(t);
    nx_[t] = nn[0], ny_[t] = nn[1], nz_[t] = nn[2];
  }
  bounds_ = mesh_.bounds();
  const lagrange::BoundingBox& bb = bounds_;
  reach_ = std::max({bb.hi[0] - bb.lo[0], bb.hi[1] - bb.lo[1], bb.hi[2] - bb.lo[2], bin_});
}

double TerrainSolid::closest(const Vec3& x, int& side) const {
  // Grow the search box until it holds a triangle; the nearest one then lies within the distance
  // found, so one more query of that half-width is exact.
  const lagrange::BoundingBox& bb = bounds_;
  double out = 0;  // distance from x to the terrain's bounding box
  for (int a = 0; a < 3; ++a) out = std::max({out, bb.lo[std::size_t(a)] - x[std::size_t(a)], x[std::size_t(a)] - bb.hi[std::size_t(a)]});
  double r = std::max(bin_, out + 1e-9 * bin_);
  double best = INFINITY;
  for (int pass = 0; pass < 64; ++pass) {
    cand_.clear();
    const double lo[3] = {x[0] - r, x[1] - r, x[2] - r}, hi[3] = {x[0] + r, x[1] + r, x[2] + r};
    grid_.query(lo, hi, cand_);
    if (cand_.empty()) {
      r *= 2.0;
      if (r > 4.0 * (reach_ + out)) break;
      continue;
    }
    best = INFINITY;
    double best_cos = -1;
    side = 1;
    for (const std::int32_t t : cand_) {
      const std::size_t tt = std::size_t(t);
      const auto P = [&](int v) {
        const std::size_t q = std::size_t(mesh_.tri[3 * tt + std::size_t(v)]);
        return Vec3{mesh_.x[q], mesh_.y[q], mesh_.z[q]};
      };
      const Vec3 q = closest_on_triangle(x, P(0), P(1), P(2));
      const Vec3 e{x[0] - q[0], x[1] - q[1], x[2] - q[2]};
      const double d = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
      const double tol = 1e-9 * std::max(d, bin_);
      if (d < best - tol) {
        best = d;
        best_cos = -1;
      }
      if (d <= best + tol) {
        const double s = d > 0 ? (nx_[tt] * e[0] + ny_[tt] * e[1] + nz_[tt] * e[2]) / d : 1.0;
        if (std::abs(s) > best_cos) best_cos = std::abs(s), side = s >= 0 ? 1 : -1;
      }
    }
    if (best <= r) break;  // every triangle closer than `best` has been seen
    r = best * (1.0 + 1e-12);
  }
  return best;
}

bool TerrainSolid::inside(const Vec3& x) const {
  int side = 1;
  closest(x, side);
  return side < 0;
}

double TerrainSolid::occupancy(const Vec3& x) const {
  int side = 1;
  const double d = closest(x, side);
  if (d <= 1e-10 * bin_) return 0.5;
  return side < 0 ? 1.0 : 0.0;
}

double TerrainSolid::distance(const Vec3& x) const {
  int side = 1;
  return closest(x, side);
}

euler::StaticSolid::Box TerrainSolid::classify(const Vec3& lo, const Vec3& hi) const {
  cand_.clear();
  const double qlo[3] = {lo[0], lo[1], lo[2]}, qhi[3] = {hi[0], hi[1], hi[2]};
  grid_.query(qlo, qhi, cand_);
  const Vec3 c{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  const double ex = 0.5 * (hi[0] - lo[0]), ey = 0.5 * (hi[1] - lo[1]), ez = 0.5 * (hi[2] - lo[2]);
  for (const std::int32_t t : cand_) {
    // The triangle's plane crosses the box if |n·(c − a)| ≤ Σ |n_i| e_i (conservative: Cut).
    const std::size_t tt = std::size_t(t), a = std::size_t(mesh_.tri[3 * tt]);
    const double s = nx_[tt] * (c[0] - mesh_.x[a]) + ny_[tt] * (c[1] - mesh_.y[a]) + nz_[tt] * (c[2] - mesh_.z[a]);
    const double reach = std::abs(nx_[tt]) * ex + std::abs(ny_[tt]) * ey + std::abs(nz_[tt]) * ez;
    if (std::abs(s) <= reach) return Box::Cut;
  }
  return inside(c) ? Box::Solid : Box::Free;
}

}  // namespace rb::coupling
