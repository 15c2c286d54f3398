// riverblock — what a module writes into, and reads back from, a checkpoint (DESIGN.md §4,
// docs/checkpoint.md). No file format here: io/checkpoint.hpp implements both with parallel HDF5.
//
// A module's state is a set of named datasets in the module's own section (the driver opens a
// section named after Module::name() before it calls save_state / load_state). Four layouts:
//   * replicated  the same value(s) on every rank: scalars, small arrays, text (every rank
//                 passes the same data; rank 0's copy is what is stored);
//   * pieces      rank-local arrays concatenated in rank order (nodes, elements, contact pairs):
//                 on reading, each rank asks for the number of entries it holds now and gets the
//                 next entries in rank order — the same pieces on the same rank count, and the
//                 whole array on rank 0 if only rank 0 holds any;
//   * box         one global 3-D array [n2][n1][n0] (index 0 fastest), each rank its own box
//                 [start, start + count) — the Euler fields in global index order, which makes a
//                 restart on another rank count (another DMDA layout) possible.
//   * per_rank    one value per rank (rank-local accumulators such as a dissipation sum):
//                 per_rank_share() gives the rank its own value back on the same rank count, and
//                 otherwise the sum over the saved ranks on rank 0 and 0 on the others (so sums
//                 over ranks are kept, to round-off).
// Every call is collective over the run's communicator, in the same order on every rank.
// A missing or misshapen dataset on reading throws rb::InputError naming the file and dataset.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rb {

class StateWriter {
 public:
  virtual ~StateWriter() = default;
  /// Section (HDF5 group) of the following datasets; set by the driver, one per module.
  virtual void section(const std::string& name) = 0;
  virtual void scalar(const std::string& name, double value) = 0;
  virtual void integer(const std::string& name, std::int64_t value) = 0;
  virtual void text(const std::string& name, const std::string& value) = 0;
  virtual void array(const std::string& name, std::span<const double> values) = 0;
  virtual void pieces(const std::string& name, std::span<const double> local) = 0;
  virtual void pieces(const std::string& name, std::span<const std::int64_t> local) = 0;
  virtual void per_rank(const std::string& name, double local) = 0;
  /// `global`, `start`, `count`: [n0, n1, n2] (axis 0 fastest); `local` holds count0·count1·count2
  /// values, axis 0 fastest.
  virtual void box(const std::string& name, const std::array<long, 3>& global, const std::array<long, 3>& start,
                   const std::array<long, 3>& count, std::span<const double> local) = 0;
};

class StateReader {
 public:
  virtual ~StateReader() = default;
  virtual void section(const std::string& name) = 0;
  virtual bool has(const std::string& name) const = 0;
  virtual double scalar(const std::string& name) const = 0;
  virtual std::int64_t integer(const std::string& name) const = 0;
  virtual std::string text(const std::string& name) const = 0;
  /// The whole dataset, whatever its layout (every rank gets all of it).
  virtual std::vector<double> array(const std::string& name) const = 0;
  /// This rank's next local.size() entries in rank order (collective).
  virtual void pieces(const std::string& name, std::span<double> local) const = 0;
  virtual void pieces(const std::string& name, std::span<std::int64_t> local) const = 0;
  virtual double per_rank_share(const std::string& name) const = 0;
  virtual void box(const std::string& name, const std::array<long, 3>& global, const std::array<long, 3>& start,
                   const std::array<long, 3>& count, std::span<double> local) const = 0;
  /// Rank count of the run that wrote the checkpoint.
  virtual int saved_ranks() const = 0;
};

}  // namespace rb
