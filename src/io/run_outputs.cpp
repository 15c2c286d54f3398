#include "io/run_outputs.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace rb::io {

FileOutputs::FileOutputs(MPI_Comm comm, const CaseConfig& config)
    : comm_(comm), frames_(comm, config.output.dir, config.output.float32, config.output.compress, config.effective_yaml) {
  MPI_Comm_rank(comm, &rank_);
  if (rank_ == 0)
    history_ = std::make_unique<TimeHistory>(config.output.dir + "/history.csv", config.output.dir + "/history.h5",
                                             config.effective_yaml);
}

void FileOutputs::history_row(const HistoryRow& row) {
  if (!history_) return;
  history_->append(row);
  summary_.add(row);
}

void FileOutputs::write_summary(const RunFacts& facts) const {
  if (rank_ == 0) summary_.write(frames_.out_dir(), facts);
}

FieldSink& FileOutputs::begin_frame(int frame, double t_s, long step) {
  frames_.begin(frame, t_s, step, false);
  return frames_;
}
void FileOutputs::end_frame() { frames_.end(); }

FieldSink& FileOutputs::begin_fault_frame(double t_s, long step) {
  frames_.begin(-1, t_s, step, true);
  return frames_;
}
void FileOutputs::end_fault_frame() { frames_.end(); }

void FileOutputs::flush() {
  if (history_) history_->flush();
}

}  // namespace rb::io

namespace rb::io {

namespace {
std::string bcast0(MPI_Comm comm, std::string s) {
  int n = int(s.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, comm);
  s.resize(std::size_t(n));
  if (n > 0) MPI_Bcast(s.data(), n, MPI_CHAR, 0, comm);
  return s;
}
}  // namespace

void FileOutputs::save_state(StateWriter& w) const {
  // Rank 0 holds the history: its columns, one after the other, as rank 0's piece.
  std::string names;
  std::vector<double> flat;
  if (history_) {
    for (const auto& n : history_->names()) names += n + "\n";
    for (const auto& col : history_->data()) flat.insert(flat.end(), col.begin(), col.end());
  }
  w.text("history_columns", bcast0(comm_, names));
  w.pieces("history_values", std::span<const double>(flat));
  w.text("frames", bcast0(comm_, frames_.memory()));
}

void FileOutputs::load_state(StateReader& r) {
  const std::string names = r.text("history_columns");
  const std::vector<double> flat = r.array("history_values");
  frames_.restore(r.text("frames"));
  if (!history_) return;
  std::vector<std::string> cols;
  for (std::size_t at = 0, nl; (nl = names.find('\n', at)) != std::string::npos; at = nl + 1)
    cols.push_back(names.substr(at, nl - at));
  const std::size_t rows = cols.empty() ? 0 : flat.size() / cols.size();
  if (rows * cols.size() != flat.size())
    throw InputError("checkpoint", "outputs/history_values",
                     fmt::format("{} values for {} columns", flat.size(), cols.size()));
  std::vector<std::vector<double>> data(cols.size());
  for (std::size_t c = 0; c < cols.size(); ++c)
    data[c].assign(flat.begin() + std::ptrdiff_t(c * rows), flat.begin() + std::ptrdiff_t((c + 1) * rows));
  // The summary tracker sees the restored rows again, in order.
  summary_.clear();
  for (std::size_t row = 0; row < rows; ++row) {
    HistoryRow hr;
    for (std::size_t c = 0; c < cols.size(); ++c) hr.set(cols[c], data[c][row]);
    summary_.add(hr);
  }
  history_->restore(std::move(cols), std::move(data));
  history_->flush();
}

}  // namespace rb::io
