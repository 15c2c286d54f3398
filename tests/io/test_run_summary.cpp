// The run summary (io/run_summary.hpp) of a synthetic history: maxima, their times, final values,
// a column that appears late, NaN rows, the friction sum, mean Δt; JSON with null for NaN; the CSV
// row; and the dam CSVs of a hand-made deposit.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "io/run_summary.hpp"

namespace {

rb::HistoryRow row(double t, double ek, double vbar, double eta, double fric) {
  rb::HistoryRow r;
  r.set("t_s", t);
  r.set("Ek_blocks_J", ek);
  r.set("v_bar_blocks_m_s", vbar);
  r.set("eta_max_m", eta);
  r.set("friction_contact_J", fric);
  return r;
}

double metric(const std::vector<std::pair<std::string, double>>& m, const std::string& name) {
  for (const auto& [n, v] : m)
    if (n == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return NAN;
}

}  // namespace

TEST(RunSummary, ExtremesTimesAndFinalValuesOfTheRows) {
  rb::io::SummaryTracker s;
  s.add(row(0.0, 0.0, 0.0, 0.0, 0.0));
  s.add(row(0.5, 8.0, 4.0, NAN, 1.0));
  s.add(row(1.0, 18.0, 6.0, 0.3, 2.5));
  rb::HistoryRow late = row(1.5, 2.0, 2.0, 0.1, 4.0);
  late.set("friction_cohesive_J", 0.5);  // a column that appears in the last row only
  s.add(late);
  rb::io::RunFacts f;
  f.case_name = "synthetic";
  f.steps = 300;
  f.t_s = 1.5;
  const auto m = s.metrics(f);
  EXPECT_EQ(metric(m, "blocks_Ek_max_J"), 18.0);
  EXPECT_EQ(metric(m, "blocks_Ek_max_t_s"), 1.0);
  EXPECT_EQ(metric(m, "blocks_v_bar_max_m_s"), 6.0);
  EXPECT_EQ(metric(m, "blocks_v_bar_final_m_s"), 2.0);
  EXPECT_EQ(metric(m, "eta_max_m"), 0.3);
  EXPECT_EQ(metric(m, "eta_max_t_s"), 1.0);
  EXPECT_EQ(metric(m, "friction_dissipation_J"), 4.5);
  EXPECT_DOUBLE_EQ(metric(m, "mean_dt_s"), 0.005);
  EXPECT_TRUE(std::isnan(metric(m, "water_Ek_max_J")));  // no such column
  EXPECT_TRUE(std::isnan(metric(m, "dam_height_m")));
  const std::string json = s.json(f);
  EXPECT_NE(json.find("\"blocks_Ek_max_J\": 18,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"water_Ek_max_J\": null,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"eta_max_m\": {\"max\": 0.29999999999999999, \"t_max\": 1,"), std::string::npos) << json;
  // CSV: one header and one row with as many fields.
  std::istringstream csv(s.csv(f));
  std::string head, values;
  std::getline(csv, head);
  std::getline(csv, values);
  EXPECT_EQ(std::count(head.begin(), head.end(), ','), std::count(values.begin(), values.end(), ','));
  EXPECT_EQ(head.rfind("case,t_end_s,steps", 0), 0u);
  EXPECT_EQ(values.rfind("synthetic,1.5,300,", 0), 0u);
}

TEST(RunSummary, DamFilesOfAHandMadeDeposit) {
  rb::DamMetricsConfig c;
  c.x_min = 0, c.x_max = 2, c.y_min = 0, c.y_max = 1, c.bin = 1, c.bed_z = 1;
  rb::lagrange::DamMap m = rb::lagrange::empty_dam_map(c);
  m.top_z[1] = 4.0, m.volume[1] = 1.5;  // bin (1, 0): top 3 m above the bed
  EXPECT_EQ(rb::io::dam_height_map_csv(m),
            "x_center_m,y_center_m,x_lo_m,x_hi_m,y_lo_m,y_hi_m,top_z_m,height_m,volume_m3\n"
            "0.5,0.5,0,1,0,1,,0,0\n"
            "1.5,0.5,1,2,0,1,4,3,1.5\n");
  EXPECT_EQ(rb::io::dam_profile_csv(m),
            "y_center_m,y_lo_m,y_hi_m,max_height_m,volume_m3,equivalent_thickness_m\n"
            "0.5,0,1,3,1.5,0.75\n");
}
