// riverblock — crash-safe file replacement.
//
// Every output file is written under a temporary name in the same folder, flushed to disk
// (fsync) and then renamed over the final name. rename(2) within one file system is atomic, so
// a crash mid-write leaves either the previous good file or the new one, never a torn file.
#pragma once

#include <functional>
#include <string>

namespace rb::io {

/// Temporary name used while `final_path` is being written ("<dir>/.<name>.tmp.<pid>").
std::string temp_path_for(const std::string& final_path);

/// fsync `path` (a complete file written by someone else, e.g. VTK or HDF5) then rename it
/// onto `final_path`. Throws rb::Error with the paths on failure.
void commit_file(const std::string& temp_path, const std::string& final_path);

/// Write `content` to `final_path` atomically.
void write_file_atomic(const std::string& final_path, const std::string& content);

/// Create a folder and its parents; throws rb::Error naming it on failure.
void make_dirs(const std::string& dir);

/// Fault injection for tests (and the checkpoint tests of later issues): the n-th commit_file
/// from now (n >= 1) throws rb::Error after the temporary file is complete but before the
/// rename, as a crash there would. n = 0 disarms it.
void inject_commit_failure(int n);

}  // namespace rb::io
