// riverblock fuzz target (c): the STL pre-check, rb::lagrange::check_stl_file — what decides
// binary or ASCII and enforces the binary size rule before VTK's reader sees a file.
//
// Input: the bytes of an .stl file. Expected outcomes: a format, or rb::InputError.
// Properties, checked from the bytes independently of the implementation:
//   Binary → size = 84 + 50 n with n ≥ 1 the little-endian uint32 at offset 80;
//   Ascii  → the first non-blank characters are "solid".
#include <cstdint>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "fuzz_util.hpp"
#include "lagrange/terrain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rb::fuzz::write_input("surface.stl", data, size);
  rb::lagrange::StlFormat f;
  try {
    f = rb::lagrange::check_stl_file(path);
  } catch (const rb::Error&) {
    return 0;
  }
  if (f == rb::lagrange::StlFormat::Binary) {
    if (size < 84) rb::fuzz::property_failed("binary STL", "shorter than 84 bytes: " + std::to_string(size));
    const std::uint64_t n = std::uint64_t(data[80]) | std::uint64_t(data[81]) << 8 | std::uint64_t(data[82]) << 16 |
                            std::uint64_t(data[83]) << 24;
    if (n == 0 || size != 84 + 50 * n)
      rb::fuzz::property_failed("binary STL", "size " + std::to_string(size) + " with n = " + std::to_string(n));
  } else {
    std::size_t i = 0;
    while (i < size && std::strchr(" \t\r\n", char(data[i])) && data[i] != 0) ++i;
    if (size - i < 5 || std::memcmp(data + i, "solid", 5) != 0)
      rb::fuzz::property_failed("ASCII STL", "does not begin with 'solid'");
  }
  return 0;
}
