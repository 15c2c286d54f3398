// riverblock — fixed terrain: mesh helpers, generators, ESRI ASCII grid, STL pre-checks.
// The geometry of every generator is in terrain.hpp and docs/terrain.md.
#include "lagrange/terrain.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"

namespace rb::lagrange {

namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Parameter check: InputError(file, "<key>.<name>", reason) unless ok.
void need(bool ok, const std::string& file, const std::string& key, const char* name, const std::string& reason) {
  if (!ok) throw InputError(file, key + "." + name, reason);
}
void need_finite(double v, const std::string& file, const std::string& key, const char* name) {
  need(std::isfinite(v), file, key, name, "must be a finite number, got " + num(v));
}
void need_positive(double v, const std::string& file, const std::string& key, const char* name) {
  need_finite(v, file, key, name);
  need(v > 0, file, key, name, "must be > 0 m, got " + num(v));
}
void need_angle(double v, const std::string& file, const std::string& key, const char* name) {
  need_finite(v, file, key, name);
  need(v > 0 && v < 90, file, key, name, "must be in (0, 90) degrees, got " + num(v));
}
void need_max_edge(double v, const std::string& file, const std::string& key) {
  need_finite(v, file, key, "max_edge");
  need(v >= 0, file, key, "max_edge", "must be >= 0 m (0: coarsest), got " + num(v));
}

// One bilinear patch P(u, v) = (1−u)(1−v) P00 + u(1−v) P10 + (1−u) v P01 + u v P11, split into
// nu × nv quads of two triangles (a, b, c), (a, c, d); counter-clockwise seen from the side of
// (P10 − P00) × (P01 − P00).
void add_patch(TerrainMesh& m, const Vec3& p00, const Vec3& p10, const Vec3& p01, const Vec3& p11, long nu, long nv,
               std::int32_t id) {
  const auto first = std::int64_t(m.points());
  for (long j = 0; j <= nv; ++j)
    for (long i = 0; i <= nu; ++i) {
      const double u = double(i) / double(nu), v = double(j) / double(nv);
      const double w00 = (1 - u) * (1 - v), w10 = u * (1 - v), w01 = (1 - u) * v, w11 = u * v;
      m.x.push_back(w00 * p00[0] + w10 * p10[0] + w01 * p01[0] + w11 * p11[0]);
      m.y.push_back(w00 * p00[1] + w10 * p10[1] + w01 * p01[1] + w11 * p11[1]);
      m.z.push_back(w00 * p00[2] + w10 * p10[2] + w01 * p01[2] + w11 * p11[2]);
    }
  auto id_of = [&](long i, long j) { return first + std::int64_t(i + (nu + 1) * j); };
  for (long j = 0; j < nv; ++j)
    for (long i = 0; i < nu; ++i) {
      const auto a = id_of(i, j), b = id_of(i + 1, j), c = id_of(i + 1, j + 1), d = id_of(i, j + 1);
      m.tri.insert(m.tri.end(), {a, b, c, a, c, d});
      m.surface_id.insert(m.surface_id.end(), {id, id});
    }
}

// Divisions of a length so that the cell side is ≤ max_edge/√2 (0: one division).
long divisions(double length, double max_edge, double factor) {
  if (max_edge <= 0) return 1;
  return std::max(1L, long(std::ceil(factor * length * std::sqrt(2.0) / max_edge - 1e-9)));
}

// Build with division factor f = 1, 1.25, 1.25², … until no edge exceeds max_edge. `estimate`
// gives the triangle count at factor f before building, for the memory guard.
TerrainMesh refine(double max_edge, const std::string& file, const std::string& key,
                   const std::function<double(double)>& estimate, const std::function<TerrainMesh(double)>& build) {
  for (double f = 1;; f *= 1.25) {
    const double n = estimate(f);
    if (n > double(max_terrain_triangles))
      throw InputError(file, key + ".max_edge",
                       "max_edge = " + num(max_edge) + " m gives about " + num(n) + " triangles (more than " +
                           std::to_string(max_terrain_triangles) + ")");
    TerrainMesh m = build(f);
    m.weld();
    if (max_edge <= 0 || m.max_edge() <= max_edge * (1 + 1e-12)) return m;
  }
}

}  // namespace

// ---- mesh helpers -------------------------------------------------------------------------

void TerrainMesh::append(const TerrainMesh& o, std::int32_t surface_id_offset) {
  const auto shift = std::int64_t(points());
  x.insert(x.end(), o.x.begin(), o.x.end());
  y.insert(y.end(), o.y.begin(), o.y.end());
  z.insert(z.end(), o.z.begin(), o.z.end());
  tri.reserve(tri.size() + o.tri.size());
  for (auto p : o.tri) tri.push_back(p + shift);
  surface_id.reserve(surface_id.size() + o.surface_id.size());
  for (auto s : o.surface_id) surface_id.push_back(s + surface_id_offset);
}

static Vec3 point_of(const TerrainMesh& m, std::int64_t p) {
  const auto i = std::size_t(p);
  return {m.x[i], m.y[i], m.z[i]};
}

static Vec3 area_vector2(const TerrainMesh& m, std::size_t t) {  // (b − a) × (c − a) = 2 A n
  const Vec3 a = point_of(m, m.tri[3 * t]), b = point_of(m, m.tri[3 * t + 1]), c = point_of(m, m.tri[3 * t + 2]);
  return cross(sub(b, a), sub(c, a));
}

Vec3 TerrainMesh::normal(std::size_t t) const {
  const Vec3 n = area_vector2(*this, t);
  const double l = norm(n);
  if (!(l > 0)) return {0, 0, 0};
  return {n[0] / l, n[1] / l, n[2] / l};
}

double TerrainMesh::area(std::size_t t) const { return 0.5 * norm(area_vector2(*this, t)); }

double TerrainMesh::total_area() const {
  double s = 0;
  for (std::size_t t = 0; t < triangles(); ++t) s += area(t);
  return s;
}

double TerrainMesh::max_edge() const {
  double e = 0;
  for (std::size_t t = 0; t < triangles(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = point_of(*this, tri[3 * t + std::size_t(k)]), b = point_of(*this, tri[3 * t + std::size_t((k + 1) % 3)]);
      e = std::max(e, norm(sub(b, a)));
    }
  return e;
}

BoundingBox TerrainMesh::bounds() const {
  RB_CHECK(points() > 0, "bounding box of an empty terrain");
  BoundingBox b{{x[0], y[0], z[0]}, {x[0], y[0], z[0]}};
  for (std::size_t i = 0; i < points(); ++i) {
    const Vec3 p{x[i], y[i], z[i]};
    for (std::size_t a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], p[a]), b.hi[a] = std::max(b.hi[a], p[a]);
  }
  return b;
}

void TerrainMesh::transform(double scale, const Vec3& t) {
  for (std::size_t i = 0; i < points(); ++i) {
    x[i] = scale * x[i] + t[0];
    y[i] = scale * y[i] + t[1];
    z[i] = scale * z[i] + t[2];
  }
  if (scale < 0) flip();  // a negative scale is a point reflection: keep the free side
}

void TerrainMesh::flip() {
  for (std::size_t t = 0; t < triangles(); ++t) std::swap(tri[3 * t + 1], tri[3 * t + 2]);
}

void TerrainMesh::weld() {
  if (points() == 0) return;
  const BoundingBox b = bounds();
  const double diag = norm(sub(b.hi, b.lo));
  const double tol = diag > 0 ? 1e-9 * diag : 1e-12;
  // Hash on cells of side tol; a point looks for an earlier one within tol in the 27 cells around.
  struct Key {
    long i, j, k;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& q) const {
      return std::size_t(q.i) * 73856093u ^ std::size_t(q.j) * 19349663u ^ std::size_t(q.k) * 83492791u;
    }
  };
  std::unordered_map<Key, std::vector<std::int64_t>, Hash> cells;
  std::vector<std::int64_t> map(points());
  TerrainMesh out;
  for (std::size_t p = 0; p < points(); ++p) {
    const Key q{long(std::floor((x[p] - b.lo[0]) / tol)), long(std::floor((y[p] - b.lo[1]) / tol)),
                long(std::floor((z[p] - b.lo[2]) / tol))};
    std::int64_t found = -1;
    for (long di = -1; di <= 1 && found < 0; ++di)
      for (long dj = -1; dj <= 1 && found < 0; ++dj)
        for (long dk = -1; dk <= 1 && found < 0; ++dk) {
          auto it = cells.find(Key{q.i + di, q.j + dj, q.k + dk});
          if (it == cells.end()) continue;
          for (auto n : it->second) {
            const auto u = std::size_t(n);
            if (std::abs(out.x[u] - x[p]) <= tol && std::abs(out.y[u] - y[p]) <= tol && std::abs(out.z[u] - z[p]) <= tol) {
              found = n;
              break;
            }
          }
        }
    if (found < 0) {
      found = std::int64_t(out.points());
      out.x.push_back(x[p]), out.y.push_back(y[p]), out.z.push_back(z[p]);
      cells[q].push_back(found);
    }
    map[p] = found;
  }
  for (auto& id : tri) id = map[std::size_t(id)];
  x = std::move(out.x), y = std::move(out.y), z = std::move(out.z);
}

// ---- generators ---------------------------------------------------------------------------

TerrainMesh make_plane(const PlaneParams& p, const std::string& file, const std::string& key) {
  for (double c : p.point) need_finite(c, file, key, "point");
  for (double c : p.normal) need_finite(c, file, key, "normal");
  const double ln = norm(p.normal);
  need(ln > 0, file, key, "normal", "must not be the zero vector");
  need_positive(p.half_size[0], file, key, "half_size");
  need_positive(p.half_size[1], file, key, "half_size");
  need_max_edge(p.max_edge, file, key);
  const Vec3 n{p.normal[0] / ln, p.normal[1] / ln, p.normal[2] / ln};
  // u: global x projected on the plane (global y when the normal is within ~25° of x); v = n × u.
  const Vec3 ref = std::abs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  Vec3 u = sub(ref, Vec3{dot(ref, n) * n[0], dot(ref, n) * n[1], dot(ref, n) * n[2]});
  const double lu = norm(u);
  u = {u[0] / lu, u[1] / lu, u[2] / lu};
  const Vec3 v = cross(n, u);
  const double a = p.half_size[0], b = p.half_size[1];
  auto corner = [&](double su, double sv) {
    return Vec3{p.point[0] + su * a * u[0] + sv * b * v[0], p.point[1] + su * a * u[1] + sv * b * v[1],
                p.point[2] + su * a * u[2] + sv * b * v[2]};
  };
  return refine(
      p.max_edge, file, key,
      [&](double f) { return 2.0 * double(divisions(2 * a, p.max_edge, f)) * double(divisions(2 * b, p.max_edge, f)); },
      [&](double f) {
        TerrainMesh m;
        add_patch(m, corner(-1, -1), corner(1, -1), corner(-1, 1), corner(1, 1), divisions(2 * a, p.max_edge, f),
                  divisions(2 * b, p.max_edge, f), 0);
        return m;
      });
}

TerrainMesh make_chute(const ChuteParams& p, const std::string& file, const std::string& key) {
  need_angle(p.angle_deg, file, key, "angle_deg");
  need_positive(p.slope_length, file, key, "slope_length");
  need_finite(p.runout_length, file, key, "runout_length");
  need(p.runout_length >= 0, file, key, "runout_length", "must be >= 0 m, got " + num(p.runout_length));
  need_positive(p.width_slope, file, key, "width_slope");
  need_positive(p.width_runout_end, file, key, "width_runout_end");
  need_finite(p.ground_margin, file, key, "ground_margin");
  need(p.ground_margin >= 0, file, key, "ground_margin", "must be >= 0 m (0: no ground), got " + num(p.ground_margin));
  need(p.ground_margin == 0 || p.runout_length > 0, file, key, "ground_margin",
       "needs a run-out (runout_length > 0): the ground continues the run-out");
  need(!p.hillside || p.ground_margin > 0, file, key, "hillside",
       "needs ground_margin > 0: the hillside reaches out to the ground's half width and meets the ground");
  for (double c : p.origin) need_finite(c, file, key, "origin");
  need_max_edge(p.max_edge, file, key);
  const double th = p.angle_deg * std::numbers::pi / 180, L = p.slope_length, Lr = p.runout_length;
  const double w0 = p.width_slope, w1 = p.width_runout_end, wmax = std::max(w0, w1), g = p.ground_margin;
  const double W = 0.5 * wmax + g;  // the ground's half width (y): the run-out's widest half width plus the margin
  const Vec3 o = p.origin;
  auto at = [&](double dx, double dy, double dz) { return Vec3{o[0] + dx, o[1] + dy, o[2] + dz}; };
  auto counts = [&](double f) {
    // slope, run-out (along x), across (y), ground beside the run-out (y), ground beyond its end (x)
    return std::array<long, 5>{divisions(L, p.max_edge, f),
                               Lr > 0 ? divisions(std::hypot(Lr, 0.5 * (w1 - w0)), p.max_edge, f) : 0,
                               divisions(wmax, p.max_edge, f),
                               g > 0 ? divisions(W - 0.5 * std::min(w0, w1), p.max_edge, f) : 0,
                               g > 0 ? divisions(g, p.max_edge, f) : 0};
  };
  return refine(
      p.max_edge, file, key,
      [&](double f) {
        const auto c = counts(f);
        return 2.0 * (double(c[0] + c[1]) * double(c[2]) + 2.0 * double(c[1] * c[3]) + double(c[4] * c[2]) +
                      2.0 * double(c[4] * c[3]) + (p.hillside ? 2.0 * double(c[0] * c[3]) : 0.0));
      },
      [&](double f) {
        const auto c = counts(f);
        TerrainMesh m;
        const double xt = -L * std::cos(th), zt = L * std::sin(th);
        // slope: u from the top edge down to the break, v along +y → normal (sin θ, 0, cos θ)
        add_patch(m, at(xt, -0.5 * w0, zt), at(0, -0.5 * w0, 0), at(xt, 0.5 * w0, zt), at(0, 0.5 * w0, 0), c[0], c[2], 0);
        if (Lr > 0)  // run-out: u along +x, v along +y → normal +z
          add_patch(m, at(0, -0.5 * w0, 0), at(Lr, -0.5 * w1, 0), at(0, 0.5 * w0, 0), at(Lr, 0.5 * w1, 0), c[1], c[2], 1);
        if (g > 0) {
          // The ground, normal +z, conforming with the run-out's edges (same divisions, so that the
          // weld leaves no interior rim): beside each side of the run-out from the break to its end,
          // then beyond the end in three strips across (beside −y, behind the run-out, beside +y).
          add_patch(m, at(0, 0.5 * w0, 0), at(Lr, 0.5 * w1, 0), at(0, W, 0), at(Lr, W, 0), c[1], c[3], 2);
          add_patch(m, at(0, -W, 0), at(Lr, -W, 0), at(0, -0.5 * w0, 0), at(Lr, -0.5 * w1, 0), c[1], c[3], 2);
          add_patch(m, at(Lr, -W, 0), at(Lr + g, -W, 0), at(Lr, -0.5 * w1, 0), at(Lr + g, -0.5 * w1, 0), c[4], c[3], 2);
          add_patch(m, at(Lr, -0.5 * w1, 0), at(Lr + g, -0.5 * w1, 0), at(Lr, 0.5 * w1, 0), at(Lr + g, 0.5 * w1, 0), c[4],
                    c[2], 2);
          add_patch(m, at(Lr, 0.5 * w1, 0), at(Lr + g, 0.5 * w1, 0), at(Lr, W, 0), at(Lr + g, W, 0), c[4], c[3], 2);
        }
        if (p.hillside) {
          // The hillside, in the slope's plane beside each of its sides out to |y| = W, with the
          // slope's divisions along it and the ground's across it: conforming with the slope's
          // sides and with the ground's edge along the break.
          add_patch(m, at(xt, 0.5 * w0, zt), at(0, 0.5 * w0, 0), at(xt, W, zt), at(0, W, 0), c[0], c[3], 3);
          add_patch(m, at(xt, -W, zt), at(0, -W, 0), at(xt, -0.5 * w0, zt), at(0, -0.5 * w0, 0), c[0], c[3], 3);
        }
        return m;
      });
}

TerrainMesh make_valley(const ValleyParams& p, const std::string& file, const std::string& key) {
  need_angle(p.source_angle_deg, file, key, "source_angle_deg");
  need_angle(p.opposite_angle_deg, file, key, "opposite_angle_deg");
  need_finite(p.bed_width, file, key, "bed_width");
  need(p.bed_width >= 0, file, key, "bed_width", "must be >= 0 m (0: a V valley), got " + num(p.bed_width));
  need_positive(p.river_length, file, key, "river_length");
  need_positive(p.source_height, file, key, "source_height");
  need_positive(p.opposite_height, file, key, "opposite_height");
  for (const auto& [v, name] : {std::pair{p.opposite_plateau_length, "opposite_plateau_length"},
                                std::pair{p.source_plateau_length, "source_plateau_length"}}) {
    need_finite(v, file, key, name);
    need(v >= 0, file, key, name, "must be >= 0 m (0: no plateau), got " + num(v));
  }
  for (double c : p.origin) need_finite(c, file, key, "origin");
  need_max_edge(p.max_edge, file, key);
  const double ts = p.source_angle_deg * std::numbers::pi / 180, to = p.opposite_angle_deg * std::numbers::pi / 180;
  const double b = p.bed_width, Lriv = p.river_length, Hs = p.source_height, Ho = p.opposite_height;
  const double ls = Hs / std::sin(ts), lo = Ho / std::sin(to);  // slope lengths along the slope
  const double Lpo = p.opposite_plateau_length, Lps = p.source_plateau_length;
  const Vec3 o = p.origin;
  auto at = [&](double dx, double dy, double dz) { return Vec3{o[0] + dx, o[1] + dy, o[2] + dz}; };
  auto counts = [&](double f) {
    return std::array<long, 6>{divisions(ls, p.max_edge, f),  b > 0 ? divisions(b, p.max_edge, f) : 0,
                               divisions(lo, p.max_edge, f),  divisions(Lriv, p.max_edge, f),
                               Lpo > 0 ? divisions(Lpo, p.max_edge, f) : 0, Lps > 0 ? divisions(Lps, p.max_edge, f) : 0};
  };
  return refine(
      p.max_edge, file, key,
      [&](double f) {
        const auto c = counts(f);
        return 2.0 * double(c[0] + c[1] + c[2] + c[4] + c[5]) * double(c[3]);
      },
      [&](double f) {
        const auto c = counts(f);
        TerrainMesh m;
        const double xs = -Hs / std::tan(ts), xo = b + Ho / std::tan(to);
        // source slope: u from its top down to the foot, v along +y → normal (sin θs, 0, cos θs)
        add_patch(m, at(xs, 0, Hs), at(0, 0, 0), at(xs, Lriv, Hs), at(0, Lriv, 0), c[0], c[3], 0);
        if (b > 0) add_patch(m, at(0, 0, 0), at(b, 0, 0), at(0, Lriv, 0), at(b, Lriv, 0), c[1], c[3], 1);
        // opposite slope: u from its foot up to the top → normal (−sin θo, 0, cos θo)
        add_patch(m, at(b, 0, 0), at(xo, 0, Ho), at(b, Lriv, 0), at(xo, Lriv, Ho), c[2], c[3], 2);
        // plateaus: u away from the crest (opposite: +x, source: towards the crest), normal +z;
        // the crest lines share their vertices with the slopes (welded below by refine)
        if (Lpo > 0) add_patch(m, at(xo, 0, Ho), at(xo + Lpo, 0, Ho), at(xo, Lriv, Ho), at(xo + Lpo, Lriv, Ho), c[4], c[3], 3);
        if (Lps > 0) add_patch(m, at(xs - Lps, 0, Hs), at(xs, 0, Hs), at(xs - Lps, Lriv, Hs), at(xs, Lriv, Hs), c[5], c[3], 4);
        return m;
      });
}

TerrainMesh make_tank(const TankParams& p, const std::string& file, const std::string& key) {
  for (std::size_t a = 0; a < 3; ++a) {
    need_finite(p.lo[a], file, key, "lo");
    need_finite(p.hi[a], file, key, "hi");
    need(p.hi[a] > p.lo[a], file, key, "hi",
         std::string("must exceed lo in every axis, got ") + char('x' + a) + ": " + num(p.lo[a]) + " >= " + num(p.hi[a]));
  }
  need_max_edge(p.max_edge, file, key);
  const Vec3 lo = p.lo, hi = p.hi;
  auto counts = [&](double f) {
    return std::array<long, 3>{divisions(hi[0] - lo[0], p.max_edge, f), divisions(hi[1] - lo[1], p.max_edge, f),
                               divisions(hi[2] - lo[2], p.max_edge, f)};
  };
  return refine(
      p.max_edge, file, key,
      [&](double f) {
        const auto c = counts(f);
        return 2.0 * double(c[0] * c[1] + 2 * c[2] * (c[0] + c[1]));
      },
      [&](double f) {
        const auto n = counts(f);
        TerrainMesh m;
        const double x0 = lo[0], x1 = hi[0], y0 = lo[1], y1 = hi[1], z0 = lo[2], z1 = hi[2];
        // (P10 − P00) × (P01 − P00) points into the box for every part.
        add_patch(m, {x0, y0, z0}, {x1, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, n[0], n[1], 0);  // floor: x × y = +z
        add_patch(m, {x0, y0, z0}, {x0, y1, z0}, {x0, y0, z1}, {x0, y1, z1}, n[1], n[2], 1);  // x−: y × z = +x
        add_patch(m, {x1, y0, z0}, {x1, y0, z1}, {x1, y1, z0}, {x1, y1, z1}, n[2], n[1], 2);  // x+: z × y = −x
        add_patch(m, {x0, y0, z0}, {x0, y0, z1}, {x1, y0, z0}, {x1, y0, z1}, n[2], n[0], 3);  // y−: z × x = +y
        add_patch(m, {x0, y1, z0}, {x1, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, n[0], n[2], 4);  // y+: x × z = −y
        return m;
      });
}

// ---- ESRI ASCII grid ----------------------------------------------------------------------

namespace {

struct Token {
  std::string_view text;
  int line;
};

std::vector<Token> tokenize(const std::string& s) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line, ++i;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == ',') {
      ++i;
    } else {
      const std::size_t j0 = i;
      while (i < s.size() && s[i] != '\0' && !std::strchr(" \t\r\n,", s[i])) ++i;
      if (i == j0) ++i;  // a NUL byte (the caller refuses those): never loop on it
      out.push_back({std::string_view(s).substr(j0, i - j0), line});
    }
  }
  return out;
}

bool parse_double(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

std::string read_whole(const std::string& path, const std::string& key) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, key, "no such file (or not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, key, "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TerrainMesh read_esri_ascii(const std::string& path, const std::string& key) {
  const std::string text = read_whole(path, key);
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(path, int(1 + std::count(text.begin(), text.begin() + long(nul), '\n')), key,
                     "NUL byte: not a text file (an ESRI ASCII grid is plain text)");
  const auto tok = tokenize(text);
  if (tok.empty()) throw InputError(path, 0, key, "empty file");
  // Header: "name value" pairs while the token starts with a letter.
  std::map<std::string, std::pair<double, int>> h;  // key → (value, line)
  std::size_t k = 0;
  static const char* known[] = {"ncols", "nrows", "xllcorner", "xllcenter", "yllcorner", "yllcenter", "cellsize", "nodata_value"};
  while (k < tok.size() && std::isalpha(static_cast<unsigned char>(tok[k].text.front()))) {
    std::string name(tok[k].text);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    // A letter-initial token that is a number ("nan", "inf") is a value, not a header key.
    double probe;
    if (parse_double(tok[k].text, probe)) break;
    const int line = tok[k].line;
    if (std::find_if(std::begin(known), std::end(known), [&](const char* n) { return name == n; }) == std::end(known))
      throw InputError(path, line, key, "unknown header key '" + std::string(tok[k].text) + "'");
    if (h.count(name)) throw InputError(path, line, key, "header key '" + name + "' given twice");
    if (k + 1 >= tok.size() || tok[k + 1].line != line)
      throw InputError(path, line, key, "header key '" + name + "' has no value");
    double v;
    if (!parse_double(tok[k + 1].text, v) || !std::isfinite(v))
      throw InputError(path, line, key, "header key '" + name + "': '" + std::string(tok[k + 1].text) + "' is not a finite number");
    h[name] = {v, line};
    k += 2;
  }
  for (const char* req : {"ncols", "nrows", "cellsize"})
    if (!h.count(req)) throw InputError(path, 0, key, std::string("missing header key '") + req + "'");
  for (const char* axis : {"x", "y"}) {
    const std::string c = std::string(axis) + "llcorner", m = std::string(axis) + "llcenter";
    if (!h.count(c) && !h.count(m)) throw InputError(path, 0, key, "missing header key '" + c + "' (or '" + m + "')");
    if (h.count(c) && h.count(m)) throw InputError(path, h[m].second, key, "both '" + c + "' and '" + m + "' given");
  }
  auto count = [&](const char* name) {
    const auto [v, line] = h[name];
    if (v != std::floor(v) || v < 2 || v > 1e8)
      throw InputError(path, line, key, std::string(name) + " must be an integer >= 2, got " + num(v));
    return long(v);
  };
  const long nc = count("ncols"), nr = count("nrows");
  const double cs = h["cellsize"].first;
  if (!(cs > 0)) throw InputError(path, h["cellsize"].second, key, "cellsize must be > 0, got " + num(cs));
  if (double(nc) * double(nr) > 2e8)
    throw InputError(path, 0, key, "grid of " + num(double(nc) * double(nr)) + " cells is too large");
  // Cell-centre coordinates of column 0 and of the southernmost row.
  const double x0 = h.count("xllcenter") ? h["xllcenter"].first : h["xllcorner"].first + 0.5 * cs;
  const double y0 = h.count("yllcenter") ? h["yllcenter"].first : h["yllcorner"].first + 0.5 * cs;
  const bool has_nodata = h.count("nodata_value") > 0;
  const double nodata = has_nodata ? h["nodata_value"].first : 0;

  const std::size_t expected = std::size_t(nc) * std::size_t(nr);
  const std::size_t found = tok.size() - k;
  if (found < expected)
    throw InputError(path, 0, key,
                     "expected " + std::to_string(expected) + " values (ncols × nrows = " + std::to_string(nc) + " × " +
                         std::to_string(nr) + "), found " + std::to_string(found));
  if (found > expected)
    throw InputError(path, tok[k + expected].line, key,
                     "more values than ncols × nrows = " + std::to_string(expected) + " (first extra: '" +
                         std::string(tok[k + expected].text) + "')");
  std::vector<double> zc(expected);
  std::vector<char> valid(expected, 1);
  for (std::size_t q = 0; q < expected; ++q) {
    const Token& t = tok[k + q];
    const long r = long(q) / nc, c = long(q) % nc;
    double v;
    if (!parse_double(t.text, v))
      throw InputError(path, t.line, key,
                       "value '" + std::string(t.text) + "' (row " + std::to_string(r + 1) + ", column " +
                           std::to_string(c + 1) + ") is not a number");
    if (has_nodata && v == nodata) {
      valid[q] = 0;
      continue;
    }
    if (!std::isfinite(v))
      throw InputError(path, t.line, key,
                       "value '" + std::string(t.text) + "' (row " + std::to_string(r + 1) + ", column " +
                           std::to_string(c + 1) + ") is not finite");
    zc[q] = v;
  }
  // Points are created when a triangle first uses them (cells surrounded by NODATA drop out).
  TerrainMesh m;
  std::vector<std::int64_t> pid(expected, -1);
  auto point = [&](long r, long c) {
    const std::size_t q = std::size_t(r * nc + c);
    if (pid[q] < 0) {
      pid[q] = std::int64_t(m.points());
      m.x.push_back(x0 + double(c) * cs);
      m.y.push_back(y0 + double(nr - 1 - r) * cs);
      m.z.push_back(zc[q]);
    }
    return pid[q];
  };
  for (long r = 0; r + 1 < nr; ++r)
    for (long c = 0; c + 1 < nc; ++c) {
      auto ok = [&](long rr, long cc) { return valid[std::size_t(rr * nc + cc)] != 0; };
      if (!ok(r, c) || !ok(r, c + 1) || !ok(r + 1, c) || !ok(r + 1, c + 1)) continue;
      // row r is north of row r+1: SW = (r+1, c), SE = (r+1, c+1), NE = (r, c+1), NW = (r, c)
      const auto sw = point(r + 1, c), se = point(r + 1, c + 1), ne = point(r, c + 1), nw = point(r, c);
      m.tri.insert(m.tri.end(), {sw, se, ne, sw, ne, nw});
      m.surface_id.insert(m.surface_id.end(), {0, 0});
    }
  if (m.triangles() == 0) throw InputError(path, 0, key, "no triangles: no square of four valid (non-NODATA) cells");
  validate_terrain(m, path, key);
  return m;
}

// ---- STL pre-check ------------------------------------------------------------------------

namespace {
// VTK's own guess (vtksys::SystemTools::DetectFileType, used by vtkSTLReader 9.1): binary when at
// least 5 % of the first 256 bytes are outside 0x20–0x7F, tab, CR, LF. The pre-check must agree
// with it, or VTK reads a file in the other format (garbage, or a huge allocation).
bool vtk_guesses_binary(const std::string& head) {
  const std::size_t n = std::min<std::size_t>(head.size(), 256);
  std::size_t odd = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (!((c >= 0x20 && c <= 0x7F) || c == '\t' || c == '\r' || c == '\n')) ++odd;
  }
  return n > 0 && double(odd) >= 0.05 * double(n);
}
}  // namespace

StlFormat check_stl_file(const std::string& path, const std::string& key) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, key, "no such file (or not a regular file)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, 0, key, "cannot read the file size");
  if (size == 0) throw InputError(path, 0, key, "empty file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, key, "cannot open file");
  std::string head(std::size_t(std::min<std::uintmax_t>(size, 1024)), '\0');
  in.read(head.data(), std::streamsize(head.size()));
  if (size >= 84) {
    const auto* b = reinterpret_cast<const unsigned char*>(head.data() + 80);
    const std::uint64_t n = std::uint64_t(b[0]) | std::uint64_t(b[1]) << 8 | std::uint64_t(b[2]) << 16 | std::uint64_t(b[3]) << 24;
    if (size == 84 + 50 * n) {
      if (n == 0) throw InputError(path, 0, key, "binary STL with no triangles");
      if (!vtk_guesses_binary(head))
        throw InputError(path, 0, key,
                         "binary STL whose first 256 bytes are text: VTK's reader would take it for an ASCII STL");
      return StlFormat::Binary;
    }
  }
  const auto first = head.find_first_not_of(" \t\r\n");
  const bool solid = first != std::string::npos && head.compare(first, 5, "solid") == 0;
  if (solid && (head.find("facet") != std::string::npos || head.find("endsolid") != std::string::npos)) {
    if (vtk_guesses_binary(head))
      throw InputError(path, 0, key,
                       "non-ASCII bytes in the first 256 bytes of an ASCII STL (VTK's reader would take it for a binary "
                       "STL); use plain ASCII in the solid name");
    return StlFormat::Ascii;
  }
  if (size < 84)
    throw InputError(path, 0, key,
                     "not an ASCII STL ('solid' … 'facet') and too short for a binary STL (" + std::to_string(size) +
                         " bytes < 84)");
  const auto* b = reinterpret_cast<const unsigned char*>(head.data() + 80);
  const std::uint64_t n = std::uint64_t(b[0]) | std::uint64_t(b[1]) << 8 | std::uint64_t(b[2]) << 16 | std::uint64_t(b[3]) << 24;
  throw InputError(path, 0, key,
                   "not an ASCII STL ('solid' … 'facet'), and as a binary STL its size " + std::to_string(size) +
                       " bytes != 84 + 50 × " + std::to_string(n) + " (the triangle count in its header)");
}

// ---- OBJ pre-check -------------------------------------------------------------------------

void check_obj_file(const std::string& path, const std::string& key) {
  const std::string text = read_whole(path, key);
  if (text.empty()) throw InputError(path, 0, key, "empty file");
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(path, int(1 + std::count(text.begin(), text.begin() + long(nul), '\n')), key,
                     "NUL byte: not a text file (an OBJ file is plain text)");
  // Pass 1: how many vertices, texture coordinates and normals the file defines.
  long nv = 0, nt = 0, nn = 0;
  std::istringstream a(text);
  std::string line;
  while (std::getline(a, line)) {
    if (line.rfind("v ", 0) == 0 || line.rfind("v\t", 0) == 0) ++nv;
    else if (line.rfind("vt", 0) == 0 && line.size() > 2 && std::isspace(static_cast<unsigned char>(line[2]))) ++nt;
    else if (line.rfind("vn", 0) == 0 && line.size() > 2 && std::isspace(static_cast<unsigned char>(line[2]))) ++nn;
  }
  // Pass 2: every face index in range (relative indices against what is defined so far).
  long sv = 0, st = 0, sn = 0;
  int ln = 0;
  std::istringstream b(text);
  while (std::getline(b, line)) {
    ++ln;
    if (line.rfind("v ", 0) == 0 || line.rfind("v\t", 0) == 0) ++sv;
    else if (line.rfind("vt", 0) == 0 && line.size() > 2 && std::isspace(static_cast<unsigned char>(line[2]))) ++st;
    else if (line.rfind("vn", 0) == 0 && line.size() > 2 && std::isspace(static_cast<unsigned char>(line[2]))) ++sn;
    if (!(line.size() > 1 && line[0] == 'f' && std::isspace(static_cast<unsigned char>(line[1])))) continue;
    std::istringstream w(line.substr(2));
    std::string corner;
    int corners = 0, form = -1;
    while (w >> corner) {
      ++corners;
      // The corner's form: v, v/vt, v//vn or v/vt/vn, the same for every corner of a face (VTK 9.1
      // dereferences a null normal or texture array when a face mixes them).
      const std::size_t s1 = corner.find('/'), s2 = s1 == std::string::npos ? s1 : corner.find('/', s1 + 1);
      const bool has_t = s1 != std::string::npos && (s2 == std::string::npos ? s1 + 1 < corner.size() : s2 > s1 + 1);
      const bool has_n = s2 != std::string::npos;
      if ((s1 != std::string::npos && !has_t && !has_n) || (has_n && s2 + 1 >= corner.size()) ||
          (has_n && corner.find('/', s2 + 1) != std::string::npos))
        throw InputError(path, ln, key, "face corner '" + corner + "' is not of the form v, v/vt, v//vn or v/vt/vn");
      const int this_form = (has_t ? 1 : 0) + (has_n ? 2 : 0);
      if (form >= 0 && this_form != form)
        throw InputError(path, ln, key, "face corner '" + corner + "' mixes forms (v, v/vt, v//vn, v/vt/vn) within one face");
      form = this_form;
      std::size_t pos = 0;
      for (int part = 0; part < 3 && pos <= corner.size(); ++part) {
        const std::size_t slash = corner.find('/', pos);
        const std::string idx = corner.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos);
        pos = slash == std::string::npos ? corner.size() + 1 : slash + 1;
        if (idx.empty()) {
          if (part == 0) throw InputError(path, ln, key, "face corner '" + corner + "' has no vertex index");
          continue;
        }
        long v = 0;
        const auto r = std::from_chars(idx.data(), idx.data() + idx.size(), v);
        if (r.ec != std::errc() || r.ptr != idx.data() + idx.size() || v == 0)
          throw InputError(path, ln, key, "face corner '" + corner + "': '" + idx + "' is not a nonzero integer index");
        const long total = part == 0 ? nv : part == 1 ? nt : nn, sofar = part == 0 ? sv : part == 1 ? st : sn;
        const bool ok = v > 0 ? v <= total : -v <= sofar;
        if (!ok)
          throw InputError(path, ln, key,
                           "face corner '" + corner + "' refers to " + (part == 0 ? "vertex" : part == 1 ? "texture coordinate" : "normal") +
                               " " + idx + ", but the file defines " + std::to_string(part == 0 ? nv : part == 1 ? nt : nn) +
                               (part == 0 ? " vertices" : part == 1 ? " texture coordinates (vt)" : " normals (vn)"));
      }
    }
    if (corners < 3) throw InputError(path, ln, key, "a face needs at least 3 corners");
  }
}

// ---- validation ---------------------------------------------------------------------------

void validate_terrain(const TerrainMesh& m, const std::string& path, const std::string& key) {
  if (m.triangles() == 0) throw InputError(path, 0, key, "no triangles");
  RB_CHECK(m.tri.size() == 3 * m.triangles() && m.y.size() == m.points() && m.z.size() == m.points(),
           "inconsistent terrain arrays");
  if (m.triangles() > max_terrain_triangles)
    throw InputError(path, 0, key, std::to_string(m.triangles()) + " triangles, more than " + std::to_string(max_terrain_triangles));
  for (std::size_t p = 0; p < m.points(); ++p)
    if (!std::isfinite(m.x[p]) || !std::isfinite(m.y[p]) || !std::isfinite(m.z[p]))
      throw InputError(path, 0, key,
                       "point " + std::to_string(p) + " has a non-finite coordinate (" + num(m.x[p]) + ", " + num(m.y[p]) +
                           ", " + num(m.z[p]) + ")");
  for (std::size_t i = 0; i < m.tri.size(); ++i)
    if (m.tri[i] < 0 || std::size_t(m.tri[i]) >= m.points())
      throw InputError(path, 0, key,
                       "triangle " + std::to_string(i / 3) + " refers to point " + std::to_string(m.tri[i]) + " of " +
                           std::to_string(m.points()));
  const BoundingBox b = m.bounds();
  const double d = norm(sub(b.hi, b.lo));
  for (std::size_t t = 0; t < m.triangles(); ++t)
    if (!(m.area(t) > 1e-14 * d * d))
      throw InputError(path, 0, key, "triangle " + std::to_string(t) + " has zero area (repeated or collinear points)");
}

// ---- output -------------------------------------------------------------------------------

void write_terrain(FieldSink& sink, const TerrainMesh& m, const std::string& name) {
  std::vector<double> sid(m.triangles()), nx(m.triangles()), ny(m.triangles()), nz(m.triangles());
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    const Vec3 n = m.normal(t);
    sid[t] = double(m.surface_id[t]);
    nx[t] = n[0], ny[t] = n[1], nz[t] = n[2];
  }
  MeshPiece p;
  p.name = name;
  p.cell_type = MeshPiece::CellType::Triangle;
  p.x = m.x, p.y = m.y, p.z = m.z;
  p.connectivity = m.tri;
  p.cell_data.push_back({"surface_id", {std::span<const double>(sid)}});
  p.cell_data.push_back({"normal", {std::span<const double>(nx), std::span<const double>(ny), std::span<const double>(nz)}});
  sink.mesh(p);
}

}  // namespace rb::lagrange
