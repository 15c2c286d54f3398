#include "app/terrain_setup.hpp"

#include "io/terrain_files.hpp"

namespace rb {

bool has_water_solid(const CaseConfig& cfg) {
  for (const auto& t : cfg.terrain)
    if (t.water_solid) return true;
  return false;
}

lagrange::TerrainMesh build_terrain(const CaseConfig& cfg, TerrainUse use) {
  lagrange::TerrainMesh all;
  for (std::size_t i = 0; i < cfg.terrain.size(); ++i) {
    const TerrainConfig& t = cfg.terrain[i];
    if (use == TerrainUse::water_solid && !t.water_solid) continue;
    const std::string key = "terrain[" + std::to_string(i) + "]";
    lagrange::TerrainMesh m;
    switch (t.type) {
      case TerrainConfig::Type::Plane: {
        lagrange::PlaneParams p;
        p.point = t.point, p.normal = t.normal, p.half_size = {t.half_length_u, t.half_length_v};
        p.max_edge = t.max_edge;
        m = lagrange::make_plane(p, cfg.file, key);
        break;
      }
      case TerrainConfig::Type::Chute: {
        lagrange::ChuteParams p;
        p.angle_deg = t.angle_deg, p.slope_length = t.slope_length, p.runout_length = t.runout_length;
        p.width_slope = t.width_slope, p.width_runout_end = t.width_runout_end, p.origin = t.origin;
        p.ground_margin = t.ground_margin, p.hillside = t.hillside, p.max_edge = t.max_edge;
        m = lagrange::make_chute(p, cfg.file, key);
        break;
      }
      case TerrainConfig::Type::Valley: {
        lagrange::ValleyParams p;
        p.source_angle_deg = t.source_angle_deg, p.opposite_angle_deg = t.opposite_angle_deg;
        p.bed_width = t.bed_width, p.river_length = t.river_length, p.source_height = t.source_height;
        p.opposite_height = t.opposite_height, p.opposite_plateau_length = t.opposite_plateau_length;
        p.source_plateau_length = t.source_plateau_length, p.origin = t.origin, p.max_edge = t.max_edge;
        m = lagrange::make_valley(p, cfg.file, key);
        break;
      }
      case TerrainConfig::Type::Tank: {
        lagrange::TankParams p;
        p.lo = t.lo, p.hi = t.hi, p.max_edge = t.max_edge;
        m = lagrange::make_tank(p, cfg.file, key);
        break;
      }
      case TerrainConfig::Type::File: {
        io::TerrainFileOptions o;
        o.format = t.format == "stl"          ? io::TerrainFileFormat::Stl
                   : t.format == "obj"        ? io::TerrainFileFormat::Obj
                   : t.format == "esri_ascii" ? io::TerrainFileFormat::EsriAscii
                                              : io::TerrainFileFormat::Auto;
        o.scale = t.scale, o.translate = t.translate, o.flip = t.flip;
        m = io::read_terrain_file(t.path, o, key, cfg.file);
        break;
      }
    }
    if (t.type != TerrainConfig::Type::File) m.transform(1.0, t.translate);
    all.append(m, std::int32_t(100 * i));
  }
  return all;
}

}  // namespace rb
