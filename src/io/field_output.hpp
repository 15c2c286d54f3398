// riverblock — field frames: VTK XML for ParaView and an HDF5 field/state file (DESIGN.md §4).
//
// For each frame and each piece a module hands over (core/field_sink.hpp):
//   * structured grid  → fields/<piece>_<frame>.vti           (one rank)
//                        fields/<piece>_<frame>_<rank>.vti + fields/<piece>_<frame>.pvti  (MPI)
//   * unstructured     → .vtu, or .vtu pieces + .pvtu under MPI
//   * <piece>.pvd      time collection of all frames, rewritten each frame
//   * state.h5         every piece's arrays of the latest frame, one file written collectively
//                      with parallel HDF5 (global arrays: grid [nz][ny][nx], mesh points/cells
//                      concatenated in rank order), the effective case as an attribute
// Every file is written under a temporary name and renamed when whole (io/atomic_file.hpp); a
// fault frame (the state that failed the health check) goes to fields/*_fault.* and fault.h5,
// never over the last good frame.
#pragma once

#include <mpi.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/field_sink.hpp"

namespace rb::io {

class FrameWriter final : public FieldSink {
 public:
  FrameWriter(MPI_Comm comm, std::string out_dir, bool float32, bool compress, std::string case_yaml);
  ~FrameWriter() override;

  /// Start frame `frame` (collective). `fault`: a diagnostic frame outside the collection.
  void begin(int frame, double t_s, long step, bool fault);
  void image(const ImagePiece& piece) override;
  void mesh(const MeshPiece& piece) override;
  /// Finish the frame (collective): close and commit the HDF5 file, update the .pvd collections.
  void end();

  /// "state.h5 (t = …, step …)" of the last complete good frame, "" if none.
  std::string last_good_state() const { return last_good_; }
  const std::string& out_dir() const { return dir_; }
  /// The .pvd collections and the last good state as text, and back (checkpoints; rank 0's
  /// collections are the ones that count).
  std::string memory() const;
  void restore(const std::string& memory);

 private:
  std::string frame_tag() const;
  std::string piece_file(const std::string& name, const char* ext, int rank) const;
  void record(const std::string& name, const std::string& file);
  void write_pvd() const;

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::string dir_;
  bool float32_, compress_;
  std::string case_yaml_;
  int frame_ = 0;
  double t_ = 0;
  long step_ = 0;
  bool fault_ = false;
  std::string last_good_;
  struct H5Frame;
  std::unique_ptr<H5Frame> h5_;
  std::map<std::string, std::vector<std::pair<double, std::string>>> collections_;  ///< piece → (t, file)
};

}  // namespace rb::io
