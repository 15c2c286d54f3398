// riverblock — command-line entry point.
//
//   riverblock                         run the embedded default case (a small dam break)
//   riverblock run [CASE.yaml] [--out DIR] [--restart CHECKPOINT.h5 [--force]] [PETSc options, e.g. -log_view]
//   riverblock check CASE.yaml         validate and print a summary (sizes, stable step, memory)
//   riverblock schema                  print the case-file reference (Markdown)
//   riverblock --help | --version
// Works alone and under `mpirun -n P`. Exit codes: 0 success, 1 run-time error, 2 bad input
// (case file, command line, a refused checkpoint), 3 numerical blow-up (NaN, negative density,
// inverted element), 4 stopped by SIGTERM/SIGINT after writing a checkpoint (docs/checkpoint.md).
#include <petscsys.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/summary.hpp"
#include "app/terrain_setup.hpp"
#include "core/case.hpp"
#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/schema.hpp"
#include "core/stop_signal.hpp"
#include "core/version.hpp"
#include "coupling/cohesive_contact.hpp"
#include "coupling/contact.hpp"
#include "coupling/fsi.hpp"
#include "coupling/terrain_solid.hpp"
#include "euler/water_grid.hpp"
#include "euler/wave_metrics.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/run_outputs.hpp"
#include "lagrange/cohesive.hpp"
#include "lagrange/dam_metrics.hpp"
#include "lagrange/solids.hpp"

namespace {

constexpr int kExitError = 1, kExitInput = 2, kExitNumerical = 3, kExitSignal = 4;

// How to restart / resume a run (`riverblock run` options beyond the case).
struct RestartOptions {
  std::string checkpoint;  ///< --restart FILE ("" : start from t = 0)
  bool force = false;      ///< --force: restart even if the case differs from the checkpoint's
  std::string case_arg;    ///< the CASE argument as given ("" : the embedded default case)
  std::string inject_unstable_step;  ///< hidden test option "STEP:FACTOR" (Driver::inject_unstable_step)
};

// The command that resumes this run from a checkpoint (for the log line after a signal).
std::string resume_prefix(const RestartOptions& o, const std::string& out_dir, int size) {
  std::string c = size > 1 ? fmt::format("mpirun -n {} riverblock run", size) : std::string("riverblock run");
  if (!o.case_arg.empty()) c += " " + o.case_arg;
  return c + " --out " + out_dir + " --restart";
}

// PETSc options start at the first argument that begins with a single '-' followed by a letter
// and is not one of ours; everything from there on is handed to PetscInitialize.
bool is_petsc_option(const std::string& a) {
  // Our own short options (-h, -v) are not PETSc's: `riverblock run -v CASE` once sent CASE to
  // PETSc and silently ran the embedded default case.
  return a.size() > 1 && a[0] == '-' && a[1] != '-' && std::isalpha(static_cast<unsigned char>(a[1])) && a != "-h" &&
         a != "-v";
}

int run_case(const rb::CaseConfig& loaded, const std::string& out_override, bool verbose, const RestartOptions& ro) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  rb::CaseConfig cfg = loaded;
  if (!out_override.empty()) cfg.output.dir = out_override;
  if (rank == 0) rb::io::make_dirs(cfg.output.dir);
  MPI_Barrier(comm);
  rb::init_logging(rank, rank == 0 ? cfg.output.dir + "/riverblock.log" : "", verbose, !ro.checkpoint.empty());
  // From here on SIGTERM/SIGINT only ask the driver to checkpoint and stop (it looks after each
  // step; PETSc's own handlers, installed by PetscInitialize, are replaced for these two).
  rb::install_stop_signal_handlers();
  // Verify the checkpoint before anything is built: a bad one is refused at once (exit code 2).
  std::unique_ptr<rb::io::CheckpointReader> ckpt;
  if (!ro.checkpoint.empty()) {
    const double t0 = MPI_Wtime();
    ckpt = std::make_unique<rb::io::CheckpointReader>(comm, ro.checkpoint);
    const double verify_s = MPI_Wtime() - t0;
    const auto& h = ckpt->header();
    const std::string fp = rb::io::case_fingerprint(cfg);
    if (h.case_fingerprint != fp) {
      const std::string why = fmt::format("written for another case (from {}; case fingerprint {}, this case {})",
                                          h.case_file, h.case_fingerprint, fp);
      if (!ro.force) throw rb::InputError(ro.checkpoint, "", why + "; --force restarts anyway");
      spdlog::warn("restarting from {} although it was {} (--force)", ro.checkpoint, why);
    }
    spdlog::info("restart from {} (verified in {:.2g} s): step {}, t = {:.9g} s, written by riverblock {} on {} "
                 "rank{}{}",
                 ro.checkpoint, verify_s, h.step, h.t, h.program_version, h.ranks, h.ranks > 1 ? "s" : "",
                 h.ranks == size ? "" : " (another rank count: the continuation agrees to round-off, not bitwise)");
  }
  spdlog::info("riverblock {} — case '{}' from {} on {} rank{}", RB_VERSION, cfg.name, cfg.file, size,
               size > 1 ? "s" : "");
  if (!cfg.description.empty()) spdlog::info("  {}", cfg.description);
  spdlog::debug("effective configuration (every default filled in):\n{}", cfg.effective_yaml);
  for (const auto& line : rb::case_summary_lines(cfg)) spdlog::info("  {}", line);

  rb::io::FileOutputs outputs(comm, cfg);
  rb::Driver driver(comm, cfg, outputs);
  // The fixed terrain: contact surface of the blocks and static solid (cut cells) of the water.
  std::optional<rb::lagrange::TerrainMesh> terrain;
  if (!cfg.terrain.empty() && (cfg.euler || cfg.contact)) terrain = rb::build_terrain(cfg);
  std::shared_ptr<rb::euler::WaterGrid> water_grid;
  if (cfg.euler) {
    std::unique_ptr<rb::coupling::TerrainSolid> solid;
    if (terrain && rb::has_water_solid(cfg)) {
      const auto t0 = std::chrono::steady_clock::now();
      // Only the entries that are part of the water's static solid (terrain[i].water_solid).
      solid = std::make_unique<rb::coupling::TerrainSolid>(rb::build_terrain(cfg, rb::TerrainUse::water_solid),
                                                           cfg.euler->h);
      auto water = std::make_shared<rb::euler::WaterGrid>(comm, *cfg.euler, cfg.gravity, solid.get());
      spdlog::info("euler: terrain cut cells sampled in {:.2f} s; open volume {:.6g} m3 of the grid's {:.6g} m3",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), water->open_volume(),
                   double(cfg.euler->cell_count()) * cfg.euler->h * cfg.euler->h * cfg.euler->h);
      driver.add(water);
      water_grid = water;
    } else {
      water_grid = std::make_shared<rb::euler::WaterGrid>(comm, *cfg.euler, cfg.gravity);
      driver.add(water_grid);
    }
    if (size > 1) {
      const rb::euler::RankLayout& l = water_grid->layout();
      if (water_grid->layout_box_imbalance() > 0)
        spdlog::info("euler: {}, balanced on the initial water's active tiles: estimated cost of the busiest rank / "
                     "mean {:.2f} (equal boxes, {}: {:.2f})",
                     l.describe(), l.imbalance(), water_grid->layout_box(), water_grid->layout_box_imbalance());
      else
        spdlog::info("euler: {}, equal boxes (euler.decomposition: box, or euler.active_tiles: false)", l.describe());
    }
    // Impulse-wave heights and arrival times (DESIGN.md §4), from the water's columns.
    driver.add(std::make_shared<rb::euler::WaveMetrics>(comm, water_grid, cfg.metrics.wave));
  }
  std::shared_ptr<rb::lagrange::Solids> solids;
  if (cfg.lagrange) {
    // Blocks owned by the ranks (docs/lagrange.md "Parallel") where every module on them supports
    // it: the blocks, their contact, cohesive interfaces and water coupling do; structures keep
    // every block on rank 0 for now.
    rb::lagrange::SolidsOptions so = rb::lagrange::solids_options(cfg);
    {
      const bool structures = !cfg.lagrange->structures.empty();
      so.distribute = size > 1 && !structures;
      // Each rank's checkpoint holds its copy of every block and its own contact points: such a
      // run continues on the rank count that wrote it.
      if (ckpt && !structures && ckpt->header().ranks != size && std::max(size, ckpt->header().ranks) > 1)
        throw rb::InputError(ro.checkpoint, "",
                             fmt::format("written on {} rank(s) with the blocks owned by the ranks; restart it on {} rank(s) "
                                         "(mpirun -n {})",
                                         ckpt->header().ranks, ckpt->header().ranks, ckpt->header().ranks));
      if (so.distribute)
        spdlog::info("blocks: owned by the {} ranks in slabs of about equal element counts, each rank holding a copy "
                     "of every block", size);
      else if (size > 1)
        spdlog::info("blocks: all on rank 0 of {} (structures are not distributed yet)", size);
    }
    solids = std::make_shared<rb::lagrange::Solids>(comm, *cfg.lagrange, so);
    driver.add(solids);
    if (solids->distributed()) {
      std::vector<long> owned(std::size_t(size), 0);
      owned[std::size_t(rank)] = long(solids->owned_block_count());
      MPI_Allreduce(MPI_IN_PLACE, owned.data(), size, MPI_LONG, MPI_SUM, comm);
      spdlog::info("blocks per rank: {}", fmt::join(owned, ", "));
    }
    if (cfg.lagrange->gravity_ramp > 0)
      spdlog::info("equilibrium stage: gravity ramped as g (1 - cos(pi t / {0:.4g} s)) / 2 until t = {0:.4g} s{1}, then "
                   "the blocks are released (DESIGN.md 2.3)",
                   cfg.lagrange->gravity_ramp,
                   cfg.lagrange->equilibrium_damping > 0
                       ? fmt::format(", kinetic damping c = {:.4g} 1/s", cfg.lagrange->equilibrium_damping)
                       : std::string());
    // Cohesive interfaces of the source rocks' planes: after the solids, before contact (DESIGN.md §2.3).
    std::shared_ptr<rb::lagrange::Cohesive> cohesive;
    {
      const double mu = cfg.contact ? cfg.contact->friction_block_block : rb::ContactConfig{}.friction_block_block;
      std::vector<rb::lagrange::CohesiveLaw> laws;
      bool any = false;
      for (const auto& r : cfg.lagrange->source_rocks) {
        laws.push_back(rb::lagrange::cohesive_law(r, cfg.lagrange->materials[std::size_t(r.material)], mu));
        any = any || (r.cohesion && r.k > 0);
        if (r.cohesion && r.k > 0)
          spdlog::info("cohesive planes of '{}': K = {:.4g} Pa/m, tn0 = {:.4g} Pa, ts0 = {:.4g} Pa, delta_d = {:.3g} m "
                       "(G_c = {:.4g} J/m^2 in mode I); failed planes: contact friction {}",
                       r.name, laws.back().K_Pa_m, laws.back().tn0_Pa, laws.back().ts0_Pa, laws.back().delta_d_m,
                       laws.back().fracture_energy_mode_I(), mu);
      }
      if (any && !(cfg.lagrange->gravity_ramp > 0))
        spdlog::warn("no equilibrium stage (lagrange.equilibrium.gravity_ramp = 0): gravity is applied at once and "
                     "overshoots the static stresses by up to 2x, which can break cohesive planes for a numerical "
                     "reason (docs/cohesive.md)");
      if (any) {
        cohesive = std::make_shared<rb::lagrange::Cohesive>(comm, solids, std::move(laws));
        driver.add(cohesive);
      }
    }
    if (cfg.contact) {
      // After the solids: contact adds its forces and spring stiffness to theirs (DESIGN.md §2.4).
      std::vector<rb::lagrange::StVenantKirchhoff> laws;
      for (const auto& m : cfg.lagrange->materials)
        laws.push_back(rb::lagrange::StVenantKirchhoff::from_young_poisson(m.E, m.nu, m.rho));
      if (!terrain) terrain = rb::build_terrain(cfg);
      spdlog::info("terrain: {} surface(s), {} triangles; contact: penalty factor {}, friction {} (blocks) / {} "
                   "(terrain), restitution {} / {}",
                   cfg.terrain.size(), terrain->triangles(), cfg.contact->penalty_factor,
                   cfg.contact->friction_block_block, cfg.contact->friction_block_terrain,
                   cfg.contact->restitution_block_block, cfg.contact->restitution_block_terrain);
      auto contact = std::make_shared<rb::coupling::Contact>(comm, solids, std::move(laws), *terrain,
                                                             rb::coupling::contact_options(&*cfg.contact));
      // Bonded block pairs are the interfaces' until they fail (coupling/cohesive_contact.hpp).
      if (cohesive) rb::coupling::link_cohesive_contact(*cohesive, contact);
      driver.add(contact);
    }
    if (cfg.coupling && water_grid)  // last: it adds its forces to the water's and the solids' (DESIGN.md §2.4)
      driver.add(std::make_shared<rb::coupling::FsiCoupling>(comm, water_grid, solids, rb::coupling::fsi_options(&*cfg.coupling)));
  }

  rb::io::CheckpointFiles checkpoints(comm, cfg, resume_prefix(ro, cfg.output.dir, size));
  driver.set_checkpoints(&checkpoints);
  if (!ro.inject_unstable_step.empty()) {
    const std::string& v = ro.inject_unstable_step;
    const auto colon = v.find(':');
    long from = -1;
    double factor = 0;
    try {
      from = colon == std::string::npos ? -1 : std::stol(v.substr(0, colon));
      factor = colon == std::string::npos ? 0 : std::stod(v.substr(colon + 1));
    } catch (const std::exception&) {
      from = -1;
    }
    if (from < 0 || !(factor > 0))
      throw rb::InputError("--inject-unstable-step", "", "expected STEP:FACTOR, got '" + v + "'");
    spdlog::warn("fault injection: from step {} on every step is {} x the stable one (--inject-unstable-step)", from,
                 factor);
    driver.inject_unstable_step(from, factor);
  }
  if (ckpt) {
    driver.restart(*ckpt, ro.checkpoint);
    ckpt.reset();  // closed before this run may replace the file
  }
  // The run's summary (summary.json, summary.csv) and, at a regular end, the landslide dam
  // (docs/outputs.md). Collective.
  auto write_summary = [&](const rb::RunSummary& s, bool with_dam) {
    rb::io::RunFacts facts;
    facts.case_name = cfg.name;
    facts.steps = s.steps;
    facts.t_s = s.t;
    facts.wall_s = s.wall_s;
    facts.stop_reason = s.stop_reason;
    facts.module_wall_s = s.module_wall_s;
    facts.ranks = size;
    const double rss = rb::io::peak_rss_bytes();
    MPI_Reduce(&rss, &facts.peak_rss_max_bytes, 1, MPI_DOUBLE, MPI_MAX, 0, comm);
    MPI_Reduce(&rss, &facts.peak_rss_sum_bytes, 1, MPI_DOUBLE, MPI_SUM, 0, comm);
    if (with_dam && cfg.metrics.dam && solids) {
      // Distributed blocks: every rank holds every block; rank 0's copy alone is binned.
      static const rb::lagrange::BlockMesh no_blocks;
      const rb::lagrange::DamMap dam = rb::lagrange::dam_map(
          comm, solids->distributed() && rank != 0 ? no_blocks : solids->mesh(), *cfg.metrics.dam);
      if (rank == 0) {
        rb::io::write_dam_files(cfg.output.dir, dam);
        const rb::lagrange::DamSummary d = rb::lagrange::dam_summary(dam);
        facts.dam = rb::io::RunFacts::Dam{d.length_m, d.width_m, d.height_m, d.volume_in_river_m3, dam.volume_blocks};
        spdlog::info("landslide dam: length {:.4g} m, width {:.4g} m, height {:.4g} m, {:.6g} m3 of blocks in the river "
                     "region (dam_height_map.csv, dam_profile.csv)",
                     d.length_m, d.width_m, d.height_m, d.volume_in_river_m3);
      }
    }
    outputs.write_summary(facts);
  };
  const double run_start = MPI_Wtime();
  rb::RunSummary s;
  try {
    s = driver.run();
  } catch (const rb::NumericalError& e) {
    // Raised on every rank alike: the summary of the rows so far (a sweep sees why a case ended),
    // without the dam of a faulty state; then the error goes on to main.
    rb::RunSummary failed;
    if (const rb::io::ColumnRecord* t = outputs.summary().column("t_s")) failed.t = t->last;
    if (const rb::io::ColumnRecord* n = outputs.summary().column("step")) failed.steps = long(n->last);
    failed.wall_s = MPI_Wtime() - run_start;
    failed.stop_reason = std::string("numerical blow-up: ") + e.what();
    write_summary(failed, false);
    throw;
  }
  spdlog::info("stopped: {} after {} steps at t = {:.6g} s ({:.2f} s wall)", s.stop_reason, s.steps, s.t, s.wall_s);
  if (s.steps > 0) spdlog::info("energy balance error at the end: {:.3e} of the largest ledger term", s.energy_error_rel);
  write_summary(s, true);
  spdlog::info("results in {}/ : open water.pvd / blocks.pvd / terrain.pvd in ParaView; history.csv, history.h5, state.h5, summary.json",
               std::filesystem::absolute(cfg.output.dir).lexically_normal().string());
  return s.stop_signal != 0 ? kExitSignal : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> ours{argv[0]};
  std::vector<char*> petsc_argv{argv[0]};
  {
    int i = 1;
    for (; i < argc && !is_petsc_option(argv[i]); ++i) ours.emplace_back(argv[i]);
    for (; i < argc; ++i) petsc_argv.push_back(argv[i]);
  }

  CLI::App app{"riverblock — rock avalanche into a river: Eulerian water (VOF) + Lagrangian rock blocks, "
               "explicit, MPI-parallel. Docs: docs/getting-started.md"};
  app.set_version_flag("--version", std::string("riverblock ") + RB_VERSION);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug messages on the console too");
  std::string run_case_file, run_out, check_case_file;
  auto* run = app.add_subcommand("run", "run a case (no CASE: the embedded default case); PETSc options may follow");
  run->add_option("case", run_case_file, "case file (YAML)")->check(CLI::ExistingFile);
  run->add_option("--out", run_out, "output folder (overrides output.dir)");
  RestartOptions restart;
  auto* restart_opt =
      run->add_option("--restart", restart.checkpoint, "continue from this checkpoint (e.g. OUT/checkpoint.h5)")
          ->check(CLI::ExistingFile);
  run->add_flag("--force", restart.force, "with --restart: accept a checkpoint written for a different case")
      ->needs(restart_opt);
  // Fault injection for the numerical-fault tests (docs/robustness.md); not in --help.
  run->add_option("--inject-unstable-step", restart.inject_unstable_step, "STEP:FACTOR")->group("");
  auto* check = app.add_subcommand("check", "validate a case and print a summary");
  check->add_option("case", check_case_file, "case file (YAML)")->required();
  auto* schema = app.add_subcommand("schema", "print the case-file reference (Markdown)");
  auto* defcase = app.add_subcommand("default-case", "print the embedded default case (YAML)");
  app.require_subcommand(0, 1);
  for (auto* sub : {run, check}) sub->fallthrough();  // -v/--verbose after the subcommand too: `riverblock run -v CASE`

  try {
    std::vector<std::string> rev(ours.rbegin(), ours.rend() - 1);
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitInput;
  }

  if (schema->parsed()) {
    std::fputs(rb::schema_markdown(rb::case_schema()).c_str(), stdout);
    return 0;
  }
  if (defcase->parsed()) {
    std::fputs(rb::default_case_yaml(), stdout);
    return 0;
  }
  if (check->parsed()) {
    try {
      const rb::CaseConfig cfg = rb::load_case(check_case_file);
      std::printf("%s: valid case '%s'\n", check_case_file.c_str(), cfg.name.c_str());
      for (const auto& line : rb::case_summary_lines(cfg)) std::printf("  %s\n", line.c_str());
      return 0;
    } catch (const rb::InputError& e) {
      std::fprintf(stderr, "riverblock: error: %s\n", e.what());
      return kExitInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "riverblock: error: %s\n", e.what());
      return kExitError;
    }
  }

  // run (explicitly or by default). A case file among the PETSc options means the options came
  // first: say so rather than run the embedded default case.
  if (run_case_file.empty())
    for (std::size_t i = 1; i < petsc_argv.size(); ++i) {
      const std::string a = petsc_argv[i];
      if (a.size() > 5 && (a.ends_with(".yaml") || a.ends_with(".yml"))) {
        std::fprintf(stderr, "riverblock: error: '%s' follows the PETSc option '%s': give the case file first "
                     "(riverblock run CASE [--out DIR] [PETSc options])\n", a.c_str(), petsc_argv[1]);
        return kExitInput;
      }
    }
  int pargc = int(petsc_argv.size());
  char** pargv = petsc_argv.data();
  if (PetscInitialize(&pargc, &pargv, nullptr, nullptr) != 0) {
    std::fprintf(stderr, "riverblock: error: PETSc/MPI initialisation failed\n");
    return kExitError;
  }
  int rank = 0, size = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  int rc = 0;
  try {
    const rb::CaseConfig cfg = run_case_file.empty() ? rb::parse_case(rb::default_case_yaml(), "<embedded default case>")
                                                     : rb::load_case(run_case_file);
    restart.case_arg = run_case_file;
    rc = run_case(cfg, run_out, verbose, restart);
  } catch (const rb::InputError& e) {
    // Every rank read the same file and failed the same way: report once, exit cleanly.
    if (rank == 0) std::fprintf(stderr, "riverblock: error: %s\n", e.what());
    rc = kExitInput;
  } catch (const rb::NumericalError& e) {
    // Raised collectively by the driver on every rank.
    if (rank == 0) {
      spdlog::error("{}", e.what());
      std::fprintf(stderr, "riverblock: error: %s\n", e.what());
    }
    rc = kExitNumerical;
  } catch (const std::exception& e) {
    // May have happened on this rank only: report it here, then abort every rank.
    std::fprintf(stderr, "riverblock: error (rank %d): %s\n", rank, e.what());
    std::fflush(stderr);
    if (size > 1) MPI_Abort(PETSC_COMM_WORLD, kExitError);
    rc = kExitError;
  }
  spdlog::shutdown();
  PetscFinalize();
  return rc;
}
