#include "io/h5_util.hpp"

#include "core/error.hpp"

namespace rb::io::h5 {

Handle::Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
  if (id_ < 0) throw Error("HDF5: " + what + " failed");
}

Handle::~Handle() {
  if (id_ >= 0 && close_) close_(id_);
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw Error("HDF5: " + what + " failed");
}

void write_string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(type, value.empty() ? 1 : value.size()), "H5Tset_size");
  check(H5Tset_strpad(type, H5T_STR_NULLTERM), "H5Tset_strpad");
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle attr(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
              "create attribute " + name);
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(attr, type, v.data()), "write attribute " + name);
}

void write_double_attribute(hid_t obj, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle attr(H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
              "create attribute " + name);
  check(H5Awrite(attr, H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

hid_t link_create_props() {
  hid_t p = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(p, 1);
  return p;
}

Handle write_collective(hid_t file, const std::string& path, hid_t type, int rank, const hsize_t* gdims,
                        const hsize_t* start, const hsize_t* count, const void* data, const std::string& where) {
  Handle fspace(H5Screate_simple(rank, gdims, nullptr), H5Sclose, "H5Screate_simple");
  Handle lcpl(link_create_props(), H5Pclose, "H5Pcreate");
  Handle ds(H5Dcreate2(file, path.c_str(), type, fspace, lcpl, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
            "create " + path + where);
  hsize_t n_local = 1, n_global = 1;
  for (int d = 0; d < rank; ++d) n_local *= count[d], n_global *= gdims[d];
  if (n_global > 0) {
    Handle mspace(H5Screate_simple(rank, count, nullptr), H5Sclose, "H5Screate_simple");
    if (n_local > 0) {
      check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr), "select " + path + where);
    } else {
      H5Sselect_none(fspace);
      H5Sselect_none(mspace);
    }
    Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "H5Pcreate");
    check(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), "H5Pset_dxpl_mpio");
    check(H5Dwrite(ds, type, mspace, fspace, dxpl, n_local > 0 ? data : nullptr), "write " + path + where);
  }
  return ds;
}

}  // namespace rb::io::h5
