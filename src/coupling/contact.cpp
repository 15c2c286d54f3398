// riverblock — penalty contact with Coulomb friction. Method and equations: contact.hpp,
// docs/contact.md.
#include "coupling/contact.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <iterator>
#include <limits>
#include <numbers>
#include <spdlog/spdlog.h>

#include "core/case.hpp"
#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"
#include "core/union_find.hpp"

namespace rb::coupling {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint8_t kVertexFace = 0, kEdgeEdge = 1, kVertexTerrain = 2, kEdgeTerrain = 3;
// face_uv: a vertex up to this fraction of the face's size outside it keeps its point.
constexpr double kFaceTol = 1e-2;
// Steps a node keeps its largest contact stiffness after its last point (compute_forces).
constexpr std::int64_t kHoldSteps = 100;

// Block faces by corner (hex node order), counter-clockwise seen from outside:
// 0 z−, 1 z+, 2 y−, 3 x+, 4 y+, 5 x−.
constexpr int kFace[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
// Block edges by corner, and their two adjacent faces.
constexpr int kEdge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
constexpr int kEdgeFaces[12][2] = {{0, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 2}, {1, 3}, {1, 4}, {1, 5}, {2, 5}, {2, 3}, {3, 4}, {4, 5}};

// The face across edge k of face f (the edge from corner kFace[f][k] to kFace[f][(k + 1) % 4]).
constexpr int side_face(int f, int k) {
  const int c0 = kFace[f][k], c1 = kFace[f][(k + 1) % 4];
  for (int g = 0; g < 6; ++g) {
    if (g == f) continue;
    int hits = 0;
    for (int j = 0; j < 4; ++j) hits += (kFace[g][j] == c0 || kFace[g][j] == c1) ? 1 : 0;
    if (hits == 2) return g;
  }
  return -1;
}

struct V3 {
  double x, y, z;
};
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// n on the shorter great-circle arc from a to b (n ⟂ the arc's axis by construction): strictly
// inside, so that parallel faces (an arc end point) never make an edge–edge axis.
inline bool in_arc(V3 n, V3 a, V3 b) {
  const V3 ab = cross(a, b);
  const double eps = 1e-9 * dot(ab, ab);
  return dot(cross(a, n), ab) > eps && dot(cross(n, b), ab) > eps;
}

// Closest points of segments p0 + s d1 and q0 + t d2, s, t ∈ [0, 1] (Ericson §5.1.9).
void closest_segments(V3 p0, V3 d1, V3 q0, V3 d2, double& s, double& t) {
  const V3 r = p0 - q0;
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r), c = dot(d1, r), b = dot(d1, d2);
  const double den = a * e - b * b;
  s = den > 1e-14 * a * e ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0, s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1, s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

// Closest point q of the triangle (a, b, c) to p (Ericson, Real-Time Collision Detection §5.1.5)
// and the feature it lies on: 0 the face, 1 + k the edge k (from vertex k to vertex k + 1 mod 3),
// 4 + v the vertex v.
int closest_on_triangle(V3 p, V3 a, V3 b, V3 c, V3& q) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return q = a, 4;
  const V3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return q = b, 5;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return q = a + (d1 / (d1 - d3)) * ab, 1;
  const V3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return q = c, 6;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return q = a + (d2 / (d2 - d6)) * ac, 3;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), 2;
  const double den = 1 / (va + vb + vc);
  return q = a + (vb * den) * ab + (vc * den) * ac, 0;
}

}  // namespace

double damping_ratio_from_restitution(double e) {
  if (!(e < 1.0)) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double contact_step_factor(double g, double kp, double S) { return std::sqrt(g / (g + S * kp)); }

ContactOptions contact_options(const ContactConfig* c) {
  ContactOptions o;
  if (!c) return o;
  o.penalty_factor = c->penalty_factor;
  o.friction_block_block = c->friction_block_block;
  o.friction_block_terrain = c->friction_block_terrain;
  o.restitution_block_block = c->restitution_block_block;
  o.restitution_block_terrain = c->restitution_block_terrain;
  o.skin = c->skin;
  return o;
}

void Contact::Points::push(std::int64_t ka, std::int64_t kb, std::uint8_t kd, std::uint8_t n_a,
                           const std::int64_t* nodes_a, const double* weights_a, std::uint8_t n_b,
                           const std::int64_t* nodes_b, const double* weights_b, double n_x, double n_y, double n_z,
                           double d, double p_x, double p_y, double p_z, double kp, double mu_, double m,
                           std::int32_t manifold_id, std::int32_t block_a) {
  key_a.push_back(ka), key_b.push_back(kb);
  kind.push_back(kd), na.push_back(n_a), nb.push_back(n_b);
  for (int q = 0; q < 4; ++q) {
    node_a.push_back(q < n_a ? nodes_a[q] : 0), w_a.push_back(q < n_a ? weights_a[q] : 0.0);
    node_b.push_back(q < n_b ? nodes_b[q] : 0), w_b.push_back(q < n_b ? weights_b[q] : 0.0);
  }
  nx.push_back(n_x), ny.push_back(n_y), nz.push_back(n_z), depth.push_back(d);
  px.push_back(p_x), py.push_back(p_y), pz.push_back(p_z);
  k.push_back(kp), mu.push_back(mu_), m_eff.push_back(m);
  manifold.push_back(manifold_id), block.push_back(block_a);
  sx.push_back(0), sy.push_back(0), sz.push_back(0);
  matched.push_back(0);
  ddot.push_back(0), fd.push_back(0), ddot_prev.push_back(0), fd_prev.push_back(0), has_prev.push_back(0);
  lat.push_back(0), face.push_back(kNoFace), partner.push_back(-1), off.push_back(0);
}

void Contact::Points::clear() {
  for (auto* v : {&key_a, &key_b, &node_a, &node_b}) v->clear();
  for (auto* v : {&kind, &na, &nb, &matched, &has_prev, &lat, &face}) v->clear();
  for (auto* v : {&w_a, &w_b, &nx, &ny, &nz, &depth, &px, &py, &pz, &k, &mu, &m_eff, &sx, &sy, &sz, &ddot, &fd,
                  &ddot_prev, &fd_prev, &off})
    v->clear();
  manifold.clear(), block.clear(), partner.clear();
}

void Contact::Points::keep(const std::vector<std::uint8_t>& mask) {
  const std::size_t n = size();
  const auto compact = [&](auto& v, std::size_t per) {
    if (v.size() != per * n) return;  // a list the checkpoint does not hold (rebuilt by the next step)
    std::size_t o = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (mask[i])
        for (std::size_t q = 0; q < per; ++q) v[o++] = v[per * i + q];
    v.resize(o);
  };
  for (auto* v : {&key_a, &key_b}) compact(*v, 1);
  for (auto* v : {&node_a, &node_b}) compact(*v, 4);
  for (auto* v : {&w_a, &w_b}) compact(*v, 4);
  for (auto* v : {&kind, &na, &nb, &matched, &has_prev, &lat, &face}) compact(*v, 1);
  for (auto* v : {&nx, &ny, &nz, &depth, &px, &py, &pz, &k, &mu, &m_eff, &sx, &sy, &sz, &ddot, &fd, &ddot_prev,
                  &fd_prev, &off})
    compact(*v, 1);
  // A residual's partner is an index into these points: renumber it (−1 where the partner is dropped),
  // or a kept residual whose manifold follows a dropped one would name another point.
  if (partner.size() == n) {
    std::vector<std::int32_t> to(n, -1);
    std::int32_t o = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (mask[i]) to[i] = o++;
    for (auto& q : partner)
      if (q >= 0) q = std::size_t(q) < n ? to[std::size_t(q)] : -1;
  }
  for (auto* v : {&manifold, &block, &partner}) compact(*v, 1);
}

Contact::Contact(MPI_Comm comm, std::shared_ptr<lagrange::Solids> solids,
                 std::vector<lagrange::StVenantKirchhoff> materials, lagrange::TerrainMesh terrain,
                 const ContactOptions& options)
    : comm_(comm), solids_(std::move(solids)), terrain_(std::move(terrain)), opt_(options) {
  RB_CHECK(solids_, "contact: no solids");
  MPI_Comm_rank(comm_, &rank_);
  RB_CHECK(opt_.penalty_factor > 0 && opt_.tangential_ratio > 0,
           "contact: penalty factor " << opt_.penalty_factor << " and k_t/k_p " << opt_.tangential_ratio
                                      << " must be > 0");
  RB_CHECK(opt_.friction_block_block >= 0 && opt_.friction_block_terrain >= 0, "contact: friction must be >= 0");
  RB_CHECK(opt_.restitution_block_block > 0 && opt_.restitution_block_block <= 1 &&
               opt_.restitution_block_terrain > 0 && opt_.restitution_block_terrain <= 1,
           "contact: restitution must be in (0, 1]");
  zeta_bb_ = damping_ratio_from_restitution(opt_.restitution_block_block);
  zeta_bt_ = damping_ratio_from_restitution(opt_.restitution_block_terrain);
  if (terrain_.triangles() > 0) terrain_lo_z_ = terrain_.bounds().lo[2];

  const lagrange::BlockMesh& m = solids_->mesh();
  const std::size_t nb = m.blocks();
  const auto mass = solids_->nodal_mass();
  node0_.resize(nb), lx_.resize(nb), ly_.resize(nb), lz_.resize(nb);
  kp_.resize(nb), side_.resize(nb), mass_.resize(nb), face_area_.resize(6 * nb), ext_.resize(nb);
  surf_first_.assign(nb + 1, 0);
  double min_side = kInf, max_extent = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const auto e0 = std::size_t(m.block_first_elem[b]), e1 = std::size_t(m.block_first_elem[b + 1]);
    const std::int64_t* h = m.hex.data() + 8 * e0;
    const std::int64_t n0 = h[0];
    const long nx = long(h[3] - h[0] - 1);
    const long ny = nx >= 1 ? long((h[4] - h[0]) / (nx + 1) - 1) : 0;
    const long ne = long(e1 - e0);
    const long nz = nx >= 1 && ny >= 1 ? ne / (nx * ny) : 0;
    const std::int64_t last = n0 + std::int64_t((nx + 1) * (ny + 1) * (nz + 1)) - 1;
    RB_CHECK(h[1] - h[0] == 1 && nx >= 1 && ny >= 1 && nz >= 1 && nx * ny * nz == ne &&
                 m.hex[8 * (e1 - 1) + 6] == last,
             "contact: block " << b << " is not a lattice of hexahedra as BlockMesh::add_brick / add_source_rock "
                                  "build them");
    node0_[b] = n0, lx_[b] = nx, ly_[b] = ny, lz_[b] = nz;
    double M = 0;
    for (std::int64_t n = n0; n <= last; ++n) M += mass[std::size_t(n)];
    mass_[b] = M;
    // Reference corners.
    V3 c[8];
    for (int k = 0; k < 8; ++k) {
      long i, j, l;
      corner_lattice(b, k, i, j, l);
      const auto n = std::size_t(lattice_node(b, i, j, l));
      c[k] = {m.X[n], m.Y[n], m.Z[n]};
    }
    const double a = std::sqrt(dot(c[1] - c[0], c[1] - c[0])), bb = std::sqrt(dot(c[3] - c[0], c[3] - c[0])),
                 cc = std::sqrt(dot(c[4] - c[0], c[4] - c[0]));
    side_[b] = std::min({a, bb, cc});
    ext_[b] = std::max({a, bb, cc});
    min_side = std::min(min_side, side_[b]);
    max_extent = std::max(max_extent, std::sqrt(a * a + bb * bb + cc * cc));
    for (int f = 0; f < 6; ++f) {
      const V3 d = cross(c[kFace[f][2]] - c[kFace[f][0]], c[kFace[f][3]] - c[kFace[f][1]]);
      face_area_[6 * b + std::size_t(f)] = 0.5 * std::sqrt(dot(d, d));
    }
    const auto& law = materials.at(std::size_t(m.elem_material[e0]));
    const double K = law.lambda_Pa + 2.0 / 3.0 * law.mu_Pa;
    const double Ve = a * bb * cc / double(ne);
    kp_[b] = opt_.penalty_factor * K * std::cbrt(Ve);
    // Surface nodes of the lattice.
    for (long l = 0; l <= nz; ++l)
      for (long j = 0; j <= ny; ++j)
        for (long i = 0; i <= nx; ++i)
          if (i == 0 || i == nx || j == 0 || j == ny || l == 0 || l == nz) surf_nodes_.push_back(lattice_node(b, i, j, l));
    surf_first_[b + 1] = std::int64_t(surf_nodes_.size());
  }
  skin_ = opt_.skin > 0 ? opt_.skin : (nb > 0 ? 0.2 * min_side : 0.0);
  cx_.resize(8 * nb), cy_.resize(8 * nb), cz_.resize(8 * nb);
  fnx_.resize(6 * nb), fny_.resize(6 * nb), fnz_.resize(6 * nb), fo_.resize(6 * nb);
  fw_.resize(6 * nb), bw_.resize(nb);
  fcx_.resize(6 * nb), fcy_.resize(6 * nb), fcz_.resize(6 * nb), fr2_.resize(6 * nb);
  ex_.resize(12 * nb), ey_.resize(12 * nb), ez_.resize(12 * nb);
  box_.resize(nb), vbox_.resize(nb);
  node_k_.assign(m.nodes(), 0.0), node_c_.assign(m.nodes(), 0.0);
  sum_hi_.assign(kSums * m.nodes(), 0.0), sum_lo_.assign(kSums * m.nodes(), 0.0), sum_mark_.assign(m.nodes(), 0);
  node_manifolds_.assign(m.nodes(), 0), node_last_manifold_.assign(m.nodes(), -1);
  node_kmem_.assign(m.nodes(), 0.0), node_cmem_.assign(m.nodes(), 0.0);
  node_loaded_.assign(m.nodes(), 0);

  // Terrain: normals, offsets, feature edges (boundary, or convex ridge above 1°).
  const std::size_t nt = terrain_.triangles();
  tnx_.resize(nt), tny_.resize(nt), tnz_.resize(nt), to_.resize(nt);
  tfeature_.assign(nt, 0);
  tarc_x_.assign(3 * nt, 0), tarc_y_.assign(3 * nt, 0), tarc_z_.assign(3 * nt, 0);
  tepn_x_.assign(3 * nt, 0), tepn_y_.assign(3 * nt, 0), tepn_z_.assign(3 * nt, 0);
  vpn_x_.assign(terrain_.points(), 0), vpn_y_.assign(terrain_.points(), 0), vpn_z_.assign(terrain_.points(), 0);
  vbnd_.assign(terrain_.points(), 0);
  tpiece_.assign(nt, 0);
  tbnd_.assign(nt, 0);
  tin_x_.assign(3 * nt, 0), tin_y_.assign(3 * nt, 0), tin_z_.assign(3 * nt, 0);
  auto tp = [&](std::size_t t, int v) {
    const auto id = std::size_t(terrain_.tri[3 * t + std::size_t(v)]);
    return V3{terrain_.x[id], terrain_.y[id], terrain_.z[id]};
  };
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3 n = terrain_.normal(t);
    tnx_[t] = n[0], tny_[t] = n[1], tnz_[t] = n[2];
    to_[t] = dot({n[0], n[1], n[2]}, tp(t, 0));
  }
  if (nb > 0 && nt > 0) {
    struct E {
      std::int64_t p, q;
      std::int32_t t, k;
    };
    std::vector<E> edges;
    edges.reserve(3 * nt);
    for (std::size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) {
        const std::int64_t p = terrain_.tri[3 * t + std::size_t(k)], q = terrain_.tri[3 * t + std::size_t((k + 1) % 3)];
        edges.push_back({std::min(p, q), std::max(p, q), std::int32_t(t), k});
      }
    std::sort(edges.begin(), edges.end(), [](const E& a, const E& b) { return a.p != b.p ? a.p < b.p : a.q < b.q; });
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i;
      while (j < edges.size() && edges[j].p == edges[i].p && edges[j].q == edges[i].q) ++j;
      const auto t1 = std::size_t(edges[i].t);
      const int k1 = edges[i].k;
      const V3 n1{tnx_[t1], tny_[t1], tnz_[t1]};
      const V3 a = tp(t1, k1), b = tp(t1, (k1 + 1) % 3), opp = tp(t1, (k1 + 2) % 3);
      V3 other{0, 0, 0};
      bool feature = false;
      if (j - i == 1) {
        // Boundary: the arc runs from n to the outward in-plane perpendicular.
        V3 out = cross(b - a, n1);
        if (dot(out, opp - a) > 0) out = -out;
        const double l = std::sqrt(dot(out, out));
        if (l > 0) other = (1.0 / l) * out, feature = true;
      } else if (j - i == 2) {
        const auto t2 = std::size_t(edges[i + 1].t);
        const int k2 = edges[i + 1].k;
        const V3 n2{tnx_[t2], tny_[t2], tnz_[t2]};
        const V3 opp2 = tp(t2, (k2 + 2) % 3);
        if (dot(n1, n2) < std::cos(std::numbers::pi / 180) && dot(n1, opp2 - a) < 0) other = n2, feature = true;
      }
      if (feature) {
        tfeature_[t1] = std::uint8_t(tfeature_[t1] | (1u << k1));
        tarc_x_[3 * t1 + std::size_t(k1)] = other.x;
        tarc_y_[3 * t1 + std::size_t(k1)] = other.y;
        tarc_z_[3 * t1 + std::size_t(k1)] = other.z;
      }
      // Pseudo-normal of a manifold edge: the sum of its two faces' normals (its sign test is
      // exact for the closest points on the edge). A boundary or non-manifold edge has none
      // (zero), and its end points none either.
      if (j - i == 2) {
        const auto t2 = std::size_t(edges[i + 1].t);
        const int k2 = edges[i + 1].k;
        const V3 pn{tnx_[t1] + tnx_[t2], tny_[t1] + tny_[t2], tnz_[t1] + tnz_[t2]};
        for (const std::size_t j3 : {3 * t1 + std::size_t(k1), 3 * t2 + std::size_t(k2)})
          tepn_x_[j3] = pn.x, tepn_y_[j3] = pn.y, tepn_z_[j3] = pn.z;
      } else {
        // A boundary (or non-manifold) edge: the terrain's open rim. Its inward in-plane unit
        // perpendicular, towards the triangle's third vertex, for the rim depth of the nodes below.
        vbnd_[std::size_t(edges[i].p)] = 1, vbnd_[std::size_t(edges[i].q)] = 1;
        for (std::size_t q = i; q < j; ++q) {
          const auto tt = std::size_t(edges[q].t);
          const int kk = edges[q].k;
          const V3 ea = tp(tt, kk), ab = tp(tt, (kk + 1) % 3) - ea, c = tp(tt, (kk + 2) % 3);
          V3 in = cross(V3{tnx_[tt], tny_[tt], tnz_[tt]}, ab);
          if (dot(in, c - ea) < 0) in = -in;
          const double l = std::sqrt(dot(in, in));
          if (!(l > 0)) continue;
          in = (1.0 / l) * in;
          tbnd_[tt] = std::uint8_t(tbnd_[tt] | (1u << kk));
          const std::size_t j3 = 3 * tt + std::size_t(kk);
          tin_x_[j3] = in.x, tin_y_[j3] = in.y, tin_z_[j3] = in.z;
        }
      }
      i = j;
    }
    // Angle-weighted vertex pseudo-normals (Bærentzen & Aanæs, IEEE TVCG 11 (2005) 243), and
    // the connected pieces of the welded surface: each piece bounds its own solid.
    UnionFind pieces(terrain_.points());
    for (std::size_t t = 0; t < nt; ++t)
      for (int v = 0; v < 3; ++v) {
        const V3 a = tp(t, v), e1 = tp(t, (v + 1) % 3) - a, e2 = tp(t, (v + 2) % 3) - a;
        const double c = dot(e1, e2) / std::sqrt(dot(e1, e1) * dot(e2, e2));
        const double angle = std::acos(std::clamp(c, -1.0, 1.0));
        const auto id = std::size_t(terrain_.tri[3 * t + std::size_t(v)]);
        vpn_x_[id] += angle * tnx_[t], vpn_y_[id] += angle * tny_[t], vpn_z_[id] += angle * tnz_[t];
        pieces.unite(terrain_.tri[3 * t + std::size_t(v)], terrain_.tri[3 * t + std::size_t((v + 1) % 3)]);
      }
    for (std::size_t t = 0; t < nt; ++t) tpiece_[t] = std::int32_t(pieces.find(terrain_.tri[3 * t]));
    tgrid_ = TriangleGrid(terrain_, max_extent + skin_);
  }
  // The state x(0): points and penalty energy for the first ledger row (no force applied).
  if (nb > 0) {
    update_geometry();
    build_lists();
    StepContext s0;
    compute_forces(s0);
  }
}

// ---- lattice helpers ------------------------------------------------------------------------------

std::int64_t Contact::lattice_node(std::size_t b, long i, long j, long k) const {
  return node0_[b] + std::int64_t(i + (lx_[b] + 1) * (j + (ly_[b] + 1) * k));
}

void Contact::corner_lattice(std::size_t b, int c, long& i, long& j, long& k) const {
  i = (c == 1 || c == 2 || c == 5 || c == 6) ? lx_[b] : 0;
  j = (c == 2 || c == 3 || c == 6 || c == 7) ? ly_[b] : 0;
  k = c >= 4 ? lz_[b] : 0;
}

void Contact::edge_nodes(std::size_t b, int e, double t, std::int64_t nodes[2], double w[2]) const {
  long a[3], c[3];
  corner_lattice(b, kEdge[e][0], a[0], a[1], a[2]);
  corner_lattice(b, kEdge[e][1], c[0], c[1], c[2]);
  long step[3], n = 0;
  for (int d = 0; d < 3; ++d) {
    const long diff = c[d] - a[d];
    n += diff < 0 ? -diff : diff;
    step[d] = diff > 0 ? 1 : diff < 0 ? -1 : 0;
  }
  const long seg = std::min(long(t * double(n)), n - 1);
  const double tt = std::clamp(t * double(n) - double(seg), 0.0, 1.0);
  nodes[0] = lattice_node(b, a[0] + seg * step[0], a[1] + seg * step[1], a[2] + seg * step[2]);
  nodes[1] = lattice_node(b, a[0] + (seg + 1) * step[0], a[1] + (seg + 1) * step[1], a[2] + (seg + 1) * step[2]);
  w[0] = 1 - tt, w[1] = tt;
}

bool Contact::face_uv(std::size_t b, int f, const double p[3], double& u, double& v) const {
  const std::size_t o = 8 * b;
  auto C = [&](int k) {
    const std::size_t i = o + std::size_t(kFace[f][k]);
    return V3{cx_[i], cy_[i], cz_[i]};
  };
  const V3 c0 = C(0), e1 = C(1) - c0, e3 = C(3) - c0, h = c0 - C(1) + C(2) - C(3), q = V3{p[0], p[1], p[2]} - c0;
  u = dot(q, e1) / dot(e1, e1);
  v = dot(q, e3) / dot(e3, e3);
  for (int it = 0; it < 3; ++it) {
    // Gauss–Newton on x(u, v) = c0 + u e1 + v e3 + u v h ≈ p.
    const V3 r = u * e1 + v * e3 + (u * v) * h - q;
    const V3 ju = e1 + v * h, jv = e3 + u * h;
    const double a11 = dot(ju, ju), a12 = dot(ju, jv), a22 = dot(jv, jv), b1 = -dot(ju, r), b2 = -dot(jv, r);
    const double det = a11 * a22 - a12 * a12;
    if (!(std::abs(det) > 0)) break;
    const double du = (a22 * b1 - a12 * b2) / det, dv = (a11 * b2 - a12 * b1) / det;
    u += du, v += dv;
    // The start is exact for a parallelogram; each step cuts the error by about the face's warp
    // over its size (≤ 1e-3 for elastic rock), so one step usually reaches round-off.
    if (std::abs(du) + std::abs(dv) < 1e-13) break;
  }
  // A vertex up to 1 % of the face size outside the face keeps its point (bilinear extrapolation).
  // At 1e-3 the corners that neighbouring blocks of a packed lattice share with the face's edges
  // dropped in and out of contact at finite depth as the blocks rocked: the force jumped between
  // steps and the frictionless sliding 1000-block cube gained energy exponentially (rotational
  // energy ×10 per 0.2 s after 0.6 s); at 1e-2 (and 5e-2) it slides at g sin θ to 1e-4 with a
  // balance error of 3e-7 (docs/contact.md).
  constexpr double tol = kFaceTol;
  return u >= -tol && u <= 1 + tol && v >= -tol && v <= 1 + tol;
}

void Contact::face_weights(std::size_t b, int f, double u, double v, std::int64_t nodes[4], double w[4]) const {
  long c0[3], c1[3], c3[3];
  corner_lattice(b, kFace[f][0], c0[0], c0[1], c0[2]);
  corner_lattice(b, kFace[f][1], c1[0], c1[1], c1[2]);
  corner_lattice(b, kFace[f][3], c3[0], c3[1], c3[2]);
  long su[3], sv[3], nu = 0, nv = 0;
  for (int d = 0; d < 3; ++d) {
    const long du = c1[d] - c0[d], dv = c3[d] - c0[d];
    nu += du < 0 ? -du : du, nv += dv < 0 ? -dv : dv;
    su[d] = du > 0 ? 1 : du < 0 ? -1 : 0;
    sv[d] = dv > 0 ? 1 : dv < 0 ? -1 : 0;
  }
  // Not clamped: a vertex just outside the face (within the 1e-3 tolerance) gets the bilinear
  // extrapolation (weights summing to 1, slightly negative ones), so that the reaction acts at the
  // vertex's own projection and the pair of forces is collinear (no spurious couple).
  const long p = std::clamp(long(std::floor(u * double(nu))), 0L, nu - 1);
  const long q = std::clamp(long(std::floor(v * double(nv))), 0L, nv - 1);
  const double uu = u * double(nu) - double(p), vv = v * double(nv) - double(q);
  auto node = [&](long a, long c) {
    return lattice_node(b, c0[0] + a * su[0] + c * sv[0], c0[1] + a * su[1] + c * sv[1], c0[2] + a * su[2] + c * sv[2]);
  };
  nodes[0] = node(p, q), nodes[1] = node(p + 1, q), nodes[2] = node(p + 1, q + 1), nodes[3] = node(p, q + 1);
  w[0] = (1 - uu) * (1 - vv), w[1] = uu * (1 - vv), w[2] = uu * vv, w[3] = (1 - uu) * vv;
}

double Contact::node_area(std::size_t b, std::int64_t node, int f) const {
  long c0[3], c1[3], c3[3];
  corner_lattice(b, kFace[f][0], c0[0], c0[1], c0[2]);
  corner_lattice(b, kFace[f][1], c1[0], c1[1], c1[2]);
  corner_lattice(b, kFace[f][3], c3[0], c3[1], c3[2]);
  const std::int64_t local = node - node0_[b];
  const long n1 = lx_[b] + 1, n2 = ly_[b] + 1;
  const long at[3] = {long(local % n1), long((local / n1) % n2), long(local / (n1 * n2))};
  double count = 1;
  long cells = 1;
  for (int d = 0; d < 3; ++d) {
    const bool along_u = c1[d] != c0[d], along_v = c3[d] != c0[d];
    if (!along_u && !along_v) {
      if (at[d] != c0[d]) return 0.0;  // not on this face
      continue;
    }
    const long n = std::abs(along_u ? c1[d] - c0[d] : c3[d] - c0[d]);
    cells *= n;
    count *= (at[d] > 0 && at[d] < n) ? 2.0 : 1.0;
  }
  return face_area_[6 * b + std::size_t(f)] / double(cells) * count / 4.0;
}

// ---- geometry and Verlet lists ------------------------------------------------------------------

void Contact::update_geometry() {
  for (std::size_t b = 0; b < node0_.size(); ++b) block_geometry(b);
}

// The blocks whose geometry the narrow phase reads: both blocks of every listed pair not bonded
// (and, distributed, evaluated by this rank), and this rank's blocks listed with terrain
// triangles. Between list rebuilds only they are updated (session 13): the bonded k = 19 rock spent
// 10 % of its step on the geometry of 8000 blocks of which only the base layer touches anything,
// and on 2 ranks every rank updated every block. A block that becomes active gets its geometry at once.
void Contact::refresh_active(bool geometry_is_current) {
  const std::size_t nb = node0_.size();
  geom_was_active_.swap(geom_active_);
  geom_was_active_.resize(nb, 0);
  geom_active_.assign(nb, 0);
  for (std::size_t p = 0; p < bb_pairs_.size(); ++p) {
    const auto [a, b] = bb_pairs_[p];
    if (!bb_excluded_[p] && evaluates_pair(a, b)) geom_active_[std::size_t(a)] = 1, geom_active_[std::size_t(b)] = 1;
  }
  for (const auto& [b, t] : bt_pairs_)
    if (own_block(b)) geom_active_[std::size_t(b)] = 1;
  active_blocks_.clear();
  for (std::size_t b = 0; b < nb; ++b)
    if (geom_active_[b]) {
      active_blocks_.push_back(std::int32_t(b));
      if (!geometry_is_current && !geom_was_active_[b]) block_geometry(b);
    }
}

void Contact::block_geometry(std::size_t b) {
  const auto x = solids_->positions();
  const double h = 0.5 * skin_;
  for (int c = 0; c < 8; ++c) {
    long i, j, k;
    corner_lattice(b, c, i, j, k);
    const auto n = std::size_t(lattice_node(b, i, j, k));
    cx_[8 * b + std::size_t(c)] = x.x[n], cy_[8 * b + std::size_t(c)] = x.y[n], cz_[8 * b + std::size_t(c)] = x.z[n];
  }
  double bw = 0;
  for (int f = 0; f < 6; ++f) {
    auto C = [&](int k) {
      const std::size_t i = 8 * b + std::size_t(kFace[f][k]);
      return V3{cx_[i], cy_[i], cz_[i]};
    };
    V3 n = cross(C(2) - C(0), C(3) - C(1));
    n = (1.0 / std::sqrt(dot(n, n))) * n;
    const V3 cen = 0.25 * (C(0) + C(1) + C(2) + C(3));
    const std::size_t i = 6 * b + std::size_t(f);
    fnx_[i] = n.x, fny_[i] = n.y, fnz_[i] = n.z, fo_[i] = dot(n, cen);
    // Warp: the corners' distance from the mean plane; the bilinear face lies within ± it.
    double w = 0;
    for (int k = 0; k < 4; ++k) w = std::max(w, std::abs(dot(n, C(k)) - fo_[i]));
    fw_[i] = w, bw = std::max(bw, w);
    double r2 = 0;  // the corners' largest squared distance from the centroid
    for (int k = 0; k < 4; ++k) {
      const V3 r = C(k) - cen;
      r2 = std::max(r2, dot(r, r));
    }
    fcx_[i] = cen.x, fcy_[i] = cen.y, fcz_[i] = cen.z, fr2_[i] = r2;
  }
  bw_[b] = bw;
  for (int e = 0; e < 12; ++e) {
    const std::size_t f1 = 6 * b + std::size_t(kEdgeFaces[e][0]), f2 = 6 * b + std::size_t(kEdgeFaces[e][1]);
    const V3 X = cross(V3{fnx_[f2], fny_[f2], fnz_[f2]}, V3{fnx_[f1], fny_[f1], fnz_[f1]});
    ex_[12 * b + std::size_t(e)] = X.x, ey_[12 * b + std::size_t(e)] = X.y, ez_[12 * b + std::size_t(e)] = X.z;
  }
  double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  for (std::int64_t s = surf_first_[b]; s < surf_first_[b + 1]; ++s) {
    const auto n = std::size_t(surf_nodes_[std::size_t(s)]);
    lo[0] = std::min(lo[0], x.x[n]), hi[0] = std::max(hi[0], x.x[n]);
    lo[1] = std::min(lo[1], x.y[n]), hi[1] = std::max(hi[1], x.y[n]);
    lo[2] = std::min(lo[2], x.z[n]), hi[2] = std::max(hi[2], x.z[n]);
  }
  box_.lo_x[b] = lo[0], box_.lo_y[b] = lo[1], box_.lo_z[b] = lo[2];
  box_.hi_x[b] = hi[0], box_.hi_y[b] = hi[1], box_.hi_z[b] = hi[2];
  vbox_.lo_x[b] = lo[0] - h, vbox_.lo_y[b] = lo[1] - h, vbox_.lo_z[b] = lo[2] - h;
  vbox_.hi_x[b] = hi[0] + h, vbox_.hi_y[b] = hi[1] + h, vbox_.hi_z[b] = hi[2] + h;
}

void Contact::build_lists() {
  grid_.find_pairs(vbox_, bb_pairs_);
  sep_axis_.assign(bb_pairs_.size(), kNoAxis);
  bb_excluded_stale_ = true;
  bt_pairs_.clear();
  if (!tgrid_.empty())
    for (std::size_t b = 0; b < node0_.size(); ++b) {
      query_.clear();
      const double lo[3] = {vbox_.lo_x[b], vbox_.lo_y[b], vbox_.lo_z[b]};
      const double hi[3] = {vbox_.hi_x[b], vbox_.hi_y[b], vbox_.hi_z[b]};
      tgrid_.query(lo, hi, query_);
      std::sort(query_.begin(), query_.end());
      for (const auto t : query_) bt_pairs_.emplace_back(std::int32_t(b), t);
    }
  const auto x = solids_->positions();
  x_build_.assign(x.x.begin(), x.x.end());
  y_build_.assign(x.y.begin(), x.y.end());
  z_build_.assign(x.z.begin(), x.z.end());
  built_ = true;
  ++list_epoch_;
  ++stats_.rebuilds;
}

// ---- narrow phase -----------------------------------------------------------------------------------

double Contact::face_depth(std::size_t b, int f, const double p[3], double u, double v, std::int64_t nodes[4],
                           double w[4]) const {
  const auto x = solids_->positions();
  face_weights(b, f, u, v, nodes, w);
  double xs[3] = {0, 0, 0};
  for (int q = 0; q < 4; ++q) {
    const auto j = std::size_t(nodes[q]);
    xs[0] += w[q] * x.x[j], xs[1] += w[q] * x.y[j], xs[2] += w[q] * x.z[j];
  }
  const std::size_t fi = 6 * b + std::size_t(f);
  return fnx_[fi] * (xs[0] - p[0]) + fny_[fi] * (xs[1] - p[1]) + fnz_[fi] * (xs[2] - p[2]);
}

void Contact::add_vertex_face(std::int32_t manifold, std::int32_t vb, std::int64_t node, std::int32_t rb, int face,
                              double nx, double ny, double nz, double depth, double u, double v, double k, double mu,
                              double m_eff, std::uint8_t kind) {
  Points& P = cur_;
  const auto x = solids_->positions();
  const auto nv = std::size_t(node);
  const double p[3] = {x.x[nv], x.y[nv], x.z[nv]};
  std::int64_t nodes[4];
  double w[4];
  // The depth from the face point x_s = Σ w_i x_i that carries the reaction (not from the face's
  // mean plane): then ∂d/∂x_i = w_i n for the face nodes and −n for the vertex, the normal
  // stiffness k c cᵀ ⊗ n nᵀ is symmetric and the contact conserves energy. (The mean plane made
  // the stiffness unsymmetric on warped, vibrating faces: a flutter that blew up resting stacks.)
  const double dmax = depth;  // the caller passes the depth limit, ½ side of the face's block
  depth = face_depth(std::size_t(rb), face, p, u, v, nodes, w);
  if (!(depth > 0 && depth < dmax)) return;
  // Band entries (session 7). A vertex in the band beyond an edge of f (u or v up to kFaceTol
  // outside [0, 1]) is beside the block R, outside its hull. If it was below f already when it
  // got there, it came from the side: pushed out of f it would appear at its whole depth below f
  // (the 5 m blocks of the k = 4 source rock gained up to 2.4e8 J in one step so, entering 0.38 m
  // deep). A point that starts in the band is therefore "lateral": its depth is the smallest of
  // its depth d_f below f and, for each edge e of f it is near, φ_e = (its depth behind the side
  // face across e) + kFaceTol × f's extent across e, which is 0 at the band's outer edge, and the
  // point acts on the face that gives the minimum. The minimum is continuous. A lateral point whose
  // d_f is the minimum becomes an ordinary point of f for the rest of its life; an ordinary point
  // (one that was inside the face or entered shallow) stays one in the band. So packed lattice
  // corners, which enter the band at penalty depth ≪ φ_e and convert at once, keep their full
  // support when an impact then drives them deep (without this memory, capping every band vertex
  // at φ_e let the 40 m/s bed impact drive blocks through each other).
  std::uint8_t lateral = 0;
  int best_face_used = face;
  const bool band = u < 0 || u > 1 || v < 0 || v > 1;
  const std::size_t jp = prev_point(manifold, node, std::int64_t(rb) * 4 + kind);
  const bool has_jp = jp < prev_.size(), was_lateral = has_jp && prev_.lat[jp];
  double offset = has_jp && !prev_.lat[jp] ? prev_.off[jp] : 0.0;  // the stress-free depth it carries [m]
  if (band || was_lateral) {
    if (!has_jp || was_lateral) {
      const std::size_t R = std::size_t(rb);
      auto C = [&](int c) {
        const std::size_t i = 8 * R + std::size_t(kFace[face][c]);
        return V3{cx_[i], cy_[i], cz_[i]};
      };
      const V3 e1 = C(1) - C(0), e3 = C(3) - C(0);
      const double L1 = std::sqrt(dot(e1, e1)), L3 = std::sqrt(dot(e3, e3));
      const double lat[4] = {v, 1 - u, 1 - v, u}, len[4] = {L3, L1, L3, L1};
      double best = depth;
      int best_face = -1;
      std::int64_t bn[4];
      double bw[4];
      for (int e = 0; e < 4; ++e) {
        // (lat + tol) len is φ_e for a side face square to f; only then can it beat d_f.
        if (!((lat[e] + kFaceTol) * len[e] < 2 * depth)) continue;
        const int sf = side_face(face, e);
        double us, vs;
        face_uv(R, sf, p, us, vs);
        std::int64_t sn[4];
        double sw[4];
        const double phi = face_depth(R, sf, p, us, vs, sn, sw) + kFaceTol * len[e];
        if (phi < best) {
          best = phi, best_face = sf;
          for (int q = 0; q < 4; ++q) bn[q] = sn[q], bw[q] = sw[q];
        }
      }
      if (best_face >= 0 && !band) {
        // A lateral point that moved on into the face (u, v in [0, 1]) becomes an ordinary point
        // of f, which carries the vertex however deep the impact drives it (the packed lattice's
        // need, above). It starts from its lateral depth: the part d_f − φ_e it is deeper below f
        // is its stress-free offset, F = k (d_f − offset), offset ← min(offset, d_f) as the bodies
        // part (LS-DYNA's treatment of initial penetrations). Until session 13 it started at its
        // whole d_f: on the k = 14 bed impact up to 0.39 m deep on 1.67 m blocks, 71 such jumps,
        // +3.6e8 J in 0.2 s, 85 % of the balance error (docs/contact.md).
        offset = depth - best;
      } else if (best_face >= 0) {
        if (!(best > 0)) return;  // beyond the band's edge on that side: no point yet
        depth = best, lateral = 1, best_face_used = best_face;
        const std::size_t fi = 6 * R + std::size_t(best_face);
        nx = fnx_[fi], ny = fny_[fi], nz = fnz_[fi];
        for (int q = 0; q < 4; ++q) nodes[q] = bn[q], w[q] = bw[q];
      }
    }
  }
  const auto n = std::size_t(node);
  const double one = 1.0;
  offset = lateral ? 0.0 : std::min(offset, depth);
  P.push(node, std::int64_t(rb) * 4 + kind, kind, 1, &node, &one, 4, nodes, w, nx, ny, nz, depth - offset, x.x[n], x.y[n],
         x.z[n], k, mu, m_eff, manifold, vb);
  P.lat.back() = lateral;
  P.face.back() = std::uint8_t(lateral ? best_face_used : face);
  P.off.back() = offset;
}

void Contact::block_pair(std::size_t pair, std::int32_t A, std::int32_t B) {
  const auto a = std::size_t(A), b = std::size_t(B);
  if (!box_.overlap(a, b)) return;
  ++stats_.pair_evaluations;
  auto corner = [&](std::size_t blk, int c) {
    const std::size_t i = 8 * blk + std::size_t(c);
    return V3{cx_[i], cy_[i], cz_[i]};
  };
  auto fnormal = [&](std::size_t blk, int f) {
    const std::size_t i = 6 * blk + std::size_t(f);
    return V3{fnx_[i], fny_[i], fnz_[i]};
  };
  // The corner hulls and mean face planes of the axes are not the bilinear faces that the points'
  // depths are measured from: a face bulges out of its mean plane by its warp, and a vertex up to
  // kFaceTol of the face outside it keeps its point (face_uv), up to 1.5 kFaceTol of the block's
  // extent outside the other block's hull. A pair counts as separated only beyond that margin;
  // inside it, the points decide by their own depth. (With a separation of 0, a vertex that was
  // below a face by a few µm of elastic warp got its point only once the hull test agreed, i.e.
  // at finite depth: in a resting two-cube stack 273 points appeared so and pumped 881 J into a
  // 1 J system in 2 s; in the 1000-block avalanche 4.8e9 J in 5 s; docs/contact.md.)
  const double sep = 1.5 * kFaceTol * std::max(ext_[a], ext_[b]) + bw_[a] + bw_[b];
  // Face axes: s_f = min over the other block's 8 corners of n_f·x − o_f. The corners are stored
  // per block in a row (cx_[8 b .. 8 b + 7]), so the 8 projections are one vector operation; the
  // support corner is found afterwards for the winning face only (same projections, same first
  // minimum: the result is bitwise that of one loop tracking both). face_axis(R, I, f) is s_f of
  // face f of block R against the corners of block I.
  const auto face_axis = [&](std::size_t R, std::size_t I, int f) {
    const double* __restrict ix = &cx_[8 * I];
    const double* __restrict iy = &cy_[8 * I];
    const double* __restrict iz = &cz_[8 * I];
    const std::size_t fi = 6 * R + std::size_t(f);
    const double nx = fnx_[fi], ny = fny_[fi], nz = fnz_[fi];
    double q[8];
    for (int c = 0; c < 8; ++c) q[c] = nx * ix[c] + ny * iy[c] + nz * iz[c];
    const double m01 = std::min(q[0], q[1]), m23 = std::min(q[2], q[3]);
    const double m45 = std::min(q[4], q[5]), m67 = std::min(q[6], q[7]);
    return std::min(std::min(m01, m23), std::min(m45, m67)) - fo_[fi];
  };
  // The face axis that separated the pair at its last evaluation is tried first: in a pile most
  // listed pairs are apart, and the same axis keeps them apart for many steps. It only adds an
  // early return that the loop below would also take (some axis beyond sep), so the points are
  // bitwise those without it.
  std::uint8_t& cached = sep_axis_[pair];
  if (cached != kNoAxis && face_axis(cached < 6 ? a : b, cached < 6 ? b : a, cached % 6) > sep) return;
  double best_s = -kInf;
  std::size_t ref = a;
  int ref_face = 0;
  for (int side = 0; side < 2; ++side) {
    const std::size_t R = side == 0 ? a : b, I = side == 0 ? b : a;
    for (int f = 0; f < 6; ++f) {
      const double s = face_axis(R, I, f);
      if (s > sep) {  // separated
        cached = std::uint8_t(6 * side + f);
        return;
      }
      if (s > best_s) best_s = s, ref = R, ref_face = f;
    }
  }
  int ref_support = 0;  // the corner of the incident block deepest along the reference face's normal
  {
    const V3 n = fnormal(ref, ref_face);
    const std::size_t I = ref == a ? b : a;
    double s = kInf;
    for (int c = 0; c < 8; ++c) {
      const double q = dot(n, corner(I, c));
      if (q < s) s = q, ref_support = c;
    }
  }
  // Edge axes (Minkowski faces only).
  double best_e = -kInf;
  int best_ea = -1, best_eb = -1;
  V3 best_n{0, 0, 0};
  // A face axis that separates the corner hulls (0 < s ≤ sep) rules out an edge–edge point (it
  // needs an edge axis deeper than every face axis): then only the vertex points are looked for.
  if (best_s <= 0) {
    // Gregorius' Minkowski-face pre-filter (the arcs a1a2 of A and −b1−b2 of B cross on the Gauss
    // map) needs, per edge pair, the four products of one block's face normals with the other's
    // edge cross products X = n_f2 × n_f1. They are the 6 × 12 products of each block's faces with
    // the other's edges, taken once (144 instead of 576 dot products per pair).
    double nAXb[6][12], nBXa[6][12];
    for (int f = 0; f < 6; ++f) {
      const std::size_t fa = 6 * a + std::size_t(f), fb = 6 * b + std::size_t(f);
      for (int e = 0; e < 12; ++e) {
        const std::size_t qa = 12 * a + std::size_t(e), qb = 12 * b + std::size_t(e);
        nAXb[f][e] = fnx_[fa] * ex_[qb] + fny_[fa] * ey_[qb] + fnz_[fa] * ez_[qb];
        nBXa[f][e] = fnx_[fb] * ex_[qa] + fny_[fb] * ey_[qa] + fnz_[fb] * ez_[qa];
      }
    }
    for (int ea = 0; ea < 12; ++ea) {
      const int fa1 = kEdgeFaces[ea][0], fa2 = kEdgeFaces[ea][1];
      // The test asks for a crossing at least ~1e-4 rad inside both arcs: edge axes closer than
      // that to a face normal are the face axis again (same separation to 1e-4 of the extent, far
      // inside the margin and the face band), and in a packed, aligned pile nearly every
      // perpendicular edge pair is such a degenerate crossing, which the exact test (strict to
      // 1e-9) accepted or not by the blocks' strain. Measured: the 1000-block avalanche's first
      // 1.5 s, 1.41x faster for the whole step, v̄ the same to 1e-4 (docs/performance.md). (A
      // tolerance of 1e-2 on the other side gives the exact test's results to the byte, but
      // skips little.) The 12 tests of a row are evaluated without branches into a bit mask (in a
      // pile they pass or fail unpredictably: the branches cost more than the products).
      constexpr double tau = 1e-4;
      unsigned pass = 0;
      for (int eb = 0; eb < 12; ++eb) {
        const double cba = -nAXb[fa1][eb], dba = -nAXb[fa2][eb];
        const double adc = nBXa[kEdgeFaces[eb][0]][ea], bdc = nBXa[kEdgeFaces[eb][1]][ea];
        pass |= unsigned((cba * dba < -tau) & (adc * bdc < -tau) & (cba * bdc > tau)) << eb;
      }
      for (; pass != 0; pass &= pass - 1) {
        const int eb = std::countr_zero(pass);
        const V3 pa = corner(a, kEdge[ea][0]), da = corner(a, kEdge[ea][1]) - pa;
        const V3 a1 = fnormal(a, fa1), a2 = fnormal(a, fa2);
        const V3 pb = corner(b, kEdge[eb][0]), db = corner(b, kEdge[eb][1]) - pb;
        V3 n = cross(da, db);
        const double nn = dot(n, n);
        if (!(nn > 1e-6 * dot(da, da) * dot(db, db))) continue;  // (nearly) parallel edges
        n = (1.0 / std::sqrt(nn)) * n;
        const V3 b1 = fnormal(b, kEdgeFaces[eb][0]), b2 = fnormal(b, kEdgeFaces[eb][1]);
        if (!(in_arc(n, b1, b2) && in_arc(-n, a1, a2))) {
          n = -n;
          if (!(in_arc(n, b1, b2) && in_arc(-n, a1, a2))) continue;
        }
        const double s = dot(n, pa - pb);
        if (s > sep) return;  // separated
        if (s > best_e) best_e = s, best_ea = ea, best_eb = eb, best_n = n;
      }
    }
  }
  const double k = std::min(kp_[a], kp_[b]), mu = opt_.friction_block_block;
  const double m_eff = mass_[a] * mass_[b] / (mass_[a] + mass_[b]);
  const auto manifold = std::int32_t(pair);
  // Face points first: vertices of the incident block I on the reference face, and vertices of
  // the reference block on the face of I most opposed to it.
  const std::size_t n_before = cur_.size();
  {
    const auto x = solids_->positions();
    const std::size_t I = ref == a ? b : a;
    const V3 n = fnormal(ref, ref_face);
    int inc_face = 0;
    double most = kInf;
    for (int g = 0; g < 6; ++g) {
      const double c = dot(fnormal(I, g), n);
      if (c < most) most = c, inc_face = g;
    }
    for (int dir = 0; dir < 2; ++dir) {
      const std::size_t R = dir == 0 ? ref : I, V = dir == 0 ? I : ref;
      const int f = dir == 0 ? ref_face : inc_face;
      const V3 nf = fnormal(R, f);
      const double off = fo_[6 * R + std::size_t(f)], dmax = 0.5 * side_[R];
      // A vertex keeps the face of R its point was on (session 13). The reference face of a pair
      // changes whenever two face axes' overlaps cross (a corner driven into an edge region of the
      // other block), and the pair's vertex points then moved at once to the new face at whatever
      // depth they had below it: ½ k (d_new² − d_old²) entered the system without work. Measured
      // on the k = 14 bed impact (7.6–7.8 s): 71 such jumps, +3.6e8 J, 85 % of the balance error.
      // A vertex whose ordinary point was on another face g of R last step is evaluated on g, and
      // goes to f only where it is no deeper below f than below g (at the crossing, continuous).
      const std::int64_t key_r = std::int64_t(R) * 4 + kVertexFace;
      const auto on_other_face = [&](std::size_t j) { return !prev_.lat[j] && prev_.face[j] < 6 && prev_.face[j] != f; };
      sticky_.clear();
      if (prev_epoch_ == list_epoch_) {
        for (std::size_t j = prev_first_[std::size_t(pair)]; j < prev_first_[std::size_t(pair) + 1]; ++j)
          if (prev_.kind[j] == kVertexFace && prev_.key_b[j] == key_r && on_other_face(j))
            sticky_.push_back({prev_.key_a[j], prev_.face[j]});
      }
      for (std::int64_t si = surf_first_[V]; si < surf_first_[V + 1]; ++si) {
        const std::int64_t node = surf_nodes_[std::size_t(si)];
        const auto nn = std::size_t(node);
        const double p[3] = {x.x[nn], x.y[nn], x.z[nn]};
        int g = -1;
        if (prev_epoch_ == list_epoch_) {
          for (const auto& e : sticky_)
            if (e.first == node) g = e.second;
        } else {
          const std::size_t j = prev_point(manifold, node, key_r);
          if (j < prev_.size() && on_other_face(j)) g = prev_.face[j];
        }
        if (g >= 0) {
          double ug, vg;
          std::int64_t gn[4];
          double gw[4];
          const double dg = face_uv(R, g, p, ug, vg) ? face_depth(R, g, p, ug, vg, gn, gw) : -kInf;
          if (dg > 0 && dg < dmax) {
            double uf, vf;
            std::int64_t fn[4];
            double fwt[4];
            const double df = face_uv(R, f, p, uf, vf) ? face_depth(R, f, p, uf, vf, fn, fwt) : -kInf;
            if (!(df > 0 && df <= dg)) {
              const V3 ng = fnormal(R, g);
              add_vertex_face(manifold, std::int32_t(V), node, std::int32_t(R), g, ng.x, ng.y, ng.z, dmax, ug, vg, k,
                              mu, m_eff, kVertexFace);
              continue;
            }
          }
        }
        // Pre-filter on the mean plane, within the face's warp of it (the bilinear depth decides).
        const double dist = nf.x * p[0] + nf.y * p[1] + nf.z * p[2] - off, warp = fw_[6 * R + std::size_t(f)];
        if (!(dist < warp && dist > -dmax - warp)) continue;
        // ... and on the distance from the face's centroid in its plane: a vertex whose point lies
        // within the face (u, v within kFaceTol of [0, 1]) is within 1.03 × the face's corner radius
        // of it, plus its depth times the tilt of the bilinear face (< 0.1 rad for any sane element);
        // beyond twice the radius face_uv (Gauss–Newton) would reject it.
        {
          const std::size_t fi = 6 * R + std::size_t(f);
          const double rx = p[0] - fcx_[fi], ry = p[1] - fcy_[fi], rz = p[2] - fcz_[fi];
          const double rn = nf.x * rx + nf.y * ry + nf.z * rz;
          if (rx * rx + ry * ry + rz * rz - rn * rn > 4.0 * fr2_[fi]) continue;
        }
        double u, v;
        if (!face_uv(R, f, p, u, v)) continue;
        add_vertex_face(manifold, std::int32_t(V), node, std::int32_t(R), f, nf.x, nf.y, nf.z, dmax, u, v, k, mu,
                        m_eff, kVertexFace);
      }
    }
  }
  // The edge–edge point: only when the best edge axis is the pair's axis of least penetration
  // (best_e >= best_s; a Minkowski edge pair far from the contact has s of the order of −side, and
  // must not make a point), with the depth beyond the pair's deepest face point (below). Its
  // closest points on the edge LINES must lie on both edges (then the edges are the support
  // features along n, depth −s_e). Before session 5 the edge axis
  // also had to beat the face axis by Box2D's bias (2 % + 1e-4 of the side) and any face point,
  // however shallow, suppressed it: tumbling cubes of the laboratory rockfall whose edges crossed
  // near a vertex lying just beyond the other face's band then sank 2–6 % of their side into each
  // other with no point at all, or with one grazing vertex point (docs/contact.md).
  // The residual point (session 7). The pair's separating-axis penetration δ = −max(best_s, best_e)
  // is a continuous function of the positions. Whatever part of it the face points do not reach
  // is carried by one point at the feature of the least-penetration axis, with depth
  // δ − d_v (d_v: the pair's deepest face point): the two edges' closest points when it is an edge
  // axis, the incident block's support corner against the reference face when it is a face axis.
  // Its potential ½ k (δ − d_v)² grows from 0, and changes continuously when the axis passes from a
  // face to an edge (the two δ are equal there); its gradient with respect to d_v acts on that face
  // point (the "partner", compute_forces). Until session 7 an edge point came on with its whole
  // depth when its edges crossed deeper than every face point by 1 % of the side, and a pair whose
  // face axis won narrowly with no vertex in the face band had no point at all: in the k = 4 dry
  // source rock 5 m blocks sank 0.58 m into each other so and were then pushed apart at once
  // (5.7e8 J in one step). Resting faces have δ = d_v: no residual.
  if (!(best_s <= 0)) return;
  double deepest = 0;
  std::int32_t i_deep = -1;
  for (std::size_t i = n_before; i < cur_.size(); ++i)
    if (cur_.depth[i] > deepest) deepest = cur_.depth[i], i_deep = std::int32_t(i);
  Points& P = cur_;
  if (best_ea >= 0 && best_e >= best_s) {
    const V3 pa = corner(a, kEdge[best_ea][0]), da = corner(a, kEdge[best_ea][1]) - pa;
    const V3 pb = corner(b, kEdge[best_eb][0]), db = corner(b, kEdge[best_eb][1]) - pb;
    const V3 r = pa - pb;
    const double aa = dot(da, da), bb2 = dot(da, db), cc = dot(db, db), dd = dot(da, r), ee = dot(db, r);
    const double den = aa * cc - bb2 * bb2;
    // Closest points of the edge lines, clamped to the edges: the depth is the axis's −s_e whatever
    // they are (session 13), so that it stays continuous when the closest points leave an edge.
    const double s = std::clamp((bb2 * ee - cc * dd) / den, 0.0, 1.0), t = std::clamp((aa * ee - bb2 * dd) / den, 0.0, 1.0);
    const V3 qa = pa + s * da;
    const double d = -best_e - deepest;
    if (!(d > 0)) return;
    std::int64_t n_a[2], n_b[2];
    double w_a[2], w_b[2];
    edge_nodes(a, best_ea, s, n_a, w_a);
    edge_nodes(b, best_eb, t, n_b, w_b);
    P.push(std::int64_t(12 * a + std::size_t(best_ea)), std::int64_t(12 * b + std::size_t(best_eb)) * 4 + kEdgeEdge,
           kEdgeEdge, 2, n_a, w_a, 2, n_b, w_b, best_n.x, best_n.y, best_n.z, d, qa.x, qa.y, qa.z, k, mu, m_eff,
           manifold, A);
    P.partner.back() = i_deep;
    return;
  }
  // Face axis: the support corner of I below the reference face f of R, measured from the bilinear
  // face point that carries the reaction (extrapolated beyond the face: the corner is usually
  // beside it), as the vertex–face points are.
  const std::size_t I = ref == a ? b : a;
  long ci, cj, ck;
  corner_lattice(I, ref_support, ci, cj, ck);
  const std::int64_t node = lattice_node(I, ci, cj, ck);
  const auto x = solids_->positions();
  const auto nn = std::size_t(node);
  const double p[3] = {x.x[nn], x.y[nn], x.z[nn]};
  double u, v;
  face_uv(ref, ref_face, p, u, v);
  std::int64_t fnodes[4];
  double fw[4];
  const V3 n = fnormal(ref, ref_face);
  face_depth(ref, ref_face, p, u, v, fnodes, fw);
  // The depth is the face axis's −s, as the edge axis's is −s_e: then it is the same continuous δ
  // when the axis passes from a face to an edge or the support corner changes (session 13: the
  // corner's bilinear depth below the extrapolated face differed from δ by the face's warp
  // times the extrapolation, and the residual's 38 000 feature changes in 0.2 s of the k = 14
  // bed impact moved 7e8 J in and out, net +6e7 J). The face's nodes take the bilinear weights.
  const double d = -best_s - deepest;
  if (!(d > 0 && d < 0.5 * side_[ref])) return;
  const double one = 1.0;
  // Keys: the node negated (no vertex–face key is negative), the reference block as kEdgeEdge.
  P.push(-1 - node, std::int64_t(ref) * 4 + kEdgeEdge, kEdgeEdge, 1, &node, &one, 4, fnodes, fw, n.x, n.y, n.z, d,
         p[0], p[1], p[2], k, mu, m_eff, manifold, std::int32_t(I));
  P.partner.back() = i_deep;
}

// Vertex–terrain points of block B against the triangles of its Verlet run bt_pairs_[first, last):
// per surface node and connected piece of the welded terrain, the closest point q of the piece
// (over the run's triangles) and its feature — face, edge or vertex; the node is inside when it
// is below the face, or behind the feature's pseudo-normal (edge: the sum of its two face normals;
// vertex: angle-weighted). Depth |x − q|, normal (q − x)/|q − x| (the face normal on a face).
// This is the signed distance to the surface, continuous everywhere: a node moving past a
// concave fold (the foot of a slope) goes from one face to the fold edge to the other face with
// no jump. (Until session 7 a node counted only while its projection fell inside a triangle: a
// node below both planes of a concave fold whose projections fell outside both triangles had no
// point, sank, and reappeared metres deep — the 12.5 m blocks of the k = 1 source rock gained
// 5·10¹⁰ J so at the valley foot.) Boundary edges and vertices (the terrain's open rim) give no
// point, as a projection outside the triangle did not: the edge–terrain points handle the rim.
void Contact::block_terrain_vertices(std::int32_t B, std::size_t first, std::size_t last) {
  const auto b = std::size_t(B);
  // A node inside the terrain is below the plane of a face at its closest point: a block with
  // every corner above every candidate's plane has none (its surface nodes are in the corners' hull).
  bool any = false;
  for (std::size_t r = first; r < last && !any; ++r) {
    const auto t = std::size_t(bt_pairs_[r].second);
    for (int c = 0; c < 8; ++c) {
      const std::size_t i = 8 * b + std::size_t(c);
      if (tnx_[t] * cx_[i] + tny_[t] * cy_[i] + tnz_[t] * cz_[i] - to_[t] < 0) {
        any = true;
        break;
      }
    }
  }
  if (!any) return;
  ++stats_.pair_evaluations;
  const double dmax = 0.5 * side_[b], k = kp_[b], mu = opt_.friction_block_terrain, m_eff = mass_[b];
  const auto manifold = std::int32_t(bb_pairs_.size() + b);
  const auto x = solids_->positions();
  auto tp = [&](std::size_t t, int v) {
    const auto id = std::size_t(terrain_.tri[3 * t + std::size_t(v)]);
    return V3{terrain_.x[id], terrain_.y[id], terrain_.z[id]};
  };
  Points& P = cur_;
  for (std::int64_t si = surf_first_[b]; si < surf_first_[b + 1]; ++si) {
    const std::int64_t node = surf_nodes_[std::size_t(si)];
    const auto nn = std::size_t(node);
    const V3 p{x.x[nn], x.y[nn], x.z[nn]};
    piece_best_.clear();
    bool below = false;
    for (std::size_t r = first; r < last; ++r) {
      const auto t = std::size_t(bt_pairs_[r].second);
      const double sd = tnx_[t] * p.x + tny_[t] * p.y + tnz_[t] * p.z - to_[t];
      below = below || sd < 0;
      const std::int32_t piece = tpiece_[t];
      PieceBest* pb = nullptr;
      for (auto& e : piece_best_)
        if (e.piece == piece) pb = &e;
      if (pb && sd * sd >= pb->d2) continue;  // the triangle is no closer than its plane
      V3 q;
      const int region = closest_on_triangle(p, tp(t, 0), tp(t, 1), tp(t, 2), q);
      const V3 dq = p - q;
      const double d2 = dot(dq, dq);
      if (!pb) {
        piece_best_.push_back({piece, std::int32_t(t), region, d2, sd, q.x, q.y, q.z});
      } else if (d2 < pb->d2) {
        *pb = {piece, std::int32_t(t), region, d2, sd, q.x, q.y, q.z};
      }
    }
    if (!below) continue;
    for (const auto& e : piece_best_) {
      const auto t = std::size_t(e.tri);
      const V3 eq{e.qx, e.qy, e.qz};
      V3 n{tnx_[t], tny_[t], tnz_[t]};
      double depth = -e.sd;
      if (e.region != 0) {
        V3 pn;
        if (e.region <= 3) {
          const std::size_t j = 3 * t + std::size_t(e.region - 1);
          pn = {tepn_x_[j], tepn_y_[j], tepn_z_[j]};
          if (pn.x == 0 && pn.y == 0 && pn.z == 0) continue;  // boundary edge
        } else {
          const auto id = std::size_t(terrain_.tri[3 * t + std::size_t(e.region - 4)]);
          if (vbnd_[id]) continue;  // boundary vertex
          pn = {vpn_x_[id], vpn_y_[id], vpn_z_[id]};
        }
        if (!(dot(pn, p - eq) < 0)) continue;
        depth = std::sqrt(e.d2);
        if (!(depth > 0)) continue;
        n = (1.0 / depth) * (eq - p);
      } else {
        // The open rim (session 7): the terrain ends at its boundary edges, as a slab with a side
        // face through them. Below a face near one, a node is only as deep as its distance inside
        // that edge, measured in the face's plane, and is pushed out through the side. A node that
        // went below the plane beyond the rim (a cube that fell off the chute's side, a block over
        // the top of the opposite slope) and comes back under the face then starts at depth 0,
        // not at its whole depth below the face (1.1e4 J in one step in the laboratory 7^3 run).
        for (std::size_t r = first; r < last; ++r) {
          const auto tt = std::size_t(bt_pairs_[r].second);
          if (!tbnd_[tt] || tpiece_[tt] != e.piece) continue;
          const V3 nt{tnx_[tt], tny_[tt], tnz_[tt]};
          const V3 pp = p - (dot(nt, p) - to_[tt]) * nt;  // p in the triangle's plane
          for (int kk = 0; kk < 3; ++kk) {
            if (!(tbnd_[tt] & (1u << kk))) continue;
            const V3 a = tp(tt, kk), ab = tp(tt, (kk + 1) % 3) - a;
            const double sa = dot(pp - a, ab) / dot(ab, ab);
            if (sa < 0 || sa > 1) continue;  // beside the edge's ends: its neighbours decide
            const std::size_t j = 3 * tt + std::size_t(kk);
            const V3 in{tin_x_[j], tin_y_[j], tin_z_[j]};
            const double lat = dot(pp - a, in);
            if (lat >= 0 && lat < depth) depth = lat, n = -in;
          }
        }
      }
      if (!(depth > 0 && depth < dmax)) continue;
      const double one = 1.0;
      P.push(node, std::int64_t(e.piece) * 4 + kVertexTerrain, kVertexTerrain, 1, &node, &one, 0, nullptr, nullptr,
             n.x, n.y, n.z, depth, p.x, p.y, p.z, k, mu, m_eff, manifold, B);
    }
  }
}

void Contact::block_terrain_edges(std::int32_t B, std::int32_t T) {
  const auto b = std::size_t(B), t = std::size_t(T);
  const Boxes& tb = tgrid_.triangle_boxes();
  if (!(box_.lo_x[b] <= tb.hi_x[t] && tb.lo_x[t] <= box_.hi_x[b] && box_.lo_y[b] <= tb.hi_y[t] &&
        tb.lo_y[t] <= box_.hi_y[b] && box_.lo_z[b] <= tb.hi_z[t] && tb.lo_z[t] <= box_.hi_z[b]))
    return;
  const V3 n{tnx_[t], tny_[t], tnz_[t]};
  const double off = to_[t];
  double lowest = kInf;
  for (int c = 0; c < 8; ++c) {
    const std::size_t i = 8 * b + std::size_t(c);
    lowest = std::min(lowest, n.x * cx_[i] + n.y * cy_[i] + n.z * cz_[i] - off);
  }
  if (lowest >= 0) return;  // the whole block is on the free side of the triangle's plane
  ++stats_.pair_evaluations;
  const double dmax = 0.5 * side_[b], k = kp_[b], mu = opt_.friction_block_terrain, m_eff = mass_[b];
  const auto manifold = std::int32_t(bb_pairs_.size() + b);
  auto tp = [&](int v) {
    const auto id = std::size_t(terrain_.tri[3 * t + std::size_t(v)]);
    return V3{terrain_.x[id], terrain_.y[id], terrain_.z[id]};
  };
  const V3 ta = tp(0), tb1 = tp(1), tc = tp(2);
  Points& P = cur_;
  if (!tfeature_[t]) return;
  // Block edges against the triangle's feature edges.
  auto corner = [&](int c) {
    const std::size_t i = 8 * b + std::size_t(c);
    return V3{cx_[i], cy_[i], cz_[i]};
  };
  auto fnormal = [&](int f) {
    const std::size_t i = 6 * b + std::size_t(f);
    return V3{fnx_[i], fny_[i], fnz_[i]};
  };
  const V3 tv[3] = {ta, tb1, tc};
  for (int kk = 0; kk < 3; ++kk) {
    if (!(tfeature_[t] & (1u << kk))) continue;
    const V3 q0 = tv[kk], dq = tv[(kk + 1) % 3] - q0;
    const V3 t2{tarc_x_[3 * t + std::size_t(kk)], tarc_y_[3 * t + std::size_t(kk)], tarc_z_[3 * t + std::size_t(kk)]};
    for (int e = 0; e < 12; ++e) {
      const V3 p0 = corner(kEdge[e][0]), dp = corner(kEdge[e][1]) - p0;
      V3 m = cross(dp, dq);
      const double mm = dot(m, m);
      if (!(mm > 1e-6 * dot(dp, dp) * dot(dq, dq))) continue;
      m = (1.0 / std::sqrt(mm)) * m;
      const V3 f1 = fnormal(kEdgeFaces[e][0]), f2 = fnormal(kEdgeFaces[e][1]);
      if (!(in_arc(m, n, t2) && in_arc(-m, f1, f2))) {
        m = -m;
        if (!(in_arc(m, n, t2) && in_arc(-m, f1, f2))) continue;
      }
      double s, u;
      closest_segments(p0, dp, q0, dq, s, u);
      if (!(s > 1e-9 && s < 1 - 1e-9 && u > 1e-9 && u < 1 - 1e-9)) continue;
      const V3 pb = p0 + s * dp, pt = q0 + u * dq;
      const double d = dot(m, pt - pb);
      if (!(d > 0 && d < dmax)) continue;
      std::int64_t nodes[2];
      double w[2];
      edge_nodes(b, e, s, nodes, w);
      P.push(std::int64_t(12 * b + std::size_t(e)), std::int64_t(3 * t + std::size_t(kk)) * 4 + kEdgeTerrain,
             kEdgeTerrain, 2, nodes, w, 0, nullptr, nullptr, m.x, m.y, m.z, d, pb.x, pb.y, pb.z, k, mu, m_eff,
             manifold, B);
    }
  }
}

// ---- history ------------------------------------------------------------------------------------------

void Contact::index_prev() {
  const Points& Q = prev_;
  const std::size_t np = Q.size();
  // A point's history can only be in its own manifold (its keys name its block pair, or its block
  // and terrain surface), and both steps make their points manifold by manifold in list order. While
  // the lists are the ones prev_ was made with, each point searches its manifold's few previous
  // points; after a rebuild (manifold ids renumbered) or a restart, all of prev_ sorted by key.
  // Both find the same candidates (the sort cost 13 % of a step of the 1000-block avalanche).
  if (prev_epoch_ == list_epoch_) {
    const std::size_t nm = bb_pairs_.size() + node0_.size();
    prev_first_.assign(nm + 1, 0);
    for (std::size_t j = 0; j < np; ++j) ++prev_first_[std::size_t(Q.manifold[j]) + 1];
    for (std::size_t m = 0; m < nm; ++m) prev_first_[m + 1] += prev_first_[m];
    return;
  }
  prev_order_.resize(np);
  for (std::size_t i = 0; i < np; ++i) prev_order_[i] = std::uint32_t(i);
  std::sort(prev_order_.begin(), prev_order_.end(), [&](std::uint32_t i, std::uint32_t j) {
    return Q.key_a[i] != Q.key_a[j] ? Q.key_a[i] < Q.key_a[j] : Q.key_b[i] < Q.key_b[j];
  });
}

std::size_t Contact::prev_point(std::int32_t manifold, std::int64_t ka, std::int64_t kb) const {
  const Points& Q = prev_;
  const std::size_t np = Q.size();
  if (prev_epoch_ == list_epoch_) {
    const auto m = std::size_t(manifold);
    for (std::size_t j = prev_first_[m]; j < prev_first_[m + 1]; ++j)
      if (Q.key_a[j] == ka && Q.key_b[j] == kb) return j;
    return np;
  }
  auto lo = std::lower_bound(prev_order_.begin(), prev_order_.end(), 0u, [&](std::uint32_t j, std::uint32_t) {
    return Q.key_a[j] != ka ? Q.key_a[j] < ka : Q.key_b[j] < kb;
  });
  return lo != prev_order_.end() && Q.key_a[*lo] == ka && Q.key_b[*lo] == kb ? std::size_t(*lo) : np;
}

void Contact::find_history() {
  Points& P = cur_;
  const Points& Q = prev_;
  const std::size_t np = Q.size();
  if (prev_epoch_ == list_epoch_) {
    for (std::size_t i = 0; i < P.size(); ++i) {
      const std::int64_t ka = P.key_a[i], kb = P.key_b[i];
      const auto m = std::size_t(P.manifold[i]);
      std::size_t best = np;
      double best_dot = 0.5;
      for (std::size_t j = prev_first_[m]; j < prev_first_[m + 1]; ++j) {
        if (Q.key_a[j] != ka || Q.key_b[j] != kb || prev_.matched[j]) continue;
        const double c = Q.nx[j] * P.nx[i] + Q.ny[j] * P.ny[i] + Q.nz[j] * P.nz[i];
        if (c > best_dot) best_dot = c, best = j;
      }
      if (best < np) take_history(i, best);
    }
    return;
  }
  for (std::size_t i = 0; i < P.size(); ++i) {
    const std::int64_t ka = P.key_a[i], kb = P.key_b[i];
    auto lo = std::lower_bound(prev_order_.begin(), prev_order_.end(), 0u, [&](std::uint32_t j, std::uint32_t) {
      return Q.key_a[j] != ka ? Q.key_a[j] < ka : Q.key_b[j] < kb;
    });
    std::size_t best = np;
    double best_dot = 0.5;
    for (auto it = lo; it != prev_order_.end() && Q.key_a[*it] == ka && Q.key_b[*it] == kb; ++it) {
      if (prev_.matched[*it]) continue;
      const double c = Q.nx[*it] * P.nx[i] + Q.ny[*it] * P.ny[i] + Q.nz[*it] * P.nz[i];
      if (c > best_dot) best_dot = c, best = *it;
    }
    if (best < np) take_history(i, best);
  }
}

void Contact::take_history(std::size_t i, std::size_t best) {
  Points& P = cur_;
  const Points& Q = prev_;
  prev_.matched[best] = 1;
  // Rotate the spring with the contact frame: project on the new tangent plane, keep its length.
  const V3 n{P.nx[i], P.ny[i], P.nz[i]};
  V3 s{Q.sx[best], Q.sy[best], Q.sz[best]};
  const double len = std::sqrt(dot(s, s));
  s = s - dot(s, n) * n;
  const double l2 = std::sqrt(dot(s, s));
  if (l2 > 0) s = (len / l2) * s;
  P.sx[i] = s.x, P.sy[i] = s.y, P.sz[i] = s.z;
  P.ddot_prev[i] = Q.ddot[best], P.fd_prev[i] = Q.fd[best], P.has_prev[i] = 1;
}

// ---- the phases -------------------------------------------------------------------------------------------

void Contact::compute_forces(const StepContext& st) {
  const std::size_t nb = node0_.size();
  if (nb == 0) return;
  bool rebuild = !built_;
  {
    const auto x = solids_->positions();
    double mx = 0;
    const std::size_t nn = x.x.size();
    for (std::size_t n = 0; n < nn; ++n) {
      const double dx = x.x[n] - x_build_[n], dy = x.y[n] - y_build_[n], dz = x.z[n] - z_build_[n];
      mx = std::max(mx, dx * dx + dy * dy + dz * dz);
    }
    rebuild = rebuild || mx > 0.25 * skin_ * skin_;
  }
  // Every block's boxes for a rebuild (and after a restart); otherwise the active blocks only.
  const bool all = rebuild || geom_all_ || opt_.full_geometry;
  if (all) {
    update_geometry();
  } else {
    for (const auto b : active_blocks_) block_geometry(std::size_t(b));
  }
  geom_all_ = false;
  if (rebuild) build_lists();
  std::swap(cur_, prev_);
  cur_.clear();
  prev_epoch_ = cur_epoch_, cur_epoch_ = list_epoch_;
  index_prev();
  stats_.pair_evaluations = 0;
  if (bb_excluded_stale_) {
    bb_excluded_.resize(bb_pairs_.size());
    for (std::size_t p = 0; p < bb_pairs_.size(); ++p)
      bb_excluded_[p] = !excluded_.empty() && excluded_block_pair(bb_pairs_[p].first, bb_pairs_[p].second);
    bb_excluded_stale_ = false;
    active_stale_ = true;
  }
  if (active_stale_) refresh_active(all), active_stale_ = false;
  // Distributed blocks (lagrange::Solids::distributed): every pair is evaluated by one rank
  // (evaluates_pair), which keeps its history and counts its energy, dissipation and statistics; its
  // forces on another rank's nodes are sent to that rank (apply_node_sums). Until session 16 a
  // pair across two ranks was evaluated on both: 30 % of the pairs of the 30-s avalanche's deposit.
  const bool all_own = !solids_->distributed();
  for (std::size_t p = 0; p < bb_pairs_.size(); ++p)
    if (!bb_excluded_[p] && evaluates_pair(bb_pairs_[p].first, bb_pairs_[p].second))
      block_pair(p, bb_pairs_[p].first, bb_pairs_[p].second);
  const std::size_t n_bb = cur_.size();
  for (std::size_t r = 0; r < bt_pairs_.size();) {
    std::size_t e = r;
    while (e < bt_pairs_.size() && bt_pairs_[e].first == bt_pairs_[r].first) ++e;
    if (!own_block(std::int32_t(bt_pairs_[r].first))) {
      r = e;
      continue;
    }
    block_terrain_vertices(bt_pairs_[r].first, r, e);
    for (std::size_t q = r; q < e; ++q) block_terrain_edges(bt_pairs_[q].first, bt_pairs_[q].second);
    r = e;
  }
  manifold_count_.assign(bb_pairs_.size() + nb, 0);
  find_history();

  Points& P = cur_;
  const std::size_t np = P.size();
  for (std::size_t i = 0; i < np; ++i) ++manifold_count_[std::size_t(P.manifold[i])];
  // The manifolds acting on each node (a point's nodes of weight ≠ 0, its partner's too). The
  // points of one manifold are consecutive (made pair by pair), so a node counts a manifold once.
  if (all_own) {
    for (const auto node : manifold_nodes_) node_manifolds_[std::size_t(node)] = 0, node_last_manifold_[std::size_t(node)] = -1;
  } else {  // the sum over the ranks below gives every node's count
    std::fill(node_manifolds_.begin(), node_manifolds_.end(), 0);
    std::fill(node_last_manifold_.begin(), node_last_manifold_.end(), -1);
  }
  manifold_nodes_.clear();
  const auto count_node = [&](std::int64_t node, double w, std::int32_t manifold) {
    const auto j = std::size_t(node);
    if (w == 0 || node_last_manifold_[j] == manifold) return;
    if (node_manifolds_[j] == 0) manifold_nodes_.push_back(node);
    node_last_manifold_[j] = manifold, ++node_manifolds_[j];
  };
  for (std::size_t i = 0; i < np; ++i) {
    const std::int32_t mf = P.manifold[i];
    for (int q = 0; q < P.na[i]; ++q) count_node(P.node_a[4 * i + std::size_t(q)], P.w_a[4 * i + std::size_t(q)], mf);
    for (int q = 0; q < P.nb[i]; ++q) count_node(P.node_b[4 * i + std::size_t(q)], P.w_b[4 * i + std::size_t(q)], mf);
  }
  // Distributed blocks: each manifold is evaluated by one rank, so a node's count is the sum of
  // the ranks' counts (the dashpots of a node's manifolds share the same budget on every rank).
  if (!all_own)
    MPI_Allreduce(MPI_IN_PLACE, node_manifolds_.data(), int(node_manifolds_.size()), MPI_INT32_T, MPI_SUM, comm_);

  const auto v = solids_->velocities();
  const auto mass = solids_->nodal_mass();
  auto f = solids_->external_force();
  auto g = solids_->gershgorin_workspace();
  auto phi2 = solids_->damping_factor2_workspace();
  const bool apply = st.dt > 0;  // the constructor's evaluation of x(0) applies nothing
  const double dt_u = st.dt_prev, kt_ratio = opt_.tangential_ratio;
  double e_pen = 0, d_slip = 0, d_damp = 0, area = 0;
  stats_.max_depth_m = 0, stats_.max_depth_rel = 0, stats_.max_depth_block = -1;
  std::size_t edges = 0, counted = 0, counted_bb = 0;
  double onset = 0, onset_rel = 0, offset = 0, onset_entry = 0, offset_exit = 0;
  for (std::size_t i = 0; i < np; ++i) {
    const std::int64_t* na = &P.node_a[4 * i];
    const std::int64_t* nbn = &P.node_b[4 * i];
    const double* wa = &P.w_a[4 * i];
    const double* wb = &P.w_b[4 * i];
    const int ca = P.na[i], cb = P.nb[i];
    const V3 n{P.nx[i], P.ny[i], P.nz[i]};
    const double d = P.depth[i], k = P.k[i], kt = kt_ratio * k;
    V3 vr{0, 0, 0};
    for (int q = 0; q < ca; ++q) {
      const auto j = std::size_t(na[q]);
      vr = vr + wa[q] * V3{v.x[j], v.y[j], v.z[j]};
    }
    for (int q = 0; q < cb; ++q) {
      const auto j = std::size_t(nbn[q]);
      vr = vr - wb[q] * V3{v.x[j], v.y[j], v.z[j]};
    }
    const bool bb = P.kind[i] <= kEdgeEdge;
    const double zeta = bb ? zeta_bb_ : zeta_bt_;
    const double m_eff = P.m_eff[i] / double(manifold_count_[std::size_t(P.manifold[i])]);
    // The node budget: n manifolds on one node act in parallel there (their springs add to n k);
    // the dashpot giving that parallel spring the ratio ζ is √n c, so each of them takes c / √n.
    std::int32_t n_node = 1;
    for (int q = 0; q < ca; ++q)
      if (wa[q] != 0) n_node = std::max(n_node, node_manifolds_[std::size_t(na[q])]);
    for (int q = 0; q < cb; ++q)
      if (wb[q] != 0) n_node = std::max(n_node, node_manifolds_[std::size_t(nbn[q])]);
    const double c = 2.0 * zeta * std::sqrt(k * m_eff / double(n_node));
    const double vn = dot(vr, n), d_dot = -vn;
    const double d_dot_n = d_dot;
    const double Fd = c * d_dot_n;
    const double Fn = k * d + Fd;
    // Work of the damping force over the step just done (trapezoidal, as the kinetic energy).
    d_damp += 0.5 * (P.fd_prev[i] + Fd) * d_dot * dt_u;
    P.ddot[i] = d_dot, P.fd[i] = Fd;
    // Coulomb friction: elastic predictor, return mapping onto the cone.
    const V3 s0{P.sx[i], P.sy[i], P.sz[i]};  // the spring of x(n−1), turned into this tangent plane
    V3 s = s0 + dt_u * (vr - vn * n);
    V3 Ft = -kt * s;
    const double limit = P.mu[i] * std::max(Fn, 0.0);
    const double ft = std::sqrt(dot(Ft, Ft));
    if (ft > limit) {
      const V3 Fs = ft > 0 ? (limit / ft) * Ft : V3{0, 0, 0};
      const V3 s_new = (-1.0 / kt) * Fs;
      const V3 slip = s - s_new;
      // Slip work by the rule of the kinetic energy (the trapezoid, ½ (F_t(n−1) + F_t(n))·Δu_t):
      // what the bodies lost minus what the spring stores, ½ k_t (s0 + s)·slip. (μ F_n(n) |slip|,
      // the force of x(n) alone, missed it whenever F_n changed: 1.3e-3 of the work of a block
      // sliding to rest on its rocking corners.)
      d_slip += 0.5 * kt * dot(s0 + s_new, slip);
      Ft = Fs, s = s_new;
    }
    P.sx[i] = s.x, P.sy[i] = s.y, P.sz[i] = s.z;
    e_pen += 0.5 * k * d * d + 0.5 * kt * dot(s, s);
    if (apply && !P.has_prev[i]) {
      onset += 0.5 * k * d * d;  // a point that starts at depth d: energy the integrator did not see come in
      // … of which the points that were outside at x(n−1) (d − ḋ Δt ≤ 0): real entries, not a
      // point re-made on another feature of a manifold that was already in contact.
      if (d <= d_dot * dt_u) onset_entry += 0.5 * k * d * d;
      onset_rel = std::max(onset_rel, d / side_[std::size_t(P.block[i])]);
    }
    const V3 F = Fn * n + Ft;
    // S = Σ |c| of the spring's node vector c (the Gershgorin row sum of k c cᵀ is k |c_i| S): 2 for
    // two sides, 1 on the terrain, 4 for a residual point with its partner (c holds both points'
    // weights: its stiffness couples all their nodes).
    const double S = P.partner[i] >= 0 ? 4.0 : bb ? 2.0 : 1.0, kg = std::max(k, kt) * S, cg = c * S;
    // An edge point's potential ½ k (d_e − d_v)² also depends on its partner's depth d_v (the
    // pair's deepest face point): its gradient pulls that point's sides together with k (d_e − d_v)
    // along the partner's normal, so that the forces are the gradient of the stored energy.
    if (apply && P.partner[i] >= 0) {
      const auto jp = std::size_t(P.partner[i]);
      const V3 Fp = (-k * d) * V3{P.nx[jp], P.ny[jp], P.nz[jp]};
      for (int q = 0; q < P.na[jp]; ++q) {
        const double wq = P.w_a[4 * jp + std::size_t(q)];
        load_node(std::size_t(P.node_a[4 * jp + std::size_t(q)]), wq * Fp.x, wq * Fp.y, wq * Fp.z, std::abs(wq) * kg,
                  0.0);
      }
      for (int q = 0; q < P.nb[jp]; ++q) {
        const double wq = P.w_b[4 * jp + std::size_t(q)];
        load_node(std::size_t(P.node_b[4 * jp + std::size_t(q)]), -wq * Fp.x, -wq * Fp.y, -wq * Fp.z,
                  std::abs(wq) * kg, 0.0);
      }
    }
    if (apply) {
      for (int q = 0; q < ca; ++q)
        load_node(std::size_t(na[q]), wa[q] * F.x, wa[q] * F.y, wa[q] * F.z, std::abs(wa[q]) * kg,
                  std::abs(wa[q]) * cg);
      for (int q = 0; q < cb; ++q)
        load_node(std::size_t(nbn[q]), -wb[q] * F.x, -wb[q] * F.y, -wb[q] * F.z, std::abs(wb[q]) * kg,
                  std::abs(wb[q]) * cg);
    }
    // Statistics.
    ++counted;
    if (i < n_bb) ++counted_bb;
    const auto blk = std::size_t(P.block[i]);
    const double rel = (d + P.off[i]) / side_[blk];  // the whole penetration, its offset included
    if (rel > stats_.max_depth_rel)
      stats_.max_depth_rel = rel, stats_.max_depth_m = d + P.off[i], stats_.max_depth_block = P.block[i],
      stats_.max_depth_at = {P.px[i], P.py[i], P.pz[i]};
    if (P.kind[i] == kEdgeEdge || P.kind[i] == kEdgeTerrain) ++edges;
    if (P.kind[i] == kVertexTerrain) {
      int face = 0;
      double most = kInf;
      for (int q = 0; q < 6; ++q) {
        const std::size_t j = 6 * blk + std::size_t(q);
        const double cq = fnx_[j] * n.x + fny_[j] * n.y + fnz_[j] * n.z;
        if (cq < most) most = cq, face = q;
      }
      area += node_area(blk, na[0], face);
    }
  }
  // Points that ended. The central difference applies a point's force of x(n−1) for half of the
  // step to x(n) as well (ΔEk = ½ (F(n−1) + F(n))·Δx): the damping force and the friction spring of a
  // point that is gone at x(n) still work on the bodies over that step. Their work is dissipated
  // (measured: without it, 2.4–2.7 % of the impact energy of a damped rebound was missing from the
  // ledger, 0.4–0.8 % with it), and the spring's ½ k_t |s|² is released into the friction
  // dissipation (its cone closed). The elastic normal force's half step is the penalty onset/offset
  // error of the integrator itself (docs/contact.md).
  if (apply)
    for (std::size_t j = 0; j < prev_.size(); ++j) {
      if (prev_.matched[j]) continue;
      offset += 0.5 * prev_.k[j] * prev_.depth[j] * prev_.depth[j];
      V3 vrj{0, 0, 0};
      for (int q = 0; q < prev_.na[j]; ++q) {
        const auto jj = std::size_t(prev_.node_a[4 * j + std::size_t(q)]);
        vrj = vrj + prev_.w_a[4 * j + std::size_t(q)] * V3{v.x[jj], v.y[jj], v.z[jj]};
      }
      for (int q = 0; q < prev_.nb[j]; ++q) {
        const auto jj = std::size_t(prev_.node_b[4 * j + std::size_t(q)]);
        vrj = vrj - prev_.w_b[4 * j + std::size_t(q)] * V3{v.x[jj], v.y[jj], v.z[jj]};
      }
      const V3 nj{prev_.nx[j], prev_.ny[j], prev_.nz[j]}, sj{prev_.sx[j], prev_.sy[j], prev_.sz[j]};
      const double ktj = kt_ratio * prev_.k[j];
      d_damp -= 0.5 * prev_.fd[j] * dot(nj, vrj) * dt_u;             // F_d(n−1) n · Δx_rel, ḋ = −n·v_rel
      d_slip += 0.5 * ktj * dot(sj, sj) + 0.5 * ktj * dot(sj, vrj) * dt_u;  // ½ k_t |s|² − ½ F_t(n−1)·Δx_rel
      // Real exits: the point's depth carried to x(n), d − n·v_rel Δt, is ≤ 0.
      if (prev_.depth[j] - dot(nj, vrj) * dt_u <= 0) offset_exit += 0.5 * prev_.k[j] * prev_.depth[j] * prev_.depth[j];
    }
  if (apply) apply_node_sums(f);
  // The nodes' Gershgorin sums: contact springs, then the damping factor of the node's highest
  // mode. The step of the next increment is chosen before its contacts are known, so a node
  // remembers its largest contact stiffness and damping, fading by 1 % a step: a resting contact
  // that opens for a step (chatter) must not let the step grow past its stiffness' limit, or the
  // contact turns unstable the step it closes again (measured: a stack of two cubes blew up at
  // f = 0.9 and was stable at 0.45 without this memory).
  for (const auto node : loaded_nodes_) {
    const auto j = std::size_t(node);
    if (node_kmem_[j] == 0 && node_cmem_[j] == 0) mem_nodes_.push_back(node);
    if (node_k_[j] >= node_kmem_[j]) node_loaded_[j] = count_;  // the memory is this step's stiffness
    node_kmem_[j] = std::max(node_kmem_[j], node_k_[j]);
    node_cmem_[j] = std::max(node_cmem_[j], node_c_[j]);
    node_k_[j] = 0, node_c_[j] = 0;
  }
  loaded_nodes_.clear();
  if (apply) {
    double xi_max = 0;
    std::size_t keep = 0;
    for (std::size_t q = 0; q < mem_nodes_.size(); ++q) {
      const auto j = std::size_t(mem_nodes_[q]);
      const double gt = g[j] + node_kmem_[j];
      const double xi = node_cmem_[j] > 0 ? node_cmem_[j] / (2.0 * std::sqrt(gt * mass[j])) : 0.0;
      const double phi = std::sqrt(1.0 + xi * xi) - xi;
      g[j] = gt / (phi * phi);
      phi2[j] = phi * phi;
      xi_max = std::max(xi_max, xi);
      // The memory holds for kHoldSteps after the node's stiffness last reached it, then fades by
      // 1 % a step: a step that followed the open and closed phases of a chattering contact would
      // pump energy into it (a time step that depends on the state breaks the central difference's
      // reversibility). Measured on an undamped two-cube stack (docs/contact.md): largest balance
      // error in 1 s at f_p = 0.1 0.12 J without the hold, 0.079 J with it (of 2.3 J); a contact
      // period is 6–20 steps, so the hold spans several.
      if (count_ - node_loaded_[j] >= kHoldSteps) node_kmem_[j] *= 0.99, node_cmem_[j] *= 0.99;
      if (node_kmem_[j] < 1e-3 * (g[j] - node_kmem_[j])) {
        node_kmem_[j] = 0, node_cmem_[j] = 0;  // faded below 0.1 % of the node's own stiffness
        phi2[j] = 1;
      } else {
        mem_nodes_[keep++] = mem_nodes_[q];
      }
    }
    mem_nodes_.resize(keep);
    stats_.max_node_damping_ratio = xi_max;
    ++count_;
  }
  e_pen_ = e_pen;
  if (apply) d_fric_ += d_slip, d_damp_ += d_damp, onset_J_ += onset, offset_J_ += offset,
                onset_entry_J_ += onset_entry, offset_exit_J_ += offset_exit;
  onset_depth_rel_ = std::max(onset_depth_rel_, onset_rel);
  stats_.points = counted, stats_.points_block_block = counted_bb, stats_.points_block_terrain = counted - counted_bb;
  stats_.edge_points = edges;
  stats_.pairs_block_block = bb_pairs_.size(), stats_.pairs_block_terrain = bt_pairs_.size();
  stats_.area_block_terrain_m2 = area;
}

// ---- block pairs joined by cohesive interfaces ---------------------------------------------------------

namespace {
std::int64_t pair_key(std::int32_t a, std::int32_t b) {
  return (std::int64_t(std::min(a, b)) << 31) + std::int64_t(std::max(a, b));
}
}  // namespace

void Contact::exclude_block_pair(std::int32_t a, std::int32_t b) {
  const std::int64_t k = pair_key(a, b);
  const auto it = std::lower_bound(excluded_.begin(), excluded_.end(), k);
  if (it == excluded_.end() || *it != k) excluded_.insert(it, k);
  bb_excluded_stale_ = true;
}

void Contact::include_block_pair(std::int32_t a, std::int32_t b) {
  const std::int64_t k = pair_key(a, b);
  const auto it = std::lower_bound(excluded_.begin(), excluded_.end(), k);
  if (it != excluded_.end() && *it == k) excluded_.erase(it);
  bb_excluded_stale_ = true;
}

void Contact::exclude_block_pairs(const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs) {
  const std::size_t n0 = excluded_.size();
  for (const auto& [a, b] : pairs) excluded_.push_back(pair_key(a, b));
  std::sort(excluded_.begin() + std::ptrdiff_t(n0), excluded_.end());
  std::inplace_merge(excluded_.begin(), excluded_.begin() + std::ptrdiff_t(n0), excluded_.end());
  excluded_.erase(std::unique(excluded_.begin(), excluded_.end()), excluded_.end());
  bb_excluded_stale_ = true;
}

void Contact::include_block_pairs(const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs) {
  std::vector<std::int64_t> keys;
  keys.reserve(pairs.size());
  for (const auto& [a, b] : pairs) keys.push_back(pair_key(a, b));
  std::sort(keys.begin(), keys.end());
  std::vector<std::int64_t> kept;
  kept.reserve(excluded_.size());
  std::set_difference(excluded_.begin(), excluded_.end(), keys.begin(), keys.end(), std::back_inserter(kept));
  excluded_.swap(kept);
  bb_excluded_stale_ = true;
}

// ---- distributed blocks: one evaluation per pair -------------------------------------------------

namespace {
// Knuth's TwoSum: s + e == a + b exactly, s = fl(a + b).
inline void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bb = s - a;
  e = (a - (s - bb)) + (b - bb);
}
}  // namespace

// A node's contact force is a sum over the points acting on it. Summed in the order the points are
// made, its rounding depends on that order, i.e. on how the pairs are split over the ranks, and an
// avalanche amplifies a last-bit difference to 1e-6 of the centre of mass within 200 steps (measured:
// a 1e-15 change of one velocity gives 2.6e-5). The sums are kept as double-doubles (error below
// 2^-106 of the terms) and rounded once, so the same points give the same force on any number of
// ranks, except where the exact sum falls within that error of a rounding boundary.
void Contact::load_node(std::size_t j, double fx, double fy, double fz, double k, double c) {
  if (!sum_mark_[j]) sum_mark_[j] = 1, sum_nodes_.push_back(std::int64_t(j));
  const double in[kSums] = {fx, fy, fz, k, c};
  double* hi = &sum_hi_[kSums * j];
  double* lo = &sum_lo_[kSums * j];
  for (int q = 0; q < kSums; ++q) {
    double e;
    two_sum(hi[q], in[q], hi[q], e);
    lo[q] += e;
  }
}

void Contact::apply_node_sums(lagrange::Vec3Spans f) {
  if (solids_->distributed()) {
    // The touched nodes of other ranks as 1 + 2 kSums doubles (node id, the sums' hi and lo) to
    // their owners, who merge them into their own sums.
    int size = 1;
    MPI_Comm_size(comm_, &size);
    const auto nr = std::size_t(size);
    constexpr int kRec = 1 + 2 * kSums;
    ff_send_n_.assign(nr, 0), ff_recv_n_.assign(nr, 0), ff_send_at_.assign(nr, 0), ff_recv_at_.assign(nr, 0);
    for (const auto node : sum_nodes_) {
      const int r = solids_->node_owner(std::size_t(node));
      if (r != rank_) ff_send_n_[std::size_t(r)] += kRec;
    }
    MPI_Alltoall(ff_send_n_.data(), 1, MPI_INT, ff_recv_n_.data(), 1, MPI_INT, comm_);
    int ns = 0, nrv = 0;
    for (std::size_t r = 0; r < nr; ++r)
      ff_send_at_[r] = ns, ff_recv_at_[r] = nrv, ns += ff_send_n_[r], nrv += ff_recv_n_[r];
    ff_send_.resize(std::size_t(ns)), ff_recv_.resize(std::size_t(nrv));
    std::vector<int>& at = ff_send_n_;  // the packing cursor, then the counts again
    for (std::size_t r = 0; r < nr; ++r) at[r] = ff_send_at_[r];
    for (const auto node : sum_nodes_) {
      const auto j = std::size_t(node);
      const auto r = std::size_t(solids_->node_owner(j));
      if (int(r) == rank_) continue;
      double* o = ff_send_.data() + at[r];
      o[0] = double(node);
      for (int q = 0; q < kSums; ++q) o[1 + q] = sum_hi_[kSums * j + q], o[1 + kSums + q] = sum_lo_[kSums * j + q];
      at[r] += kRec;
    }
    for (std::size_t r = 0; r < nr; ++r) at[r] -= ff_send_at_[r];
    MPI_Alltoallv(ff_send_.data(), ff_send_n_.data(), ff_send_at_.data(), MPI_DOUBLE, ff_recv_.data(),
                  ff_recv_n_.data(), ff_recv_at_.data(), MPI_DOUBLE, comm_);
    const std::size_t nn = node_k_.size();
    for (std::size_t p = 0; p + kRec <= ff_recv_.size(); p += kRec) {
      const auto j = std::size_t(ff_recv_[p]);
      RB_CHECK(j < nn && solids_->owns_node(j), "contact: a rank sent forces for node " << j << ", not this rank's");
      if (!sum_mark_[j]) sum_mark_[j] = 1, sum_nodes_.push_back(std::int64_t(j));
      for (int q = 0; q < kSums; ++q) {
        double e;
        two_sum(sum_hi_[kSums * j + q], ff_recv_[p + 1 + q], sum_hi_[kSums * j + q], e);
        sum_lo_[kSums * j + q] += e + ff_recv_[p + 1 + kSums + q];
      }
    }
  }
  for (const auto node : sum_nodes_) {
    const auto j = std::size_t(node);
    double* hi = &sum_hi_[kSums * j];
    double* lo = &sum_lo_[kSums * j];
    if (solids_->owns_node(j)) {
      f.x[j] += hi[0] + lo[0], f.y[j] += hi[1] + lo[1], f.z[j] += hi[2] + lo[2];
      node_k_[j] = hi[3] + lo[3], node_c_[j] = hi[4] + lo[4];
      loaded_nodes_.push_back(node);
    }
    for (int q = 0; q < kSums; ++q) hi[q] = 0.0, lo[q] = 0.0;
    sum_mark_[j] = 0;
  }
  sum_nodes_.clear();
}

void Contact::drop_points_evaluated_elsewhere() {
  if (!solids_->distributed()) return;
  const std::size_t n = cur_.size(), n_bb = bb_pairs_.size();
  std::vector<std::uint8_t> keep(n, 1);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto m = std::size_t(cur_.manifold[i]);
    if (m < n_bb && !evaluates_pair(bb_pairs_[m].first, bb_pairs_[m].second)) keep[i] = 0, ++dropped;
  }
  if (dropped > 0) cur_.keep(keep);
}

bool Contact::excluded_block_pair(std::int32_t a, std::int32_t b) const {
  return std::binary_search(excluded_.begin(), excluded_.end(), pair_key(a, b));
}

std::optional<HealthFault> Contact::check_health() const {
  if (stats_.max_depth_rel > 0.5)
    return HealthFault{"penetration depth / block side",
                       fmt::format("block {} (depth {:.4g} m, side {:.4g} m), contact point", stats_.max_depth_block,
                                   stats_.max_depth_m, side_[std::size_t(stats_.max_depth_block)]),
                       stats_.max_depth_at, stats_.max_depth_rel};
  return std::nullopt;
}

void Contact::energy(Ledger& ledger) const {
  ledger.add("Ep_contact", Ledger::Role::Stored, e_pen_);
  ledger.add("friction_contact", Ledger::Role::Dissipated, d_fric_);
  ledger.add("damping_contact", Ledger::Role::Dissipated, d_damp_);
}

void Contact::history(HistoryRow& row) const {
  row.set("contacts", double(stats_.points));
  row.set("contacts_block_terrain", double(stats_.points_block_terrain));
  row.set("contacts_edge", double(stats_.edge_points));
  row.set("contact_area_blocks_terrain_m2", stats_.area_block_terrain_m2);
  row.set("contact_max_penetration_m", stats_.max_depth_m, HistoryRow::Reduce::Max);
  row.set("contact_max_penetration_rel", stats_.max_depth_rel, HistoryRow::Reduce::Max);
  row.set("contact_max_node_damping_ratio", stats_.max_node_damping_ratio, HistoryRow::Reduce::Max);
  row.set("contact_onset_energy_J", onset_J_);
  row.set("contact_offset_energy_J", offset_J_);
  row.set("contact_onset_entry_energy_J", onset_entry_J_);
  row.set("contact_offset_exit_energy_J", offset_exit_J_);
  row.set("contact_onset_max_depth_rel", onset_depth_rel_, HistoryRow::Reduce::Max);
  onset_depth_rel_ = 0;
  struct {
    double v;
    int r;
  } in{stats_.max_depth_rel, rank_}, out{};
  MPI_Allreduce(&in, &out, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_);
  const bool mine = out.r == rank_;
  row.set("contact_max_penetration_x_m", mine ? stats_.max_depth_at[0] : 0.0);
  row.set("contact_max_penetration_y_m", mine ? stats_.max_depth_at[1] : 0.0);
  row.set("contact_max_penetration_z_m", mine ? stats_.max_depth_at[2] : 0.0);
  // Blocks wholly below the terrain's lowest point have left the model: nothing can stop them,
  // they fall for ever and soon dominate Ek and v-bar. Counted, and said once in the log.
  double below = 0;
  const auto& z = solids_->mesh().z;
  for (std::size_t b = 0; b + 1 < surf_first_.size(); ++b) {
    if (!solids_->owns_block(b)) continue;
    double top = -kInf;
    for (std::int64_t s = surf_first_[b]; s < surf_first_[b + 1]; ++s) top = std::max(top, z[std::size_t(surf_nodes_[std::size_t(s)])]);
    if (top < terrain_lo_z_) below += 1;
  }
  row.set("blocks_below_terrain", below);
  double below_global = 0;
  MPI_Allreduce(&below, &below_global, 1, MPI_DOUBLE, MPI_SUM, comm_);
  if (below_global > 0 && !warned_below_) {
    warned_below_ = true;
    if (rank_ == 0)
      spdlog::warn("{:.0f} block(s) have fallen below the terrain's lowest point (z = {:.4g} m): they have left the "
                   "model and fall freely from now on, inflating Ek and v_bar (history column blocks_below_terrain); "
                   "extend the terrain (e.g. terrain.valley opposite_plateau_length) or close it with walls",
                   below_global, terrain_lo_z_);
  }
}

void Contact::write_fields(FieldSink& sink) const {
  if (rank_ == 0) {
    lagrange::write_terrain(sink, terrain_);
  } else {
    lagrange::write_terrain(sink, lagrange::TerrainMesh{});
  }
}

}  // namespace rb::coupling
