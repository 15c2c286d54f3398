// riverblock fuzz target (a): the case-file loader, rb::load_case (core/case.hpp).
//
// Input: the bytes of a case file. The terrain files of tests/data/terrain are copied next to it
// so that a `file: plane.asc` in a mutated case resolves (the loader checks that a terrain file
// exists). Expected outcomes: a CaseConfig, or rb::InputError / rb::Error.
// Property of an accepted case: its effective YAML (every default filled in) is itself a valid
// case — it is echoed into the log and every HDF5 file and must describe a loadable run.
#include <cstdint>
#include <filesystem>

#include "core/case.hpp"
#include "core/error.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(RB_SOURCE_DIR) / "tests/data/terrain", ec))
    if (e.is_regular_file()) fs::copy_file(e.path(), rb::fuzz::temp_dir() / e.path().filename(), ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = rb::fuzz::write_input("case.yaml", data, size);
  rb::CaseConfig c;
  try {
    c = rb::load_case(path);
  } catch (const rb::Error&) {
    return 0;  // rejected with a message: expected
  }
  try {
    (void)rb::parse_case(c.effective_yaml, path);
  } catch (const rb::Error& e) {
    rb::fuzz::property_failed("the effective YAML of an accepted case does not load again",
                              std::string(e.what()) + "\n--- effective YAML ---\n" + c.effective_yaml);
  }
  return 0;
}
