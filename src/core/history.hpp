// riverblock — one row of the time history (DESIGN.md §4): named scalar columns that the modules
// fill, each with the reduction that combines the ranks' local values.
#pragma once

#include <string>
#include <vector>

namespace rb {

class HistoryRow {
 public:
  enum class Reduce { Sum, Max, Min };
  struct Column {
    std::string name;  ///< with its unit, e.g. "Ek_water_J"
    Reduce reduce;
    double value;
  };
  /// Set (or combine into) column `name`.
  void set(const std::string& name, double value, Reduce reduce = Reduce::Sum);
  const std::vector<Column>& columns() const { return columns_; }
  std::vector<Column>& columns() { return columns_; }
  void clear() { columns_.clear(); }

 private:
  std::vector<Column> columns_;
};

}  // namespace rb
