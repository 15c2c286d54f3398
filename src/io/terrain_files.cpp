// riverblock — terrain from STL / OBJ files with VTK's readers (see terrain_files.hpp).
#include "io/terrain_files.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"

namespace rb::io {

namespace {

// Collects VTK's error (and warning) messages instead of letting them reach stderr: an object
// with an ErrorEvent observer does not print its errors.
struct VtkMessages {
  std::string first_error, first_warning;
  vtkNew<vtkCallbackCommand> cb;
  VtkMessages() {
    cb->SetClientData(this);
    cb->SetCallback([](vtkObject*, unsigned long event, void* self, void* call_data) {
      auto* m = static_cast<VtkMessages*>(self);
      std::string& dst = event == vtkCommand::ErrorEvent ? m->first_error : m->first_warning;
      if (dst.empty() && call_data) dst = one_line(static_cast<const char*>(call_data));
    });
  }
  void watch(vtkObject* o) {
    o->AddObserver(vtkCommand::ErrorEvent, cb);
    o->AddObserver(vtkCommand::WarningEvent, cb);
  }
  // "ERROR: In …/vtkSTLReader.cxx, line 123\nvtkSTLReader (0x…): the message\n\n" → "the message"
  static std::string one_line(std::string s) {
    const auto p = s.find("): ");
    if (p != std::string::npos) s = s.substr(p + 3);
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
  }
};

// Copy VTK poly data into a TerrainMesh: triangles as they are, polygons as fans.
lagrange::TerrainMesh to_terrain(vtkPolyData* pd) {
  lagrange::TerrainMesh m;
  if (!pd || !pd->GetPoints()) return m;
  const vtkIdType np = pd->GetNumberOfPoints();
  m.x.resize(std::size_t(np)), m.y.resize(std::size_t(np)), m.z.resize(std::size_t(np));
  double p[3];
  for (vtkIdType i = 0; i < np; ++i) {
    pd->GetPoint(i, p);
    m.x[std::size_t(i)] = p[0], m.y[std::size_t(i)] = p[1], m.z[std::size_t(i)] = p[2];
  }
  vtkCellArray* polys = pd->GetPolys();
  if (!polys) return m;
  const vtkIdType* ids = nullptr;
  vtkIdType n = 0;
  for (polys->InitTraversal(); polys->GetNextCell(n, ids);)
    for (vtkIdType k = 1; k + 1 < n; ++k) {
      m.tri.insert(m.tri.end(), {std::int64_t(ids[0]), std::int64_t(ids[k]), std::int64_t(ids[k + 1])});
      m.surface_id.push_back(0);
    }
  return m;
}

void need_readable(const std::string& path, const std::string& key) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, key, "no such file (or not a regular file)");
  if (std::filesystem::file_size(path, ec) == 0 && !ec) throw InputError(path, 0, key, "empty file");
}

template <class Reader>
lagrange::TerrainMesh read_with(Reader* r, const std::string& path, const std::string& key, const char* what) {
  VtkMessages msg;
  msg.watch(r);
  msg.watch(r->GetExecutive());
  r->SetFileName(path.c_str());
  r->Update();
  if (!msg.first_error.empty()) throw InputError(path, 0, key, std::string("not a valid ") + what + ": " + msg.first_error);
  lagrange::TerrainMesh m = to_terrain(r->GetOutput());
  if (m.triangles() == 0)
    throw InputError(path, 0, key,
                     std::string("no triangles (not a valid ") + what + "?)" +
                         (msg.first_warning.empty() ? std::string() : ": " + msg.first_warning));
  lagrange::validate_terrain(m, path, key);
  return m;
}

}  // namespace

lagrange::TerrainMesh read_stl(const std::string& path, const std::string& key) {
  const auto format = lagrange::check_stl_file(path, key);  // size rule, ASCII signature
  vtkNew<vtkSTLReader> r;
  r->MergingOn();  // shared points: edges between triangles are recognisable
  return read_with(r.Get(), path, key, format == lagrange::StlFormat::Binary ? "binary STL" : "ASCII STL");
}

lagrange::TerrainMesh read_obj(const std::string& path, const std::string& key) {
  need_readable(path, key);
  lagrange::check_obj_file(path, key);  // face indices in range: VTK 9.1 crashes otherwise
  vtkNew<vtkOBJReader> r;
  // vtkOBJReader duplicates a vertex for each distinct normal/texture index: weld coincident
  // points again so that neighbouring triangles share their edges.
  lagrange::TerrainMesh m = read_with(r.Get(), path, key, "OBJ file");
  m.weld();
  return m;
}

lagrange::TerrainMesh read_terrain_file(const std::string& path, const TerrainFileOptions& opt, const std::string& key,
                                        const std::string& case_file) {
  if (!(std::isfinite(opt.scale) && opt.scale > 0))
    throw InputError(case_file, key + ".scale", "must be a finite number > 0, got " + std::to_string(opt.scale));
  for (double t : opt.translate)
    if (!std::isfinite(t)) throw InputError(case_file, key + ".translate", "must be finite");
  const std::string fkey = key + ".file";
  TerrainFileFormat f = opt.format;
  if (f == TerrainFileFormat::Auto) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".stl") f = TerrainFileFormat::Stl;
    else if (ext == ".obj") f = TerrainFileFormat::Obj;
    else if (ext == ".asc") f = TerrainFileFormat::EsriAscii;
    else throw InputError(path, 0, fkey, "unknown extension '" + ext + "' (expected .stl, .obj or .asc, or give format)");
  }
  lagrange::TerrainMesh m = f == TerrainFileFormat::Stl   ? read_stl(path, fkey)
                            : f == TerrainFileFormat::Obj ? read_obj(path, fkey)
                                                          : lagrange::read_esri_ascii(path, fkey);
  m.transform(opt.scale, opt.translate);
  if (opt.flip) m.flip();
  return m;
}

}  // namespace rb::io
