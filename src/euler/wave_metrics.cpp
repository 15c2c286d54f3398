#include "euler/wave_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/history.hpp"
#include "euler/water_grid.hpp"

namespace rb::euler {

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
double or_nan(double v) { return std::isfinite(v) ? v : kNaN; }
}  // namespace

void column_alpha_sums(const LocalBox& box, const double* W, double V, std::span<double> sums) {
  const long cx = box.oe[0] - box.os[0];
  for (long k = box.os[2]; k < box.oe[2]; ++k)
    for (long j = box.os[1]; j < box.oe[1]; ++j) {
      const double* w = W + box.idx(box.os[0], j, k);
      double* s = sums.data() + std::size_t((j - box.os[1]) * cx);
      for (long i = 0; i < cx; ++i) s[i] += std::clamp(w[i] / V, 0.0, 1.0);
    }
}

WaveMetrics::WaveMetrics(MPI_Comm comm, std::shared_ptr<WaterGrid> water, const WaveMetricsConfig& cfg)
    : comm_(comm), water_(std::move(water)), cfg_(cfg) {
  RB_CHECK(water_ != nullptr, "wave metrics without a water grid");
  const LocalBox& b = water_->local_box();
  os_ = {b.os[0], b.os[1]}, oe_ = {b.oe[0], b.oe[1]}, n_ = {b.n[0], b.n[1]};
  h_ = water_->config().h;
  // The ranks of one plan-view box: the DMDA layout is a tensor product, so equal (os_x, os_y)
  // means the same columns. Key: the z start, so the column root holds the lowest cells.
  const int color = int(b.os[1] * b.n[0] + b.os[0]);
  MPI_Comm_split(comm_, color, int(b.os[2]), &col_comm_);
  int col_rank = 0;
  MPI_Comm_rank(col_comm_, &col_rank);
  col_root_ = col_rank == 0;
  const std::size_t cols = std::size_t((oe_[0] - os_[0]) * (oe_[1] - os_[1]));
  partial_.assign(cols, 0.0);
  full_.assign(cols, 0.0);
  arrival_[0].threshold = arrival_[1].threshold = cfg_.arrival_threshold;
  if (cfg_.splash_margin) {
    margin_cells_ = long(std::ceil(*cfg_.splash_margin / h_ - 1e-9));
    phi_partial_.assign(cols, 0.0);
    phi_full_.assign(cols, 0.0);
    near_blocks_.assign(std::size_t(n_[0] * n_[1]), 0);
    prefix_.assign(std::size_t((n_[0] + 1) * (n_[1] + 1)), 0);
  }
  if (cfg_.still_level) {
    // d = h Σ_k θ_k clamp((L − z_k) / h, 0, 1), z_k the bottom of cell k.
    const std::vector<double> theta = water_->open_fraction();  // owned cells, x fastest
    const double L = *cfg_.still_level, z0 = water_->config().origin[2];
    const long cx = oe_[0] - os_[0], cy = oe_[1] - os_[1];
    std::size_t c = 0;
    for (long k = b.os[2]; k < b.oe[2]; ++k) {
      const double f = std::clamp((L - (z0 + h_ * double(k))) / h_, 0.0, 1.0);
      for (long j = 0; j < cy; ++j)
        for (long i = 0; i < cx; ++i, ++c) partial_[std::size_t(j * cx + i)] += theta[c] * f;
    }
    std::vector<double> d(cols, 0.0);
    MPI_Reduce(partial_.data(), d.data(), int(cols), MPI_DOUBLE, MPI_SUM, 0, col_comm_);
    if (col_root_) {
      for (double& v : d) v *= h_;
      d_ = std::move(d);
    }
    has_reference_ = true;
  }
}

WaveMetrics::~WaveMetrics() {
  if (col_comm_ != MPI_COMM_NULL) MPI_Comm_free(&col_comm_);
}

void WaveMetrics::column_depths(std::vector<double>& out) const {
  std::fill(partial_.begin(), partial_.end(), 0.0);
  const double V = h_ * h_ * h_;
  column_alpha_sums(water_->local_box(), water_->fields().W, V, partial_);
  MPI_Reduce(partial_.data(), out.data(), int(partial_.size()), MPI_DOUBLE, MPI_SUM, 0, col_comm_);
  if (col_root_)
    for (double& v : out) v *= h_;
}

void WaveMetrics::block_footprint() const {
  // Columns holding block material: the largest φ of their cells (none without the coupling).
  const LocalBox& b = water_->local_box();
  const double* phi = water_->fields().phi;
  std::fill(phi_partial_.begin(), phi_partial_.end(), 0.0);
  const long cx = oe_[0] - os_[0];
  if (phi)
    for (long k = b.os[2]; k < b.oe[2]; ++k)
      for (long j = b.os[1]; j < b.oe[1]; ++j)
        for (long i = b.os[0]; i < b.oe[0]; ++i) {
          double& m = phi_partial_[std::size_t((j - b.os[1]) * cx + (i - b.os[0]))];
          m = std::max(m, phi[b.idx(i, j, k)]);
        }
  MPI_Reduce(phi_partial_.data(), phi_full_.data(), int(phi_partial_.size()), MPI_DOUBLE, MPI_MAX, 0, col_comm_);
  std::fill(near_blocks_.begin(), near_blocks_.end(), 0);
  if (col_root_)
    for (long j = os_[1]; j < oe_[1]; ++j)
      for (long i = os_[0]; i < oe_[0]; ++i)
        near_blocks_[std::size_t(j * n_[0] + i)] = phi_full_[std::size_t((j - os_[1]) * cx + (i - os_[0]))] > 0;
  MPI_Allreduce(MPI_IN_PLACE, near_blocks_.data(), int(near_blocks_.size()), MPI_UNSIGNED_CHAR, MPI_MAX, comm_);
  if (margin_cells_ <= 0) return;
  // Dilation by r cells along x and y (a square window): a 2-D prefix sum of the mask, then one
  // window count per column. O(nx ny).
  const long nx = n_[0], ny = n_[1], r = margin_cells_;
  auto P = [&](long i, long j) -> int& { return prefix_[std::size_t(j * (nx + 1) + i)]; };
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i)
      P(i + 1, j + 1) = P(i, j + 1) + P(i + 1, j) - P(i, j) + near_blocks_[std::size_t(j * nx + i)];
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const long i0 = std::max(0L, i - r), i1 = std::min(nx, i + r + 1), j0 = std::max(0L, j - r), j1 = std::min(ny, j + r + 1);
      near_blocks_[std::size_t(j * nx + i)] = (P(i1, j1) - P(i0, j1) - P(i1, j0) + P(i0, j0)) > 0;
    }
}

void WaveMetrics::history(HistoryRow& row) const {
  column_depths(full_);
  if (margin_cells_ >= 0) block_footprint();
  if (!has_reference_) {
    if (col_root_) d_ = full_;
    has_reference_ = true;
  }
  const auto& gauges = water_->config().gauges;
  const Vec3 origin = water_->config().origin;
  // Local candidates, reduced by MPI_MAX: [η_max, η_max outside, −η_min, |η| y_min row, |η| y_max row, gauges...]
  std::vector<double> v(5 + gauges.size(), kNegInf);
  if (col_root_) {
    const long cx = oe_[0] - os_[0];
    for (long j = os_[1]; j < oe_[1]; ++j) {
      const double yc = origin[1] + h_ * (double(j) + 0.5);
      const bool y_in = cfg_.has_splash_zone && yc >= cfg_.splash_y_min && yc <= cfg_.splash_y_max;
      const bool first = j == 0, last = j == n_[1] - 1;
      for (long i = os_[0]; i < oe_[0]; ++i) {
        const std::size_t c = std::size_t((j - os_[1]) * cx + (i - os_[0]));
        if (!(d_[c] > 0)) continue;  // not part of the still water's surface
        const double eta = full_[c] - d_[c];
        v[0] = std::max(v[0], eta);
        v[2] = std::max(v[2], -eta);
        bool inside = false;
        if (y_in) {
          const double xc = origin[0] + h_ * (double(i) + 0.5);
          inside = xc >= cfg_.splash_x_min && xc <= cfg_.splash_x_max;
        }
        if (margin_cells_ >= 0 && near_blocks_[std::size_t(j * n_[0] + i)]) inside = true;
        if (!inside) v[1] = std::max(v[1], eta);
        if (first) v[3] = std::max(v[3], std::abs(eta));
        if (last) v[4] = std::max(v[4], std::abs(eta));
      }
    }
    // Gauges: the same column as the depth gauge of water_grid.cpp (clamped into the grid).
    for (std::size_t g = 0; g < gauges.size(); ++g) {
      const long i = std::clamp(long(std::floor((gauges[g].x - origin[0]) / h_)), 0L, n_[0] - 1);
      const long j = std::clamp(long(std::floor((gauges[g].y - origin[1]) / h_)), 0L, n_[1] - 1);
      if (i < os_[0] || i >= oe_[0] || j < os_[1] || j >= oe_[1]) continue;
      const std::size_t c = std::size_t((j - os_[1]) * (oe_[0] - os_[0]) + (i - os_[0]));
      v[5 + g] = full_[c] - d_[c];
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_DOUBLE, MPI_MAX, comm_);
  const double eta_max = or_nan(v[0]), eta_out = or_nan(v[1]), eta_min = or_nan(-v[2]);
  max_all_.add(t_, eta_max);
  max_outside_.add(t_, eta_out);
  arrival_[0].add(t_, or_nan(v[3]));
  arrival_[1].add(t_, or_nan(v[4]));
  using R = HistoryRow::Reduce;  // every rank holds the same values
  row.set("eta_max_m", eta_max, R::Max);
  row.set("eta_min_m", eta_min, R::Max);
  row.set("eta_max_outside_splash_m", eta_out, R::Max);
  row.set("eta_max_running_m", or_nan(max_all_.value), R::Max);
  row.set("eta_max_running_t_s", max_all_.t, R::Max);
  row.set("eta_max_outside_splash_running_m", or_nan(max_outside_.value), R::Max);
  row.set("eta_max_outside_splash_running_t_s", max_outside_.t, R::Max);
  row.set("eta_abs_max_y_min_m", or_nan(v[3]), R::Max);
  row.set("eta_abs_max_y_max_m", or_nan(v[4]), R::Max);
  row.set("wave_arrival_y_min_s", arrival_[0].t, R::Max);
  row.set("wave_arrival_y_max_s", arrival_[1].t, R::Max);
  for (std::size_t g = 0; g < gauges.size(); ++g) row.set("eta_" + gauges[g].name + "_m", or_nan(v[5 + g]), R::Max);
}

void WaveMetrics::save_state(StateWriter& w) const {
  // d as one global [ny][nx] array (replicated): the column roots fill their boxes, one sum.
  std::vector<double> d(std::size_t(n_[0] * n_[1]), 0.0);
  if (col_root_ && has_reference_)
    for (long j = os_[1]; j < oe_[1]; ++j)
      for (long i = os_[0]; i < oe_[0]; ++i)
        d[std::size_t(j * n_[0] + i)] = d_[std::size_t((j - os_[1]) * (oe_[0] - os_[0]) + (i - os_[0]))];
  MPI_Allreduce(MPI_IN_PLACE, d.data(), int(d.size()), MPI_DOUBLE, MPI_SUM, comm_);
  w.integer("has_reference", has_reference_ ? 1 : 0);
  w.array("still_depth_m", d);
  w.scalar("t_s", t_);
  w.array("running", std::vector<double>{max_all_.value, max_all_.t, max_outside_.value, max_outside_.t});
  std::vector<double> a;
  for (const auto& e : arrival_) a.insert(a.end(), {e.t, e.prev_t, e.prev_v});
  w.array("arrival", a);
}

void WaveMetrics::load_state(StateReader& r) {
  has_reference_ = r.integer("has_reference") != 0;
  const std::vector<double> d = r.array("still_depth_m");
  if (d.size() != std::size_t(n_[0] * n_[1]))
    throw InputError("checkpoint", "wave_metrics/still_depth_m",
                     fmt::format("{} values for a grid of {} x {} columns", d.size(), n_[0], n_[1]));
  d_.clear();
  if (col_root_ && has_reference_)
    for (long j = os_[1]; j < oe_[1]; ++j)
      for (long i = os_[0]; i < oe_[0]; ++i) d_.push_back(d[std::size_t(j * n_[0] + i)]);
  t_ = r.scalar("t_s");
  const std::vector<double> m = r.array("running");
  RB_CHECK(m.size() == 4, "wave_metrics/running: " << m.size() << " values, expected 4");
  max_all_.value = m[0], max_all_.t = m[1], max_outside_.value = m[2], max_outside_.t = m[3];
  const std::vector<double> a = r.array("arrival");
  RB_CHECK(a.size() == 6, "wave_metrics/arrival: " << a.size() << " values, expected 6");
  for (std::size_t e = 0; e < 2; ++e) arrival_[e].t = a[3 * e], arrival_[e].prev_t = a[3 * e + 1], arrival_[e].prev_v = a[3 * e + 2];
}

}  // namespace rb::euler
