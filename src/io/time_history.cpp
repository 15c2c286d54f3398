#include "io/time_history.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "io/atomic_file.hpp"
#include "io/h5_util.hpp"

namespace rb::io {

TimeHistory::TimeHistory(std::string csv_path, std::string h5_path, std::string case_yaml)
    : csv_path_(std::move(csv_path)), h5_path_(std::move(h5_path)), case_yaml_(std::move(case_yaml)) {}

void TimeHistory::append(const HistoryRow& row) {
  const std::size_t n = rows();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& c : row.columns()) {
    std::size_t i = 0;
    while (i < names_.size() && names_[i] != c.name) ++i;
    if (i == names_.size()) {
      names_.push_back(c.name);
      data_.emplace_back(n, nan);
    }
  }
  for (auto& col : data_) col.push_back(nan);
  for (const auto& c : row.columns())
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == c.name) data_[i].back() = c.value;
}

void TimeHistory::restore(std::vector<std::string> names, std::vector<std::vector<double>> data) {
  names_ = std::move(names);
  data_ = std::move(data);
  data_.resize(names_.size());
}

void TimeHistory::flush() const {
  // CSV: full precision (%.17g round-trips doubles).
  std::string csv;
  for (std::size_t i = 0; i < names_.size(); ++i) csv += (i ? "," : "") + names_[i];
  csv += "\n";
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (i) csv += ',';
      csv += fmt::format("{:.17g}", data_[i][r]);
    }
    csv += '\n';
  }
  write_file_atomic(csv_path_, csv);

  // HDF5: one 1-D dataset per column under /history, the case echoed as an attribute.
  const std::string tmp = temp_path_for(h5_path_);
  {
    h5::Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "create " + tmp);
    h5::write_string_attribute(file, "case_yaml", case_yaml_);
    h5::Handle group(H5Gcreate2(file, "history", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "create /history");
    const hsize_t dims[1] = {hsize_t(rows())};
    for (std::size_t i = 0; i < names_.size(); ++i) {
      h5::Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose, "H5Screate_simple");
      h5::Handle ds(H5Dcreate2(group, names_[i].c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT),
                    H5Dclose, "create /history/" + names_[i]);
      if (rows() > 0) h5::check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data_[i].data()),
                                "write /history/" + names_[i]);
    }
    h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flush " + tmp);
  }
  commit_file(tmp, h5_path_);
}

}  // namespace rb::io
