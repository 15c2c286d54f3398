#include "euler/water_grid.hpp"

#include <petscdmda.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"
#include "euler/eos.hpp"

namespace rb::euler {

#define RB_PETSC(call)                                                              \
  do {                                                                              \
    PetscErrorCode rb_ierr_ = (call);                                               \
    RB_CHECK(rb_ierr_ == 0, "PETSc call " #call " failed with error " << rb_ierr_); \
  } while (0)

namespace {

// Top (z, m) of primitive `r` if point x lies inside it, NaN otherwise.
double top_if_inside(const WaterRegion& r, const Vec3& x, double grid_top) {
  if (r.type == WaterRegion::Type::Below) return x[2] < r.level ? std::min(r.level, grid_top) : NAN;
  for (int a = 0; a < 3; ++a)
    if (!(x[a] >= r.min[a] && x[a] < r.max[a])) return NAN;
  return std::min(r.max[2], grid_top);
}

}  // namespace

WaterGrid::WaterGrid(MPI_Comm comm, const EulerConfig& cfg, const Vec3& gravity)
    : comm_(comm), cfg_(cfg), gravity_(gravity) {
  const auto bt = [](BoundaryKind) { return DM_BOUNDARY_NONE; };  // ghost handling arrives with the solver
  RB_PETSC(DMDACreate3d(comm_, bt(cfg.boundaries[0]), bt(cfg.boundaries[2]), bt(cfg.boundaries[4]), DMDA_STENCIL_BOX,
                        PetscInt(cfg.cells[0]), PetscInt(cfg.cells[1]), PetscInt(cfg.cells[2]), PETSC_DECIDE,
                        PETSC_DECIDE, PETSC_DECIDE, 1, 2, nullptr, nullptr, nullptr, &da_));
  RB_PETSC(DMSetFromOptions(da_));
  RB_PETSC(DMSetUp(da_));
  PetscInt xs, ys, zs, xm, ym, zm;
  RB_PETSC(DMDAGetCorners(da_, &xs, &ys, &zs, &xm, &ym, &zm));
  begin_ = {long(xs), long(ys), long(zs)};
  end_ = {long(xs + xm), long(ys + ym), long(zs + zm)};

  const std::size_t n = std::size_t(xm) * std::size_t(ym) * std::size_t(zm);
  alpha_.assign(n, 0.0);
  rho_.assign(n, cfg.material.rho0);
  p_.assign(n, 0.0);
  ux_.assign(n, 0.0);
  uy_.assign(n, 0.0);
  uz_.assign(n, 0.0);

  MieGruneisen eos{cfg.material.rho0, cfg.material.c0, cfg.material.s, cfg.material.gamma0, cfg.material.p_min};
  const double g = std::abs(gravity_[2]);
  const double grid_top = cfg.upper()[2];
  const int ns = cfg.samples;
  const double inv = 1.0 / double(ns * ns * ns);
  for (long k = begin_[2]; k < end_[2]; ++k)
    for (long j = begin_[1]; j < end_[1]; ++j)
      for (long i = begin_[0]; i < end_[0]; ++i) {
        const std::size_t c = local_index(i, j, k);
        int inside = 0;
        for (int sk = 0; sk < ns; ++sk)
          for (int sj = 0; sj < ns; ++sj)
            for (int si = 0; si < ns; ++si) {
              const Vec3 x{cfg.origin[0] + cfg.h * (double(i) + (si + 0.5) / ns),
                           cfg.origin[1] + cfg.h * (double(j) + (sj + 0.5) / ns),
                           cfg.origin[2] + cfg.h * (double(k) + (sk + 0.5) / ns)};
              for (const auto& r : cfg.water)
                if (!std::isnan(top_if_inside(r, x, grid_top))) {
                  ++inside;
                  break;
                }
            }
        alpha_[c] = inside * inv;
        if (inside == 0) continue;
        // Hydrostatic start: depth below the highest top of the primitives holding the centre.
        const Vec3 xc = cell_center(i, j, k);
        double top = NAN;
        for (const auto& r : cfg.water) {
          const double t = top_if_inside(r, xc, grid_top);
          if (!std::isnan(t)) top = std::isnan(top) ? t : std::max(top, t);
        }
        const double depth = std::isnan(top) ? 0.0 : std::max(0.0, top - xc[2]);
        p_[c] = cfg.material.rho0 * g * depth;
        rho_[c] = eos.density_for_pressure(p_[c]);
      }
}

WaterGrid::~WaterGrid() {
  if (da_) DMDestroy(&da_);
}

std::size_t WaterGrid::local_index(long i, long j, long k) const {
  const long nx = end_[0] - begin_[0], ny = end_[1] - begin_[1];
  return std::size_t((k - begin_[2]) * ny * nx + (j - begin_[1]) * nx + (i - begin_[0]));
}

Vec3 WaterGrid::cell_center(long i, long j, long k) const {
  return {cfg_.origin[0] + cfg_.h * (double(i) + 0.5), cfg_.origin[1] + cfg_.h * (double(j) + 0.5),
          cfg_.origin[2] + cfg_.h * (double(k) + 0.5)};
}

double WaterGrid::local_mass() const {
  const double v = cfg_.h * cfg_.h * cfg_.h;
  double m = 0;
  for (std::size_t c = 0; c < alpha_.size(); ++c) m += alpha_[c] * rho_[c] * v;
  return m;
}

StableStep WaterGrid::stable_step() const {
  // CFL bound of the explicit water step: h / (c + |u|) over cells holding water.
  MieGruneisen eos{cfg_.material.rho0, cfg_.material.c0, cfg_.material.s, cfg_.material.gamma0, cfg_.material.p_min};
  StableStep s;
  s.who = "euler.cfl";
  std::size_t arg = 0;
  for (std::size_t c = 0; c < alpha_.size(); ++c) {
    if (alpha_[c] <= 0) continue;
    const double u = std::sqrt(ux_[c] * ux_[c] + uy_[c] * uy_[c] + uz_[c] * uz_[c]);
    const double dt = cfg_.h / (std::sqrt(eos.sound_speed_sq(rho_[c], 0.0)) + u);
    if (dt < s.dt) {
      s.dt = dt;
      arg = c;
    }
  }
  if (std::isfinite(s.dt)) {
    const long nx = end_[0] - begin_[0], ny = end_[1] - begin_[1];
    const long i = begin_[0] + long(arg) % nx, j = begin_[1] + (long(arg) / nx) % ny, k = begin_[2] + long(arg) / (nx * ny);
    s.where = fmt::format("cell ({}, {}, {})", i, j, k);
  }
  return s;
}

std::optional<HealthFault> WaterGrid::check_health() const {
  const long nx = end_[0] - begin_[0], ny = end_[1] - begin_[1];
  for (std::size_t c = 0; c < alpha_.size(); ++c) {
    const char* what = nullptr;
    double value = 0;
    if (!std::isfinite(alpha_[c]) || alpha_[c] < -1e-12 || alpha_[c] > 1 + 1e-12) what = "volume fraction alpha", value = alpha_[c];
    else if (!std::isfinite(rho_[c])) what = "NaN/Inf in density", value = rho_[c];
    else if (alpha_[c] > 0 && rho_[c] <= 0) what = "negative density", value = rho_[c];
    else if (!std::isfinite(p_[c])) what = "NaN/Inf in pressure", value = p_[c];
    else if (!std::isfinite(ux_[c]) || !std::isfinite(uy_[c]) || !std::isfinite(uz_[c]))
      what = "NaN/Inf in velocity", value = ux_[c] + uy_[c] + uz_[c];
    if (!what) continue;
    const long i = begin_[0] + long(c) % nx, j = begin_[1] + (long(c) / nx) % ny, k = begin_[2] + long(c) / (nx * ny);
    return HealthFault{what, fmt::format("cell ({}, {}, {})", i, j, k), cell_center(i, j, k), value};
  }
  return std::nullopt;
}

void WaterGrid::energy(Ledger& ledger) const {
  const double v = cfg_.h * cfg_.h * cfg_.h;
  double ek = 0, ep = 0;
  const long nx = end_[0] - begin_[0], ny = end_[1] - begin_[1];
  for (std::size_t c = 0; c < alpha_.size(); ++c) {
    const double m = alpha_[c] * rho_[c] * v;
    if (m == 0) continue;
    ek += 0.5 * m * (ux_[c] * ux_[c] + uy_[c] * uy_[c] + uz_[c] * uz_[c]);
    const long i = begin_[0] + long(c) % nx, j = begin_[1] + (long(c) / nx) % ny, k = begin_[2] + long(c) / (nx * ny);
    const Vec3 x = cell_center(i, j, k);
    ep -= m * (gravity_[0] * x[0] + gravity_[1] * x[1] + gravity_[2] * x[2]);
  }
  ledger.add("Ek_water", Ledger::Role::Stored, ek);
  ledger.add("Ep_water", Ledger::Role::Stored, ep);
}

void WaterGrid::history(HistoryRow& row) const {
  row.set("water_mass_kg", local_mass());
  double vol = 0;
  for (double a : alpha_) vol += a;
  row.set("water_volume_m3", vol * cfg_.h * cfg_.h * cfg_.h);
  double pmax = 0;
  for (double p : p_) pmax = std::max(pmax, p);
  row.set("p_max_water_Pa", pmax, HistoryRow::Reduce::Max);
}

void WaterGrid::write_fields(FieldSink& sink) const {
  ImagePiece piece;
  piece.name = "water";
  piece.global_cells = cfg_.cells;
  piece.begin = begin_;
  piece.end = end_;
  piece.origin = cfg_.origin;
  piece.h = cfg_.h;
  piece.cell_data = {{"alpha", {alpha_}},
                     {"density_kg_m3", {rho_}},
                     {"pressure_Pa", {p_}},
                     {"velocity_m_s", {ux_, uy_, uz_}}};
  sink.image(piece);
}

}  // namespace rb::euler
