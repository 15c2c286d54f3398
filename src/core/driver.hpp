// riverblock — the explicit driver: one time loop for every module (DESIGN.md §2.5).
//
// Per step (see core/module.hpp for each module's part):
//   dt(n+1) = min( f · min_modules dt_stable , growth · dt(n) , dt_max , t_end − t )
//   compute_forces → advance → t += dt(n+1) → check_health → history / fields / progress
// The stable bound is reduced over all ranks; the log names the module and the place that set it.
// A fault found by any rank (NaN, negative density, inverted element) stops every rank with a
// NumericalError naming quantity, place, step and time; the last frame written before it is the
// last good state on disk, and the faulty state is written beside it for diagnosis.
// Checkpoints (docs/checkpoint.md): after a step's outputs, every checkpoint_step_interval steps
// and every checkpoint_wall_interval s of wall-clock time (rank 0's clock), at the end, and when
// a SIGTERM/SIGINT arrives (polled once per step and agreed over the ranks by one small
// allreduce; then the run stops with RunSummary::stop_signal set).
#pragma once

#include <mpi.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/case.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"
#include "core/module.hpp"
#include "core/state_io.hpp"

namespace rb {

class FieldSink;

/// Where the driver sends what a run produces (implemented in io/run_outputs.hpp).
class RunOutputs {
 public:
  virtual ~RunOutputs() = default;
  /// A rank-reduced history row (called on every rank; the writer decides who writes).
  virtual void history_row(const HistoryRow& row) = 0;
  /// Field frame `frame` at time t (collective): modules write into the sink between the calls.
  virtual FieldSink& begin_frame(int frame, double t_s, long step) = 0;
  virtual void end_frame() = 0;
  /// Diagnostic frame of a faulty state (collective); does not replace the last good frame.
  virtual FieldSink& begin_fault_frame(double t_s, long step) = 0;
  virtual void end_fault_frame() = 0;
  /// Make everything written so far durable (history files rewritten atomically).
  virtual void flush() = 0;
  /// Human-readable description of the last good state on disk ("" if none yet).
  virtual std::string last_good_state() const = 0;
  /// What the outputs carry from step to step (history rows, frame collections), for
  /// checkpoints (collective; core/state_io.hpp). The defaults keep nothing.
  virtual void save_state(StateWriter&) const {}
  virtual void load_state(StateReader&) {}
};

/// A checkpoint that has been made whole on disk.
struct CheckpointRecord {
  std::string path;
  double bytes = 0;    ///< file size
  double seconds = 0;  ///< wall-clock time to write and commit it
};

/// Where the driver writes checkpoints (implemented in io/checkpoint.hpp). Collective calls.
class CheckpointStore {
 public:
  virtual ~CheckpointStore() = default;
  /// Start a checkpoint of the state at (t, step); the driver then writes its sections.
  virtual StateWriter& begin(double t_s, long step) = 0;
  /// Make it whole and current (the previous one is kept until then).
  virtual CheckpointRecord commit() = 0;
  /// Drop a checkpoint that was begun but cannot be completed (a module without support).
  virtual void abandon() = 0;
  /// The command line that resumes from `checkpoint` (for the log).
  virtual std::string resume_command(const std::string& checkpoint) const = 0;
};

struct RunSummary {
  long steps = 0;
  int stop_signal = 0;          ///< SIGTERM / SIGINT that stopped the run, 0 if none
  std::string checkpoint;       ///< the last checkpoint written by this run ("" if none)
  double t = 0;                 ///< s
  double wall_s = 0;            ///< s of wall-clock time in the time loop
  std::string stop_reason;
  StableStep last_limit;        ///< the bound that set the last step
  double energy_error_rel = 0;  ///< |E(t) − E(0)| / scale at the end
  /// Wall-clock time of each module's compute_forces + advance in this run's time loop [s] (the
  /// largest over the ranks), in the modules' order, and the rest of the loop ("driver": the stable
  /// step, the health checks, outputs and checkpoints) last.
  std::vector<std::pair<std::string, double>> module_wall_s;
};

class Driver {
 public:
  Driver(MPI_Comm comm, const CaseConfig& config, RunOutputs& outputs);
  /// Modules run in the order added: physics modules first, coupling modules after.
  void add(std::shared_ptr<Module> module);
  RunSummary run();

  /// Write checkpoints into `store` at the case's intervals, at the end and on SIGTERM/SIGINT
  /// (output.checkpoint_*); without a store the run writes none (and still stops on a signal).
  void set_checkpoints(CheckpointStore* store) { store_ = store; }
  /// Continue from a checkpoint instead of the initial state (collective; call after add() and
  /// before run()): the driver's own state, every module's and the outputs'.
  /// `from`: where the checkpoint came from (for the log).
  void restart(StateReader& reader, const std::string& from = "");

  /// The reduced stable step and its origin (collective), before the factor f.
  StableStep global_stable_step() const;

  /// Fault injection for tests (docs/robustness.md, "Numerical faults"; `riverblock run
  /// --inject-unstable-step STEP:FACTOR`): from step `from_step` on (the step that leaves the
  /// state of that step count), every step is `factor` times the one the driver chose, i.e.
  /// beyond every stable bound for a factor well above 1. factor <= 0 turns it off.
  void inject_unstable_step(long from_step, double factor) { inject_from_ = from_step, inject_factor_ = factor; }

 private:
  // Throws rb::Error unless every rank has n entries of `what` (collective).
  void same_count_on_all_ranks(std::size_t n, const char* what) const;
  void write_history(const StepContext& s);
  void write_frame(const StepContext& s);
  void check_health(const StepContext& s);
  void progress(const StepContext& s, const StableStep& limit, bool force);
  /// Write a checkpoint of the state after step s.step; false if a module cannot (logged once,
  /// checkpoints then stay off for this run).
  bool checkpoint(const StepContext& s, RunSummary& summary);

  MPI_Comm comm_;
  int rank_ = 0;
  const CaseConfig& cfg_;
  RunOutputs& out_;
  std::vector<std::shared_ptr<Module>> modules_;
  Ledger ledger_;
  int frame_ = 0;
  double next_history_t_ = 0, next_field_t_ = 0;
  CheckpointStore* store_ = nullptr;
  bool restarted_ = false;
  std::string restart_from_;
  StepContext start_;             ///< the state to start from (restored by restart())
  double last_checkpoint_wall_ = 0;
  long last_checkpoint_step_ = -1;
  double wall_start_ = 0, last_log_wall_ = -1e30, last_tty_wall_ = -1e30;
  bool tty_ = false;
  std::string last_checkpoint_path_;  ///< the last checkpoint committed (or restarted from) by this run
  long inject_from_ = 0;
  double inject_factor_ = 0;
};

}  // namespace rb
