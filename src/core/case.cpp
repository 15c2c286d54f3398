#include "core/case.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/error.hpp"
#include "core/schema.hpp"

namespace rb {

namespace {

Vec3 vec3(const YAML::Node& n) { return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()}; }
Int3 int3(const YAML::Node& n) { return {n[0].as<long>(), n[1].as<long>(), n[2].as<long>()}; }

// A name that becomes part of a history column or file name: [A-Za-z0-9_-]+.
bool is_column_name(const std::string& s) {
  return !s.empty() &&
         s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos;
}

// Index of the lagrange.materials entry named by `node` (key `key`), or an InputError.
int material_index(const LagrangeConfig& lc, const YAML::Node& node, const std::string& file, const std::string& key) {
  const std::string mat = node.as<std::string>();
  for (std::size_t j = 0; j < lc.materials.size(); ++j)
    if (lc.materials[j].name == mat) return int(j);
  throw InputError(file, yaml_line(node), key, "unknown material '" + mat + "' (define it in lagrange.materials)");
}

BoundaryKind boundary(const YAML::Node& n) {
  const std::string s = n.as<std::string>();
  if (s == "open") return BoundaryKind::Open;
  if (s == "sponge") return BoundaryKind::Sponge;
  return BoundaryKind::Wall;
}

// Cross-key checks and conversion to the typed model. The tree is already validated and complete.
CaseConfig build(const YAML::Node& root, const std::string& file) {
  CaseConfig c;
  c.file = file;
  c.name = root["case"]["name"].as<std::string>();
  if (!std::regex_match(c.name, std::regex("[A-Za-z0-9_-]+")))
    throw InputError(file, yaml_line(root["case"]["name"]), "case.name",
                     "'" + c.name + "' may contain only letters, digits, '_' and '-'");
  c.description = root["case"]["description"].as<std::string>();

  const YAML::Node t = root["time"];
  c.time.end_time = t["end_time"].as<double>();
  c.time.max_steps = t["max_steps"].as<long>();
  c.time.cfl = t["cfl"].as<double>();
  c.time.dt_growth = t["dt_growth"].as<double>();
  c.time.dt_max = t["dt_max"].as<double>();
  c.gravity = vec3(root["gravity"]);

  const YAML::Node o = root["output"];
  c.output.dir = o["dir"].as<std::string>();
  if (c.output.dir.empty()) c.output.dir = "results/" + c.name;
  c.output.history_interval = o["history_interval"].as<double>();
  c.output.field_interval = o["field_interval"].as<double>();
  c.output.float32 = o["field_precision"].as<std::string>() == "float32";
  c.output.compress = o["compress"].as<bool>();
  c.output.progress_interval = o["progress_interval"].as<double>();
  c.output.checkpoint_wall_interval = o["checkpoint_wall_interval"].as<double>();
  c.output.checkpoint_step_interval = o["checkpoint_step_interval"].as<long>();
  c.output.checkpoint_at_end = o["checkpoint_at_end"].as<bool>();

  if (const YAML::Node e = root["euler"]; e.IsDefined()) {
    EulerConfig ec;
    ec.origin = vec3(e["origin"]);
    ec.cells = int3(e["cells"]);
    ec.h = e["h"].as<double>();
    const double cells = double(ec.cells[0]) * double(ec.cells[1]) * double(ec.cells[2]);
    if (cells > 2.0e9)
      throw InputError(file, yaml_line(e["cells"]), "euler.cells",
                       "the grid has " + std::to_string(cells) + " cells, more than the 2e9 that 32-bit PETSc indices hold");
    const YAML::Node m = e["material"];
    ec.material = {m["rho0"].as<double>(), m["c0"].as<double>(),        m["s"].as<double>(),
                   m["gamma0"].as<double>(), m["viscosity"].as<double>(), m["p_min"].as<double>()};
    ec.bulk_linear = e["bulk_viscosity"]["linear"].as<double>();
    ec.bulk_quadratic = e["bulk_viscosity"]["quadratic"].as<double>();
    const char* faces[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
    for (int f = 0; f < 6; ++f) ec.boundaries[f] = boundary(e["boundaries"][faces[f]]);
    ec.samples = e["samples"].as<int>();
    const Vec3 lo = ec.origin, hi = ec.upper();
    if (const YAML::Node w = e["water"]; w.IsDefined()) {
      for (std::size_t i = 0; i < w.size(); ++i) {
        const std::string key = "euler.water[" + std::to_string(i) + "]";
        WaterRegion r;
        if (w[i]["type"].as<std::string>() == "box") {
          r.type = WaterRegion::Type::Box;
          r.min = vec3(w[i]["min"]);
          r.max = vec3(w[i]["max"]);
          for (int a = 0; a < 3; ++a)
            if (!(r.min[a] < r.max[a]))
              throw InputError(file, yaml_line(w[i]), key, "box min must be below max on every axis (empty box)");
          bool inside = true;
          for (int a = 0; a < 3; ++a) inside = inside && r.min[a] < hi[a] && r.max[a] > lo[a];
          if (!inside) throw InputError(file, yaml_line(w[i]), key, "water outside the grid: the box does not overlap the Euler grid");
          for (int a = 0; a < 3; ++a)
            if (r.min[a] < lo[a] - 1e-9 * ec.h || r.max[a] > hi[a] + 1e-9 * ec.h)
              throw InputError(file, yaml_line(w[i]), key,
                               "water outside the grid: the box reaches beyond the Euler grid on axis " +
                                   std::string(1, char('x' + a)));
        } else if (w[i]["type"].as<std::string>() == "sphere") {
          r.type = WaterRegion::Type::Sphere;
          r.min = vec3(w[i]["center"]);
          r.level = w[i]["radius"].as<double>();
          for (int a = 0; a < 3; ++a)
            if (r.min[std::size_t(a)] - r.level < lo[std::size_t(a)] - 1e-9 * ec.h ||
                r.min[std::size_t(a)] + r.level > hi[std::size_t(a)] + 1e-9 * ec.h)
              throw InputError(file, yaml_line(w[i]), key,
                               "water outside the grid: the sphere reaches beyond the Euler grid on axis " +
                                   std::string(1, char('x' + a)));
        } else {
          r.type = WaterRegion::Type::Below;
          r.level = w[i]["level"].as<double>();
          if (!(r.level > lo[2]))
            throw InputError(file, yaml_line(w[i]), key + ".level", "water outside the grid: the level is below the grid's bottom");
        }
        ec.water.push_back(r);
      }
    }
    ec.interface_plic = e["interface"].as<std::string>() == "plic";
    ec.active_tiles = e["active_tiles"].as<bool>();
    ec.decomposition = e["decomposition"].as<std::string>() == "box" ? EulerConfig::Decomposition::Box
                                                                     : EulerConfig::Decomposition::Water;
    ec.trace_cutoff = e["trace_cutoff"].as<double>();
    if (const YAML::Node r = e["ranks"]; r.IsDefined() && !r.IsNull())
      for (std::size_t a = 0; a < 3; ++a) ec.ranks[a] = r[a].as<long>();
    if (const YAML::Node gs = e["gauges"]; gs.IsDefined()) {
      for (std::size_t i = 0; i < gs.size(); ++i) {
        const std::string key = "euler.gauges[" + std::to_string(i) + "]";
        WaterGauge gauge{gs[i]["name"].as<std::string>(), gs[i]["x"].as<double>(), gs[i]["y"].as<double>()};
        if (!is_column_name(gauge.name))
          throw InputError(file, yaml_line(gs[i]["name"]), key + ".name", "a gauge name is [A-Za-z0-9_-]+");
        for (const auto& other : ec.gauges)
          if (other.name == gauge.name)
            throw InputError(file, yaml_line(gs[i]["name"]), key + ".name", "gauge '" + gauge.name + "' is defined twice");
        if (!(gauge.x >= lo[0] && gauge.x < hi[0]))
          throw InputError(file, yaml_line(gs[i]["x"]), key + ".x", "the gauge is outside the Euler grid along x");
        if (!(gauge.y >= lo[1] && gauge.y < hi[1]))
          throw InputError(file, yaml_line(gs[i]["y"]), key + ".y", "the gauge is outside the Euler grid along y");
        ec.gauges.push_back(gauge);
      }
    }
    if (!ec.water.empty() && (c.gravity[0] != 0 || c.gravity[1] != 0))
      throw InputError(file, yaml_line(root["gravity"]), "gravity",
                       "the hydrostatic start of the water needs gravity along -z (or zero gravity)");
    c.euler = ec;
  }

  if (const YAML::Node l = root["lagrange"]; l.IsDefined()) {
    LagrangeConfig lc;
    const YAML::Node mats = l["materials"];
    for (std::size_t i = 0; i < mats.size(); ++i) {
      SolidMaterial sm{mats[i]["name"].as<std::string>(), mats[i]["E"].as<double>(), mats[i]["nu"].as<double>(),
                       mats[i]["rho"].as<double>()};
      for (const auto& other : lc.materials)
        if (other.name == sm.name)
          throw InputError(file, yaml_line(mats[i]["name"]), "lagrange.materials[" + std::to_string(i) + "].name",
                           "material '" + sm.name + "' is defined twice");
      lc.materials.push_back(sm);
    }
    lc.bulk_linear = l["bulk_viscosity"]["linear"].as<double>();
    lc.bulk_quadratic = l["bulk_viscosity"]["quadratic"].as<double>();
    lc.gravity_ramp = l["equilibrium"]["gravity_ramp"].as<double>();
    lc.equilibrium_damping = l["equilibrium"]["damping"].as<double>();
    if (lc.equilibrium_damping > 0 && !(lc.gravity_ramp > 0))
      throw InputError(file, yaml_line(l["equilibrium"]["damping"]), "lagrange.equilibrium.damping",
                       "kinetic damping acts during the equilibrium stage only: set lagrange.equilibrium.gravity_ramp > 0");
    if (const YAML::Node src = l["source_rock"]; src.IsDefined()) {
      for (std::size_t i = 0; i < src.size(); ++i) {
        const std::string key = "lagrange.source_rock[" + std::to_string(i) + "]";
        SourceRockConfig s;
        s.name = src[i]["name"].as<std::string>();
        s.material = material_index(lc, src[i]["material"], file, key + ".material");
        s.size = vec3(src[i]["size"]);
        s.center = vec3(src[i]["center"]);
        s.rotation_deg = vec3(src[i]["rotation"]);
        s.k = src[i]["k"].as<long>();
        s.m = src[i]["m"].as<long>();
        s.cohesion = src[i]["cohesion"].as<bool>();
        s.cohesive_stiffness = src[i]["cohesive_stiffness"].as<double>();
        s.tensile_strength = src[i]["tensile_strength"].as<double>();
        s.shear_strength = src[i]["shear_strength"].as<double>();
        s.damage_displacement = src[i]["damage_displacement"].as<double>();
        const double blocks = double(s.k + 1) * double(s.k + 1) * double(s.k + 1);
        const double elems = blocks * double(s.m) * double(s.m) * double(s.m);
        if (elems > 1.0e9)
          throw InputError(file, yaml_line(src[i]), key, "(k+1)^3 m^3 = " + std::to_string(elems) + " elements is more than 1e9");
        lc.source_rocks.push_back(s);
      }
    }
    if (const YAML::Node st = l["structures"]; st.IsDefined()) {
      for (std::size_t i = 0; i < st.size(); ++i) {
        const std::string key = "lagrange.structures[" + std::to_string(i) + "]";
        StructureConfig s;
        s.name = st[i]["name"].as<std::string>();
        if (!is_column_name(s.name))
          throw InputError(file, yaml_line(st[i]["name"]), key + ".name",
                           "'" + s.name + "' must be [A-Za-z0-9_-]+ (it names history columns)");
        for (const auto& other : lc.structures)
          if (other.name == s.name)
            throw InputError(file, yaml_line(st[i]["name"]), key + ".name", "structure '" + s.name + "' is defined twice");
        s.material = material_index(lc, st[i]["material"], file, key + ".material");
        s.min = vec3(st[i]["min"]);
        s.max = vec3(st[i]["max"]);
        for (int a = 0; a < 3; ++a)
          if (!(s.max[std::size_t(a)] > s.min[std::size_t(a)]))
            throw InputError(file, yaml_line(st[i]["max"]), key + ".max",
                             std::string("max.") + "xyz"[a] + " must be greater than min." + "xyz"[a]);
        s.cells = int3(st[i]["cells"]);
        const double elems = double(s.cells[0]) * double(s.cells[1]) * double(s.cells[2]);
        if (elems > 1.0e9)
          throw InputError(file, yaml_line(st[i]["cells"]), key + ".cells", std::to_string(elems) + " elements is more than 1e9");
        const char* faces[6] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
        for (std::size_t f = 0; f < 6; ++f) s.fixed_faces[f] = st[i]["fixed_faces"][faces[f]].as<bool>();
        lc.structures.push_back(s);
      }
    }
    c.lagrange = lc;
  }

  if (const YAML::Node tr = root["terrain"]; tr.IsDefined()) {
    for (std::size_t i = 0; i < tr.size(); ++i) {
      const YAML::Node n = tr[i];
      const std::string key = "terrain[" + std::to_string(i) + "]";
      TerrainConfig tc;
      tc.line = yaml_line(n);
      const std::string type = n["type"].as<std::string>();
      tc.translate = vec3(n["translate"]);
      tc.water_solid = n["water_solid"].as<bool>();
      if (type == "plane") {
        tc.type = TerrainConfig::Type::Plane;
        tc.point = vec3(n["point"]);
        tc.normal = vec3(n["normal"]);
        if (tc.normal[0] == 0 && tc.normal[1] == 0 && tc.normal[2] == 0)
          throw InputError(file, yaml_line(n["normal"]), key + ".normal", "must not be the zero vector");
        tc.half_length_u = n["half_length_u"].as<double>();
        tc.half_length_v = n["half_length_v"].as<double>();
        tc.max_edge = n["max_edge"].as<double>();
      } else if (type == "chute") {
        tc.type = TerrainConfig::Type::Chute;
        tc.angle_deg = n["angle_deg"].as<double>();
        tc.slope_length = n["slope_length"].as<double>();
        tc.runout_length = n["runout_length"].as<double>();
        tc.width_slope = n["width_slope"].as<double>();
        tc.width_runout_end = n["width_runout_end"].as<double>();
        tc.ground_margin = n["ground_margin"].as<double>();
        tc.hillside = n["hillside"].as<bool>();
        tc.origin = vec3(n["origin"]);
        tc.max_edge = n["max_edge"].as<double>();
      } else if (type == "valley") {
        tc.type = TerrainConfig::Type::Valley;
        tc.source_angle_deg = n["source_angle_deg"].as<double>();
        tc.opposite_angle_deg = n["opposite_angle_deg"].as<double>();
        tc.bed_width = n["bed_width"].as<double>();
        tc.river_length = n["river_length"].as<double>();
        tc.source_height = n["source_height"].as<double>();
        tc.opposite_height = n["opposite_height"].as<double>();
        tc.opposite_plateau_length = n["opposite_plateau_length"].as<double>();
        tc.source_plateau_length = n["source_plateau_length"].as<double>();
        tc.origin = vec3(n["origin"]);
        tc.max_edge = n["max_edge"].as<double>();
      } else if (type == "tank") {
        tc.type = TerrainConfig::Type::Tank;
        tc.lo = vec3(n["lo"]);
        tc.hi = vec3(n["hi"]);
        for (int a = 0; a < 3; ++a)
          if (!(tc.lo[std::size_t(a)] < tc.hi[std::size_t(a)]))
            throw InputError(file, yaml_line(n), key, std::string("tank lo must be below hi on every axis (axis ") +
                                                          char('x' + a) + ")");
        tc.max_edge = n["max_edge"].as<double>();
      } else {
        tc.type = TerrainConfig::Type::File;
        tc.path = n["path"].as<std::string>();
        const std::filesystem::path fp(tc.path);
        if (fp.is_relative() && file.find('<') != 0)
          tc.path = (std::filesystem::path(file).parent_path() / fp).lexically_normal().string();
        std::error_code ec;
        if (!std::filesystem::is_regular_file(tc.path, ec))
          throw InputError(file, yaml_line(n["path"]), key + ".path", "no such file: '" + tc.path + "'");
        tc.format = n["format"].as<std::string>();
        tc.scale = n["scale"].as<double>();
        tc.flip = n["flip"].as<bool>();
      }
      c.terrain.push_back(tc);
    }
  }
  if (const YAML::Node ct = root["contact"]; ct.IsDefined() || !c.terrain.empty()) {
    ContactConfig cc;
    if (ct.IsDefined()) {
      cc.penalty_factor = ct["penalty_factor"].as<double>();
      cc.friction_block_block = ct["friction_block_block"].as<double>();
      cc.friction_block_terrain = ct["friction_block_terrain"].as<double>();
      cc.restitution_block_block = ct["restitution_block_block"].as<double>();
      cc.restitution_block_terrain = ct["restitution_block_terrain"].as<double>();
      cc.skin = ct["skin"].as<double>();
      if (!c.lagrange)
        throw InputError(file, yaml_line(ct), "contact", "contact needs solids: the case has no lagrange section");
    }
    if (c.lagrange) c.contact = cc;
  }

  if (const YAML::Node cp = root["coupling"]; cp.IsDefined() || (c.euler && c.lagrange)) {
    CouplingConfig cc;
    if (cp.IsDefined()) {
      cc.penalty_factor = cp["penalty_factor"].as<double>();
      cc.damping_ratio = cp["damping_ratio"].as<double>();
      cc.points_per_cell = cp["points_per_cell"].as<double>();
      cc.hardening_depth = cp["hardening_depth"].as<double>();
      if (!c.euler || !c.lagrange)
        throw InputError(file, yaml_line(cp), "coupling", "coupling needs both an euler and a lagrange section");
    }
    c.coupling = cc;
  }

  {
    const YAML::Node mw = root["metrics"]["wave"];
    WaveMetricsConfig& w = c.metrics.wave;
    w.arrival_threshold = mw["arrival_threshold"].as<double>();
    if (mw["still_level"].IsDefined() && !mw["still_level"].IsNull()) w.still_level = mw["still_level"].as<double>();
    if (const YAML::Node z = mw["splash_zone"]; z.IsDefined() && !z.IsNull()) {
      w.has_splash_zone = true;
      w.splash_x_min = z["x_min"].as<double>(), w.splash_x_max = z["x_max"].as<double>();
      w.splash_y_min = z["y_min"].as<double>(), w.splash_y_max = z["y_max"].as<double>();
      if (!(w.splash_x_min < w.splash_x_max) || !(w.splash_y_min < w.splash_y_max))
        throw InputError(file, yaml_line(z), "metrics.wave.splash_zone", "x_min must be below x_max and y_min below y_max");
      if (!c.euler) throw InputError(file, yaml_line(z), "metrics.wave.splash_zone", "wave metrics need water: the case has no euler section");
    }
    if (mw["splash_margin"].IsDefined() && !mw["splash_margin"].IsNull()) {
      w.splash_margin = mw["splash_margin"].as<double>();
      if (!c.euler)
        throw InputError(file, yaml_line(mw["splash_margin"]), "metrics.wave.splash_margin",
                         "wave metrics need water: the case has no euler section");
    }
    if (w.still_level && !c.euler)
      throw InputError(file, yaml_line(mw["still_level"]), "metrics.wave.still_level",
                       "wave metrics need water: the case has no euler section");
    if (const YAML::Node d = root["metrics"]["dam"]; d.IsDefined() && !d.IsNull()) {
      DamMetricsConfig dc;
      dc.x_min = d["x_min"].as<double>(), dc.x_max = d["x_max"].as<double>();
      dc.y_min = d["y_min"].as<double>(), dc.y_max = d["y_max"].as<double>();
      dc.bed_z = d["bed_z"].as<double>();
      dc.bin = d["bin"].as<double>();
      dc.samples = d["samples"].as<int>();
      if (!(dc.x_min < dc.x_max) || !(dc.y_min < dc.y_max))
        throw InputError(file, yaml_line(d), "metrics.dam", "x_min must be below x_max and y_min below y_max");
      const double bins = std::ceil((dc.x_max - dc.x_min) / dc.bin) * std::ceil((dc.y_max - dc.y_min) / dc.bin);
      if (bins > 1e8)
        throw InputError(file, yaml_line(d["bin"]), "metrics.dam.bin", "the river region holds " + std::to_string(bins) + " bins, more than 1e8");
      if (!c.lagrange) throw InputError(file, yaml_line(d), "metrics.dam", "the dam metrics need solids: the case has no lagrange section");
      c.metrics.dam = dc;
    }
  }

  if (!c.euler && !c.lagrange)
    throw InputError(file, 0, "euler", "empty domain: the case has neither an euler nor a lagrange section");

  YAML::Emitter out;
  out << root;
  c.effective_yaml = out.c_str();
  return c;
}

}  // namespace

CaseConfig parse_case(const std::string& yaml_text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) throw InputError(file, 0, "", "the case file is empty");
  try {
    validate_and_fill(root, case_schema(), file);
    return build(root, file);
  } catch (const YAML::Exception& e) {
    // Only reached if the schema and the typed model disagree: a programming error, but still
    // reported as a one-line message about the file.
    throw InputError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", std::string("cannot read: ") + e.msg);
  }
}

CaseConfig load_case(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open the case file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_case(ss.str(), path);
}

const char* default_case_yaml() {
  // The embedded default case: the dam break of DESIGN.md §3.1 at a coarse 1 cm grid.
  return R"(# riverblock embedded default case: the Koshizuka & Oka (1996) dam break on a coarse grid.
case:
  name: default_dam_break
  description: "water column 0.146 m x 0.292 m collapsing in a 0.584 m tank (DESIGN.md 3.1), h = 1 cm, c0 = 30 m/s"
time:
  end_time: 0.6            # s; the surge reaches the far wall at t = 0.26 s and runs up it
output:
  field_interval: 0.02
  history_interval: 0.005
euler:
  origin: [0, 0, 0]
  cells: [58, 4, 58]
  h: 0.01006896551724138   # 0.584 m / 58
  # Weakly compressible (DESIGN.md 2.1) so that the default case finishes in about a minute:
  # Mach <= sqrt(2 g 0.292 m) / c0 = 0.08. The study's water has c0 = 1500 m/s (cases/dam_break.yaml).
  material: {c0: 30}
  boundaries: {x_min: wall, x_max: wall, y_min: wall, y_max: wall, z_min: wall, z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.146, 0.04027586206896552, 0.292]}
)";
}

}  // namespace rb
