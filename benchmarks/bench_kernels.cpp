// riverblock — kernel benchmarks (Google Benchmark). Figures of merit:
//   hex8 internal forces: elements per second (2×2×2 Gauss, St Venant–Kirchhoff), per instruction set
//   EOS kernel: cells per second
//   Euler step (Lagrange + remap, dam break 96 x 4 x 96 cells): cell updates per second
//   Euler step on a 64³ and a 96³ box half filled with water (issue #3's figure of merit)
//   contact: narrow-phase pair evaluations per second (and contact points per second) of a pile of
//   (k+1)³ touching 1 m blocks on a plane, 10³ and about 10⁴ blocks (issue #4's figure of merit)
//   cohesive interfaces: points per second of a bonded rock of (k+1)³ blocks, and their cost per
//   step over the cost of the elements they join (issue #5 item 7: at most 1)
// Run: cmake --build build --target benchmarks   (start-up excluded by the framework)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include <petscsys.h>

#include "coupling/contact.hpp"
#include "lagrange/cohesive.hpp"
#include "euler/eos.hpp"
#include "euler/water_grid.hpp"
#include "lagrange/block_mesh.hpp"
#include "lagrange/hex8.hpp"

namespace {

void BM_hex8_internal_forces(benchmark::State& state) {
  using namespace rb::lagrange;
  rb::SourceRockConfig cfg;
  cfg.size = {10, 10, 10};
  cfg.k = state.range(0) - 1;  // (k+1)^3 single-element blocks
  cfg.m = 1;
  cfg.material = 0;
  BlockMesh mesh;
  mesh.add_source_rock(cfg);
  for (auto& z : mesh.z) z *= 1.001;  // a small strain so the kernel does real work
  const auto law = StVenantKirchhoff::from_young_poisson(10e9, 0.25, 2500);
  const Hex8Reference ref({mesh.X, mesh.Y, mesh.Z}, mesh.hex);
  std::vector<double> fx(mesh.nodes()), fy(mesh.nodes()), fz(mesh.nodes());
  const ElementRange all{0, rb::Index(mesh.elements())};
  Hex8ForceOptions opt;
  opt.isa = static_cast<Hex8Isa>(state.range(1));
  if (!hex8_isa_available(opt.isa)) {
    state.SkipWithError("this CPU lacks the instruction set");
    return;
  }
  state.SetLabel(hex8_isa_name(opt.isa));
  for (auto _ : state) {
    auto r = internal_forces(ref, mesh.hex, law, all, {mesh.x, mesh.y, mesh.z}, {fx, fy, fz}, opt);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(fx.data());
  }
  state.counters["elements/s"] =
      benchmark::Counter(double(mesh.elements()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
// Second argument: the kernel variant (Hex8Isa: 0 automatic, 1 baseline SSE2, 2 AVX2, 3 AVX-512F).
BENCHMARK(BM_hex8_internal_forces)->ArgsProduct({{10, 20}, {1, 2, 3}});

void BM_eos_kernel(benchmark::State& state) {
  const rb::euler::MieGruneisen eos{1000, 1500, 1.79, 1.65, 0};
  const std::size_t n = std::size_t(state.range(0));
  std::vector<double> rho(n), e(n, 1e3), p(n), c(n);
  for (std::size_t i = 0; i < n; ++i) rho[i] = 1000 + double(i % 100);
  for (auto _ : state) {
    auto r = rb::euler::eos_kernel(eos, rho, e, p, c);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["cells/s"] = benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_eos_kernel)->Arg(1 << 16);

// The timed loop of the Euler benchmarks: steps at 0.9 of the stable bound, cell updates per second.
void time_steps(benchmark::State& state, rb::euler::WaterGrid& w, rb::Index cells) {
  rb::StepContext s;
  for (auto _ : state) {
    s.dt = 0.9 * w.stable_step().dt;
    w.advance(s);
    s.t += s.dt, s.dt_prev = s.dt, ++s.step;
  }
  state.counters["cells/s"] = benchmark::Counter(double(cells) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["active/s"] =
      benchmark::Counter(double(w.active_cells()) * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_euler_step(benchmark::State& state) {
  rb::EulerConfig e;
  e.origin = {0, 0, 0};
  e.cells = {96, 4, 96};
  e.h = 0.006;
  e.material.c0 = 30;
  for (auto& b : e.boundaries) b = rb::BoundaryKind::Wall;
  e.water.push_back({rb::WaterRegion::Type::Box, {0, 0, 0}, {0.2, 0.024, 0.4}, 0});
  e.active_tiles = state.range(0) != 0;
  rb::euler::WaterGrid w(PETSC_COMM_SELF, e, {0, 0, -9.81});
  time_steps(state, w, e.cell_count());
}
// Arg: active tiles off (0) / on (1). cells/s counts every cell of the grid (the effective rate).
BENCHMARK(BM_euler_step)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Issue #3's figure of merit: an n³ box half filled with still water (a pool), c0 = 1500 m/s,
// after a first step; cell updates per second on one core.
void BM_euler_box_half_full(benchmark::State& state) {
  const long n = state.range(0);
  rb::EulerConfig e;
  e.origin = {0, 0, 0};
  e.cells = {n, n, n};
  e.h = 0.01;
  for (auto& b : e.boundaries) b = rb::BoundaryKind::Wall;
  e.water.push_back({rb::WaterRegion::Type::Below, {}, {}, 0.01 * double(n) * double(state.range(2)) / 100.0});
  e.active_tiles = state.range(1) != 0;
  rb::euler::WaterGrid w(PETSC_COMM_SELF, e, {0, 0, -9.81});
  w.set_face_velocity([](const rb::Vec3& x, int d) { return d == 0 ? 0.1 * std::sin(10 * x[1]) : 0.0; });
  time_steps(state, w, e.cell_count());
}
// Args: n, active tiles off/on, water depth in % of the box height (50: issue #3's half-full box;
// 10: a river-like grid that is mostly void).
BENCHMARK(BM_euler_box_half_full)
    ->Args({64, 0, 50})->Args({64, 1, 50})->Args({96, 0, 50})->Args({96, 1, 50})->Args({96, 0, 10})->Args({96, 1, 10})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);

// A cube of n³ single-element 1 m blocks resting on z = 0 (the source-rock generator with k = n − 1),
// each block scaled by `factor` about its own centre: > 1 makes neighbouring faces overlap, < 1 opens
// them.
rb::lagrange::BlockMesh unit_block_cube(long n, double factor) {
  rb::SourceRockConfig cfg;
  cfg.size = {double(n), double(n), double(n)};
  cfg.center = {0, 0, 0.5 * double(n)};
  cfg.k = n - 1;
  cfg.m = 1;
  cfg.material = 0;
  rb::lagrange::BlockMesh mesh;
  mesh.add_source_rock(cfg);
  for (std::size_t b = 0; b < mesh.blocks(); ++b) {
    double c[3] = {0, 0, 0};
    for (int a = 0; a < 8; ++a) {
      const auto id = std::size_t(8 * b + std::size_t(a));
      c[0] += mesh.x[id] / 8, c[1] += mesh.y[id] / 8, c[2] += mesh.z[id] / 8;
    }
    for (int a = 0; a < 8; ++a) {
      const auto id = std::size_t(8 * b + std::size_t(a));
      mesh.x[id] = c[0] + factor * (mesh.x[id] - c[0]);
      mesh.y[id] = c[1] + factor * (mesh.y[id] - c[1]);
      mesh.z[id] = c[2] + factor * (mesh.z[id] - c[2]);
    }
  }
  return mesh;
}

// Contact search and forces of a cube of (k+1)³ unit blocks, each blown up by 1e-4 about its
// centre so that every face touches its neighbours' (and the bottom layer the ground): every
// block pair across a face, an edge or a corner is a narrow-phase evaluation. Only the contact
// phase is timed (the element forces are BM_hex8_internal_forces).
void BM_contact_pile(benchmark::State& state) {
  using namespace rb::lagrange;
  const long n = state.range(0);
  const BlockMesh mesh = unit_block_cube(n, 1.0001);
  const auto law = StVenantKirchhoff::from_young_poisson(10e9, 0.25, 2500);
  auto solids = std::make_shared<Solids>(PETSC_COMM_SELF, mesh, std::vector{law});
  PlaneParams p;
  p.half_size = {double(n), double(n)};
  rb::coupling::Contact contact(PETSC_COMM_SELF, solids, std::vector{law}, make_plane(p));
  rb::StepContext s;
  s.dt = s.dt_prev = 1e-5;
  // One evaluation first: it builds the Verlet lists (rebuilt only when a node has moved half the
  // skin) and finds every point's history by the full sort; the timed steps are the steady state.
  contact.compute_forces(s);
  double pairs = 0, points = 0;
  for (auto _ : state) {
    contact.compute_forces(s);
    pairs += double(contact.stats().pair_evaluations);
    points += double(contact.stats().points);
  }
  state.counters["blocks"] = double(mesh.blocks());
  state.counters["pairs/s"] = benchmark::Counter(pairs, benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(points, benchmark::Counter::kIsRate);
  state.counters["pairs/step"] = pairs / double(state.iterations());
}
BENCHMARK(BM_contact_pile)->Arg(10)->Arg(22)->Unit(benchmark::kMillisecond);

// A bonded source rock of (k+1)³ single-element 1 m blocks, every face between two blocks joined
// by a cohesive interface (4 points per face pair), each block shrunk by 1e-4 about its centre so
// that every interface opens by 1e-4 m and carries a bonded tension (K δ = 0.4 MPa, below the
// 0.8 MPa strength: the state does not change). Timed:
// the interfaces' evaluation (Cohesive::compute_forces), and in the same run the hexahedron kernel
// over the elements they join; the counter cost_over_elements is the ratio of the two per step.
void BM_cohesive_interfaces(benchmark::State& state) {
  using namespace rb::lagrange;
  const BlockMesh mesh = unit_block_cube(state.range(0), 0.9999);
  const auto law = StVenantKirchhoff::from_young_poisson(10e9, 0.25, 2500);
  auto solids = std::make_shared<Solids>(PETSC_COMM_SELF, mesh, std::vector{law});
  CohesiveLaw cl;
  cl.K_Pa_m = 10e9 / 2.5;
  Cohesive coh(PETSC_COMM_SELF, solids, std::vector{cl});
  rb::StepContext s;
  s.dt = s.dt_prev = 1e-5;
  coh.compute_forces(s);
  const Hex8Reference ref({mesh.X, mesh.Y, mesh.Z}, mesh.hex);
  std::vector<double> fx(mesh.nodes()), fy(mesh.nodes()), fz(mesh.nodes());
  const ElementRange all{0, rb::Index(mesh.elements())};
  double t_coh = 0, t_el = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    coh.compute_forces(s);
    const auto t1 = std::chrono::steady_clock::now();
    auto r = internal_forces(ref, mesh.hex, law, all, {mesh.x, mesh.y, mesh.z}, {fx, fy, fz}, Hex8ForceOptions{});
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(fx.data());
    t_coh += std::chrono::duration<double>(t1 - t0).count(), t_el += std::chrono::duration<double>(t2 - t1).count();
  }
  if (coh.stats().points_damaged + coh.stats().points_failed != 0) state.SkipWithError("interfaces damaged");
  const double iters = double(state.iterations());
  state.counters["blocks"] = double(mesh.blocks());
  state.counters["points"] = double(coh.stats().points);
  state.counters["points/s"] = benchmark::Counter(double(coh.stats().points) * iters / t_coh);
  state.counters["us_interfaces"] = 1e6 * t_coh / iters;
  state.counters["us_elements"] = 1e6 * t_el / iters;
  state.counters["cost_over_elements"] = t_coh / t_el;
}
BENCHMARK(BM_cohesive_interfaces)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  PetscFinalize();
  return 0;
}
