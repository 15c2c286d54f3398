// riverblock — the per-run summary (DESIGN.md §4; docs/outputs.md "Run summary"): summary.json
// and summary.csv in the output folder at the end of a run.
//
// A tracker on rank 0 takes every history row as the driver produces it (and the restored rows
// of a checkpoint) and keeps, per column, its largest and smallest value with their times and its
// last value: the summary is made of those, not re-read from history.csv. The time of a row is
// its t_s column. The run's own facts (steps, wall time, memory, the dam) come from the caller.
#pragma once

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/history.hpp"
#include "lagrange/dam_metrics.hpp"

namespace rb::io {

/// The extremes of one history column over the rows (NaN values skipped).
struct ColumnRecord {
  double max = std::numeric_limits<double>::quiet_NaN(), t_max = std::numeric_limits<double>::quiet_NaN();
  double min = std::numeric_limits<double>::quiet_NaN(), t_min = std::numeric_limits<double>::quiet_NaN();
  double first = std::numeric_limits<double>::quiet_NaN();  ///< first non-NaN value
  double last = std::numeric_limits<double>::quiet_NaN();   ///< value of the last row (may be NaN)
};

/// What the summary needs besides the history rows.
struct RunFacts {
  std::string case_name;
  long steps = 0;          ///< completed steps since t = 0 (restarts included)
  double t_s = 0;          ///< time reached
  double wall_s = 0;       ///< wall-clock time of this run's time loop (since the restart, if any)
  std::string stop_reason;
  int ranks = 1;
  double peak_rss_max_bytes = 0;  ///< largest peak resident set of one rank
  double peak_rss_sum_bytes = 0;  ///< sum over the ranks of their peaks
  /// The landslide dam (metrics.dam), if computed.
  struct Dam {
    double length_m = 0, width_m = 0, height_m = 0, volume_in_river_m3 = 0, volume_blocks_m3 = 0;
  };
  std::optional<Dam> dam;
  /// Wall time of each module in this run's time loop [s] (Driver's RunSummary::module_wall_s).
  std::vector<std::pair<std::string, double>> module_wall_s;
};

class SummaryTracker {
 public:
  void add(const HistoryRow& row);
  void clear() { columns_.clear(), order_.clear(); }
  /// The record of a column, or null if no row had it.
  const ColumnRecord* column(const std::string& name) const;
  /// The summary's named metrics in order (name, value; NaN when the run has no such column).
  std::vector<std::pair<std::string, double>> metrics(const RunFacts& facts) const;
  /// summary.json: {"case", "stop_reason", "metrics": {...}, "columns": {name: {max, t_max, min,
  /// t_min, final}}}; NaN and infinities are written as null.
  std::string json(const RunFacts& facts) const;
  /// summary.csv: a header line and one row of metrics(facts) (empty field for NaN).
  std::string csv(const RunFacts& facts) const;
  /// Write both into `dir` atomically (io/atomic_file.hpp).
  void write(const std::string& dir, const RunFacts& facts) const;

 private:
  std::map<std::string, ColumnRecord> columns_;
  std::vector<std::string> order_;  ///< columns in order of first appearance
};

/// dam_height_map.csv (one line per bin) and dam_profile.csv (one line per row of bins along the
/// river) of the deposit `map` (lagrange/dam_metrics.hpp), written atomically into `dir`.
std::string dam_height_map_csv(const lagrange::DamMap& map);
std::string dam_profile_csv(const lagrange::DamMap& map);
void write_dam_files(const std::string& dir, const lagrange::DamMap& map);

/// This process's peak resident set size [bytes] (getrusage).
double peak_rss_bytes();

}  // namespace rb::io
