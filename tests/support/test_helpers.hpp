// riverblock tests — small helpers shared by several test files (header only).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"

namespace rb::test {

/// The message of the rb::InputError `f` throws, or "(no InputError)".
inline std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const rb::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

/// Discards every field frame.
class NullSink final : public FieldSink {
 public:
  void image(const ImagePiece&) override {}
  void mesh(const MeshPiece&) override {}
};

/// Keeps the history rows in memory and discards fields (fast; FileOutputs is used where files matter).
class MemoryOutputs final : public RunOutputs {
 public:
  std::vector<HistoryRow> rows;
  void history_row(const HistoryRow& r) override { rows.push_back(r); }
  FieldSink& begin_frame(int, double, long) override { return sink_; }
  void end_frame() override {}
  FieldSink& begin_fault_frame(double, long) override { return sink_; }
  void end_fault_frame() override {}
  void flush() override {}
  std::string last_good_state() const override { return ""; }

 private:
  NullSink sink_;
};

/// The value of history column `name` in row `r` (a test failure if there is none).
inline double column(const HistoryRow& r, const std::string& name) {
  for (const auto& c : r.columns())
    if (c.name == name) return c.value;
  ADD_FAILURE() << "no history column " << name;
  return NAN;
}

}  // namespace rb::test
