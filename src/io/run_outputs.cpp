#include "io/run_outputs.hpp"

namespace rb::io {

FileOutputs::FileOutputs(MPI_Comm comm, const CaseConfig& config)
    : frames_(comm, config.output.dir, config.output.float32, config.output.compress, config.effective_yaml) {
  MPI_Comm_rank(comm, &rank_);
  if (rank_ == 0)
    history_ = std::make_unique<TimeHistory>(config.output.dir + "/history.csv", config.output.dir + "/history.h5",
                                             config.effective_yaml);
}

void FileOutputs::history_row(const HistoryRow& row) {
  if (history_) history_->append(row);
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
