#include "core/schema.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fmt/format.h>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace rb {

// ---------------------------------------------------------------------------------------------
// Builders: short constructors so the table below reads like the reference it generates.
namespace {

Spec scalar(Kind kind, std::string key, std::string def, std::string unit, std::string doc) {
  Spec s;
  s.key = std::move(key);
  s.kind = kind;
  s.presence = def.empty() ? Presence::Required : Presence::Defaulted;
  s.default_yaml = def == "<required>" ? std::string() : std::move(def);
  if (s.default_yaml.empty()) s.presence = Presence::Required;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}
// def "" or "<required>" → required key.
Spec real(std::string key, std::string def, std::string unit, std::string doc) {
  return scalar(Kind::Real, std::move(key), std::move(def), std::move(unit), std::move(doc));
}
Spec integer(std::string key, std::string def, std::string doc) {
  return scalar(Kind::Int, std::move(key), std::move(def), "-", std::move(doc));
}
Spec boolean(std::string key, std::string def, std::string doc) {
  return scalar(Kind::Bool, std::move(key), std::move(def), "-", std::move(doc));
}
Spec string(std::string key, std::string def, std::string doc) {
  Spec s = scalar(Kind::String, std::move(key), def, "-", std::move(doc));
  if (def == "\"\"") s.presence = Presence::Defaulted;
  return s;
}
Spec choice(std::string key, std::string def, std::vector<std::string> choices, std::string doc) {
  Spec s = scalar(Kind::Choice, std::move(key), std::move(def), "-", std::move(doc));
  s.choices = std::move(choices);
  return s;
}
Spec vec3(std::string key, std::string def, std::string unit, std::string doc) {
  return scalar(Kind::RealVec, std::move(key), std::move(def), std::move(unit), std::move(doc));
}
Spec int3(std::string key, std::string def, std::string doc) {
  return scalar(Kind::IntVec, std::move(key), std::move(def), "-", std::move(doc));
}
Spec map(std::string key, Presence p, std::string doc, std::vector<Spec> fields) {
  Spec s;
  s.key = std::move(key);
  s.kind = Kind::Map;
  s.presence = p;
  s.doc = std::move(doc);
  s.fields = std::move(fields);
  return s;
}
Spec list(std::string key, Presence p, std::string doc, std::vector<Spec> fields) {
  Spec s = map(std::move(key), p, std::move(doc), std::move(fields));
  s.kind = Kind::List;
  return s;
}
Spec gt(Spec s, double v) { s.min = v; s.min_exclusive = true; return s; }
Spec ge(Spec s, double v) { s.min = v; s.min_exclusive = false; return s; }
Spec lt(Spec s, double v) { s.max = v; s.max_exclusive = true; return s; }
Spec le(Spec s, double v) { s.max = v; s.max_exclusive = false; return s; }

Spec make_schema() {
  std::vector<Spec> root;

  root.push_back(map("case", Presence::Required, "Identification of the run.",
                     {string("name", "", "run name: [A-Za-z0-9_-]+, used in output file names"),
                      string("description", "\"\"", "free text, echoed into the log and every HDF5 file")}));

  root.push_back(map(
      "time", Presence::Required, "Explicit time integration (DESIGN.md §2.5).",
      {gt(real("end_time", "", "s", "physical time at which the run stops"), 0.0),
       ge(integer("max_steps", "0", "stop after this many steps as well (0: no step limit)"), 0),
       le(gt(real("cfl", "0.9", "-", "safety factor f applied to the stable-step bound, 0 < f <= 1"), 0.0), 1.0),
       le(ge(real("dt_growth", "1.1", "-", "largest ratio dt(n+1)/dt(n) from one step to the next"), 1.0), 10.0),
       gt(real("dt_max", "1", "s", "upper bound on the time step"), 0.0)}));

  root.push_back(vec3("gravity", "[0, 0, -9.81]", "m/s^2", "gravitational acceleration (z up)"));

  root.push_back(map(
      "output", Presence::Defaulted, "What a run writes (DESIGN.md §4) and where.",
      {string("dir", "\"\"", "output folder; empty: results/<case.name>; `--out` overrides it"),
       ge(real("history_interval", "0.01", "s", "time-history row interval (0: every step)"), 0.0),
       ge(real("field_interval", "0.1", "s", "VTK/HDF5 field frame interval (0: first and last frame only)"), 0.0),
       choice("field_precision", "float32", {"float32", "float64"}, "floating-point type of VTK field arrays"),
       boolean("compress", "true", "zlib-compress VTK appended data"),
       gt(real("progress_interval", "10", "s (wall clock)", "interval of the plain progress lines in the log file"),
          0.0),
       ge(real("checkpoint_wall_interval", "3600", "s (wall clock)",
               "write checkpoint.h5 (restart file, docs/checkpoint.md) this often (0: off)"),
          0.0),
       ge(integer("checkpoint_step_interval", "0", "write checkpoint.h5 every this many steps (0: off)"), 0),
       boolean("checkpoint_at_end", "true",
               "write checkpoint.h5 when the run ends (end time, step limit); SIGTERM/SIGINT always write one")}));

  std::vector<Spec> material = {
      gt(real("rho0", "1000", "kg/m^3", "reference density rho0"), 0.0),
      gt(real("c0", "1500", "m/s", "bulk sound speed c0 (Us = c0 + s Up); a reduced c0 is a weakly compressible run"),
         0.0),
      ge(real("s", "0", "-", "Hugoniot slope s"), 0.0),
      ge(real("gamma0", "0", "-", "Grueneisen coefficient Gamma0"), 0.0),
      ge(real("viscosity", "0.001", "Pa s", "dynamic viscosity (Newtonian deviatoric stress)"), 0.0),
      le(real("p_min", "0", "Pa", "tension cut-off: p >= p_min (0: water cavitates rather than pulls)"), 0.0)};

  std::string bc_doc = "boundary condition of this face: wall (no normal flow), open (outflow), sponge "
                       "(non-reflecting layer toward a hydrostatic far field)";
  std::vector<Spec> faces;
  for (const char* f : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"})
    faces.push_back(choice(f, "wall", {"wall", "open", "sponge"}, bc_doc));

  Spec water = list("water", Presence::Optional,
                    "Regions initially filled with water (union of the listed primitives); the water starts "
                    "hydrostatic with respect to the highest free surface of each region.",
                    {});
  water.variants = {{"box", {vec3("min", "", "m", "lower corner"), vec3("max", "", "m", "upper corner")}},
                    {"below", {real("level", "", "m", "still-water level: the whole grid below z = level")}},
                    {"sphere", {vec3("center", "", "m", "centre"), gt(real("radius", "", "m", "radius"), 0.0)}}};
  water.variant_doc = "box: axis-aligned box [min, max]\nbelow: half-space z < level\nsphere: ball of the given centre and radius";

  Spec euler_ranks = ge(int3("ranks", "", "ranks along x, y, z (px py pz; their product must be the run's rank "
                                           "count); absent: chosen by euler.decomposition"),
                        1);
  euler_ranks.presence = Presence::Optional;
  root.push_back(map(
      "euler", Presence::Optional, "Eulerian water on a fixed Cartesian grid (DESIGN.md §2.1). Absent: no water.",
      {vec3("origin", "", "m", "lower corner of the grid"),
       ge(int3("cells", "", "number of cells along x, y, z (each >= 1)"), 1),
       gt(real("h", "", "m", "cell side (cubic cells)"), 0.0),
       map("material", Presence::Defaulted, "Water: Mie-Grueneisen Us-Up equation of state and viscosity.",
           material),
       map("bulk_viscosity", Presence::Defaulted, "Artificial bulk viscosity for shocks.",
           {ge(real("linear", "0.06", "-", "linear coefficient"), 0.0),
            ge(real("quadratic", "1.2", "-", "quadratic coefficient"), 0.0)}),
       map("boundaries", Presence::Defaulted, "Boundary condition per face of the grid box.", faces),
       le(ge(integer("samples", "4", "sub-cell samples per axis for the initial volume fraction"), 1), 16),
       choice("interface", "plic", {"plic", "thinc"},
              "interface reconstruction of the remap: plic (one plane per mixed cell, centred-columns normal) or "
              "thinc (THINC/SW tanh profile per sweep; more diffusive, for comparison)"),
       boolean("active_tiles", "true",
               "work only on tiles of 16 x 4 x 4 cells that hold water or touch such a tile (the rest is void at "
               "rest: the same result, bitwise, at a cost proportional to the wet part of the grid); false: every "
               "cell every step"),
       choice("decomposition", "water", {"water", "box"},
              "rank layout of the grid on several ranks (DESIGN.md §5): water balances the estimated cost of the "
              "tiles the initial water makes active (split points per axis and the factorisation px x py x pz "
              "chosen for the least loaded busiest rank); box: equal boxes of the smallest exchanged surface. "
              "The results do not depend on it beyond round-off"),
       euler_ranks,
       lt(ge(real("trace_cutoff", "0", "-",
                   "trace removal: a cell whose water fills less than this fraction of its open volume, and whose 26 "
                   "neighbours' water does too (isolated mist, not the edge of a body of water), is emptied after "
                   "each step; the mass goes to the history column water_trace_removed_kg, its energy to the "
                   "ledger term Etrace_water (docs/euler.md \"Traces\"). 0: never (mass conserved to round-off)"),
              0.0),
          1e-3),
       water,
       list("gauges", Presence::Optional,
            "Water-depth gauges: history column depth_<name>_m = h x (sum of alpha) over the column of cells "
            "above (x, y).",
            {string("name", "", "gauge name: [A-Za-z0-9_-]+, used in the history column name"),
             real("x", "", "m", "x of the gauge (inside the grid)"), real("y", "", "m", "y of the gauge (inside the grid)")})}));

  Spec rock_material = list(
      "materials", Presence::Required, "Solid materials (linear isotropic elasticity, DESIGN.md §2.2).",
      {string("name", "", "material name, referenced by bodies"), gt(real("E", "", "Pa", "Young's modulus"), 0.0),
       lt(gt(real("nu", "", "-", "Poisson's ratio, -1 < nu < 0.5"), -1.0), 0.5),
       gt(real("rho", "", "kg/m^3", "density"), 0.0)});
  Spec source = list(
      "source_rock", Presence::Optional,
      "Source-rock bodies: a box cut by k planes per axis into (k+1)^3 blocks, each meshed m x m x m "
      "hexahedra (DESIGN.md §2.3).",
      {string("name", "\"source\"", "body name"), string("material", "", "name of a lagrange.materials entry"),
       gt(vec3("size", "", "m", "edge lengths of the box along its own axes"), 0.0),
       vec3("center", "", "m", "position of the box centre"),
       vec3("rotation", "[0, 0, 0]", "deg",
            "rotation of the box about the global x, then y, then z axis (through its centre)"),
       ge(integer("k", "0", "structural planes per axis (fully persistent, equally spaced)"), 0),
       ge(integer("m", "1", "hexahedra per block edge"), 1),
       boolean("cohesion", "true",
               "join the blocks across the planes by cohesive damage interfaces (docs/cohesive.md); false: separate "
               "blocks that only touch (contact)"),
       ge(real("cohesive_stiffness", "0", "Pa/m",
               "K of the planes, normal and shear (t = K delta before damage; it enters the stable step); 0: E / 2.5 m "
               "of the body's material"),
          0.0),
       gt(real("tensile_strength", "8e5", "Pa", "tn0: damage starts when the normal traction reaches it"), 0.0),
       gt(real("shear_strength", "8e5", "Pa",
               "ts0: damage starts when the resultant shear traction sqrt(ts^2 + tt^2) reaches it"),
          0.0),
       gt(real("damage_displacement", "1e-6", "m",
               "delta_d: further effective separation from damage initiation to complete failure (linear softening)"),
          0.0)});
  Spec solid_bulk = map("bulk_viscosity", Presence::Defaulted,
                        "Artificial bulk viscosity of the solid elements (both 0: off).",
                        {le(ge(real("linear", "0.06", "-", "linear coefficient c1"), 0.0), 1.0),
                         le(ge(real("quadratic", "1.2", "-", "quadratic coefficient c2"), 0.0), 10.0)});
  Spec equilibrium = map(
      "equilibrium", Presence::Defaulted,
      "Initial equilibrium stage before the release (DESIGN.md §2.3, docs/cohesive.md): suddenly applied gravity "
      "overshoots the static stresses by up to 2x and breaks bonds for a numerical reason.",
      {ge(real("gravity_ramp", "0", "s",
               "gravity ramped as g (1 - cos(pi t / T)) / 2 over this time T, then full (0: full gravity at t = 0)"),
          0.0),
       ge(real("damping", "0", "1/s",
               "kinetic (mass-proportional) damping c during the ramp, force -c m v on every node (needs "
               "gravity_ramp > 0); about 2 x the lowest frequency of the source [rad/s] damps it critically"),
          0.0)});
  std::vector<Spec> support_faces;
  for (const char* f : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"})
    support_faces.push_back(boolean(f, "false", "hold every node on this face of the box (all components)"));
  Spec structure = list(
      "structures", Presence::Optional,
      "Deformable structures held at supports (DESIGN.md §2.2, the elastic glass tank of the dam break; "
      "docs/lagrange.md \"Structures\"): an axis-aligned box of hexahedra with the same elements as the blocks; "
      "water loads it through the coupling, blocks through contact; the history has its support reaction and "
      "largest displacement. Not a block of the block metrics.",
      {string("name", "", "structure name: [A-Za-z0-9_-]+, used in the history column names"),
       string("material", "", "name of a lagrange.materials entry"), vec3("min", "", "m", "lower corner of the box"),
       vec3("max", "", "m", "upper corner of the box (each component > min's)"),
       ge(int3("cells", "[1, 1, 1]", "hexahedra along x, y, z (each >= 1)"), 1),
       map("fixed_faces", Presence::Defaulted,
           "Supports: the faces of the box whose nodes are held fixed (none: a free body).", support_faces)});
  root.push_back(map("lagrange", Presence::Optional,
                     "Lagrangian solid bodies (DESIGN.md §2.2). Absent: no solids.",
                     {rock_material, solid_bulk, equilibrium, source, structure}));

  // Fixed terrain (DESIGN.md §2.2, docs/terrain.md): a list of generated or read surfaces.
  auto translate = [] {
    return vec3("translate", "[0, 0, 0]", "m", "added to every point after generating (or reading and scaling)");
  };
  auto water_solid = [] {
    return boolean("water_solid", "true",
                   "part of the Euler grid's static solid (cut cells); false: a contact surface for the blocks only, "
                   "e.g. end walls on the grid's own boundaries (the cut cells find the side of the nearest surface, "
                   "so a wall reaching into the terrain would open cells inside it)");
  };
  auto max_edge = [] {
    return ge(real("max_edge", "0", "m", "longest triangle edge (0: the coarsest mesh, one quad per planar part)"), 0.0);
  };
  auto angle = [](std::string key, std::string def, std::string doc) {
    return lt(gt(real(std::move(key), std::move(def), "deg", std::move(doc)), 0.0), 90.0);
  };
  Spec terrain = list("terrain", Presence::Optional,
                      "Fixed terrain surfaces (triangulated, normals to the free side): built-in generators or "
                      "files (docs/terrain.md). With solids, their contact is on (see `contact`).",
                      {});
  terrain.variants = {
      {"plane",
       {vec3("point", "[0, 0, 0]", "m", "centre of the rectangle"),
        vec3("normal", "[0, 0, 1]", "-", "normal towards the free side (need not be unit, must not be zero)"),
        gt(real("half_length_u", "50", "m", "half extent along u (the global x axis projected on the plane)"), 0.0),
        gt(real("half_length_v", "50", "m", "half extent along v = n x u"), 0.0), max_edge(), translate(), water_solid()}},
      {"chute",
       {angle("angle_deg", "35", "slope angle to the horizontal"),
        gt(real("slope_length", "4", "m", "slope length L along the slope"), 0.0),
        ge(real("runout_length", "10", "m", "horizontal run-out length (0: none)"), 0.0),
        gt(real("width_slope", "2", "m", "width of the slope and of the run-out at the break"), 0.0),
        gt(real("width_runout_end", "6", "m", "width at the end of the run-out"), 0.0),
        ge(real("ground_margin", "0", "m", "horizontal ground at the run-out's level beyond its two sides and its end (0: none, cubes that leave the run-out fall out of the model; needs runout_length > 0)"), 0.0),
        boolean("hillside", "false", "the slope's plane continued beside the slope's two sides out to the ground's half width max(width_slope, width_runout_end)/2 + ground_margin (the hill the slope lies on: cubes that leave the slope sideways stay in the model; needs ground_margin > 0)"),
        vec3("origin", "[0, 0, 0]", "m", "centre of the slope break"), max_edge(), translate(), water_solid()}},
      {"valley",
       {angle("source_angle_deg", "45", "source slope angle"), angle("opposite_angle_deg", "30", "opposite slope angle"),
        ge(real("bed_width", "2.68", "m", "flat bed width (0: a V valley)"), 0.0),
        gt(real("river_length", "150", "m", "length along the river (+y)"), 0.0),
        gt(real("source_height", "150", "m", "top of the source slope above the bed"), 0.0),
        gt(real("opposite_height", "110", "m", "top of the opposite slope above the bed"), 0.0),
        ge(real("opposite_plateau_length", "0", "m", "horizontal plateau at opposite_height beyond the opposite crest (+x; 0: none, blocks that overtop the crest leave the model)"), 0.0),
        ge(real("source_plateau_length", "0", "m", "horizontal plateau at source_height beyond the source crest (-x; 0: none)"), 0.0),
        vec3("origin", "[0, 0, 0]", "m", "foot of the source slope at the upstream end"), max_edge(), translate(), water_solid()}},
      {"tank",
       {vec3("lo", "[0, 0, 0]", "m", "lower corner of the box (the floor)"),
        vec3("hi", "[1, 1, 1]", "m", "upper corner (the walls' top)"), max_edge(), translate(), water_solid()}},
      {"file",
       {string("path", "", "STL (ASCII or binary), OBJ or ESRI ASCII grid; relative to the case file's folder"),
        choice("format", "auto", {"auto", "stl", "obj", "esri_ascii"}, "file format (auto: from the extension)"),
        gt(real("scale", "1", "-", "file units to m (e.g. 0.001 for mm), applied before translate"), 0.0),
        boolean("flip", "false", "reverse every triangle (the file's normals point into the ground)"), translate(), water_solid()}}};
  terrain.variant_doc =
      "plane: a rectangle about a point\nchute: the laboratory rockfall slope and run-out (DESIGN.md §3.4)\n"
      "valley: the river valley of DESIGN.md §3.2\ntank: the inside of an open-top box\n"
      "file: a surface read from a file";
  root.push_back(terrain);

  root.push_back(map(
      "contact", Presence::Optional,
      "Penalty contact with Coulomb friction, block-block and block-terrain (DESIGN.md §2.4, docs/contact.md). "
      "On when given or when the case has a terrain; absent without terrain: blocks pass through each other.",
      {le(gt(real("penalty_factor", "0.2", "-",
                   "f_p in the normal penalty stiffness k_p = f_p K V_e^(1/3) (K bulk modulus, V_e element volume); "
                   "at 0.2 and above undamped resting contacts can chatter unstably: give piles some damping (docs/contact.md)"),
              0.0),
           10.0),
       ge(real("friction_block_block", "0.2", "-", "Coulomb friction coefficient between blocks"), 0.0),
       ge(real("friction_block_terrain", "0.2", "-", "Coulomb friction coefficient between blocks and terrain"), 0.0),
       le(gt(real("restitution_block_block", "1", "-",
                  "coefficient of restitution of the normal contact damping between blocks (1: no damping)"),
             0.0),
          1.0),
       le(gt(real("restitution_block_terrain", "1", "-",
                  "coefficient of restitution of the normal contact damping on the terrain (1: no damping)"),
             0.0),
          1.0),
       ge(real("skin", "0", "m", "Verlet skin of the contact search (0: 0.2 x the smallest block side)"), 0.0)}));

  root.push_back(map(
      "coupling", Presence::Optional,
      "Water-structure penalty coupling between the Euler water and the blocks (DESIGN.md §2.4, docs/coupling.md). "
      "On whenever the case has both an euler and a lagrange section (these defaults if not given).",
      {le(gt(real("penalty_factor", "0.1", "-",
                  "f in the coupling stiffness k_p = f K A_p^2 / h^3 per point (K = rho0 c0^2, A_p the point's area, "
                  "h the Euler cell)"),
             0.0),
          10.0),
       le(ge(real("damping_ratio", "0.5", "-",
                  "zeta: damping of each coupling spring as a fraction of critical, with rho0 A_p h of water"),
             0.0),
          1.0),
       le(ge(real("points_per_cell", "2", "-", "coupling points per Euler cell width on every block face (>= 2)"), 2.0),
          16.0),
       le(ge(real("hardening_depth", "0.25", "-",
                  "d_h / h: each coupling spring hardens with its penetration d, F = k_p d (1 + (d/d_h)^2), so "
                  "that water driven at a block by a squeeze flow is held within a cell (LS-DYNA's "
                  "penetration-dependent coupling pressure); 0: linear F = k_p d"),
             0.0),
          10.0)}));

  // Run metrics (DESIGN.md §4, docs/outputs.md "Wave metrics" and "Landslide dam").
  Spec still_level = real("still_level", "", "m",
                          "z of the still water surface that defines each column's still depth d (d = the depth "
                          "a still pool up to this level would have in the column); absent: d = the column's depth "
                          "h x (sum of alpha) in the initial state");
  still_level.presence = Presence::Optional;
  Spec splash = map("splash_zone", Presence::Optional,
                    "Plan-view box around the impact excluded from eta_max_outside_splash_m (the water columns "
                    "whose centre lies inside it). Absent: nothing excluded.",
                    {real("x_min", "", "m", "lower x of the box"), real("x_max", "", "m", "upper x of the box"),
                     real("y_min", "", "m", "lower y of the box"), real("y_max", "", "m", "upper y of the box")});
  Spec splash_margin = ge(real("splash_margin", "", "m",
                                "the columns within this distance (in whole cells, ceil(margin / h), along x and y) of a "
                                "column holding block material (the water-block coupling's moving-solid fraction > 0 in "
                                "any of its cells) count as splash zone too, at every history row; absent: off"),
                           0.0);
  splash_margin.presence = Presence::Optional;
  Spec dam = map("dam", Presence::Optional,
                 "The landslide dam at the end of the run: plan-view height map, longitudinal profile and volume "
                 "of the blocks in the river region (files dam_height_map.csv, dam_profile.csv). Absent: off.",
                 {real("x_min", "", "m", "river region: lower x (the water-line bank on that side)"),
                  real("x_max", "", "m", "river region: upper x (the other water-line bank)"),
                  real("y_min", "", "m", "river region: upstream end (y)"),
                  real("y_max", "", "m", "river region: downstream end (y)"),
                  real("bed_z", "0", "m", "level the deposit heights are measured from (the river bed)"),
                  gt(real("bin", "1", "m", "side of the square plan-view bins of the height map and profile"), 0.0),
                  le(ge(integer("samples", "4", "sample points per element edge for the deposit's volume and top"), 1),
                     16)});
  root.push_back(map(
      "metrics", Presence::Defaulted, "Run metrics of the river case (DESIGN.md §4, docs/outputs.md).",
      {map("wave", Presence::Defaulted,
           "Impulse-wave height eta = h x (sum of alpha) - d per water column (history columns eta_*, "
           "wave_arrival_*).",
           {gt(real("arrival_threshold", "0.05", "m",
                    "abs(eta) in a column next to the y_min or y_max end of the grid that marks the wave's arrival there"),
               0.0),
            still_level, splash, splash_margin}),
       dam}));

  Spec s = map("", Presence::Required, "A riverblock case file.", std::move(root));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Validation.

std::string join_path(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Real: return "a real number";
    case Kind::Int: return "an integer";
    case Kind::Bool: return "true or false";
    case Kind::String: return "a string";
    case Kind::Choice: return "one of the listed words";
    case Kind::RealVec: return "a list of 3 real numbers [x, y, z]";
    case Kind::IntVec: return "a list of 3 integers [nx, ny, nz]";
    case Kind::Map: return "a map of keys";
    case Kind::List: return "a list";
  }
  return "?";
}

std::string range_text(const Spec& s) {
  std::string r;
  if (std::isfinite(s.min)) r += fmt::format("{} {}", s.min_exclusive ? ">" : ">=", s.min);
  if (std::isfinite(s.max)) r += fmt::format("{}{} {}", r.empty() ? "" : " and ", s.max_exclusive ? "<" : "<=", s.max);
  return r;
}

struct Validator {
  const std::string& file;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& path, const std::string& reason) const {
    throw InputError(file, yaml_line(n), path, reason);
  }

  void check_range(const Spec& s, double v, const YAML::Node& n, const std::string& path) const {
    bool ok = true;
    if (std::isfinite(s.min)) ok = ok && (s.min_exclusive ? v > s.min : v >= s.min);
    if (std::isfinite(s.max)) ok = ok && (s.max_exclusive ? v < s.max : v <= s.max);
    if (!ok) fail(n, path, fmt::format("must be {} (got {})", range_text(s), v));
  }

  double real_value(const Spec& s, const YAML::Node& n, const std::string& path) const {
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v))
      fail(n, path, std::string("expected ") + kind_name(Kind::Real) + describe(n));
    if (!std::isfinite(v)) fail(n, path, "must be finite (got " + n.Scalar() + ")");
    check_range(s, v, n, path);
    return v;
  }

  long int_value(const Spec& s, const YAML::Node& n, const std::string& path) const {
    long v = 0;
    if (!n.IsScalar() || !YAML::convert<long>::decode(n, v))
      fail(n, path, std::string("expected ") + kind_name(Kind::Int) + describe(n));
    check_range(s, static_cast<double>(v), n, path);
    return v;
  }

  static std::string describe(const YAML::Node& n) {
    if (n.IsScalar()) return " (got '" + n.Scalar() + "')";
    if (n.IsSequence()) return " (got a list)";
    if (n.IsMap()) return " (got a map)";
    return " (got nothing)";
  }

  void value(const Spec& s, YAML::Node n, const std::string& path) const {
    switch (s.kind) {
      case Kind::Real: real_value(s, n, path); break;
      case Kind::Int: int_value(s, n, path); break;
      case Kind::Bool: {
        bool b = false;
        if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b)) fail(n, path, "expected true or false" + describe(n));
        break;
      }
      case Kind::String:
        if (!n.IsScalar()) fail(n, path, "expected a string" + describe(n));
        break;
      case Kind::Choice: {
        if (!n.IsScalar()) fail(n, path, "expected one of " + fmt::format("{}", fmt::join(s.choices, ", ")) + describe(n));
        bool found = false;
        for (const auto& c : s.choices) found = found || c == n.Scalar();
        if (!found)
          fail(n, path, fmt::format("'{}' is not one of: {}", n.Scalar(), fmt::join(s.choices, ", ")));
        break;
      }
      case Kind::RealVec:
      case Kind::IntVec: {
        if (!n.IsSequence() || n.size() != 3) fail(n, path, std::string("expected ") + kind_name(s.kind) + describe(n));
        for (std::size_t i = 0; i < 3; ++i) {
          std::string p = path + "[" + std::to_string(i) + "]";
          if (s.kind == Kind::RealVec) real_value(s, n[i], p);
          else int_value(s, n[i], p);
        }
        break;
      }
      case Kind::Map: map_fields(s.fields, n, path); break;
      case Kind::List: list_items(s, n, path); break;
    }
  }

  void map_fields(const std::vector<Spec>& fields, YAML::Node n, const std::string& path) const {
    if (n.IsNull()) n = YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) fail(n, path.empty() ? "<top level>" : path, "expected a map of keys" + describe(n));
    // Unknown and repeated keys first: a misspelt key must never fall back silently to a default.
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (!seen.insert(k).second) fail(it->first, join_path(path, k), "key given twice");
      bool known = false;
      for (const auto& f : fields) known = known || f.key == k;
      if (!known) {
        std::vector<std::string> names;
        for (const auto& f : fields) names.push_back(f.key);
        fail(it->first, join_path(path, k), fmt::format("unknown key (known here: {})", fmt::join(names, ", ")));
      }
    }
    for (const auto& f : fields) {
      const std::string p = join_path(path, f.key);
      YAML::Node child = n[f.key];
      if (!child.IsDefined() || (child.IsNull() && f.kind != Kind::Map)) {
        if (f.presence == Presence::Required) {
          // The line of the map that lacks the key (none for the top level).
          if (path.empty()) throw InputError(file, 0, p, "missing required key");
          fail(n, p, "missing required key (in the map starting here)");
        }
        if (f.presence == Presence::Optional) continue;
        if (f.kind == Kind::Map) {
          YAML::Node m(YAML::NodeType::Map);
          map_fields(f.fields, m, p);
          n[f.key] = m;
        } else {
          n[f.key] = YAML::Load(f.default_yaml);
        }
        continue;
      }
      if (f.kind == Kind::Map && child.IsNull()) {
        YAML::Node m(YAML::NodeType::Map);
        map_fields(f.fields, m, p);
        n[f.key] = m;
        continue;
      }
      value(f, child, p);
    }
  }

  void list_items(const Spec& s, YAML::Node n, const std::string& path) const {
    if (!n.IsSequence()) fail(n, path, "expected a list" + describe(n));
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      YAML::Node item = n[i];
      if (s.variants.empty()) {
        map_fields(s.fields, item, p);
        continue;
      }
      if (!item.IsMap()) fail(item, p, "expected a map with a 'type' key" + describe(item));
      YAML::Node t = item["type"];
      std::vector<std::string> names;
      for (const auto& v : s.variants) names.push_back(v.first);
      if (!t.IsDefined()) fail(item, p + ".type", fmt::format("missing required key (one of: {})", fmt::join(names, ", ")));
      const std::vector<Spec>* fields = nullptr;
      for (const auto& v : s.variants)
        if (t.IsScalar() && v.first == t.Scalar()) fields = &v.second;
      if (!fields) fail(t, p + ".type", fmt::format("'{}' is not one of: {}", t.IsScalar() ? t.Scalar() : "?", fmt::join(names, ", ")));
      std::vector<Spec> with_type = *fields;
      with_type.insert(with_type.begin(), choice("type", "", names, "primitive"));
      map_fields(with_type, item, p);
    }
  }
};

void markdown_fields(const std::vector<Spec>& fields, const std::string& path, std::string& out);

void markdown_section(const Spec& s, const std::string& path, std::string& out) {
  out += fmt::format("\n### `{}`{}\n\n{}\n", path,
                     s.presence == Presence::Required ? " (required)" :
                     s.presence == Presence::Optional ? " (optional)" : "",
                     s.doc);
  if (s.kind == Kind::List && !s.variants.empty()) {
    out += "\nA list; each item has a `type` key choosing one of:\n";
    std::istringstream vd(s.variant_doc);
    for (const auto& v : s.variants) {
      std::string d;
      std::getline(vd, d);
      out += fmt::format("\n**`type: {}`** — {}\n\n", v.first, d);
      out += "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
      for (const auto& f : v.second) {
        std::string tmp;
        std::vector<Spec> one{f};
        markdown_fields(one, path + "[]", tmp);
        out += tmp;
      }
    }
    return;
  }
  if (s.kind == Kind::List) out += "\nA list; each item has the keys:\n";
  out += "\n| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  markdown_fields(s.fields, s.kind == Kind::List ? path + "[]" : path, out);
  for (const auto& f : s.fields)
    if (f.kind == Kind::Map || f.kind == Kind::List)
      markdown_section(f, join_path(s.kind == Kind::List ? path + "[]" : path, f.key), out);
}

void markdown_fields(const std::vector<Spec>& fields, const std::string& path, std::string& out) {
  for (const auto& f : fields) {
    if (f.kind == Kind::Map || f.kind == Kind::List) {
      out += fmt::format("| `{}` | {} | | {} | | see below |\n", f.key, f.kind == Kind::Map ? "map" : "list",
                         f.presence == Presence::Required ? "required" :
                         f.presence == Presence::Optional ? "absent: off" : "(defaults)");
      continue;
    }
    std::string type;
    switch (f.kind) {
      case Kind::Real: type = "real"; break;
      case Kind::Int: type = "integer"; break;
      case Kind::Bool: type = "bool"; break;
      case Kind::String: type = "string"; break;
      case Kind::Choice: type = fmt::format("{}", fmt::join(f.choices, " \\| ")); break;
      case Kind::RealVec: type = "[real, real, real]"; break;
      case Kind::IntVec: type = "[int, int, int]"; break;
      default: break;
    }
    std::string def = f.presence == Presence::Required ? "required" :
                      f.presence == Presence::Optional ? "absent: off" : "`" + f.default_yaml + "`";
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", f.key, type, f.unit, def, range_text(f), f.doc);
  }
  (void)path;
}

}  // namespace

int yaml_line(const YAML::Node& n) { return n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

const Spec& case_schema() {
  static const Spec schema = make_schema();
  return schema;
}

void validate_and_fill(YAML::Node root, const Spec& schema, const std::string& file) {
  Validator v{file};
  v.map_fields(schema.fields, root, "");
}

std::string schema_markdown(const Spec& schema) {
  std::string out;
  out += "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  markdown_fields(schema.fields, "", out);
  for (const auto& f : schema.fields)
    if (f.kind == Kind::Map || f.kind == Kind::List) markdown_section(f, f.key, out);
  return out;
}

}  // namespace rb
