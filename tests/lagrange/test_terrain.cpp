// Fixed terrain (lagrange/terrain.hpp): the generators against their analytic areas, normals on
// the free side, welded parts (edges shared by exactly two triangles, boundary length equal to the
// perimeter), the resolution bound, parameter errors; the ESRI ASCII grid of a known plane; the
// STL pre-check and the one-line messages for broken files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <utility>

#include "core/error.hpp"
#include "lagrange/terrain.hpp"
#include "../support/test_helpers.hpp"

using namespace rb::lagrange;

namespace {

const std::string data_dir = std::string(RB_TEST_DATA_DIR) + "/terrain/";
constexpr double deg = std::numbers::pi / 180;

// Directed edge (a → b) counts; an edge of a consistently oriented surface that two triangles
// share appears once in each direction.
struct Edges {
  std::map<std::pair<std::int64_t, std::int64_t>, int> directed, undirected;
  explicit Edges(const TerrainMesh& m) {
    for (std::size_t t = 0; t < m.triangles(); ++t)
      for (int k = 0; k < 3; ++k) {
        const auto a = m.tri[3 * t + std::size_t(k)], b = m.tri[3 * t + std::size_t((k + 1) % 3)];
        ++directed[{a, b}];
        ++undirected[{std::min(a, b), std::max(a, b)}];
      }
  }
  // Every edge used once or twice; twice-used edges opposite in direction. Returns the boundary length.
  double check_manifold(const TerrainMesh& m) const {
    double boundary = 0;
    for (const auto& [e, n] : undirected) {
      EXPECT_TRUE(n == 1 || n == 2) << "edge " << e.first << "-" << e.second << " used " << n << " times";
      if (n == 2) {
        EXPECT_EQ(directed.count({e.first, e.second}), 1u);
        EXPECT_EQ(directed.count({e.second, e.first}), 1u) << "inconsistent orientation across an edge";
      } else {
        const auto a = std::size_t(e.first), b = std::size_t(e.second);
        boundary += std::hypot(m.x[a] - m.x[b], m.y[a] - m.y[b], m.z[a] - m.z[b]);
      }
    }
    return boundary;
  }
};

using rb::test::message_of;

}  // namespace

TEST(TerrainMesh, AppendShiftsIdsAndSurfaceIds) {
  TankParams t;
  TerrainMesh a = make_plane({}), b = make_tank(t);
  const auto na = a.points(), ta = a.triangles();
  const double area = a.total_area() + b.total_area();
  a.append(b, 10);
  EXPECT_EQ(a.points(), na + b.points());
  EXPECT_EQ(a.triangles(), ta + b.triangles());
  EXPECT_NEAR(a.total_area(), area, 1e-9);
  EXPECT_EQ(a.surface_id.back(), 14);  // tank part 4 (y+) + 10
  const auto bb = a.bounds();
  EXPECT_DOUBLE_EQ(bb.lo[0], -50);
  EXPECT_DOUBLE_EQ(bb.hi[2], 1);
}

TEST(TerrainGenerators, PlaneAreaAndNormal) {
  for (rb::Vec3 n : {rb::Vec3{0, 0, 1}, rb::Vec3{1, 1, 1}, rb::Vec3{-1, 0, 0}, rb::Vec3{0.2, -3, 0.5}}) {
    PlaneParams p;
    p.point = {1, 2, 3};
    p.normal = n;
    p.half_size = {4, 2.5};
    p.max_edge = 0.7;
    const TerrainMesh m = make_plane(p);
    EXPECT_NEAR(m.total_area(), 4 * 4 * 2.5, 1e-9);
    EXPECT_LE(m.max_edge(), 0.7 * (1 + 1e-12));
    const double ln = std::hypot(n[0], n[1], n[2]);
    for (std::size_t t = 0; t < m.triangles(); ++t) {
      const auto nt = m.normal(t);
      ASSERT_NEAR(nt[0] * n[0] + nt[1] * n[1] + nt[2] * n[2], ln, 1e-12);
    }
    // the plane passes through the point: every vertex satisfies n·(x − p) = 0
    for (std::size_t i = 0; i < m.points(); ++i)
      ASSERT_NEAR(n[0] * (m.x[i] - 1) + n[1] * (m.y[i] - 2) + n[2] * (m.z[i] - 3), 0, 1e-12);
    const double boundary = Edges(m).check_manifold(m);
    EXPECT_NEAR(boundary, 2 * (8 + 5), 1e-9);
  }
  EXPECT_EQ(make_plane({}).triangles(), 2u);  // max_edge 0: coarsest
}

TEST(TerrainGenerators, LaboratoryChute) {
  ChuteParams p;  // 35°, 4 m slope 2 m wide, 10 m run-out widening to 6 m
  p.max_edge = 0.25;
  const TerrainMesh m = make_chute(p);
  const double L = 4, Lr = 10, w0 = 2, w1 = 6;
  EXPECT_NEAR(m.total_area(), L * w0 + Lr * (w0 + w1) / 2, 1e-9);
  EXPECT_LE(m.max_edge(), 0.25 * (1 + 1e-12));
  double slope_area = 0;
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    const auto n = m.normal(t);
    ASSERT_GT(n[2], 0) << "triangle " << t;
    if (m.surface_id[t] == 0) {
      slope_area += m.area(t);
      ASSERT_NEAR(n[0], std::sin(35 * deg), 1e-12);
      ASSERT_NEAR(n[2], std::cos(35 * deg), 1e-12);
    } else {
      ASSERT_NEAR(n[2], 1, 1e-14);
    }
  }
  EXPECT_NEAR(slope_area, L * w0, 1e-9);
  // slope and run-out are welded at the break: the only boundary is the outline
  const double perimeter = 2 * L + w0 + w1 + 2 * std::hypot(Lr, (w1 - w0) / 2);
  EXPECT_NEAR(Edges(m).check_manifold(m), perimeter, 1e-9);
  const auto b = m.bounds();
  EXPECT_NEAR(b.lo[0], -L * std::cos(35 * deg), 1e-12);
  EXPECT_NEAR(b.hi[2], L * std::sin(35 * deg), 1e-12);
  EXPECT_NEAR(b.hi[0], Lr, 1e-12);
  EXPECT_NEAR(b.hi[1] - b.lo[1], w1, 1e-12);
}

TEST(TerrainGenerators, LaboratoryChuteGroundAndHillsideContinueTheRunOutAndTheSlope) {
  ChuteParams p;  // the DESIGN.md §3.4 chute with 3 m of ground beside and beyond the run-out
  p.max_edge = 0.25;
  p.ground_margin = 3;
  const TerrainMesh m = make_chute(p);
  const double L = 4, Lr = 10, w0 = 2, w1 = 6, g = 3, W = w1 / 2 + g;
  // the ground is the rectangle [0, Lr + g] x [-W, W] without the run-out's trapezoid
  const double runout = Lr * (w0 + w1) / 2, ground = (Lr + g) * 2 * W - runout;
  EXPECT_NEAR(m.total_area(), L * w0 + runout + ground, 1e-9);
  EXPECT_LE(m.max_edge(), 0.25 * (1 + 1e-12));
  double ground_area = 0;
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    if (m.surface_id[t] != 2) continue;
    ground_area += m.area(t);
    ASSERT_NEAR(m.normal(t)[2], 1, 1e-14) << "triangle " << t;
    for (int k = 0; k < 3; ++k) ASSERT_EQ(m.z[std::size_t(m.tri[3 * t + std::size_t(k)])], 0.0);
  }
  EXPECT_NEAR(ground_area, ground, 1e-9);
  // conforming and welded to the run-out: the run-out's sides and end are interior edges, the
  // boundary is the slope's outline and the ground's (its edge along the break, its sides, its end)
  const double boundary = 2 * L + w0 + 2 * (W - w0 / 2) + 2 * (Lr + g) + 2 * W;
  EXPECT_NEAR(Edges(m).check_manifold(m), boundary, 1e-9);
  const auto b = m.bounds();
  EXPECT_NEAR(b.hi[0], Lr + g, 1e-12);
  EXPECT_NEAR(b.hi[1] - b.lo[1], 2 * W, 1e-12);
  {  // a run-out that narrows (w1 < w0): the ground is max(w0, w1)/2 + g wide, every triangle faces up
    ChuteParams q = p;
    q.width_slope = 6, q.width_runout_end = 2, q.ground_margin = 1;
    const TerrainMesh n = make_chute(q);
    for (std::size_t t = 0; t < n.triangles(); ++t) ASSERT_GT(n.normal(t)[2], 0) << "triangle " << t;
    EXPECT_NEAR(n.total_area(), 4 * 6 + (10 + 1) * 2 * (3 + 1), 1e-9);  // slope + the ground's rectangle
  }
  {  // with the hillside: the slope's plane continued beside the slope out to |y| = W, welded to the
     // slope's sides and to the ground's edge along the break
    ChuteParams q = p;
    q.hillside = true;
    const TerrainMesh h = make_chute(q);
    EXPECT_NEAR(h.total_area(), L * 2 * W + runout + ground, 1e-9);
    EXPECT_LE(h.max_edge(), 0.25 * (1 + 1e-12));
    double hill_area = 0;
    for (std::size_t t = 0; t < h.triangles(); ++t) {
      if (h.surface_id[t] != 3) continue;
      hill_area += h.area(t);
      const auto n = h.normal(t);
      ASSERT_NEAR(n[0], std::sin(35 * deg), 1e-12) << "triangle " << t;
      ASSERT_NEAR(n[1], 0, 1e-12) << "triangle " << t;
      ASSERT_NEAR(n[2], std::cos(35 * deg), 1e-12) << "triangle " << t;
      for (int k = 0; k < 3; ++k) {  // beside the slope: w0/2 <= |y| <= W, in the slope's plane
        const auto v = std::size_t(h.tri[3 * t + std::size_t(k)]);
        ASSERT_GE(std::abs(h.y[v]), w0 / 2 - 1e-12);
        ASSERT_LE(std::abs(h.y[v]), W + 1e-12);
        ASSERT_NEAR(h.x[v] * std::sin(35 * deg) + h.z[v] * std::cos(35 * deg), 0, 1e-12);
      }
    }
    EXPECT_NEAR(hill_area, L * 2 * (W - w0 / 2), 1e-9);
    // boundary: the top edge across 2W, the hillside's outer sides, the ground's sides and end
    EXPECT_NEAR(Edges(h).check_manifold(h), 2 * W + 2 * L + 2 * (Lr + g) + 2 * W, 1e-9);
    ChuteParams r = q;
    r.ground_margin = 0;
    EXPECT_EQ(message_of([&] { make_chute(r, "c.yaml", "terrain[0]"); }),
              "c.yaml: terrain[0].hillside: needs ground_margin > 0: the hillside reaches out to the ground's half "
              "width and meets the ground");
  }
  p.ground_margin = -1;
  EXPECT_EQ(message_of([&] { make_chute(p, "c.yaml", "terrain[0]"); }),
            "c.yaml: terrain[0].ground_margin: must be >= 0 m (0: no ground), got -1");
  p.ground_margin = 1, p.runout_length = 0;
  EXPECT_EQ(message_of([&] { make_chute(p, "c.yaml", "terrain[0]"); }),
            "c.yaml: terrain[0].ground_margin: needs a run-out (runout_length > 0): the ground continues the run-out");
}

TEST(TerrainGenerators, RiverValley) {
  ValleyParams p;  // DESIGN.md §3.2 reconstruction
  p.max_edge = 5;
  const TerrainMesh m = make_valley(p);
  const double ls = 150 / std::sin(45 * deg), lo = 110 / std::sin(30 * deg);
  EXPECT_NEAR(m.total_area(), (ls + 2.68 + lo) * 150, 1e-6);
  EXPECT_LE(m.max_edge(), 5 * (1 + 1e-12));
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    const auto n = m.normal(t);
    ASSERT_GT(n[2], 0);
    const double expected_nx[3] = {std::sin(45 * deg), 0, -std::sin(30 * deg)};
    ASSERT_NEAR(n[0], expected_nx[m.surface_id[t]], 1e-12) << "part " << m.surface_id[t];
  }
  // the water line 10 m above the bed is 30 m wide (the reconstruction's check)
  EXPECT_NEAR(10 / std::tan(45 * deg) + 2.68 + 10 / std::tan(30 * deg), 30, 0.01);
  EXPECT_NEAR(Edges(m).check_manifold(m), 2 * 150 + 2 * (ls + 2.68 + lo), 1e-6);
  // V valley: no bed, two parts welded along the thalweg
  p.bed_width = 0;
  p.max_edge = 0;
  const TerrainMesh v = make_valley(p);
  EXPECT_EQ(v.triangles(), 4u);
  EXPECT_NEAR(v.total_area(), (ls + lo) * 150, 1e-6);
  EXPECT_NEAR(Edges(v).check_manifold(v), 2 * 150 + 2 * (ls + lo), 1e-6);
}

TEST(TerrainGenerators, ValleyPlateausContinueBeyondTheCrests) {
  ValleyParams p;
  p.max_edge = 5;
  p.opposite_plateau_length = 60, p.source_plateau_length = 20;
  const TerrainMesh m = make_valley(p);
  const double ls = 150 / std::sin(45 * deg), lo = 110 / std::sin(30 * deg);
  const double xs = -150 / std::tan(45 * deg), xo = 2.68 + 110 / std::tan(30 * deg);
  EXPECT_NEAR(m.total_area(), (ls + 2.68 + lo + 60 + 20) * 150, 1e-6);
  EXPECT_LE(m.max_edge(), 5 * (1 + 1e-12));
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    const int id = m.surface_id[t];
    if (id < 3) continue;
    const auto n = m.normal(t);
    ASSERT_NEAR(n[2], 1, 1e-12);  // horizontal, facing up
    for (int k = 0; k < 3; ++k) {
      const auto i = std::size_t(m.tri[3 * t + std::size_t(k)]);
      ASSERT_NEAR(m.z[i], id == 3 ? 110 : 150, 1e-9);
      if (id == 3) ASSERT_TRUE(m.x[i] >= xo - 1e-9 && m.x[i] <= xo + 60 + 1e-9);
      else ASSERT_TRUE(m.x[i] >= xs - 20 - 1e-9 && m.x[i] <= xs + 1e-9);
    }
  }
  // welded along both crests: the boundary is only the outer rim (the crests are interior edges)
  EXPECT_NEAR(Edges(m).check_manifold(m), 2 * 150 + 2 * (ls + 2.68 + lo + 60 + 20), 1e-6);
  const auto bb = m.bounds();
  EXPECT_NEAR(bb.lo[0], xs - 20, 1e-9);
  EXPECT_NEAR(bb.hi[0], xo + 60, 1e-9);
  p.opposite_plateau_length = -1;
  EXPECT_EQ(message_of([&] { make_valley(p, "c.yaml", "terrain[0]"); }),
            "c.yaml: terrain[0].opposite_plateau_length: must be >= 0 m (0: no plateau), got -1");
}

TEST(TerrainGenerators, TankIsWatertightExceptItsRim) {
  TankParams p;
  p.lo = {0, 0, 0};
  p.hi = {0.584, 0.02, 0.584};  // the dam-break tank, a thin slab
  p.max_edge = 0.05;
  const TerrainMesh m = make_tank(p);
  const double a = 0.584, b = 0.02, h = 0.584;
  EXPECT_NEAR(m.total_area(), a * b + 2 * h * (a + b), 1e-12);
  EXPECT_LE(m.max_edge(), 0.05 * (1 + 1e-12));
  const Edges e(m);
  EXPECT_NEAR(e.check_manifold(m), 2 * (a + b), 1e-12);  // boundary = the rim at the top
  for (const auto& [edge, n] : e.undirected)
    if (n == 1) {
      ASSERT_DOUBLE_EQ(m.z[std::size_t(edge.first)], h);
      ASSERT_DOUBLE_EQ(m.z[std::size_t(edge.second)], h);
    }
  // normals inward: from each triangle's centroid, a step along n stays inside the box
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    const auto n = m.normal(t);
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const auto q = std::size_t(m.tri[3 * t + std::size_t(k)]);
      c[0] += m.x[q] / 3, c[1] += m.y[q] / 3, c[2] += m.z[q] / 3;
    }
    const double s = 1e-3;
    ASSERT_TRUE(c[0] + s * n[0] > 0 && c[0] + s * n[0] < a && c[1] + s * n[1] > 0 && c[1] + s * n[1] < b &&
                c[2] + s * n[2] > 0)
        << "triangle " << t << " part " << m.surface_id[t];
  }
}

TEST(TerrainGenerators, ParameterErrorsNameTheKey) {
  ChuteParams c;
  c.angle_deg = 95;
  EXPECT_EQ(message_of([&] { make_chute(c, "case.yaml", "terrain[0]"); }),
            "case.yaml: terrain[0].angle_deg: must be in (0, 90) degrees, got 95");
  c = {};
  c.width_runout_end = -1;
  EXPECT_EQ(message_of([&] { make_chute(c, "case.yaml", "terrain[1]"); }),
            "case.yaml: terrain[1].width_runout_end: must be > 0 m, got -1");
  ValleyParams v;
  v.bed_width = -2;
  EXPECT_EQ(message_of([&] { make_valley(v, "c.yaml", "terrain[0]"); }),
            "c.yaml: terrain[0].bed_width: must be >= 0 m (0: a V valley), got -2");
  PlaneParams p;
  p.normal = {0, 0, 0};
  EXPECT_EQ(message_of([&] { make_plane(p, "c.yaml", "terrain[2]"); }), "c.yaml: terrain[2].normal: must not be the zero vector");
  TankParams t;
  t.hi = {1, 0, 1};
  EXPECT_EQ(message_of([&] { make_tank(t, "c.yaml", "terrain[3]"); }),
            "c.yaml: terrain[3].hi: must exceed lo in every axis, got y: 0 >= 0");
  ValleyParams big;
  big.max_edge = 0.01;  // ≈ 6.5e4 m² / 5e-5 m² per triangle: over the guard
  EXPECT_NE(message_of([&] { make_valley(big, "c.yaml", "terrain[0]"); }).find("terrain[0].max_edge: max_edge = 0.01 m gives about"),
            std::string::npos);
}

TEST(TerrainEsri, PlaneIsReproducedAtEveryNode) {
  const TerrainMesh m = read_esri_ascii(data_dir + "plane.asc");
  const double a = 0.5, b = -0.25, c = 10, cs = 2;
  ASSERT_EQ(m.points(), 20u);
  ASSERT_EQ(m.triangles(), 2u * 4 * 3);
  for (std::size_t i = 0; i < m.points(); ++i) {
    ASSERT_NEAR(m.z[i], a * m.x[i] + b * m.y[i] + c, 1e-6);
    // nodes are the cell centres: corner (100, 200) + (i + ½) cellsize
    const double fi = (m.x[i] - 100) / cs - 0.5, fj = (m.y[i] - 200) / cs - 0.5;
    ASSERT_NEAR(fi, std::round(fi), 1e-12);
    ASSERT_NEAR(fj, std::round(fj), 1e-12);
  }
  EXPECT_NEAR(m.total_area(), 4 * 3 * cs * cs * std::sqrt(1 + a * a + b * b), 1e-5);
  for (std::size_t t = 0; t < m.triangles(); ++t) ASSERT_GT(m.normal(t)[2], 0);
  const auto bb = m.bounds();
  EXPECT_DOUBLE_EQ(bb.lo[0], 101);
  EXPECT_DOUBLE_EQ(bb.hi[1], 207);
}

TEST(TerrainEsri, NodataCellsGiveNoTriangles) {
  const TerrainMesh m = read_esri_ascii(data_dir + "nodata.asc");
  // 4 × 3 centres, 3 × 2 squares; the NODATA centre (row 2, column 2) touches 4 of them
  EXPECT_EQ(m.triangles(), 4u);
  EXPECT_EQ(m.points(), 6u);
  EXPECT_NEAR(m.total_area(), 2, 1e-12);
  for (std::size_t i = 0; i < m.points(); ++i) EXPECT_GE(m.x[i], 2);  // xllcenter 0: the right two columns
}

TEST(TerrainEsri, BrokenFilesAreRejectedWithOneLine) {
  const std::string d = data_dir;
  EXPECT_EQ(message_of([&] { read_esri_ascii(d + "empty.asc"); }), d + "empty.asc: terrain.file: empty file");
  EXPECT_EQ(message_of([&] { read_esri_ascii(d + "missing_cellsize.asc"); }),
            d + "missing_cellsize.asc: terrain.file: missing header key 'cellsize'");
  EXPECT_EQ(message_of([&] { read_esri_ascii(d + "non_numeric.asc"); }),
            d + "non_numeric.asc:7: terrain.file: value 'x4' (row 2, column 2) is not a number");
  EXPECT_EQ(message_of([&] { read_esri_ascii(d + "wrong_count.asc"); }),
            d + "wrong_count.asc: terrain.file: expected 6 values (ncols × nrows = 3 × 2), found 5");
  EXPECT_EQ(message_of([&] { read_esri_ascii(d + "no_such_file.asc", "terrain[4].file"); }),
            d + "no_such_file.asc: terrain[4].file: no such file (or not a regular file)");
  EXPECT_EQ(message_of([&] { read_esri_ascii(d + "garbage.stl"); }),
            d + "garbage.stl:1: terrain.file: unknown header key 'this'");
}

TEST(TerrainStlCheck, FormatAndSizeRule) {
  const std::string d = data_dir;
  EXPECT_EQ(check_stl_file(d + "pyramid_ascii.stl"), StlFormat::Ascii);
  EXPECT_EQ(message_of([&] { check_stl_file(d + "empty.stl"); }), d + "empty.stl: terrain.file: empty file");
  EXPECT_EQ(message_of([&] { check_stl_file(d + "truncated_binary.stl"); }),
            d + "truncated_binary.stl: terrain.file: not an ASCII STL ('solid' … 'facet'), and as a binary STL its size "
                "154 bytes != 84 + 50 × 2 (the triangle count in its header)");
  EXPECT_EQ(message_of([&] { check_stl_file(d + "garbage.stl"); }),
            d + "garbage.stl: terrain.file: not an ASCII STL ('solid' … 'facet') and too short for a binary STL (19 bytes < 84)");
  // a binary file whose 80-byte header begins with "solid" is still binary when the size fits
  const std::string f = testing::TempDir() + "solid_header.stl";
  {
    std::ofstream o(f, std::ios::binary);
    std::string header = "solid but binary";
    header.resize(80, ' ');
    o.write(header.data(), 80);
    const std::uint32_t n = 1;
    o.write(reinterpret_cast<const char*>(&n), 4);
    const float v[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    o.write(reinterpret_cast<const char*>(v), sizeof v);
    o.write("\0\0", 2);
  }
  EXPECT_EQ(check_stl_file(f), StlFormat::Binary);
}

TEST(TerrainValidate, RejectsNonFiniteAndDegenerate) {
  TerrainMesh m = make_plane({});
  m.z[1] = std::nan("");
  EXPECT_EQ(message_of([&] { validate_terrain(m, "f.stl"); }), "f.stl: terrain.file: point 1 has a non-finite coordinate (50, -50, nan)");
  m = make_plane({});
  m.tri[2] = m.tri[1];
  EXPECT_EQ(message_of([&] { validate_terrain(m, "f.stl"); }),
            "f.stl: terrain.file: triangle 0 has zero area (repeated or collinear points)");
  EXPECT_EQ(message_of([&] { validate_terrain(TerrainMesh{}, "f.obj"); }), "f.obj: terrain.file: no triangles");
}

TEST(TerrainMesh, TransformAndFlip) {
  TerrainMesh m = make_chute({});
  const double a = m.total_area();
  m.transform(2, {1, 2, 3});
  EXPECT_NEAR(m.total_area(), 4 * a, 1e-9);
  EXPECT_NEAR(m.bounds().hi[0], 2 * 10 + 1, 1e-12);
  m.flip();
  for (std::size_t t = 0; t < m.triangles(); ++t) ASSERT_LT(m.normal(t)[2], 0);
}
