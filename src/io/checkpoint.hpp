// riverblock — checkpoint files: one HDF5 file per checkpoint, written collectively with
// parallel HDF5 (MPI-IO), read back for a restart (DESIGN.md §4, docs/checkpoint.md).
//
// Files in the output folder:
//   checkpoint.h5        the latest whole checkpoint
//   checkpoint.prev.h5   the one before it (a hard link made before the new one replaces it)
// A checkpoint is written under a temporary name (.checkpoint.h5.tmp.<pid>), closed, flushed
// to disk (fsync) and renamed over checkpoint.h5 (io/atomic_file.hpp); checkpoint.h5 is whole at
// every instant, so a crash in the middle of writing leaves the previous checkpoint usable.
//
// Layout: one group per section (driver, then each module by name, then outputs), every value
// a dataset (core/state_io.hpp: replicated, pieces in rank order, global boxes [n2][n1][n0], one
// value per rank). Root attributes: format_version, program_version, case_fingerprint, case_yaml,
// case_file, ranks, time_s, step, datasets, header_checksum. Integrity: each dataset carries
//   checksum = Σ_i mix64(mix64(i + seed(name)) ⊕ bits(v_i))   (mod 2^64, i the global index)
// — an order-independent sum, so the ranks add their parts with one MPI_SUM — and the file is in
// HDF5's latest format, whose metadata blocks carry their own checksums. Opening a checkpoint
// first verifies every dataset on rank 0 (serial read of the whole file); a truncated, corrupted
// or foreign file is refused with one InputError "FILE: what is wrong" on every rank (exit 2).
#pragma once

#include <mpi.h>

#include <memory>
#include <string>

#include "core/case.hpp"
#include "core/driver.hpp"
#include "core/state_io.hpp"

namespace rb::io {

inline constexpr int kCheckpointFormatVersion = 1;

/// Hash of the parts of a case that decide the state: the effective case without its `output`
/// section and without time.end_time and time.max_steps (a restart may run further). Hex.
std::string case_fingerprint(const CaseConfig& cfg);

/// Header of a checkpoint file.
struct CheckpointHeader {
  int format_version = 0;
  std::string program_version, case_fingerprint, case_yaml, case_file;
  int ranks = 0;
  double t = 0;   ///< s
  long step = 0;
};

/// Writes <dir>/checkpoint.h5 (and keeps checkpoint.prev.h5). Collective.
class CheckpointFiles final : public CheckpointStore {
 public:
  /// `resume_prefix`: the command that restarts this run, without the checkpoint path, e.g.
  /// "mpirun -n 2 riverblock run case.yaml --out results/x --restart" (for the log).
  CheckpointFiles(MPI_Comm comm, const CaseConfig& cfg, std::string resume_prefix);
  ~CheckpointFiles() override;
  StateWriter& begin(double t_s, long step) override;
  CheckpointRecord commit() override;
  void abandon() override;
  std::string resume_command(const std::string& checkpoint) const override;
  std::string path() const { return dir_ + "/checkpoint.h5"; }
  std::string prev_path() const { return dir_ + "/checkpoint.prev.h5"; }

 private:
  class Writer;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::string dir_, fingerprint_, case_yaml_, case_file_, resume_prefix_;
  std::unique_ptr<Writer> writer_;
  double t0_ = 0, header_t_ = 0;
  long header_step_ = 0;
};

/// An open, verified checkpoint (every rank reads its parts with serial HDF5). Collective.
class CheckpointReader final : public StateReader {
 public:
  /// Verify (rank 0) and open `path`. Throws InputError("path: reason") on every rank if the
  /// file is not a whole riverblock checkpoint of this format.
  CheckpointReader(MPI_Comm comm, const std::string& path);
  ~CheckpointReader() override;
  const CheckpointHeader& header() const { return header_; }
  const std::string& path() const { return path_; }

  void section(const std::string& name) override { section_ = name; }
  bool has(const std::string& name) const override;
  double scalar(const std::string& name) const override;
  std::int64_t integer(const std::string& name) const override;
  std::string text(const std::string& name) const override;
  std::vector<double> array(const std::string& name) const override;
  void pieces(const std::string& name, std::span<double> local) const override;
  void pieces(const std::string& name, std::span<std::int64_t> local) const override;
  double per_rank_share(const std::string& name) const override;
  void box(const std::string& name, const std::array<long, 3>& global, const std::array<long, 3>& start,
           const std::array<long, 3>& count, std::span<double> local) const override;
  int saved_ranks() const override { return header_.ranks; }

 private:
  std::string full(const std::string& name) const { return "/" + section_ + "/" + name; }
  template <class T>
  void read_pieces(const std::string& name, std::span<T> local) const;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::string path_, section_;
  long long file_ = -1;  ///< hid_t
  CheckpointHeader header_;
};

/// Check a checkpoint file without MPI (rank-0 part of the reader; `riverblock` tests): ""
/// if whole, else what is wrong.
std::string verify_checkpoint(const std::string& path, CheckpointHeader* header = nullptr);

/// Fault injection for tests: the n-th commit from now (n >= 1) fails after the temporary file
/// is complete and flushed but before it replaces checkpoint.h5, as a crash there would; the
/// temporary file is left behind. Every rank throws rb::Error. n = 0 disarms it.
void inject_checkpoint_commit_failure(int n);

}  // namespace rb::io
