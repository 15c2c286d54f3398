// Terrain files through VTK (io/terrain_files.hpp): a binary STL cube written here and read back
// (area 6, outward normals, 8 merged points), the ASCII STL and OBJ samples (triangle count, area,
// normals), scale/translate/flip, every broken file rejected with its one-line message, and the
// terrain written through the FieldSink read back with vtkXMLUnstructuredGridReader.
#include <gtest/gtest.h>
#include <mpi.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/error.hpp"
#include "io/field_output.hpp"
#include "io/terrain_files.hpp"
#include "lagrange/terrain.hpp"
#include "../support/test_helpers.hpp"

using namespace rb;

namespace {

const std::string data_dir = std::string(RB_TEST_DATA_DIR) + "/terrain/";

using rb::test::message_of;

// Unit cube [0,1]³ as 12 triangles, counter-clockwise seen from outside; header starts "solid"
// on purpose (binary files exported by some CAD tools do).
void write_binary_cube(const std::string& path) {
  const float c[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  const float normals[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  std::ofstream o(path, std::ios::binary);
  std::string header = "solid cube written by test_terrain_files";
  header.resize(80, ' ');
  o.write(header.data(), 80);
  const std::uint32_t n = 12;
  o.write(reinterpret_cast<const char*>(&n), 4);
  for (int f = 0; f < 6; ++f)
    for (const auto& t : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
      o.write(reinterpret_cast<const char*>(normals[f]), 12);
      for (int k : t) o.write(reinterpret_cast<const char*>(c[quads[f][k]]), 12);
      o.write("\0\0", 2);
    }
}

}  // namespace

TEST(TerrainFiles, BinaryStlCubeRoundTrip) {
  const std::string f = testing::TempDir() + "rb_cube.stl";
  write_binary_cube(f);
  ASSERT_EQ(std::filesystem::file_size(f), 84u + 50u * 12u);
  ASSERT_EQ(lagrange::check_stl_file(f), lagrange::StlFormat::Binary);
  const lagrange::TerrainMesh m = io::read_stl(f);
  EXPECT_EQ(m.triangles(), 12u);
  EXPECT_EQ(m.points(), 8u);  // merged
  EXPECT_NEAR(m.total_area(), 6, 1e-12);
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    const auto n = m.normal(t);
    // outward: the normal is a unit axis vector pointing away from the centre (½, ½, ½)
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const auto q = std::size_t(m.tri[3 * t + std::size_t(k)]);
      c[0] += m.x[q] / 3, c[1] += m.y[q] / 3, c[2] += m.z[q] / 3;
    }
    ASSERT_NEAR(std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]), 1, 1e-12);
    ASSERT_GT(n[0] * (c[0] - 0.5) + n[1] * (c[1] - 0.5) + n[2] * (c[2] - 0.5), 0.1) << "triangle " << t;
  }
}

TEST(TerrainFiles, AsciiStlAndObjSamples) {
  const auto p = io::read_stl(data_dir + "pyramid_ascii.stl");
  EXPECT_EQ(p.triangles(), 4u);
  EXPECT_EQ(p.points(), 5u);
  EXPECT_NEAR(p.total_area(), 4 * std::sqrt(2.0), 1e-6);
  for (std::size_t t = 0; t < p.triangles(); ++t) EXPECT_NEAR(p.normal(t)[2], std::sqrt(0.5), 1e-6);

  const auto o = io::read_obj(data_dir + "strip_quads.obj");
  EXPECT_EQ(o.triangles(), 6u);  // 3 quads as fans
  EXPECT_EQ(o.points(), 8u);
  EXPECT_NEAR(o.total_area(), 3, 1e-12);
  for (std::size_t t = 0; t < o.triangles(); ++t) EXPECT_NEAR(o.normal(t)[2], 1, 1e-12);
}

TEST(TerrainFiles, ScaleTranslateFlipAndDispatch) {
  io::TerrainFileOptions opt;
  opt.scale = 0.5;
  opt.translate = {10, 0, -1};
  opt.flip = true;
  const auto m = io::read_terrain_file(data_dir + "strip_quads.obj", opt, "terrain[3]");
  EXPECT_NEAR(m.total_area(), 0.75, 1e-12);
  EXPECT_NEAR(m.bounds().lo[0], 10, 1e-12);
  EXPECT_NEAR(m.bounds().hi[2], 0, 1e-12);
  for (std::size_t t = 0; t < m.triangles(); ++t) EXPECT_NEAR(m.normal(t)[2], -1, 1e-12);
  EXPECT_EQ(io::read_terrain_file(data_dir + "plane.asc").triangles(), 24u);
  opt.scale = 0;
  EXPECT_EQ(message_of([&] { io::read_terrain_file(data_dir + "plane.asc", opt, "terrain[1]", "case.yaml"); }),
            "case.yaml: terrain[1].scale: must be a finite number > 0, got 0.000000");
  EXPECT_EQ(message_of([&] { io::read_terrain_file(data_dir + "x.ply", {}, "terrain[1]"); }),
            data_dir + "x.ply: terrain[1].file: unknown extension '.ply' (expected .stl, .obj or .asc, or give format)");
}

TEST(TerrainFiles, BrokenFilesAreRejectedWithOneLine) {
  const std::string d = data_dir;
  EXPECT_EQ(message_of([&] { io::read_stl(d + "empty.stl"); }), d + "empty.stl: terrain.file: empty file");
  EXPECT_EQ(message_of([&] { io::read_stl(d + "truncated_binary.stl"); }),
            d + "truncated_binary.stl: terrain.file: not an ASCII STL ('solid' … 'facet'), and as a binary STL its size "
                "154 bytes != 84 + 50 × 2 (the triangle count in its header)");
  EXPECT_EQ(message_of([&] { io::read_stl(d + "garbage.stl"); }),
            d + "garbage.stl: terrain.file: not an ASCII STL ('solid' … 'facet') and too short for a binary STL (19 bytes < 84)");
  EXPECT_EQ(message_of([&] { io::read_stl(d + "no_facets.stl"); }).rfind(d + "no_facets.stl: terrain.file: ", 0), 0u);
  EXPECT_NE(message_of([&] { io::read_stl(d + "nan_vertex.stl"); }).find(d + "nan_vertex.stl: terrain.file: "), std::string::npos);
  EXPECT_EQ(message_of([&] { io::read_obj(d + "garbage.obj"); }).rfind(d + "garbage.obj: terrain.file: ", 0), 0u);
  EXPECT_EQ(message_of([&] { io::read_obj(d + "empty.stl"); }), d + "empty.stl: terrain.file: empty file");
  EXPECT_EQ(message_of([&] { io::read_obj(d + "missing.obj"); }), d + "missing.obj: terrain.file: no such file (or not a regular file)");
  // print the VTK-derived messages so the report can quote them
  for (const char* f : {"no_facets.stl", "nan_vertex.stl"}) std::cout << message_of([&] { io::read_stl(d + f); }) << "\n";
  std::cout << message_of([&] { io::read_obj(d + "garbage.obj"); }) << "\n";
}

TEST(TerrainFiles, FieldSinkWritesTriangles) {
  lagrange::ChuteParams c;
  c.max_edge = 1;
  const auto m = lagrange::make_chute(c);
  const std::string dir = testing::TempDir() + "rb_terrain_fields";
  std::filesystem::remove_all(dir);
  {
    io::FrameWriter w(MPI_COMM_SELF, dir, false, false, "terrain: test");
    w.begin(0, 0.0, 0, false);
    lagrange::write_terrain(w, m);
    w.end();
  }
  std::string vtu;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.path().extension() == ".vtu") vtu = e.path().string();
  ASSERT_FALSE(vtu.empty());
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(vtu.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  ASSERT_EQ(g->GetNumberOfCells(), vtkIdType(m.triangles()));
  ASSERT_EQ(g->GetNumberOfPoints(), vtkIdType(m.points()));
  EXPECT_EQ(g->GetCellType(0), VTK_TRIANGLE);
  vtkDataArray* sid = g->GetCellData()->GetArray("surface_id");
  ASSERT_NE(sid, nullptr);
  EXPECT_DOUBLE_EQ(sid->GetTuple1(vtkIdType(m.triangles() - 1)), 1);  // run-out
  vtkDataArray* n = g->GetCellData()->GetArray("normal");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->GetNumberOfComponents(), 3);
  EXPECT_NEAR(n->GetTuple3(0)[2], std::cos(35 * std::acos(-1.0) / 180), 1e-12);
}

TEST(TerrainFiles, BrokenAsciiStlReportsVtkReason) {
  const std::string d = data_dir;
  for (const char* f : {"truncated_ascii.stl", "bad_number_ascii.stl"}) {
    const std::string msg = message_of([&] { io::read_stl(d + f); });
    std::cout << msg << "\n";
    EXPECT_EQ(msg.rfind(d + f + ": terrain.file: ", 0), 0u);
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
}

TEST(TerrainFiles, FuzzFindingsAreRefusedWithAnInputError) {
  // The reproducers libFuzzer found (fuzz/findings, docs/robustness.md): a NUL byte that hung the
  // ESRI tokenizer, ASCII STL files VTK would read as binary (garbage, an 18.8 GB allocation), OBJ
  // faces whose normal/texture index has no vn/vt line (a segfault inside vtkOBJReader). Each must
  // now be a one-line rb::InputError naming the file.
  const std::string d = std::string(RB_SOURCE_DIR) + "/fuzz/findings/";
  const std::pair<const char*, std::function<void(const std::string&)>> cases[] = {
      {"esri_ascii-nul-byte-hang.asc", [](const std::string& p) { lagrange::read_esri_ascii(p); }},
      {"esri_ascii-nul-after-grid-hang.asc", [](const std::string& p) { lagrange::read_esri_ascii(p); }},
      {"fuzz_esri_ascii-timeout-8b45ce3a510725aa58fad83264c1aea981eb6b0e",
       [](const std::string& p) { lagrange::read_esri_ascii(p); }},
      {"stl-ascii-utf8-name-read-as-binary.stl", [](const std::string& p) { io::read_stl(p); }},
      {"stl-ascii-read-as-binary-by-vtk.stl", [](const std::string& p) { io::read_stl(p); }},
      {"obj-normal-index-without-vn-segv.obj", [](const std::string& p) { io::read_obj(p); }},
      {"obj-texture-index-without-vt-segv.obj", [](const std::string& p) { io::read_obj(p); }},
      {"obj-malformed-corner-segv.obj", [](const std::string& p) { io::read_obj(p); }},
      {"obj-mixed-corner-forms.obj", [](const std::string& p) { io::read_obj(p); }},
  };
  for (const auto& [name, read] : cases) {
    const std::string path = d + name;
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    const std::string msg = message_of([&] { read(path); });
    EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << name << ": " << msg;
    std::cout << msg << "\n";
  }
}
