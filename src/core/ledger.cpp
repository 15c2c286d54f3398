#include "core/ledger.hpp"

#include <algorithm>
#include <cmath>

namespace rb {

void Ledger::add(const std::string& name, Role role, double value_J) {
  for (auto& t : terms_)
    if (t.name == name) {
      t.value += value_J;
      return;
    }
  terms_.push_back({name, role, value_J});
}

void Ledger::clear_values() {
  for (auto& t : terms_) t.value = 0;
}

double Ledger::total() const {
  double e = 0;
  for (const auto& t : terms_) e += t.role == Role::Work ? -t.value : t.value;
  return e;
}

double Ledger::scale() const {
  for (const auto& t : terms_) scale_ = std::max(scale_, std::abs(t.value));
  scale_ = std::max(scale_, std::abs(reference_total_));
  return scale_;
}

}  // namespace rb
