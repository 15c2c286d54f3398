// riverblock fuzz target (b): the ESRI ASCII grid reader, rb::lagrange::read_esri_ascii.
//
// Input: the bytes of an .asc file. Expected outcomes: a terrain mesh, or rb::InputError.
// Properties of an accepted grid (independent of the reader's own validate_terrain): at least one
// triangle, three point ids in range per triangle, finite coordinates.
//
// RB_FUZZ_SKIP_KNOWN=1 in the environment skips inputs that hold a NUL byte: finding F1 of
// docs/robustness.md (tokenize() never advances past '\0' and fills memory). Only to explore
// beyond it while it is open; scripts/fuzz.sh runs without it.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "fuzz_util.hpp"
#include "lagrange/terrain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool skip_known = std::getenv("RB_FUZZ_SKIP_KNOWN") != nullptr;
  if (skip_known && std::memchr(data, 0, size)) return 0;
  const std::string path = rb::fuzz::write_input("grid.asc", data, size);
  rb::lagrange::TerrainMesh m;
  try {
    m = rb::lagrange::read_esri_ascii(path);
  } catch (const rb::Error&) {
    return 0;
  }
  if (m.triangles() == 0) rb::fuzz::property_failed("accepted grid", "no triangles");
  if (m.tri.size() != 3 * m.triangles() || m.y.size() != m.points() || m.z.size() != m.points())
    rb::fuzz::property_failed("accepted grid", "inconsistent array sizes");
  for (const auto id : m.tri)
    if (id < 0 || std::size_t(id) >= m.points()) rb::fuzz::property_failed("accepted grid", "point id out of range");
  for (std::size_t p = 0; p < m.points(); ++p)
    if (!std::isfinite(m.x[p]) || !std::isfinite(m.y[p]) || !std::isfinite(m.z[p]))
      rb::fuzz::property_failed("accepted grid", "non-finite point " + std::to_string(p));
  return 0;
}
