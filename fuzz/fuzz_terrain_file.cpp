// riverblock fuzz target (d): the whole STL / OBJ terrain path, rb::io::read_terrain_file —
// the pre-check (check_stl_file), VTK's vtkSTLReader / vtkOBJReader, the copy into a
// TerrainMesh (polygons as fans), validate_terrain and, for OBJ, weld.
//
// Input: one selector byte (even: STL, odd: OBJ), then the file's bytes. Expected outcomes: a
// mesh, or rb::InputError. VTK is not instrumented (Debian's build): coverage guidance comes from
// riverblock's code only, but a crash or ASan report inside VTK on a file that passed our
// pre-checks still counts as a finding (our wrapper let it through).
//
// RB_FUZZ_SKIP_KNOWN=1 in the environment skips the STL inputs of finding F2 of
// docs/robustness.md — the pre-check calls them ASCII ("solid" … "facet") while VTK's own guess
// (vtksys DetectFileType: ≥ 5 % of the first 256 bytes outside 0x20–0x7F, \t, \n, \r) reads them
// as binary — and the OBJ inputs of finding F3 (vtkOBJReader dereferences a null pointer on a face
// "f 1//1 …" or "f 1/1 …" whose normal / texture index has no vn / vt record; skipped crudely: any
// OBJ input holding a '/'). Only to explore beyond them while they are open; scripts/fuzz.sh runs
// without it.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "fuzz_util.hpp"
#include "io/terrain_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool obj = data[0] & 1;
  static const bool skip_known = std::getenv("RB_FUZZ_SKIP_KNOWN") != nullptr;
  if (skip_known && obj && std::memchr(data + 1, '/', size - 1)) return 0;
  if (skip_known && !obj) {
    std::size_t i = 1;
    while (i < size && std::strchr(" \t\r\n", char(data[i])) && data[i] != 0) ++i;
    const bool solid = size - i >= 5 && std::memcmp(data + i, "solid", 5) == 0;
    const std::size_t n = std::min<std::size_t>(size - 1, 256);
    std::size_t text = 0;
    for (std::size_t k = 1; k <= n; ++k) {
      const unsigned char c = data[k];
      text += (c >= 0x20 && c <= 0x7f) || c == '\n' || c == '\r' || c == '\t';
    }
    if (solid && n > 0 && double(n - text) / double(n) >= 0.05) return 0;
  }
  const std::string path = rb::fuzz::write_input(obj ? "surface.obj" : "surface.stl", data + 1, size - 1);
  try {
    const auto m = rb::io::read_terrain_file(path);
    for (const auto id : m.tri)
      if (id < 0 || std::size_t(id) >= m.points()) rb::fuzz::property_failed("accepted surface", "point id out of range");
  } catch (const rb::Error&) {
  }
  return 0;
}
