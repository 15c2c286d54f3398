// riverblock — the Euler water's part of a checkpoint (docs/checkpoint.md).
//
// Saved: the cell unknowns m, W, E and the face velocities u (and the time-centred ub) of the
// owned cells and faces, each as one global array in grid index order (core/state_io.hpp "box":
// cells [nz][ny][nx], faces of axis d with one more entry along d), so that a checkpoint can be
// read by another rank count; the remap's sweep-order counter; the cumulative ledger terms
// (remap and viscous dissipation, outflow mass and energy, free-surface work) per rank. Everything
// else — the active tiles, the stress P, pressure, sound speed and the stable-step bound — is a
// function of these and is recomputed
// after loading exactly as at the end of a step (ghost exchange, then the EOS/stress phase), so
// the continuation is bitwise on the same rank count.
#include <fmt/format.h>

#include "core/error.hpp"
#include "euler/water_grid.hpp"

namespace rb::euler {

namespace {

// Owned faces of axis d as a box in face index space: the lower faces of the owned cells, plus
// the grid's upper boundary face on the rank that owns the last cell along d.
struct FaceBox {
  std::array<long, 3> global, start, count;
};

FaceBox face_box(const LocalBox& b, int d) {
  FaceBox f;
  for (int a = 0; a < 3; ++a) {
    const auto ua = std::size_t(a);
    f.global[ua] = b.n[ua] + (a == d ? 1 : 0);
    f.start[ua] = b.os[ua];
    f.count[ua] = b.oe[ua] - b.os[ua] + (a == d && b.oe[ua] == b.n[ua] ? 1 : 0);
  }
  return f;
}

template <class Fn>
void for_box(const LocalBox& b, const std::array<long, 3>& start, const std::array<long, 3>& count, Fn&& fn) {
  std::size_t q = 0;
  for (long k = start[2]; k < start[2] + count[2]; ++k)
    for (long j = start[1]; j < start[1] + count[1]; ++j)
      for (long i = start[0]; i < start[0] + count[0]; ++i) fn(q++, b.idx(i, j, k));
}

}  // namespace

void WaterGrid::save_state(StateWriter& w) const {
  const FieldPtrs f = const_cast<WaterGrid*>(this)->acquire();
  const std::array<long, 3> cstart = box_.os, ccount = {box_.oe[0] - box_.os[0], box_.oe[1] - box_.os[1],
                                                        box_.oe[2] - box_.os[2]};
  std::vector<double> buf(local_cells());
  const std::pair<const char*, const double*> cells[] = {{"m_kg", f.m}, {"W_m3", f.W}, {"E_J", f.E}};
  for (const auto& [name, src] : cells) {
    for_box(box_, cstart, ccount, [&](std::size_t q, std::size_t c) { buf[q] = src[c]; });
    w.box(name, box_.n, cstart, ccount, buf);
  }
  for (int d = 0; d < 3; ++d) {
    const FaceBox fb = face_box(box_, d);
    buf.resize(std::size_t(fb.count[0] * fb.count[1] * fb.count[2]));
    for (int which = 0; which < 2; ++which) {
      const double* src = which == 0 ? f.u[std::size_t(d)] : f.ub[std::size_t(d)];
      for_box(box_, fb.start, fb.count, [&](std::size_t q, std::size_t c) { buf[q] = src[c]; });
      w.box(fmt::format("{}{}_m_s", which == 0 ? "u" : "ub", "xyz"[d]), fb.global, fb.start, fb.count, buf);
    }
  }
  w.integer("step", step_);
  w.per_rank("remap_dissipation_J", remap_dissipation_);
  w.per_rank("viscous_dissipation_J", viscous_dissipation_);
  w.per_rank("outflow_mass_kg", outflow_mass_);
  w.per_rank("outflow_energy_J", outflow_energy_);
  w.per_rank("free_surface_work_J", free_surface_work_);
  w.per_rank("trace_mass_kg", trace_mass_);
  w.per_rank("trace_energy_J", trace_energy_);
}

void WaterGrid::load_state(StateReader& r) {
  FieldPtrs f = acquire();
  const std::array<long, 3> cstart = box_.os, ccount = {box_.oe[0] - box_.os[0], box_.oe[1] - box_.os[1],
                                                        box_.oe[2] - box_.os[2]};
  std::vector<double> buf(local_cells());
  const std::pair<const char*, double*> cells[] = {{"m_kg", f.m}, {"W_m3", f.W}, {"E_J", f.E}};
  for (const auto& [name, dst] : cells) {
    r.box(name, box_.n, cstart, ccount, buf);
    for_box(box_, cstart, ccount, [&](std::size_t q, std::size_t c) { dst[c] = buf[q]; });
  }
  for (int d = 0; d < 3; ++d) {
    const FaceBox fb = face_box(box_, d);
    buf.resize(std::size_t(fb.count[0] * fb.count[1] * fb.count[2]));
    for (int which = 0; which < 2; ++which) {
      double* dst = which == 0 ? f.u[std::size_t(d)] : f.ub[std::size_t(d)];
      r.box(fmt::format("{}{}_m_s", which == 0 ? "u" : "ub", "xyz"[d]), fb.global, fb.start, fb.count, buf);
      for_box(box_, fb.start, fb.count, [&](std::size_t q, std::size_t c) { dst[c] = buf[q]; });
    }
  }
  step_ = long(r.integer("step"));
  remap_dissipation_ = r.per_rank_share("remap_dissipation_J");
  viscous_dissipation_ = r.per_rank_share("viscous_dissipation_J");
  outflow_mass_ = r.per_rank_share("outflow_mass_kg");
  outflow_energy_ = r.per_rank_share("outflow_energy_J");
  free_surface_work_ = r.per_rank_share("free_surface_work_J");
  // Written since session 21; a checkpoint from before removed no traces.
  trace_mass_ = r.has("trace_mass_kg") ? r.per_rank_share("trace_mass_kg") : 0.0;
  trace_energy_ = r.has("trace_energy_J") ? r.per_rank_share("trace_energy_J") : 0.0;
  // As at the end of a step: ghosts of every field, the active tiles of the state (inactive ones
  // are exact void at rest, as in the uninterrupted run), then the stress of the state.
  exchange({m_, W_, E_, P_, u_[0], u_[1], u_[2], ub_[0], ub_[1], ub_[2]});
  update_tiles(true);
  compute_stress();
}

}  // namespace rb::euler
