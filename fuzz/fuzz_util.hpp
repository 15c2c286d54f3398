// riverblock fuzzing — shared helpers for the libFuzzer targets (docs/robustness.md).
//
// The readers under test take a path, so each input is written to a file in a private temporary
// folder (on /dev/shm when it exists: no disk I/O per input) and the reader is called on it.
// Every rb::Error (rb::InputError included) is the expected rejection of a bad input; anything
// else — another exception (std::terminate → abort), a crash, a hang (-timeout), an allocation
// over the limit (-rss_limit_mb / -malloc_limit_mb) or an ASan/UBSan report — is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace rb::fuzz {

/// A private folder for this process, created once, removed at exit.
inline const std::filesystem::path& temp_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    std::string templ = (base / "rb-fuzz-XXXXXX").string();
    if (!mkdtemp(templ.data())) {
      std::perror("rb fuzz: mkdtemp");
      std::abort();
    }
    static const std::string keep = templ;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return fs::path(templ);
  }();
  return dir;
}

/// Write the fuzzer's bytes to `name` in the private folder; returns the full path.
inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (temp_dir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  out.close();
  if (!out) {
    std::perror("rb fuzz: cannot write the input file");
    std::abort();
  }
  return path;
}

/// A property of the result that must hold for every accepted input: a failure is a finding.
[[noreturn]] inline void property_failed(const char* what, const std::string& detail) {
  std::fprintf(stderr, "rb fuzz: PROPERTY FAILED: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace rb::fuzz
