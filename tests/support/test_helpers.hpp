// riverblock tests — small helpers shared by several test files (header only).
#pragma once

#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/module.hpp"

namespace rb::test {

/// Rank of this process in MPI_COMM_WORLD.
inline int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

/// The case of a driver test: `end_time` [s] (and `max_steps`), cfl 0.9, outputs in the temp
/// folder `<prefix><name>`, history only at the first and last steps, no fields, no progress.
inline CaseConfig run_config(const std::string& prefix, const std::string& name, double end_time, long max_steps = 0) {
  CaseConfig c;
  c.name = name;
  c.file = "<test>";
  c.time.end_time = end_time;
  c.time.max_steps = max_steps;
  c.time.cfl = 0.9;
  c.output.dir = (std::filesystem::temp_directory_path() / (prefix + name)).string();
  c.output.history_interval = 1e9;
  c.output.field_interval = 0;
  c.output.progress_interval = 1e9;
  c.effective_yaml = "case: {name: " + name + "}";
  return c;
}

/// A module without dynamics that calls `forces` in the force phase and `after` at the end of
/// every step (tests watch, measure or perturb the run through it).
class Watch final : public Module {
 public:
  std::function<void(const StepContext&)> forces, after;
  std::string name() const override { return "watch"; }
  bool has_dynamics() const override { return false; }
  void compute_forces(const StepContext& s) override {
    if (forces) forces(s);
  }
  void advance(const StepContext& s) override {
    if (after) after(s);
  }
};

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
