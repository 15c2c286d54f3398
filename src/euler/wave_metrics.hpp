// riverblock — impulse-wave metrics of the water (DESIGN.md §4; docs/outputs.md "Wave metrics").
//
// Per water column (i, j) of the Euler grid (the cells of every k above one plan-view cell):
//   D_ij = h Σ_k α_ijk                 water depth of the column [m] (α clamped to [0, 1])
//   η_ij = D_ij − d_ij                 wave height: elevation of the free surface above the still level
// with d_ij the still depth: D_ij of the initial state (default), or, given a still level L,
//   d_ij = h Σ_k θ_ijk clamp((L − z_k) / h, 0, 1)   (z_k the bottom of cell k, θ its open fraction)
// which is the depth the initial placement gives a still pool up to L, exactly in every cell not cut
// by both the terrain and the level. Over the "water surface" — the columns with d_ij > 0, the
// plan-view area of the still water — each history row reports
//   eta_max_m, eta_min_m                     max / min η_ij
//   eta_max_outside_splash_m                 max η_ij over the columns outside the splash zone: the
//                                            case's box (columns whose centre lies in it) and, with
//                                            splash_margin, the columns within ceil(margin/h) cells
//                                            (along x and y) of a column holding block material
//                                            (moving-solid fraction φ > 0 in a cell); = eta_max_m without
//   eta_max_running_m / _t_s (and _outside_splash_): the largest value of the rows so far and its time
//   eta_<gauge>_m                            η of each gauge's column (euler.gauges)
//   eta_abs_max_y_min_m, eta_abs_max_y_max_m max |η_ij| over the wet columns of the first (j = 0)
//                                            and the last (j = ny − 1) row of columns of the grid
//   wave_arrival_y_min_s, wave_arrival_y_max_s  the first time that max |η| reached the threshold
//                                            (metrics.wave.arrival_threshold), linearly interpolated
//                                            between the two history rows that bracket it; NaN before.
// Sampled at the history rows (output.history_interval), so the running maxima are those of the rows.
//
// Parallel: the DMDA may split a column over ranks along z. The ranks that own the same plan-view
// box of columns form a column communicator; their partial sums Σ_k α are reduced to its first
// rank (the lowest k), which alone evaluates η; one allreduce of a few numbers then gives every
// rank the same row values (set with Reduce::Max). The result is the same on any rank count up to
// the round-off of the column sums.
#pragma once

#include <mpi.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "core/case.hpp"
#include "core/module.hpp"
#include "euler/remap.hpp"

namespace rb::euler {

class WaterGrid;

/// Running maximum and threshold arrival over a sequence of samples (t_k, v_k), pure: the part of
/// the wave metrics that remembers the past rows (tested on synthetic sequences).
struct RunningMax {
  double value = -std::numeric_limits<double>::infinity();
  double t = std::numeric_limits<double>::quiet_NaN();
  /// Take sample v at time t; NaN samples are ignored. The first of equal maxima keeps its time.
  void add(double t_s, double v) {
    if (v > value) value = v, t = t_s;
  }
};

struct Arrival {
  double threshold = 0.05;  ///< m
  double t = std::numeric_limits<double>::quiet_NaN();  ///< s, NaN until reached
  double prev_t = std::numeric_limits<double>::quiet_NaN(), prev_v = std::numeric_limits<double>::quiet_NaN();
  /// Take sample v >= 0 at time t (after the previous one): the first time v >= threshold, linearly
  /// interpolated between the previous sample (below the threshold) and this one.
  void add(double t_s, double v) {
    if (std::isnan(t) && v >= threshold) {
      if (std::isfinite(prev_v) && prev_v < threshold && v > prev_v)
        t = prev_t + (threshold - prev_v) / (v - prev_v) * (t_s - prev_t);
      else
        t = t_s;
    }
    if (std::isfinite(v)) prev_t = t_s, prev_v = v;
  }
};

/// Kernel: add the column sums Σ_k clamp(α, 0, 1) of the owned cells of `box` into `sums`
/// (one entry per owned column, i fastest), α = W / V.
void column_alpha_sums(const LocalBox& box, const double* W, double V, std::span<double> sums);

class WaveMetrics final : public Module {
 public:
  /// `water`: the grid whose columns are measured (added to the driver before this module).
  /// Collective (splits the column communicator; with a still level, computes d).
  WaveMetrics(MPI_Comm comm, std::shared_ptr<WaterGrid> water, const WaveMetricsConfig& cfg);
  ~WaveMetrics() override;
  WaveMetrics(const WaveMetrics&) = delete;
  WaveMetrics& operator=(const WaveMetrics&) = delete;

  std::string name() const override { return "wave_metrics"; }
  bool has_dynamics() const override { return false; }
  /// Remembers the time of the new state, t + Δt (for the history rows).
  void advance(const StepContext& s) override { t_ = s.t + s.dt; }
  /// The columns of the header comment (collective; the same values on every rank). The first call
  /// of a run that did not restart takes d from the state (without a still level).
  void history(HistoryRow& row) const override;
  /// Checkpoint: d as one global plan-view array, the running maxima and arrivals (replicated).
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;

  /// This rank's still depths d of its owned columns, i fastest (empty on ranks that are not the
  /// first of their column communicator, and before the reference is taken) [m].
  const std::vector<double>& still_depth() const { return d_; }

 private:
  /// Σ_k α of the owned columns reduced to the column root (valid there only).
  void column_depths(std::vector<double>& out) const;
  /// With splash_margin: the plan-view mask (global, j * nx + i) of the columns within the margin
  /// of block material, on every rank (collective).
  void block_footprint() const;

  MPI_Comm comm_;
  std::shared_ptr<WaterGrid> water_;
  WaveMetricsConfig cfg_;
  MPI_Comm col_comm_ = MPI_COMM_NULL;
  bool col_root_ = false;
  std::array<long, 2> os_{}, oe_{};  ///< owned columns [os, oe) along x, y
  std::array<long, 2> n_{};          ///< global columns along x, y
  double h_ = 0;
  double t_ = 0;  ///< s, time of the current state
  mutable bool has_reference_ = false;
  mutable std::vector<double> d_;                  ///< m, still depth (column root only)
  mutable std::vector<double> partial_, full_;     ///< scratch, one per owned column
  mutable RunningMax max_all_, max_outside_;
  mutable std::array<Arrival, 2> arrival_;         ///< y_min, y_max ends
  long margin_cells_ = -1;                         ///< ceil(splash_margin / h), −1: off
  mutable std::vector<double> phi_partial_, phi_full_;  ///< max φ per owned column (scratch)
  mutable std::vector<unsigned char> near_blocks_;      ///< global mask: within the margin of blocks
  mutable std::vector<int> prefix_;                     ///< scratch of the dilation
};

}  // namespace rb::euler
