// riverblock — command-line entry point.
//
//   riverblock                         run the embedded default case (a small dam break)
//   riverblock run [CASE.yaml] [--out DIR] [PETSc options, e.g. -log_view]
//   riverblock check CASE.yaml         validate and print a summary (sizes, stable step, memory)
//   riverblock schema                  print the case-file reference (Markdown)
//   riverblock --help | --version
// Works alone and under `mpirun -n P`. Exit codes: 0 success, 1 run-time error, 2 bad input
// (case file, command line), 3 numerical blow-up (NaN, negative density, inverted element).
#include <petscsys.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <string>
#include <vector>

#include "app/summary.hpp"
#include "core/case.hpp"
#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/schema.hpp"
#include "core/version.hpp"
#include "euler/water_grid.hpp"
#include "io/atomic_file.hpp"
#include "io/run_outputs.hpp"
#include "lagrange/solids.hpp"

namespace {

constexpr int kExitError = 1, kExitInput = 2, kExitNumerical = 3;

// PETSc options start at the first argument that begins with a single '-' followed by a letter
// and is not one of ours; everything from there on is handed to PetscInitialize.
bool is_petsc_option(const std::string& a) {
  return a.size() > 1 && a[0] == '-' && a[1] != '-' && std::isalpha(static_cast<unsigned char>(a[1])) && a != "-h";
}

int run_case(const rb::CaseConfig& loaded, const std::string& out_override, bool verbose) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  rb::CaseConfig cfg = loaded;
  if (!out_override.empty()) cfg.output.dir = out_override;
  if (rank == 0) rb::io::make_dirs(cfg.output.dir);
  MPI_Barrier(comm);
  rb::init_logging(rank, rank == 0 ? cfg.output.dir + "/riverblock.log" : "", verbose);
  spdlog::info("riverblock {} — case '{}' from {} on {} rank{}", RB_VERSION, cfg.name, cfg.file, size,
               size > 1 ? "s" : "");
  if (!cfg.description.empty()) spdlog::info("  {}", cfg.description);
  spdlog::debug("effective configuration (every default filled in):\n{}", cfg.effective_yaml);
  for (const auto& line : rb::case_summary_lines(cfg)) spdlog::info("  {}", line);

  rb::io::FileOutputs outputs(comm, cfg);
  rb::Driver driver(comm, cfg, outputs);
  if (cfg.euler) driver.add(std::make_shared<rb::euler::WaterGrid>(comm, *cfg.euler, cfg.gravity));
  if (cfg.lagrange)
    driver.add(std::make_shared<rb::lagrange::Solids>(comm, *cfg.lagrange, rb::lagrange::solids_options(cfg)));

  const rb::RunSummary s = driver.run();
  spdlog::info("stopped: {} after {} steps at t = {:.6g} s ({:.2f} s wall)", s.stop_reason, s.steps, s.t, s.wall_s);
  if (s.steps > 0) spdlog::info("energy balance error at the end: {:.3e} of the largest ledger term", s.energy_error_rel);
  spdlog::info("results in {}/ : open water.pvd / blocks.pvd in ParaView; history.csv, history.h5, state.h5",
               std::filesystem::absolute(cfg.output.dir).lexically_normal().string());
  return 0;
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
  auto* check = app.add_subcommand("check", "validate a case and print a summary");
  check->add_option("case", check_case_file, "case file (YAML)")->required();
  auto* schema = app.add_subcommand("schema", "print the case-file reference (Markdown)");
  auto* defcase = app.add_subcommand("default-case", "print the embedded default case (YAML)");
  app.require_subcommand(0, 1);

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

  // run (explicitly or by default)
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
    rc = run_case(cfg, run_out, verbose);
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
