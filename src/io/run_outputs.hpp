// riverblock — the files one run writes into its output folder (implements rb::RunOutputs):
//   history.csv, history.h5   time history (rank 0, io/time_history.hpp)
//   <piece>.pvd, fields/      VTK frames for ParaView (io/field_output.hpp)
//   state.h5                  HDF5 field/state file of the last good frame
//   fault.h5, fields/*_fault  the state that failed the health check, if any
//   summary.json, summary.csv the run's metrics (rank 0, io/run_summary.hpp), by write_summary()
#pragma once

#include <mpi.h>

#include <memory>

#include "core/driver.hpp"
#include "io/field_output.hpp"
#include "io/run_summary.hpp"
#include "io/time_history.hpp"

namespace rb::io {

class FileOutputs final : public RunOutputs {
 public:
  FileOutputs(MPI_Comm comm, const CaseConfig& config);
  void history_row(const HistoryRow& row) override;
  FieldSink& begin_frame(int frame, double t_s, long step) override;
  void end_frame() override;
  FieldSink& begin_fault_frame(double t_s, long step) override;
  void end_fault_frame() override;
  void flush() override;
  std::string last_good_state() const override { return frames_.last_good_state(); }
  const std::string& dir() const { return frames_.out_dir(); }
  /// Checkpoints: every history row so far and the frame collections. On restart the rows
  /// after the checkpoint are dropped (rewritten by the continued run) and the files rewritten.
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  /// The summary tracker fed with every history row (rank 0; empty on the other ranks).
  const SummaryTracker& summary() const { return summary_; }
  /// Write summary.json and summary.csv (rank 0; a no-op elsewhere).
  void write_summary(const RunFacts& facts) const;

 private:
  MPI_Comm comm_;
  int rank_ = 0;
  FrameWriter frames_;
  std::unique_ptr<TimeHistory> history_;  ///< rank 0 only
  SummaryTracker summary_;                 ///< rank 0 only
};

}  // namespace rb::io
