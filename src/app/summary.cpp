#include "app/summary.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "euler/eos.hpp"
#include "euler/water_grid.hpp"
#include "app/terrain_setup.hpp"
#include "coupling/contact.hpp"
#include "lagrange/cohesive.hpp"
#include "lagrange/hex8.hpp"
#include "lagrange/solids.hpp"

namespace rb {

namespace {

std::string bytes(double b) {
  const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) b /= 1024, ++u;
  return fmt::format("{:.1f} {}", b, unit[u]);
}

// Water volume of the primitives clipped to the grid (their union is at most the sum).
double water_volume_bound(const EulerConfig& e) {
  const Vec3 lo = e.origin, hi = e.upper();
  double v = 0;
  for (const auto& r : e.water) {
    if (r.type == WaterRegion::Type::Sphere) {
      v += 4.0 / 3.0 * 3.14159265358979323846 * r.level * r.level * r.level;
      continue;
    }
    double box = 1;
    for (int a = 0; a < 3; ++a) {
      const double l = r.type == WaterRegion::Type::Box ? std::max(r.min[a], lo[a]) : lo[a];
      const double h = r.type == WaterRegion::Type::Box ? std::min(r.max[a], hi[a]) : (a == 2 ? std::min(r.level, hi[a]) : hi[a]);
      box *= std::max(0.0, h - l);
    }
    v += box;
  }
  return std::min(v, (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]));
}

}  // namespace

std::vector<std::string> case_summary_lines(const CaseConfig& cfg) {
  std::vector<std::string> out;
  double memory = 0;
  double dt = INFINITY;
  std::string dt_who = "time.dt_max";
  out.push_back(fmt::format("time: end {:.6g} s, cfl factor {:.3g}, max growth {:.3g}/step{}", cfg.time.end_time,
                            cfg.time.cfl, cfg.time.dt_growth,
                            cfg.time.max_steps > 0 ? fmt::format(", at most {} steps", cfg.time.max_steps) : ""));
  if (cfg.euler) {
    const auto& e = *cfg.euler;
    const Vec3 hi = e.upper();
    out.push_back(fmt::format("euler grid: {} x {} x {} = {} cells of h = {:.6g} m, box [{:.6g}, {:.6g}] x [{:.6g}, "
                              "{:.6g}] x [{:.6g}, {:.6g}] m",
                              e.cells[0], e.cells[1], e.cells[2], e.cell_count(), e.h, e.origin[0], hi[0], e.origin[1],
                              hi[1], e.origin[2], hi[2]));
    const double vw = water_volume_bound(e);
    out.push_back(fmt::format("water: {} region(s), at most {:.6g} m^3 ({:.0f} cells' worth), rho0 = {:.6g} kg/m^3, "
                              "c0 = {:.6g} m/s",
                              e.water.size(), vw, vw / (e.h * e.h * e.h), e.material.rho0, e.material.c0));
    // Weakly compressible runs (DESIGN.md §2.1): the Mach number bound of the water's fall height.
    double top = e.origin[2];
    for (const auto& r : e.water)
      top = std::max(top, r.type == WaterRegion::Type::Box      ? r.max[2]
                          : r.type == WaterRegion::Type::Sphere ? r.min[2] + r.level
                                                                : r.level);
    top = std::min(top, hi[2]);
    const double H = top - e.origin[2], u_fall = std::sqrt(2.0 * std::abs(cfg.gravity[2]) * H);
    out.push_back(fmt::format("water Mach bound: sqrt(2 g H) / c0 = {:.3g} m/s / {:.6g} m/s = {:.3g} (H = {:.4g} m, "
                              "the water's height above the grid floor){}",
                              u_fall, e.material.c0, u_fall / e.material.c0, H,
                              e.material.c0 < 1500 ? "; c0 below 1500 m/s: a weakly compressible run" : ""));
    const euler::MieGruneisen eos{e.material.rho0, e.material.c0, e.material.s, e.material.gamma0, e.material.p_min};
    // The solver's bound for water at rest (docs/euler.md): h / (c √D), D the axes with > 1 cell.
    const double dims = double((e.cells[0] > 1) + (e.cells[1] > 1) + (e.cells[2] > 1));
    const double dte = e.h / (eos.sound_speed(e.material.rho0, 0.0) * std::sqrt(std::max(1.0, dims)));
    if (dte < dt) dt = dte, dt_who = "euler.cfl (h / (c0 sqrt D), water at rest)";
    memory += double(e.cell_count()) * euler::WaterGrid::bytes_per_cell;
  }
  if (cfg.lagrange) {
    const auto c = lagrange::count_solids(*cfg.lagrange);
    out.push_back(fmt::format("solids: {} material(s), {:.0f} blocks, {:.0f} nodes, {:.0f} hexahedra, {:.0f} interface "
                              "face pairs on structural planes{}; element kernel {}",
                              cfg.lagrange->materials.size(), c.blocks, c.nodes, c.elements, c.interface_faces,
                              c.structures > 0 ? fmt::format(", {:.0f} structure(s)", c.structures) : std::string(),
                              lagrange::hex8_isa_name(lagrange::Hex8Isa::automatic)));
    // With cohesive planes the bonded interior blocks set the first bound (docs/cohesive.md).
    const StableStep s = lagrange::estimate_bonded_stable_step(*cfg.lagrange, lagrange::solids_options(cfg));
    if (s.dt < dt) dt = s.dt, dt_who = s.who + " (" + s.where + ")";
    memory += c.nodes * lagrange::bytes_per_node + c.elements * lagrange::bytes_per_element;
    const double mu = cfg.contact ? cfg.contact->friction_block_block : ContactConfig{}.friction_block_block;
    for (const auto& r : cfg.lagrange->source_rocks) {
      if (!(r.cohesion && r.k > 0)) continue;
      const auto law = lagrange::cohesive_law(r, cfg.lagrange->materials[std::size_t(r.material)], mu);
      const double faces = 3.0 * double(r.k) * double(r.k + 1) * double(r.k + 1) * double(r.m) * double(r.m);
      out.push_back(fmt::format("cohesive planes of '{}': {:.0f} interface faces, K = {:.4g} Pa/m, tn0 = {:.4g} Pa, "
                                "ts0 = {:.4g} Pa, delta_d = {:.3g} m, G_c = {:.4g} J/m^2 (mode I){}",
                                r.name, faces, law.K_Pa_m, law.tn0_Pa, law.ts0_Pa, law.delta_d_m,
                                law.fracture_energy_mode_I(),
                                cfg.lagrange->gravity_ramp > 0
                                    ? fmt::format("; equilibrium stage {:.4g} s", cfg.lagrange->gravity_ramp)
                                    : std::string("; no equilibrium stage")));
      memory += 4.0 * faces * lagrange::bytes_per_cohesive_point;
    }
  }
  if (!cfg.terrain.empty()) {
    const lagrange::TerrainMesh t = build_terrain(cfg);
    const lagrange::BoundingBox b = t.bounds();
    out.push_back(fmt::format("terrain: {} surface(s), {} triangles, {:.6g} m^2, box [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] x "
                              "[{:.6g}, {:.6g}] m",
                              cfg.terrain.size(), t.triangles(), t.total_area(), b.lo[0], b.hi[0], b.lo[1], b.hi[1],
                              b.lo[2], b.hi[2]));
  }
  if (cfg.contact && cfg.lagrange && !cfg.lagrange->source_rocks.empty() && std::isfinite(dt)) {
    // Penalty stiffness of the first body's blocks and what one block-block point on a corner
    // node does to its Gershgorin step (docs/contact.md): sqrt(g / (g + 2 k_p)), g = 4 m / dt^2.
    const auto& s = cfg.lagrange->source_rocks.front();
    const auto& mat = cfg.lagrange->materials[std::size_t(s.material)];
    const auto law = lagrange::StVenantKirchhoff::from_young_poisson(mat.E, mat.nu, mat.rho);
    const double nb = double(s.k + 1), m = double(s.m);
    const double ve = (s.size[0] / (nb * m)) * (s.size[1] / (nb * m)) * (s.size[2] / (nb * m));
    const double kp = cfg.contact->penalty_factor * (law.lambda_Pa + 2.0 / 3.0 * law.mu_Pa) * std::cbrt(ve);
    const double m_node = mat.rho * ve / 8.0, g = 4.0 * m_node / (dt * dt);
    out.push_back(fmt::format("contact: k_p = {:.4g} N/m per point (penalty factor {:.3g}); one block-block point on a "
                              "corner node lowers its step by {:.3f}, three by {:.3f}; friction {:.3g} / {:.3g} "
                              "(blocks / terrain), restitution {:.3g} / {:.3g}",
                              kp, cfg.contact->penalty_factor, coupling::contact_step_factor(g, kp, 2.0),
                              coupling::contact_step_factor(g, kp, 6.0), cfg.contact->friction_block_block,
                              cfg.contact->friction_block_terrain, cfg.contact->restitution_block_block,
                              cfg.contact->restitution_block_terrain));
  }
  if (cfg.euler) {
    const auto& w = cfg.metrics.wave;
    out.push_back(fmt::format(
        "wave metrics: still depth {}; splash zone {}; arrival at the y ends when |eta| >= {:.3g} m",
        w.still_level ? fmt::format("up to the level z = {:.6g} m", *w.still_level) : std::string("of the initial state"),
        w.has_splash_zone ? fmt::format("[{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] m", w.splash_x_min, w.splash_x_max,
                                        w.splash_y_min, w.splash_y_max)
                          : std::string("none"),
        w.arrival_threshold));
    if (w.splash_margin)
      out.push_back(fmt::format("wave metrics: the splash zone also follows the blocks, {:.4g} m around the columns that "
                                "hold block material",
                                *w.splash_margin));
  }
  if (cfg.metrics.dam) {
    const auto& d = *cfg.metrics.dam;
    out.push_back(fmt::format("landslide dam at the end: river region [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] m, bins of "
                              "{:.4g} m, heights above z = {:.6g} m",
                              d.x_min, d.x_max, d.y_min, d.y_max, d.bin, d.bed_z));
  }
  if (std::isfinite(dt))
    out.push_back(fmt::format("estimated stable step: {:.4g} s x cfl {:.3g} = {:.4g} s, set by {}; about {:.3g} steps",
                              dt, cfg.time.cfl, dt * cfg.time.cfl, dt_who, cfg.time.end_time / (dt * cfg.time.cfl)));
  out.push_back(fmt::format("memory estimate (field storage, all ranks): {}", bytes(memory)));
  out.push_back(fmt::format("output: {} (history every {:.3g} s, fields every {:.3g} s)", cfg.output.dir,
                            cfg.output.history_interval, cfg.output.field_interval));
  return out;
}

}  // namespace rb
