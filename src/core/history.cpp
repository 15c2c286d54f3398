#include "core/history.hpp"

#include <algorithm>

namespace rb {

void HistoryRow::set(const std::string& name, double value, Reduce reduce) {
  for (auto& c : columns_)
    if (c.name == name) {
      c.value = reduce == Reduce::Sum ? c.value + value
                : reduce == Reduce::Max ? std::max(c.value, value)
                                        : std::min(c.value, value);
      return;
    }
  columns_.push_back({name, reduce, value});
}

}  // namespace rb
