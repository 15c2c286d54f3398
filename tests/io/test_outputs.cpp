// Output files, read back with VTK's own readers and the HDF5 library: a grid decomposed over
// the ranks and a hexahedral mesh, values compared with the analytic fields that were written;
// crash safety of the atomic replacement by fault injection; the time history in CSV and HDF5.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPImageDataReader.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/field_output.hpp"
#include "io/time_history.hpp"

namespace fs = std::filesystem;

namespace {

struct Ranks {
  int rank = 0, size = 1;
  Ranks() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
};

std::string fresh_dir(const std::string& name) {
  Ranks r;
  const std::string d = (fs::temp_directory_path() / ("rb_test_outputs_" + name + "_np" + std::to_string(r.size))).string();
  if (r.rank == 0) fs::remove_all(d), fs::create_directories(d);
  MPI_Barrier(MPI_COMM_WORLD);
  return d;
}

double f_cell(long i, long j, long k) { return double(i) + 10.0 * double(j) + 100.0 * double(k); }

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Outputs, GridPiecesReadBackWithVtkAndHdf5) {
  Ranks r;
  const std::string dir = fresh_dir("grid");
  const rb::Int3 n{6, 3, 8};
  // Slab decomposition in z: rank r owns k in [b, e).
  const long b = n[2] * r.rank / r.size, e = n[2] * (r.rank + 1) / r.size;
  std::vector<double> f, vx, vy, vz;
  for (long k = b; k < e; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i) {
        f.push_back(f_cell(i, j, k));
        vx.push_back(1.0 * double(i)), vy.push_back(2.0 * double(j)), vz.push_back(-3.0 * double(k));
      }
  rb::io::FrameWriter w(MPI_COMM_WORLD, dir, /*float32=*/false, /*compress=*/true, "case: {name: io}");
  for (int frame = 0; frame < 2; ++frame) {
    w.begin(frame, 0.5 * frame, 10 * frame, false);
    rb::ImagePiece p;
    p.name = "water";
    p.global_cells = n;
    p.begin = {0, 0, b};
    p.end = {n[0], n[1], e};
    p.origin = {1.0, 2.0, 3.0};
    p.h = 0.25;
    p.cell_data = {{"f", {f}}, {"velocity", {vx, vy, vz}}};
    w.image(p);
    w.end();
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (r.rank != 0) return;

  // VTK: the whole grid through the reader that matches what was written.
  vtkImageData* img = nullptr;
  vtkNew<vtkXMLImageDataReader> serial;
  vtkNew<vtkXMLPImageDataReader> parallel;
  if (r.size == 1) {
    serial->SetFileName((dir + "/fields/water_000001.vti").c_str());
    serial->Update();
    img = serial->GetOutput();
  } else {
    parallel->SetFileName((dir + "/fields/water_000001.pvti").c_str());
    parallel->Update();
    img = parallel->GetOutput();
  }
  ASSERT_EQ(img->GetNumberOfCells(), n[0] * n[1] * n[2]);
  double sp[3], org[3];
  img->GetSpacing(sp);
  img->GetOrigin(org);
  EXPECT_DOUBLE_EQ(sp[0], 0.25);
  EXPECT_DOUBLE_EQ(org[2], 3.0);
  vtkDataArray* af = img->GetCellData()->GetArray("f");
  vtkDataArray* av = img->GetCellData()->GetArray("velocity");
  ASSERT_TRUE(af && av);
  EXPECT_EQ(av->GetNumberOfComponents(), 3);
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i) {
        int ijk[3] = {int(i), int(j), int(k)};
        const vtkIdType c = img->ComputeCellId(ijk);
        ASSERT_DOUBLE_EQ(af->GetTuple1(c), f_cell(i, j, k));
        ASSERT_DOUBLE_EQ(av->GetComponent(c, 2), -3.0 * double(k));
      }

  // The .pvd collection lists both frames with their times.
  const std::string pvd = slurp(dir + "/water.pvd");
  EXPECT_NE(pvd.find("timestep=\"0.5\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find(r.size == 1 ? "fields/water_000001.vti" : "fields/water_000001.pvti"), std::string::npos);

  // HDF5: the global [nz][ny][nx] array, whatever the rank count.
  const hid_t file = H5Fopen((dir + "/state.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t ds = H5Dopen2(file, "/water/f", H5P_DEFAULT);
  ASSERT_GE(ds, 0);
  std::vector<double> all(std::size_t(n[0] * n[1] * n[2]));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, all.data());
  H5Dclose(ds);
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i) ASSERT_DOUBLE_EQ(all[std::size_t((k * n[1] + j) * n[0] + i)], f_cell(i, j, k));
  double t = -1;
  const hid_t at = H5Aopen(file, "time_s", H5P_DEFAULT);
  H5Aread(at, H5T_NATIVE_DOUBLE, &t);
  H5Aclose(at);
  EXPECT_DOUBLE_EQ(t, 0.5);
  EXPECT_GT(H5Aexists(file, "case_yaml"), 0);
  H5Fclose(file);
}

TEST(Outputs, HexMeshPiecesReadBackWithVtkAndHdf5) {
  Ranks r;
  const std::string dir = fresh_dir("mesh");
  // Each rank writes one unit hexahedron shifted by its rank along x.
  std::vector<double> x, y, z, ux;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        x.push_back(double(r.rank) * 2 + i), y.push_back(j), z.push_back(k);
        ux.push_back(double(r.rank));
      }
  std::vector<std::int64_t> conn{0, 1, 3, 2, 4, 5, 7, 6};
  std::vector<double> id{double(r.rank)};
  rb::io::FrameWriter w(MPI_COMM_WORLD, dir, true, false, "case: {name: io}");
  w.begin(0, 0.0, 0, false);
  rb::MeshPiece p;
  p.name = "blocks";
  p.x = x, p.y = y, p.z = z;
  p.connectivity = conn;
  p.point_data = {{"ux", {ux}}};
  p.cell_data = {{"block_id", {id}}};
  w.mesh(p);
  w.end();
  MPI_Barrier(MPI_COMM_WORLD);
  if (r.rank != 0) return;

  vtkUnstructuredGrid* ug = nullptr;
  vtkNew<vtkXMLUnstructuredGridReader> serial;
  vtkNew<vtkXMLPUnstructuredGridReader> parallel;
  if (r.size == 1) {
    serial->SetFileName((dir + "/fields/blocks_000000.vtu").c_str());
    serial->Update();
    ug = serial->GetOutput();
  } else {
    parallel->SetFileName((dir + "/fields/blocks_000000.pvtu").c_str());
    parallel->Update();
    ug = parallel->GetOutput();
  }
  ASSERT_EQ(ug->GetNumberOfCells(), r.size);
  ASSERT_EQ(ug->GetNumberOfPoints(), 8 * r.size);
  EXPECT_EQ(ug->GetCellType(0), VTK_HEXAHEDRON);
  // A unit cube: its hexahedron has volume 1 only if the node order is the VTK one.
  double bounds[6];
  ug->GetCell(0)->GetBounds(bounds);
  EXPECT_DOUBLE_EQ(bounds[1] - bounds[0], 1.0);
  vtkDataArray* bid = ug->GetCellData()->GetArray("block_id");
  ASSERT_TRUE(bid);
  for (int c = 0; c < r.size; ++c) EXPECT_DOUBLE_EQ(bid->GetTuple1(c), double(c));

  const hid_t file = H5Fopen((dir + "/state.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t ds = H5Dopen2(file, "/blocks/connectivity", H5P_DEFAULT);
  std::vector<long long> cc(std::size_t(8 * r.size));
  H5Dread(ds, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, cc.data());
  H5Dclose(ds);
  for (int c = 0; c < r.size; ++c) EXPECT_EQ(cc[std::size_t(8 * c)], 8LL * c);  // global point ids
  H5Fclose(file);
}

TEST(Outputs, AtomicReplaceKeepsTheGoodFileWhenTheWriteCrashes) {
  Ranks r;
  if (r.rank != 0) return;
  const std::string dir = (fs::temp_directory_path() / "rb_test_atomic").string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string f = dir + "/good.txt";
  rb::io::write_file_atomic(f, "good\n");
  rb::io::inject_commit_failure(1);  // the next commit "crashes" after writing the temporary file
  EXPECT_THROW(rb::io::write_file_atomic(f, "half-written garbage"), rb::Error);
  EXPECT_EQ(slurp(f), "good\n");
  rb::io::write_file_atomic(f, "newer\n");  // the fault is spent: the next write replaces it
  EXPECT_EQ(slurp(f), "newer\n");
}

TEST(Outputs, AFrameThatCrashesMidWriteLeavesThePreviousStateReadable) {
  Ranks r;
  if (r.size != 1) GTEST_SKIP() << "single-rank fault injection";
  const std::string dir = fresh_dir("crash");
  rb::io::FrameWriter w(MPI_COMM_WORLD, dir, true, true, "case: {name: io}");
  std::vector<double> a{1.0};
  auto write = [&](int frame, double value) {
    a[0] = value;
    w.begin(frame, double(frame), frame, false);
    rb::ImagePiece p{"water", {1, 1, 1}, {0, 0, 0}, {1, 1, 1}, {0, 0, 0}, 1.0, {{"a", {a}}}};
    w.image(p);
    w.end();
  };
  write(0, 7.0);
  rb::io::inject_commit_failure(1);  // the .vti of frame 1 "crashes" before its rename
  EXPECT_THROW(write(1, 8.0), rb::Error);
  rb::io::inject_commit_failure(0);
  EXPECT_FALSE(fs::exists(dir + "/fields/water_000001.vti"));
  const hid_t file = H5Fopen((dir + "/state.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  double v = 0;
  const hid_t ds = H5Dopen2(file, "/water/a", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v);
  H5Dclose(ds);
  H5Fclose(file);
  EXPECT_DOUBLE_EQ(v, 7.0);  // still the previous good frame
}

TEST(Outputs, TimeHistoryCsvAndHdf5HoldTheSameSeries) {
  Ranks r;
  if (r.rank != 0) return;
  const std::string dir = (fs::temp_directory_path() / "rb_test_history").string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  rb::io::TimeHistory h(dir + "/h.csv", dir + "/h.h5", "case: {name: h}");
  for (int i = 0; i < 5; ++i) {
    rb::HistoryRow row;
    row.set("t_s", 0.1 * i);
    row.set("E_J", 1.0 / 3.0 * i);
    if (i >= 2) row.set("late", 42.0);  // a column that appears later: NaN before
    h.append(row);
  }
  h.flush();
  std::ifstream csv(dir + "/h.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t_s,E_J,late");
  std::getline(csv, line);
  EXPECT_EQ(line, "0,0,nan");
  std::getline(csv, line);
  std::getline(csv, line);
  EXPECT_EQ(std::stod(line.substr(line.find(',') + 1)), 2.0 / 3.0);  // %.17g round-trips doubles

  const hid_t file = H5Fopen((dir + "/h.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  std::vector<double> e(5);
  const hid_t ds = H5Dopen2(file, "/history/E_J", H5P_DEFAULT);
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e.data());
  H5Dclose(ds);
  H5Fclose(file);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(e[std::size_t(i)], 1.0 / 3.0 * i);
}
