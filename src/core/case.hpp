// riverblock — the typed case model.
//
// load_case() reads a YAML case file, validates it against the schema (core/schema.hpp) —
// unknown, missing, mistyped or non-physical keys raise rb::InputError ("file:line: key: reason",
// exit code 2) — fills in every default, runs the cross-key checks (water outside the grid,
// unknown material, ...), and returns a CaseConfig. Nothing is allocated before the whole case
// has been validated.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace rb {

struct TimeConfig {
  double end_time = 0;    ///< s
  long max_steps = 0;     ///< 0: no step limit
  double cfl = 0.9;       ///< safety factor f on the stable-step bound
  double dt_growth = 1.1; ///< max dt(n+1)/dt(n)
  double dt_max = 1.0;    ///< s
};

struct OutputConfig {
  std::string dir;                 ///< resolved output folder
  double history_interval = 0.01;  ///< s
  double field_interval = 0.1;     ///< s; 0: first and last only
  bool float32 = true;
  bool compress = true;
  double progress_interval = 10;  ///< s of wall-clock time
};

enum class BoundaryKind { Wall, Open, Sponge };

struct WaterMaterial {
  double rho0 = 1000, c0 = 1500, s = 0, gamma0 = 0;  ///< kg/m^3, m/s, -, -
  double viscosity = 0.001;                          ///< Pa s
  double p_min = 0;                                  ///< Pa
};

struct WaterRegion {
  enum class Type { Box, Below, Sphere } type = Type::Box;
  Vec3 min{}, max{};  ///< Box: corners, m; Sphere: min is the centre, m
  double level = 0;   ///< Below: the level, m; Sphere: the radius, m
};

/// A water-depth gauge: the column of cells above (x, y) (DESIGN.md §4).
struct WaterGauge {
  std::string name;
  double x = 0, y = 0;  ///< m
};

struct EulerConfig {
  Vec3 origin{};     ///< m
  Int3 cells{};      ///< per axis
  double h = 0;      ///< m
  WaterMaterial material;
  double bulk_linear = 0.06, bulk_quadratic = 1.2;
  std::array<BoundaryKind, 6> boundaries{};  ///< x_min, x_max, y_min, y_max, z_min, z_max
  int samples = 4;
  std::vector<WaterRegion> water;
  std::vector<WaterGauge> gauges;
  bool interface_plic = true;  ///< remap interface reconstruction: PLIC (true) or THINC/SW (false)
  bool active_tiles = true;    ///< the kernels skip tiles of void at rest (bitwise the same state)

  Index cell_count() const { return cells[0] * cells[1] * cells[2]; }
  Vec3 upper() const {
    return {origin[0] + h * double(cells[0]), origin[1] + h * double(cells[1]), origin[2] + h * double(cells[2])};
  }
};

struct SolidMaterial {
  std::string name;
  double E = 0, nu = 0, rho = 0;  ///< Pa, -, kg/m^3
};

struct SourceRockConfig {
  std::string name;
  int material = -1;  ///< index into LagrangeConfig::materials
  Vec3 size{}, center{}, rotation_deg{};
  long k = 0, m = 1;
};

struct LagrangeConfig {
  std::vector<SolidMaterial> materials;
  double bulk_linear = 0.06, bulk_quadratic = 1.2;  ///< artificial bulk viscosity c1, c2 (both 0: off)
  std::vector<SourceRockConfig> source_rocks;
};

struct CaseConfig {
  std::string file;  ///< where it came from ("<embedded default>" for the built-in case)
  std::string name, description;
  TimeConfig time;
  Vec3 gravity{0, 0, -9.81};
  OutputConfig output;
  std::optional<EulerConfig> euler;
  std::optional<LagrangeConfig> lagrange;
  std::string effective_yaml;  ///< the normalised case with every default filled in
};

/// Load and validate a case file. Throws rb::InputError on any problem with the file.
CaseConfig load_case(const std::string& path);
/// Same, from text (the embedded default case, tests). `file` is used in messages.
CaseConfig parse_case(const std::string& yaml_text, const std::string& file);

/// The built-in default case run by `riverblock` / `riverblock run` without a file.
const char* default_case_yaml();

}  // namespace rb
