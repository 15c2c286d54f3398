#include "io/field_output.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <fmt/format.h>

#include <filesystem>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_util.hpp"

namespace rb::io {

namespace {

vtkSmartPointer<vtkDataArray> make_array(const FieldArray& a, bool float32) {
  vtkSmartPointer<vtkDataArray> arr;
  if (float32) arr = vtkSmartPointer<vtkFloatArray>::New();
  else arr = vtkSmartPointer<vtkDoubleArray>::New();
  const int nc = int(a.components.size());
  const vtkIdType n = nc ? vtkIdType(a.components[0].size()) : 0;
  arr->SetName(a.name.c_str());
  arr->SetNumberOfComponents(nc);
  arr->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i)
    for (int c = 0; c < nc; ++c) arr->SetComponent(i, c, a.components[std::size_t(c)][std::size_t(i)]);
  return arr;
}

template <class Writer>
void write_vtk(Writer* w, vtkDataObject* data, const std::string& final_path, bool compress) {
  const std::string tmp = temp_path_for(final_path);
  w->SetInputData(data);
  w->SetFileName(tmp.c_str());
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();
  w->SetHeaderTypeToUInt64();
  if (compress) w->SetCompressorTypeToZLib();
  else w->SetCompressorTypeToNone();
  if (w->Write() != 1) throw Error("VTK could not write " + tmp);
  commit_file(tmp, final_path);
}

std::string pdata_arrays(const std::vector<FieldArray>& arrays, bool float32) {
  std::string s;
  for (const auto& a : arrays)
    s += fmt::format("      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n",
                     float32 ? "Float32" : "Float64", a.name, a.components.size());
  return s;
}

std::string basename(const std::string& p) { return std::filesystem::path(p).filename().string(); }

}  // namespace

// The HDF5 file of the current frame, open collectively between begin() and end().
struct FrameWriter::H5Frame {
  std::string final_path, temp_path;
  hid_t file = -1;
  ~H5Frame() {
    if (file >= 0) H5Fclose(file);
  }
};

FrameWriter::FrameWriter(MPI_Comm comm, std::string out_dir, bool float32, bool compress, std::string case_yaml)
    : comm_(comm), dir_(std::move(out_dir)), float32_(float32), compress_(compress), case_yaml_(std::move(case_yaml)) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  if (rank_ == 0) make_dirs(dir_ + "/fields");
  MPI_Barrier(comm_);
}

FrameWriter::~FrameWriter() = default;

std::string FrameWriter::frame_tag() const { return fault_ ? std::string("fault") : fmt::format("{:06d}", frame_); }

std::string FrameWriter::piece_file(const std::string& name, const char* ext, int rank) const {
  std::string f = dir_ + "/fields/" + name + "_" + frame_tag();
  if (rank >= 0) f += fmt::format("_{}", rank);
  return f + ext;
}

void FrameWriter::begin(int frame, double t_s, long step, bool fault) {
  frame_ = frame;
  t_ = t_s;
  step_ = step;
  fault_ = fault;
  h5_ = std::make_unique<H5Frame>();
  h5_->final_path = dir_ + (fault ? "/fault.h5" : "/state.h5");
  // Every rank must use the same temporary name: take rank 0's.
  std::string tmp = temp_path_for(h5_->final_path);
  int n = int(tmp.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, comm_);
  tmp.resize(std::size_t(n));
  MPI_Bcast(tmp.data(), n, MPI_CHAR, 0, comm_);
  h5_->temp_path = tmp;
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate");
  h5::check(H5Pset_fapl_mpio(fapl, comm_, MPI_INFO_NULL), "H5Pset_fapl_mpio");
  h5_->file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (h5_->file < 0) throw Error("HDF5: cannot create " + tmp);
  h5::write_string_attribute(h5_->file, "case_yaml", case_yaml_);
  h5::write_double_attribute(h5_->file, "time_s", t_s);
  h5::write_double_attribute(h5_->file, "step", double(step));
}

namespace {

// Collective write of a [n_global][ncomp] double dataset from this rank's rows [offset, offset+n_local).
void write_rows(hid_t file, const std::string& path, hsize_t n_global, hsize_t offset, hsize_t n_local, int ncomp,
                const void* data, hid_t type = H5T_NATIVE_DOUBLE) {
  const hsize_t gdims[2] = {n_global, hsize_t(ncomp)}, start[2] = {offset, 0}, count[2] = {n_local, hsize_t(ncomp)};
  h5::write_collective(file, path, type, ncomp > 1 ? 2 : 1, gdims, start, count, data);
}

std::vector<double> interleave(const FieldArray& a) {
  const std::size_t nc = a.components.size(), n = nc ? a.components[0].size() : 0;
  std::vector<double> buf(n * nc);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < nc; ++c) buf[i * nc + c] = a.components[c][i];
  return buf;
}

}  // namespace

void FrameWriter::image(const ImagePiece& p) {
  // --- VTK piece(s)
  vtkNew<vtkImageData> img;
  img->SetExtent(int(p.begin[0]), int(p.end[0]), int(p.begin[1]), int(p.end[1]), int(p.begin[2]), int(p.end[2]));
  img->SetOrigin(p.origin[0], p.origin[1], p.origin[2]);
  img->SetSpacing(p.h, p.h, p.h);
  for (const auto& a : p.cell_data) img->GetCellData()->AddArray(make_array(a, float32_));
  vtkNew<vtkXMLImageDataWriter> w;
  const std::string file = piece_file(p.name, ".vti", size_ > 1 ? rank_ : -1);
  write_vtk(w.Get(), img, file, compress_);

  std::string collection_file = file;
  if (size_ > 1) {
    long ext[6] = {p.begin[0], p.end[0], p.begin[1], p.end[1], p.begin[2], p.end[2]};
    std::vector<long> all(std::size_t(6 * size_));
    MPI_Gather(ext, 6, MPI_LONG, all.data(), 6, MPI_LONG, 0, comm_);
    collection_file = piece_file(p.name, ".pvti", -1);
    if (rank_ == 0) {
      std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"1.0\" "
                      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
      x += fmt::format("  <PImageData WholeExtent=\"0 {} 0 {} 0 {}\" GhostLevel=\"0\" Origin=\"{:.17g} {:.17g} "
                       "{:.17g}\" Spacing=\"{:.17g} {:.17g} {:.17g}\">\n",
                       p.global_cells[0], p.global_cells[1], p.global_cells[2], p.origin[0], p.origin[1], p.origin[2],
                       p.h, p.h, p.h);
      x += "    <PCellData>\n" + pdata_arrays(p.cell_data, float32_) + "    </PCellData>\n";
      for (int r = 0; r < size_; ++r) {
        const long* e = &all[std::size_t(6 * r)];
        x += fmt::format("    <Piece Extent=\"{} {} {} {} {} {}\" Source=\"{}\"/>\n", e[0], e[1], e[2], e[3], e[4],
                         e[5], basename(piece_file(p.name, ".vti", r)));
      }
      x += "  </PImageData>\n</VTKFile>\n";
      write_file_atomic(collection_file, x);
    }
  }
  record(p.name, collection_file);

  // --- HDF5: global arrays [nz][ny][nx](ncomp), this rank's box as a hyperslab
  const hsize_t gd[4] = {hsize_t(p.global_cells[2]), hsize_t(p.global_cells[1]), hsize_t(p.global_cells[0]), 0};
  const hsize_t start[4] = {hsize_t(p.begin[2]), hsize_t(p.begin[1]), hsize_t(p.begin[0]), 0};
  const hsize_t cnt[4] = {hsize_t(p.end[2] - p.begin[2]), hsize_t(p.end[1] - p.begin[1]), hsize_t(p.end[0] - p.begin[0]), 0};
  for (const auto& a : p.cell_data) {
    const std::string path = "/" + p.name + "/" + a.name;
    const int nc = int(a.components.size());
    hsize_t g[4] = {gd[0], gd[1], gd[2], hsize_t(nc)}, s[4] = {start[0], start[1], start[2], 0},
            c[4] = {cnt[0], cnt[1], cnt[2], hsize_t(nc)};
    const int r = nc > 1 ? 4 : 3;
    h5::Handle fspace(H5Screate_simple(r, g, nullptr), H5Sclose, "H5Screate_simple");
    h5::Handle lcpl(h5::link_create_props(), H5Pclose, "H5Pcreate");
    h5::Handle ds(H5Dcreate2(h5_->file, path.c_str(), H5T_NATIVE_DOUBLE, fspace, lcpl, H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose, "create " + path);
    h5::Handle mspace(H5Screate_simple(r, c, nullptr), H5Sclose, "H5Screate_simple");
    const bool empty = c[0] * c[1] * c[2] == 0;
    if (empty) {
      H5Sselect_none(fspace);
      H5Sselect_none(mspace);
    } else {
      h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, s, nullptr, c, nullptr), "select " + path);
    }
    h5::Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "H5Pcreate");
    h5::check(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), "H5Pset_dxpl_mpio");
    const std::vector<double> buf = interleave(a);
    h5::check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mspace, fspace, dxpl, buf.data()), "write " + path);
  }
  {  // attributes are metadata: every rank writes the same values (collective)
    h5::Handle g(H5Gopen2(h5_->file, ("/" + p.name).c_str(), H5P_DEFAULT), H5Gclose, "open /" + p.name);
    h5::write_double_attribute(g, "h_m", p.h);
    for (int a = 0; a < 3; ++a) {
      h5::write_double_attribute(g, std::string("origin_") + char('x' + a) + "_m", p.origin[std::size_t(a)]);
      h5::write_double_attribute(g, std::string("cells_") + char('x' + a), double(p.global_cells[std::size_t(a)]));
    }
  }
}

void FrameWriter::mesh(const MeshPiece& p) {
  const bool hex = p.cell_type == MeshPiece::CellType::Hexahedron;
  const int npc = hex ? 8 : 3;
  const vtkIdType np = vtkIdType(p.x.size()), nc = vtkIdType(p.connectivity.size() / std::size_t(npc));
  // --- VTK piece(s)
  vtkNew<vtkUnstructuredGrid> ug;
  vtkNew<vtkPoints> pts;
  pts->SetDataType(float32_ ? VTK_FLOAT : VTK_DOUBLE);
  pts->SetNumberOfPoints(np);
  for (vtkIdType i = 0; i < np; ++i) pts->SetPoint(i, p.x[std::size_t(i)], p.y[std::size_t(i)], p.z[std::size_t(i)]);
  ug->SetPoints(pts);
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(nc, nc * npc);
  vtkIdType ids[8];
  for (vtkIdType c = 0; c < nc; ++c) {
    for (int k = 0; k < npc; ++k) ids[k] = vtkIdType(p.connectivity[std::size_t(c * npc + k)]);
    cells->InsertNextCell(npc, ids);
  }
  ug->SetCells(hex ? VTK_HEXAHEDRON : VTK_TRIANGLE, cells);
  for (const auto& a : p.point_data) ug->GetPointData()->AddArray(make_array(a, float32_));
  for (const auto& a : p.cell_data) ug->GetCellData()->AddArray(make_array(a, float32_));
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  const std::string file = piece_file(p.name, ".vtu", size_ > 1 ? rank_ : -1);
  write_vtk(w.Get(), ug, file, compress_);
  std::string collection_file = file;
  if (size_ > 1) {
    collection_file = piece_file(p.name, ".pvtu", -1);
    if (rank_ == 0) {
      std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
                      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PUnstructuredGrid GhostLevel=\"0\">\n";
      x += "    <PPointData>\n" + pdata_arrays(p.point_data, float32_) + "    </PPointData>\n";
      x += "    <PCellData>\n" + pdata_arrays(p.cell_data, float32_) + "    </PCellData>\n";
      x += fmt::format("    <PPoints>\n      <PDataArray type=\"{}\" NumberOfComponents=\"3\"/>\n    </PPoints>\n",
                       float32_ ? "Float32" : "Float64");
      for (int r = 0; r < size_; ++r)
        x += fmt::format("    <Piece Source=\"{}\"/>\n", basename(piece_file(p.name, ".vtu", r)));
      x += "  </PUnstructuredGrid>\n</VTKFile>\n";
      write_file_atomic(collection_file, x);
    }
  }
  record(p.name, collection_file);

  // --- HDF5: points and cells concatenated in rank order; connectivity in global point ids.
  long local[2] = {long(np), long(nc)}, offset[2] = {0, 0}, total[2] = {0, 0};
  MPI_Exscan(local, offset, 2, MPI_LONG, MPI_SUM, comm_);
  if (rank_ == 0) offset[0] = offset[1] = 0;
  MPI_Allreduce(local, total, 2, MPI_LONG, MPI_SUM, comm_);
  std::vector<double> xyz(std::size_t(3 * np));
  for (std::size_t i = 0; i < std::size_t(np); ++i) {
    xyz[3 * i] = p.x[i];
    xyz[3 * i + 1] = p.y[i];
    xyz[3 * i + 2] = p.z[i];
  }
  write_rows(h5_->file, "/" + p.name + "/points_m", hsize_t(total[0]), hsize_t(offset[0]), hsize_t(np), 3, xyz.data());
  std::vector<long long> conn(p.connectivity.size());
  for (std::size_t i = 0; i < conn.size(); ++i) conn[i] = (long long)(p.connectivity[i] + offset[0]);
  write_rows(h5_->file, "/" + p.name + "/connectivity", hsize_t(total[1]), hsize_t(offset[1]), hsize_t(nc), npc,
             conn.data(), H5T_NATIVE_LLONG);
  for (const auto& a : p.point_data) {
    const auto buf = interleave(a);
    write_rows(h5_->file, "/" + p.name + "/point/" + a.name, hsize_t(total[0]), hsize_t(offset[0]), hsize_t(np),
               int(a.components.size()), buf.data());
  }
  for (const auto& a : p.cell_data) {
    const auto buf = interleave(a);
    write_rows(h5_->file, "/" + p.name + "/cell/" + a.name, hsize_t(total[1]), hsize_t(offset[1]), hsize_t(nc),
               int(a.components.size()), buf.data());
  }
}

void FrameWriter::record(const std::string& name, const std::string& file) {
  if (fault_ || rank_ != 0) return;
  collections_[name].emplace_back(t_, "fields/" + basename(file));
}

void FrameWriter::write_pvd() const {
  for (const auto& [name, frames] : collections_) {
    std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                    "byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& [t, f] : frames)
      x += fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, f);
    x += "  </Collection>\n</VTKFile>\n";
    write_file_atomic(dir_ + "/" + name + ".pvd", x);
  }
}

// One line per frame, "piece\ttime\tfile", then a last line "\tlast_good".
std::string FrameWriter::memory() const {
  std::string m;
  for (const auto& [name, frames] : collections_)
    for (const auto& [t, f] : frames) m += fmt::format("{}\t{:.17g}\t{}\n", name, t, f);
  return m + "\t" + last_good_;
}

void FrameWriter::restore(const std::string& memory) {
  collections_.clear();
  std::size_t at = 0;
  while (at < memory.size()) {
    const std::size_t nl = memory.find('\n', at);
    if (nl == std::string::npos) break;
    const std::string line = memory.substr(at, nl - at);
    at = nl + 1;
    const std::size_t a = line.find('\t'), b = line.find('\t', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    if (rank_ == 0)
      collections_[line.substr(0, a)].emplace_back(std::stod(line.substr(a + 1, b - a - 1)), line.substr(b + 1));
  }
  last_good_ = at < memory.size() ? memory.substr(at + 1) : std::string();
}

void FrameWriter::end() {
  h5::check(H5Fflush(h5_->file, H5F_SCOPE_GLOBAL), "flush " + h5_->temp_path);
  h5::check(H5Fclose(h5_->file), "close " + h5_->temp_path);
  h5_->file = -1;
  MPI_Barrier(comm_);
  if (rank_ == 0) {
    commit_file(h5_->temp_path, h5_->final_path);
    if (!fault_) write_pvd();
  }
  MPI_Barrier(comm_);
  if (!fault_) last_good_ = fmt::format("{} and frame {} in {}/*.pvd (t = {:.9g} s, step {})", h5_->final_path,
                                        frame_, dir_, t_, step_);
  h5_.reset();
}

}  // namespace rb::io
