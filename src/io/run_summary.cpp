#include "io/run_summary.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <fmt/format.h>

#include "io/atomic_file.hpp"

namespace rb::io {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null"; }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", int(static_cast<unsigned char>(c)));
    else out += c;
  }
  return out + "\"";
}

}  // namespace

void SummaryTracker::add(const HistoryRow& row) {
  double t = kNaN;
  for (const auto& c : row.columns())
    if (c.name == "t_s") t = c.value;
  for (auto& [name, rec] : columns_) rec.last = kNaN;  // a column missing from this row
  for (const auto& c : row.columns()) {
    auto it = columns_.find(c.name);
    if (it == columns_.end()) {
      it = columns_.emplace(c.name, ColumnRecord{}).first;
      order_.push_back(c.name);
    }
    ColumnRecord& r = it->second;
    r.last = c.value;
    if (std::isnan(c.value)) continue;
    if (std::isnan(r.first)) r.first = c.value;
    if (std::isnan(r.max) || c.value > r.max) r.max = c.value, r.t_max = t;
    if (std::isnan(r.min) || c.value < r.min) r.min = c.value, r.t_min = t;
  }
}

const ColumnRecord* SummaryTracker::column(const std::string& name) const {
  const auto it = columns_.find(name);
  return it == columns_.end() ? nullptr : &it->second;
}

std::vector<std::pair<std::string, double>> SummaryTracker::metrics(const RunFacts& f) const {
  auto get = [&](const std::string& col, double ColumnRecord::*field) {
    const ColumnRecord* r = column(col);
    return r ? r->*field : kNaN;
  };
  using C = ColumnRecord;
  std::vector<std::pair<std::string, double>> m;
  m.emplace_back("t_end_s", f.t_s);
  m.emplace_back("steps", double(f.steps));
  m.emplace_back("mean_dt_s", f.steps > 0 ? f.t_s / double(f.steps) : kNaN);
  m.emplace_back("wall_time_s", f.wall_s);
  m.emplace_back("ranks", double(f.ranks));
  m.emplace_back("peak_rss_max_rank_MB", f.peak_rss_max_bytes / 1e6);
  m.emplace_back("peak_rss_all_ranks_MB", f.peak_rss_sum_bytes / 1e6);
  // Blocks.
  m.emplace_back("blocks_Ek_max_J", get("Ek_blocks_J", &C::max));
  m.emplace_back("blocks_Ek_max_t_s", get("Ek_blocks_J", &C::t_max));
  m.emplace_back("blocks_v_bar_max_m_s", get("v_bar_blocks_m_s", &C::max));
  m.emplace_back("blocks_v_bar_max_t_s", get("v_bar_blocks_m_s", &C::t_max));
  m.emplace_back("blocks_v_bar_final_m_s", get("v_bar_blocks_m_s", &C::last));
  m.emplace_back("blocks_Ek_final_J", get("Ek_blocks_J", &C::last));
  m.emplace_back("contact_area_blocks_terrain_max_m2", get("contact_area_blocks_terrain_m2", &C::max));
  m.emplace_back("contact_area_blocks_terrain_max_t_s", get("contact_area_blocks_terrain_m2", &C::t_max));
  m.emplace_back("contact_area_blocks_terrain_final_m2", get("contact_area_blocks_terrain_m2", &C::last));
  // Friction dissipation: the contact's and the failed cohesive planes' (cumulative, last row).
  {
    const double a = get("friction_contact_J", &C::last), b = get("friction_cohesive_J", &C::last);
    m.emplace_back("friction_dissipation_J",
                   std::isnan(a) && std::isnan(b) ? kNaN : (std::isnan(a) ? 0.0 : a) + (std::isnan(b) ? 0.0 : b));
  }
  m.emplace_back("interfaces_broken_final", get("interfaces_broken", &C::last));
  // Water.
  m.emplace_back("water_Ek_max_J", get("Ek_water_J", &C::max));
  m.emplace_back("water_Ek_max_t_s", get("Ek_water_J", &C::t_max));
  m.emplace_back("water_Ek_final_J", get("Ek_water_J", &C::last));
  m.emplace_back("water_u_max_bulk_m_s", get("u_max_bulk_water_m_s", &C::max));
  m.emplace_back("water_u_max_bulk_t_s", get("u_max_bulk_water_m_s", &C::t_max));
  m.emplace_back("water_p_max_bulk_Pa", get("p_max_bulk_water_Pa", &C::max));
  m.emplace_back("water_p_max_bulk_t_s", get("p_max_bulk_water_Pa", &C::t_max));
  m.emplace_back("water_mass_initial_kg", get("water_mass_kg", &C::first));
  m.emplace_back("water_mass_final_kg", get("water_mass_kg", &C::last));
  m.emplace_back("eta_max_m", get("eta_max_m", &C::max));
  m.emplace_back("eta_max_t_s", get("eta_max_m", &C::t_max));
  m.emplace_back("eta_max_outside_splash_m", get("eta_max_outside_splash_m", &C::max));
  m.emplace_back("eta_max_outside_splash_t_s", get("eta_max_outside_splash_m", &C::t_max));
  m.emplace_back("eta_min_m", get("eta_min_m", &C::min));
  m.emplace_back("eta_min_t_s", get("eta_min_m", &C::t_min));
  m.emplace_back("wave_arrival_y_min_s", get("wave_arrival_y_min_s", &C::last));
  m.emplace_back("wave_arrival_y_max_s", get("wave_arrival_y_max_s", &C::last));
  // Energy balance.
  m.emplace_back("energy_error_rel_final", get("energy_error_rel", &C::last));
  m.emplace_back("energy_error_rel_max", get("energy_error_rel", &C::max));
  m.emplace_back("energy_error_final_J", get("energy_error_J", &C::last));
  // The landslide dam.
  const bool dam = f.dam.has_value();
  m.emplace_back("dam_length_m", dam ? f.dam->length_m : kNaN);
  m.emplace_back("dam_width_m", dam ? f.dam->width_m : kNaN);
  m.emplace_back("dam_height_m", dam ? f.dam->height_m : kNaN);
  m.emplace_back("dam_volume_in_river_m3", dam ? f.dam->volume_in_river_m3 : kNaN);
  m.emplace_back("blocks_volume_m3", dam ? f.dam->volume_blocks_m3 : kNaN);
  return m;
}

std::string SummaryTracker::json(const RunFacts& f) const {
  std::string s = "{\n";
  s += "  \"case\": " + quoted(f.case_name) + ",\n";
  s += "  \"stop_reason\": " + quoted(f.stop_reason) + ",\n";
  s += "  \"metrics\": {\n";
  const auto m = metrics(f);
  for (std::size_t i = 0; i < m.size(); ++i)
    s += fmt::format("    {}: {}{}\n", quoted(m[i].first), num(m[i].second), i + 1 < m.size() ? "," : "");
  s += "  },\n  \"module_wall_s\": {";
  for (std::size_t i = 0; i < f.module_wall_s.size(); ++i)
    s += fmt::format("{}{}: {}", i ? ", " : "", quoted(f.module_wall_s[i].first), num(f.module_wall_s[i].second));
  s += "},\n  \"columns\": {\n";
  for (std::size_t i = 0; i < order_.size(); ++i) {
    const ColumnRecord& r = columns_.at(order_[i]);
    s += fmt::format("    {}: {{\"max\": {}, \"t_max\": {}, \"min\": {}, \"t_min\": {}, \"final\": {}}}{}\n",
                     quoted(order_[i]), num(r.max), num(r.t_max), num(r.min), num(r.t_min), num(r.last),
                     i + 1 < order_.size() ? "," : "");
  }
  s += "  }\n}\n";
  return s;
}

std::string SummaryTracker::csv(const RunFacts& f) const {
  const auto m = metrics(f);
  std::string head = "case", row = f.case_name;
  for (const auto& [name, v] : m) {
    head += ',';
    head += name;
    row += ',';
    if (std::isfinite(v)) row += fmt::format("{:.17g}", v);
  }
  return head + "\n" + row + "\n";
}

void SummaryTracker::write(const std::string& dir, const RunFacts& facts) const {
  write_file_atomic(dir + "/summary.json", json(facts));
  write_file_atomic(dir + "/summary.csv", csv(facts));
}

std::string dam_height_map_csv(const lagrange::DamMap& m) {
  std::string s = "x_center_m,y_center_m,x_lo_m,x_hi_m,y_lo_m,y_hi_m,top_z_m,height_m,volume_m3\n";
  for (long j = 0; j < m.ny; ++j)
    for (long i = 0; i < m.nx; ++i) {
      const double top = m.top_z[std::size_t(j * m.nx + i)];
      s += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g},{:.17g}\n",
                       0.5 * (m.x_lo(i) + m.x_hi(i)), 0.5 * (m.y_lo(j) + m.y_hi(j)), m.x_lo(i), m.x_hi(i), m.y_lo(j),
                       m.y_hi(j), std::isfinite(top) ? fmt::format("{:.17g}", top) : std::string(), m.height(i, j),
                       m.volume[std::size_t(j * m.nx + i)]);
    }
  return s;
}

std::string dam_profile_csv(const lagrange::DamMap& m) {
  std::string s = "y_center_m,y_lo_m,y_hi_m,max_height_m,volume_m3,equivalent_thickness_m\n";
  const double width = m.cfg.x_max - m.cfg.x_min;
  for (long j = 0; j < m.ny; ++j) {
    double hmax = 0, vol = 0;
    for (long i = 0; i < m.nx; ++i) hmax = std::max(hmax, m.height(i, j)), vol += m.volume[std::size_t(j * m.nx + i)];
    const double area = width * (m.y_hi(j) - m.y_lo(j));
    s += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", 0.5 * (m.y_lo(j) + m.y_hi(j)), m.y_lo(j),
                     m.y_hi(j), hmax, vol, vol / area);
  }
  return s;
}

void write_dam_files(const std::string& dir, const lagrange::DamMap& map) {
  write_file_atomic(dir + "/dam_height_map.csv", dam_height_map_csv(map));
  write_file_atomic(dir + "/dam_profile.csv", dam_profile_csv(map));
}

double peak_rss_bytes() {
  struct rusage u {};
  if (getrusage(RUSAGE_SELF, &u) != 0) return kNaN;
  return double(u.ru_maxrss) * 1024.0;  // Linux: kilobytes
}

}  // namespace rb::io
