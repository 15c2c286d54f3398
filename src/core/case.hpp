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
  // Checkpoints (docs/checkpoint.md): <dir>/checkpoint.h5, the one before it checkpoint.prev.h5.
  double checkpoint_wall_interval = 3600;  ///< s of wall-clock time between checkpoints; 0: off
  long checkpoint_step_interval = 0;       ///< steps between checkpoints; 0: off
  bool checkpoint_at_end = true;           ///< also one when the run stops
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
  /// Rank layout of the grid: balanced on the estimated cost of the initial water's active tiles,
  /// or equal boxes of the smallest exchanged surface (euler/decomposition.hpp).
  enum class Decomposition { Water, Box } decomposition = Decomposition::Water;
  /// Trace cutoff: an isolated cell holding less water than this fraction of its open volume is
  /// emptied, its mass and energy booked (0: never).
  double trace_cutoff = 0;
  Int3 ranks{0, 0, 0};  ///< ranks per axis (their product = the run's rank count); 0, 0, 0: chosen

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
  // Cohesive interfaces of its structural planes (DESIGN.md §2.3, docs/cohesive.md).
  bool cohesion = true;               ///< false: the blocks are separate (contact only)
  double cohesive_stiffness = 0;      ///< Pa/m, K; 0: E / 2.5 m of the body's material
  double tensile_strength = 0.8e6;    ///< Pa, tn0
  double shear_strength = 0.8e6;      ///< Pa, ts0 (of the resultant shear traction)
  double damage_displacement = 1e-6;  ///< m, δ_d: further effective separation to failure
};

/// A deformable structure held at supports (DESIGN.md §2.2: "deformable Lagrangian structures
/// other than blocks use the same elements", the elastic glass tank of the dam break): an
/// axis-aligned box meshed by cells[0] x cells[1] x cells[2] hexahedra, whose nodes on the faces
/// listed in fixed_faces are held (every component). It is a body of the block mesh (its
/// elements, coupling points and contact are those of a block) but not a block of the metrics.
struct StructureConfig {
  std::string name;
  int material = -1;          ///< index into LagrangeConfig::materials
  Vec3 min{}, max{};          ///< m, corners of the box
  Int3 cells{1, 1, 1};        ///< hexahedra per axis
  std::array<bool, 6> fixed_faces{};  ///< x_min, x_max, y_min, y_max, z_min, z_max: nodes held
};

struct LagrangeConfig {
  std::vector<SolidMaterial> materials;
  double bulk_linear = 0.06, bulk_quadratic = 1.2;  ///< artificial bulk viscosity c1, c2 (both 0: off)
  double gravity_ramp = 0;         ///< s, equilibrium stage: gravity ramped over this time (0: none)
  double equilibrium_damping = 0;  ///< 1/s, kinetic damping c during the stage
  std::vector<SourceRockConfig> source_rocks;
  std::vector<StructureConfig> structures;  ///< appended to the mesh after the source rocks
};

/// One fixed terrain surface (DESIGN.md §2.2): a built-in generator or a file. The generators'
/// parameters mirror lagrange/terrain.hpp (docs/terrain.md); only the ones of `type` are used.
struct TerrainConfig {
  enum class Type { Plane, Chute, Valley, Tank, File } type = Type::Plane;
  int line = 0;  ///< line of the entry in the case file (for errors found while building it)
  // plane
  Vec3 point{0, 0, 0}, normal{0, 0, 1};
  double half_length_u = 50, half_length_v = 50;  ///< m
  // chute
  double angle_deg = 35, slope_length = 4, runout_length = 10, width_slope = 2, width_runout_end = 6,
         ground_margin = 0;  ///< m
  bool hillside = false;     ///< chute: the slope's plane continued beside the slope
  // valley
  double source_angle_deg = 45, opposite_angle_deg = 30, bed_width = 2.68, river_length = 150,
         source_height = 150, opposite_height = 110,
         opposite_plateau_length = 0, source_plateau_length = 0;  ///< m
  Vec3 origin{0, 0, 0};      ///< m, chute and valley
  Vec3 lo{0, 0, 0}, hi{1, 1, 1};  ///< m, tank
  double max_edge = 0;       ///< m, generators
  // file
  std::string path;          ///< resolved against the case file's folder
  std::string format = "auto";  ///< auto | stl | obj | esri_ascii
  double scale = 1;
  bool flip = false;
  Vec3 translate{0, 0, 0};   ///< m, every type: added after generating / reading (and scaling)
  /// Every type: part of the Euler grid's static solid (cut cells); false: a contact surface for
  /// the blocks only (e.g. walls standing on the grid's own boundaries).
  bool water_solid = true;
};

/// Penalty contact with Coulomb friction between blocks and with the terrain (DESIGN.md §2.4).
struct ContactConfig {
  double penalty_factor = 0.2;             ///< f_p in k_p = f_p K V_e^(1/3)
  double friction_block_block = 0.2, friction_block_terrain = 0.2;
  double restitution_block_block = 1, restitution_block_terrain = 1;  ///< 1: no contact damping
  double skin = 0;                         ///< m; 0: 0.2 x the smallest block side
};

/// Water–structure coupling (DESIGN.md §2.4, coupling/fsi.hpp, docs/coupling.md).
struct CouplingConfig {
  double penalty_factor = 0.1;  ///< f in k_p = f K A_p^2 / h^3
  double damping_ratio = 0.5;   ///< ζ of the coupling springs
  double points_per_cell = 2;   ///< coupling points per Euler cell width (>= 2)
  double hardening_depth = 0.25;  ///< d_h / h of the hardening spring F = k d (1 + (d/d_h)^2); 0: linear
};

/// Impulse-wave metrics of the water (DESIGN.md §4, docs/outputs.md "Wave metrics").
struct WaveMetricsConfig {
  double arrival_threshold = 0.05;  ///< m, |eta| that marks the wave's arrival at a grid end
  /// Plan-view box [x_min, x_max] x [y_min, y_max] around the impact, excluded from
  /// eta_max_outside_splash_m (absent: nothing excluded).
  bool has_splash_zone = false;
  double splash_x_min = 0, splash_x_max = 0, splash_y_min = 0, splash_y_max = 0;  ///< m
  /// Also splash zone: the columns within this distance [m] (in whole cells, along x and y) of a
  /// column that holds block material (the coupling's moving-solid fraction > 0); absent: off.
  std::optional<double> splash_margin;
  /// Still-water level z [m] that defines the still depth d of every column; absent: d is the
  /// column's depth in the initial state.
  std::optional<double> still_level;
};

/// The landslide dam at the end of a run (DESIGN.md §4, docs/outputs.md "Landslide dam").
struct DamMetricsConfig {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  ///< m, the river region in plan view
  double bed_z = 0;   ///< m, the level heights are measured from
  double bin = 1;     ///< m, side of the square plan-view bins
  int samples = 4;    ///< sample points per element edge
};

struct MetricsConfig {
  WaveMetricsConfig wave;
  std::optional<DamMetricsConfig> dam;  ///< on when given (needs solids)
};

struct CaseConfig {
  std::string file;  ///< where it came from ("<embedded default>" for the built-in case)
  std::string name, description;
  TimeConfig time;
  Vec3 gravity{0, 0, -9.81};
  OutputConfig output;
  std::optional<EulerConfig> euler;
  std::optional<LagrangeConfig> lagrange;
  std::vector<TerrainConfig> terrain;
  std::optional<ContactConfig> contact;  ///< on if given, or if the case has a terrain (defaults)
  std::optional<CouplingConfig> coupling;  ///< on if the case has both water and solids (defaults)
  MetricsConfig metrics;
  std::string effective_yaml;  ///< the normalised case with every default filled in
};

/// Load and validate a case file. Throws rb::InputError on any problem with the file.
CaseConfig load_case(const std::string& path);
/// Same, from text (the embedded default case, tests). `file` is used in messages.
CaseConfig parse_case(const std::string& yaml_text, const std::string& file);

/// The built-in default case run by `riverblock` / `riverblock run` without a file.
const char* default_case_yaml();

}  // namespace rb
