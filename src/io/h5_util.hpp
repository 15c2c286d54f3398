// riverblock — small helpers over the HDF5 C API (the Open MPI build of HDF5 1.10).
#pragma once

#include <hdf5.h>

#include <string>

namespace rb::io::h5 {

/// RAII handle for any hid_t with its close function.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what);
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  ~Handle();
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

/// Check an herr_t; throws rb::Error naming `what`.
void check(herr_t status, const std::string& what);
/// Write a variable-length string attribute on `obj`.
void write_string_attribute(hid_t obj, const std::string& name, const std::string& value);
void write_double_attribute(hid_t obj, const std::string& name, double value);
/// Create intermediate groups of `path` ("/a/b/c" creates /a and /a/b).
hid_t link_create_props();
/// Create the dataset `path` (global dimensions gdims[0..rank)) in `file` and write this rank's
/// hyperslab [start, start + count) of it collectively (MPI-IO); a rank with no part selects
/// none. Collective. `where` ends the error messages (e.g. " in FILE"). Returns the dataset.
Handle write_collective(hid_t file, const std::string& path, hid_t type, int rank, const hsize_t* gdims,
                        const hsize_t* start, const hsize_t* count, const void* data, const std::string& where = "");

}  // namespace rb::io::h5
