// Case-file loading: defaults filled from the schema, the broken-file corpus (each file states the
// key, line and reason it must be rejected with), and the shipped cases.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/case.hpp"
#include "core/error.hpp"
#include "core/schema.hpp"

namespace fs = std::filesystem;

namespace {

const char* kMinimal = R"(
case: {name: t}
time: {end_time: 2}
euler: {origin: [0, 0, 0], cells: [10, 2, 5], h: 0.1}
)";

}  // namespace

TEST(Case, DefaultsAreFilledFromTheSchema) {
  const rb::CaseConfig c = rb::parse_case(kMinimal, "min.yaml");
  EXPECT_EQ(c.name, "t");
  EXPECT_DOUBLE_EQ(c.time.end_time, 2.0);
  // DESIGN.md §2.5 (f = 0.9), §2.1 (water parameters, bulk viscosity 0.06 / 1.2), z up, g = 9.81.
  EXPECT_DOUBLE_EQ(c.time.cfl, 0.9);
  EXPECT_DOUBLE_EQ(c.gravity[2], -9.81);
  ASSERT_TRUE(c.euler);
  EXPECT_DOUBLE_EQ(c.euler->material.rho0, 1000);
  EXPECT_DOUBLE_EQ(c.euler->material.c0, 1500);
  EXPECT_DOUBLE_EQ(c.euler->material.s, 0);
  EXPECT_DOUBLE_EQ(c.euler->material.gamma0, 0);
  EXPECT_DOUBLE_EQ(c.euler->material.viscosity, 0.001);
  EXPECT_DOUBLE_EQ(c.euler->material.p_min, 0);
  EXPECT_DOUBLE_EQ(c.euler->bulk_linear, 0.06);
  EXPECT_DOUBLE_EQ(c.euler->bulk_quadratic, 1.2);
  for (auto b : c.euler->boundaries) EXPECT_EQ(b, rb::BoundaryKind::Wall);
  EXPECT_EQ(c.output.dir, "results/t");
  EXPECT_FALSE(c.lagrange);
  // The effective configuration echoes every filled-in default, and loads again to the same case.
  const rb::CaseConfig again = rb::parse_case(c.effective_yaml, "echo.yaml");
  EXPECT_EQ(again.effective_yaml, c.effective_yaml);
  EXPECT_NE(c.effective_yaml.find("bulk_viscosity"), std::string::npos);
}

TEST(Case, MetricsKeysAndTheirDefaults) {
  // Without a metrics section: the wave metrics' defaults (DESIGN.md §4, docs/outputs.md), no dam.
  const rb::CaseConfig c = rb::parse_case(kMinimal, "min.yaml");
  EXPECT_DOUBLE_EQ(c.metrics.wave.arrival_threshold, 0.05);
  EXPECT_FALSE(c.metrics.wave.still_level);
  EXPECT_FALSE(c.metrics.wave.has_splash_zone);
  EXPECT_FALSE(c.metrics.dam);
  const std::string with = std::string(kMinimal) + R"(
lagrange:
  materials: [{name: rock, E: 1.0e10, nu: 0.25, rho: 2500}]
metrics:
  wave: {arrival_threshold: 0.1, still_level: 0.3, splash_zone: {x_min: 0.1, x_max: 0.2, y_min: 0, y_max: 0.1}}
  dam: {x_min: -1, x_max: 1, y_min: 0, y_max: 5}
)";
  const rb::CaseConfig m = rb::parse_case(with, "metrics.yaml");
  EXPECT_DOUBLE_EQ(m.metrics.wave.arrival_threshold, 0.1);
  ASSERT_TRUE(m.metrics.wave.still_level);
  EXPECT_DOUBLE_EQ(*m.metrics.wave.still_level, 0.3);
  EXPECT_TRUE(m.metrics.wave.has_splash_zone);
  EXPECT_DOUBLE_EQ(m.metrics.wave.splash_x_max, 0.2);
  ASSERT_TRUE(m.metrics.dam);
  EXPECT_DOUBLE_EQ(m.metrics.dam->x_min, -1);
  EXPECT_DOUBLE_EQ(m.metrics.dam->bin, 1.0);
  EXPECT_DOUBLE_EQ(m.metrics.dam->bed_z, 0.0);
  EXPECT_EQ(m.metrics.dam->samples, 4);
  // The echo loads again to the same case.
  EXPECT_EQ(rb::parse_case(m.effective_yaml, "echo.yaml").effective_yaml, m.effective_yaml);
}

TEST(Case, EveryDefaultInTheSchemaIsValidAgainstItsOwnRange) {
  // Walk the schema: each defaulted scalar's default must itself pass validation, i.e. a case
  // that spells out every default explicitly is accepted and yields the same configuration.
  const rb::CaseConfig implicit = rb::parse_case(kMinimal, "a.yaml");
  const rb::CaseConfig explicit_ = rb::parse_case(implicit.effective_yaml, "b.yaml");
  EXPECT_DOUBLE_EQ(explicit_.output.history_interval, implicit.output.history_interval);
  EXPECT_EQ(explicit_.output.float32, implicit.output.float32);
}

TEST(Case, SchemaMarkdownListsEveryKey) {
  const std::string md = rb::schema_markdown(rb::case_schema());
  for (const char* key : {"end_time", "cfl", "dt_growth", "rho0", "c0", "gamma0", "p_min", "viscosity", "x_min",
                          "samples", "history_interval", "field_precision", "source_rock", "nu"})
    EXPECT_NE(md.find(std::string("`") + key + "`"), std::string::npos) << key;
}

TEST(Case, BrokenCorpusGivesTheExpectedOneLineError) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(RB_TEST_DATA_DIR) / "bad_cases")) {
    const std::string path = entry.path().string();
    std::ifstream in(path);
    std::string line, key, reason;
    int expect_line = 0;
    while (std::getline(in, line) && line.rfind("# expect", 0) == 0) {
      std::smatch m;
      if (std::regex_match(line, m, std::regex("# expect-key: *(.*)"))) key = m[1];
      if (std::regex_match(line, m, std::regex("# expect-line: *(.*)"))) expect_line = std::stoi(m[1]);
      if (std::regex_match(line, m, std::regex("# expect: *(.*)"))) reason = m[1];
    }
    ASSERT_FALSE(reason.empty()) << path << " has no '# expect:' line";
    try {
      rb::load_case(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const rb::InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.key(), key) << msg;
      if (expect_line > 0) {
        EXPECT_EQ(e.line(), expect_line) << msg;
      }
      EXPECT_NE(msg.find(reason), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    }
    ++n;
  }
  EXPECT_GE(n, 20);
}

TEST(Case, MissingFileIsAnInputError) {
  try {
    rb::load_case("/nonexistent/case.yaml");
    FAIL();
  } catch (const rb::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Case, ShippedCasesAndTheDefaultLoad) {
  EXPECT_NO_THROW(rb::parse_case(rb::default_case_yaml(), "<default>"));
  int n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(RB_SOURCE_DIR) / "cases")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(rb::load_case(entry.path().string())) << entry.path();
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(Case, SourceRockReferencesItsMaterial) {
  const rb::CaseConfig c = rb::parse_case(R"(
case: {name: rock}
time: {end_time: 1}
lagrange:
  materials:
    - {name: a, E: 1.0e9, nu: 0.2, rho: 2000}
    - {name: b, E: 1.0e10, nu: 0.25, rho: 2500}
  source_rock:
    - {material: b, size: [25, 25, 25], center: [0, 0, 12.5], k: 4}
)",
                                          "rock.yaml");
  ASSERT_TRUE(c.lagrange);
  ASSERT_EQ(c.lagrange->source_rocks.size(), 1u);
  EXPECT_EQ(c.lagrange->source_rocks[0].material, 1);
  EXPECT_EQ(c.lagrange->source_rocks[0].k, 4);
  EXPECT_EQ(c.lagrange->source_rocks[0].m, 1);  // default
}
