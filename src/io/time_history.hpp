// riverblock — the time-history writer (DESIGN.md §4): CSV plus the same series in HDF5.
//
// Rank 0 keeps the rows; flush() rewrites history.csv and history.h5 atomically (temporary name,
// fsync, rename), so a crash never leaves a torn history. Columns are the union of all rows'
// columns in order of first appearance; a value missing from a row is written as NaN.
#pragma once

#include <string>
#include <vector>

#include "core/history.hpp"

namespace rb::io {

class TimeHistory {
 public:
  /// `csv_path`, `h5_path`: final file names; `case_yaml`: echoed into the HDF5 file.
  TimeHistory(std::string csv_path, std::string h5_path, std::string case_yaml);
  void append(const HistoryRow& row);
  void flush() const;
  const std::vector<std::string>& names() const { return names_; }
  std::size_t rows() const { return data_.empty() ? 0 : data_[0].size(); }
  /// Columns of every row so far, data()[column][row] (checkpoints).
  const std::vector<std::vector<double>>& data() const { return data_; }
  /// Replace every row (restart from a checkpoint): the rows written after it are dropped.
  void restore(std::vector<std::string> names, std::vector<std::vector<double>> data);

 private:
  std::string csv_path_, h5_path_, case_yaml_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> data_;  ///< data_[column][row]
};

}  // namespace rb::io
