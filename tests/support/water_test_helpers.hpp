// riverblock tests — helpers of the Euler-water tests (header only): a wall-bounded grid, MPI
// reductions, and the driver's step loop without outputs.
#pragma once

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <map>
#include <string>

#include "core/case.hpp"
#include "core/ledger.hpp"
#include "euler/water_grid.hpp"

namespace rb::test {

/// A grid of `cells` cubes of side h [m] at the origin, walls all round, water of sound speed c0
/// [m/s], `samples` sub-cell samples per axis; no water yet.
inline rb::EulerConfig water_grid_config(rb::Int3 cells, double h, double c0, int samples = 4) {
  rb::EulerConfig e;
  e.origin = {0, 0, 0};
  e.cells = cells;
  e.h = h;
  e.samples = samples;
  e.material.c0 = c0;
  for (auto& b : e.boundaries) b = rb::BoundaryKind::Wall;
  return e;
}

inline double sum_all(double v) {
  double s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return s;
}
inline double max_all(double v) {
  double s = 0;
  MPI_Allreduce(&v, &s, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return s;
}

/// The water's energy ledger summed over the ranks: its balance (stores and dissipation minus
/// work, constant when the ledger closes) and each term by name [J].
struct LedgerSums {
  double total = 0;
  std::map<std::string, double> terms;
  double operator[](const std::string& name) const {
    const auto it = terms.find(name);
    return it == terms.end() ? 0.0 : it->second;
  }
};
inline LedgerSums ledger_sums(const rb::euler::WaterGrid& w) {
  rb::Ledger l;
  w.energy(l);
  LedgerSums r;
  for (const auto& term : l.terms()) {
    const double v = sum_all(term.value);
    r.terms[term.name] = v;
    r.total += term.role == rb::Ledger::Role::Work ? -v : v;
  }
  return r;
}

/// The driver's loop without outputs: dt = f · global stable bound, growth ≤ 1.1 per step; a
/// health fault fails the test (fatally) with its quantity, place, step and value.
struct WaterRunner {
  rb::euler::WaterGrid& w;
  double cfl = 0.9, t = 0, dt_prev = 0;
  long steps = 0;
  void step() {
    double dt = -max_all(-w.stable_step().dt) * cfl;  // global min
    if (dt_prev > 0) dt = std::min(dt, 1.1 * dt_prev);
    rb::StepContext s;
    s.step = steps, s.t = t, s.dt_prev = dt_prev, s.dt = dt;
    w.advance(s);
    const auto fault = w.check_health();
    ASSERT_FALSE(fault.has_value()) << fault->quantity << " at " << fault->where << " step " << steps << " value "
                                    << fault->value;
    t += dt, dt_prev = dt, ++steps;
  }
  void until(double t_end) {
    while (t < t_end && !::testing::Test::HasFatalFailure()) step();
  }
};

}  // namespace rb::test
