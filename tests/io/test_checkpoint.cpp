// Checkpoint and restart (io/checkpoint.hpp, docs/checkpoint.md), in one process:
//  * a run interrupted by a checkpoint and continued from it in new modules ends in exactly the
//    state of the uninterrupted run (water, solids, blocks in contact with each other and a
//    slope, with friction, and bonded blocks breaking into contact), on this run's rank count, and a
//    checkpoint of 2 ranks continued on 1 rank agrees to round-off;
//  * a fault injected while a checkpoint is committed leaves the previous one, which restarts;
//  * a truncated, bit-flipped or foreign file is refused with a one-line error naming it;
//  * a stop signal writes a checkpoint and stops the run; a module without checkpoint support
//    turns checkpoints off with a message instead of failing the run; the wall-clock interval
//    writes checkpoints and keeps the previous one.
// The command-line tests (kill -9, SIGTERM/SIGINT, damaged files, another case) are
// tests/app/checkpoint_cli.sh.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/case.hpp"
#include "core/driver.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "coupling/cohesive_contact.hpp"
#include "coupling/contact.hpp"
#include "coupling/fsi.hpp"
#include "euler/water_grid.hpp"
#include "io/checkpoint.hpp"
#include "io/run_outputs.hpp"
#include "lagrange/cohesive.hpp"
#include "lagrange/solids.hpp"
#include "app/terrain_setup.hpp"

namespace fs = std::filesystem;

namespace {

int rank_of(MPI_Comm c) {
  int r = 0;
  MPI_Comm_rank(c, &r);
  return r;
}
int size_of(MPI_Comm c) {
  int s = 0;
  MPI_Comm_size(c, &s);
  return s;
}

// A folder of this test and rank count (tests on 1 and 2 ranks run at the same time).
std::string dir(const std::string& name, MPI_Comm comm = MPI_COMM_WORLD) {
  const std::string d =
      (fs::temp_directory_path() / ("rb_test_checkpoint_np" + std::to_string(size_of(MPI_COMM_WORLD)))).string() +
      "/" + name + "_c" + std::to_string(size_of(comm));
  if (rank_of(comm) == 0) fs::remove_all(d);
  MPI_Barrier(comm);
  return d;
}

// A small dam break (water sloshing in a closed box, an open top) and a few elastic blocks
// under gravity with bulk viscosity; 60 steps, checkpoints every 25 steps.
const char* kWaterCase = R"(
case: {name: ckpt_water}
time: {end_time: 1.0, max_steps: 60}
output: {history_interval: 0, field_interval: 0.01, checkpoint_step_interval: 25, checkpoint_at_end: false}
euler:
  origin: [0, 0, 0]
  cells: [16, 4, 16]
  h: 0.025
  material: {c0: 30}
  boundaries: {z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.15, 0.1, 0.3]}
)";

const char* kSolidsCase = R"(
case: {name: ckpt_solids}
time: {end_time: 1.0, max_steps: 60}
output: {history_interval: 0, field_interval: 0.0, checkpoint_step_interval: 25, checkpoint_at_end: false}
lagrange:
  materials:
    - {name: rock, E: 1.0e9, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [2, 2, 2], center: [0, 0, 5], rotation: [10, 20, 30], k: 1, m: 2}
)";

// Eight 0.5 m blocks (a 1 m cube cut once per axis, no cohesion) resting 2 mm deep on a 30°
// slope, spun and pushed by CaseRun, sliding and tumbling with friction and contact damping; a
// Verlet skin of 2 mm makes the lists rebuild often. 240 steps (the stiffness memory's hold of
// 100 steps runs out), checkpoints every 100.
const char* kContactCase = R"(
case: {name: ckpt_contact}
time: {end_time: 1.0, max_steps: 240}
output: {history_interval: 0, field_interval: 0.0, checkpoint_step_interval: 100, checkpoint_at_end: false}
lagrange:
  materials:
    - {name: rock, E: 1.0e8, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [1, 1, 1], center: [0.249, 0, 0.4313], rotation: [0, 30, 0], k: 1, m: 2,
       cohesion: false}
terrain:
  - {type: plane, point: [0, 0, 0], normal: [0.5, 0, 0.8660254], half_length_u: 5, half_length_v: 5}
contact: {penalty_factor: 0.1, friction_block_block: 0.3, friction_block_terrain: 0.3, restitution_block_block: 0.5,
          restitution_block_terrain: 0.5, skin: 0.002}
)";

// A 6 cm block (2 x 2 x 2 elements), spun and pushed by CaseRun, half in the water of a small
// tank: the water-block coupling (coupling/fsi.hpp) is active at the checkpoint.
const char* kFsiCase = R"(
case: {name: ckpt_fsi}
time: {end_time: 1.0, max_steps: 60}
output: {history_interval: 0, field_interval: 0.0, checkpoint_step_interval: 25, checkpoint_at_end: false}
euler:
  origin: [0, 0, 0]
  cells: [16, 4, 16]
  h: 0.025
  material: {c0: 30}
  boundaries: {z_max: open}
  water:
    - {type: box, min: [0, 0, 0], max: [0.4, 0.1, 0.2]}
lagrange:
  materials:
    - {name: rock, E: 1.0e8, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [0.06, 0.06, 0.06], center: [0.21, 0.052, 0.2], rotation: [5, 10, 0], k: 0, m: 2}
)";

// One run: the case's modules, file outputs and checkpoints on `comm`.
struct CaseRun {
  rb::CaseConfig cfg;
  std::unique_ptr<rb::io::FileOutputs> out;
  std::unique_ptr<rb::Driver> driver;
  std::unique_ptr<rb::io::CheckpointFiles> store;
  std::shared_ptr<rb::euler::WaterGrid> water;
  std::shared_ptr<rb::lagrange::Solids> solids;
  std::shared_ptr<rb::lagrange::Cohesive> cohesive;
  std::shared_ptr<rb::coupling::Contact> contact;
  std::shared_ptr<rb::coupling::FsiCoupling> fsi;

  CaseRun(MPI_Comm comm, const char* yaml, const std::string& out_dir, long max_steps = 60) {
    cfg = rb::parse_case(yaml, "<test>");
    cfg.output.dir = out_dir;
    cfg.output.progress_interval = 1e9;
    cfg.time.max_steps = max_steps;
    if (rank_of(comm) == 0) fs::create_directories(out_dir);
    MPI_Barrier(comm);
    out = std::make_unique<rb::io::FileOutputs>(comm, cfg);
    driver = std::make_unique<rb::Driver>(comm, cfg, *out);
    if (cfg.euler) {
      water = std::make_shared<rb::euler::WaterGrid>(comm, *cfg.euler, cfg.gravity);
      driver->add(water);
    }
    if (cfg.lagrange) {
      solids = std::make_shared<rb::lagrange::Solids>(comm, *cfg.lagrange, rb::lagrange::solids_options(cfg));
      // Spin and a held node, so that velocities, stresses, bulk viscosity and reaction work
      // all evolve.
      auto x = solids->positions();
      auto v = solids->velocities();
      for (std::size_t n = 0; n < x.x.size(); ++n) {
        v.x[n] = -3.0 * x.y[n] + 0.1;
        v.y[n] = 3.0 * x.x[n];
        v.z[n] = 0.5 * x.x[n];
      }
      if (solids->n_nodes() > 0) solids->constrain(0, rb::lagrange::kFixZ, {0, 0, 0});
      solids->evaluate_state();
      driver->add(solids);
      bool bonded = false;
      for (const auto& r : cfg.lagrange->source_rocks) bonded = bonded || (r.cohesion && r.k > 0);
      if (bonded) {  // as src/app/main.cpp builds it
        std::vector<rb::lagrange::CohesiveLaw> laws;
        const double mu = cfg.contact ? cfg.contact->friction_block_block : 0.2;
        for (const auto& r : cfg.lagrange->source_rocks)
          laws.push_back(rb::lagrange::cohesive_law(r, cfg.lagrange->materials[std::size_t(r.material)], mu));
        cohesive = std::make_shared<rb::lagrange::Cohesive>(comm, solids, std::move(laws));
        driver->add(cohesive);
      }
      if (cfg.contact) {  // as src/app/main.cpp builds it
        std::vector<rb::lagrange::StVenantKirchhoff> laws;
        for (const auto& m : cfg.lagrange->materials)
          laws.push_back(rb::lagrange::StVenantKirchhoff::from_young_poisson(m.E, m.nu, m.rho));
        contact = std::make_shared<rb::coupling::Contact>(comm, solids, std::move(laws), rb::build_terrain(cfg),
                                                          rb::coupling::contact_options(&*cfg.contact));
        if (cohesive) rb::coupling::link_cohesive_contact(*cohesive, contact);
        driver->add(contact);
      }
      if (cfg.coupling && water) {  // as src/app/main.cpp builds it
        fsi = std::make_shared<rb::coupling::FsiCoupling>(comm, water, solids, rb::coupling::fsi_options(&*cfg.coupling));
        driver->add(fsi);
      }
    }
    store = std::make_unique<rb::io::CheckpointFiles>(comm, cfg, "riverblock run --restart");
    driver->set_checkpoints(store.get());
  }
  void restart(MPI_Comm comm, const std::string& file) {
    rb::io::CheckpointReader r(comm, file);
    driver->restart(r, file);
  }
};

// Every evolving array of the modules on this rank.
std::vector<std::vector<double>> state_of(const CaseRun& r) {
  std::vector<std::vector<double>> s;
  if (r.water) {
    s.push_back(r.water->alpha());
    s.push_back(r.water->rho());
    s.push_back(r.water->pressure());
    for (int d = 0; d < 3; ++d) s.push_back(r.water->face_velocity(d));
  }
  if (r.solids) {
    const rb::lagrange::Solids& solids = *r.solids;
    const rb::lagrange::ConstVec3Spans x = solids.positions(), v = solids.velocities();
    for (auto sp : {x.x, x.y, x.z, v.x, v.y, v.z}) s.emplace_back(sp.begin(), sp.end());
  }
  if (r.cohesive) {
    const rb::lagrange::Cohesive& c = *r.cohesive;
    s.emplace_back(c.damage().begin(), c.damage().end());
    s.emplace_back(c.traction_n().begin(), c.traction_n().end());
    s.push_back({double(c.stats().pairs_released), c.stats().damage_J, c.stats().stored_J});
  }
  if (r.fsi) {
    const rb::Vec3 F = r.fsi->force_on_solids();
    s.push_back({F[0], F[1], F[2], r.fsi->leak_volume()});
  }
  if (r.contact) {
    const rb::coupling::Contact& c = *r.contact;
    const rb::coupling::ContactStats& st = c.stats();
    s.push_back({c.penalty_energy(), c.friction_dissipation(), c.damping_dissipation(), double(st.points),
                 double(st.points_block_block), double(st.rebuilds), st.max_depth_m, st.area_block_terrain_m2});
  }
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A dataset of an HDF5 file, whole (serial read).
std::vector<double> read_dataset(const std::string& file, const std::string& path) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  const hid_t ds = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << path;
  const hid_t sp = H5Dget_space(ds);
  std::vector<double> v(std::size_t(H5Sget_simple_extent_npoints(sp)));
  H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(ds);
  H5Fclose(f);
  return v;
}

// Continue `yaml` from the checkpoint `file` in `out_dir` and compare with the uninterrupted
// run `ref`: bitwise, every array of every module, the history and the frame collection.
void expect_bitwise_continuation(const char* yaml, const CaseRun& ref, const std::string& file,
                                 const std::string& out_dir, long steps = 60,
                                 const std::function<void(const CaseRun&)>& after_restart = {}) {
  CaseRun c(MPI_COMM_WORLD, yaml, out_dir, steps);
  c.restart(MPI_COMM_WORLD, file);
  if (after_restart) after_restart(c);
  const rb::RunSummary s = c.driver->run();
  EXPECT_EQ(s.steps, steps);
  const auto a = state_of(ref), b = state_of(c);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size());
    for (std::size_t j = 0; j < a[i].size(); ++j) ASSERT_EQ(a[i][j], b[i][j]) << "array " << i << " entry " << j;
  }
  if (rank_of(MPI_COMM_WORLD) == 0) {
    EXPECT_EQ(slurp(ref.cfg.output.dir + "/history.csv"), slurp(out_dir + "/history.csv"));
    for (const char* pvd : {"/water.pvd", "/blocks.pvd"})
      if (fs::exists(ref.cfg.output.dir + pvd)) {
        EXPECT_EQ(slurp(ref.cfg.output.dir + pvd), slurp(out_dir + pvd));
      }
  }
}

}  // namespace

TEST(Checkpoint, WaterRunContinuesBitwiseFromACheckpoint) {
  CaseRun a(MPI_COMM_WORLD, kWaterCase, dir("water_a"));
  const rb::RunSummary s = a.driver->run();
  ASSERT_EQ(s.steps, 60);
  // checkpoint.h5 of step 50, checkpoint.prev.h5 of step 25.
  rb::io::CheckpointHeader h;
  if (rank_of(MPI_COMM_WORLD) == 0) {
    EXPECT_EQ(rb::io::verify_checkpoint(a.store->path(), &h), "");
    EXPECT_EQ(h.step, 50);
    EXPECT_EQ(rb::io::verify_checkpoint(a.store->prev_path(), &h), "");
    EXPECT_EQ(h.step, 25);
    EXPECT_EQ(h.ranks, size_of(MPI_COMM_WORLD));
  }
  expect_bitwise_continuation(kWaterCase, a, a.store->prev_path(), dir("water_b"));
}

// The active tiles (docs/euler.md) are not in the checkpoint: they are a function of the saved
// fields (a tile is active when it or one of its 26 neighbours holds water, m != 0 or W != 0;
// inactive tiles are exact void), rebuilt on loading. Here the dam break sits in the first of
// four tiles along x, so the checkpoint of step 25 has inactive ones.
TEST(Checkpoint, WaterRunWithInactiveTilesContinuesBitwise) {
  std::string wide = kWaterCase;
  wide.replace(wide.find("[16, 4, 16]"), 11, "[64, 4, 16]");
  CaseRun a(MPI_COMM_WORLD, wide.c_str(), dir("tiles_a"));
  ASSERT_EQ(a.driver->run().steps, 60);
  expect_bitwise_continuation(wide.c_str(), a, a.store->prev_path(), dir("tiles_b"), 60, [](const CaseRun& c) {
    unsigned long tiles[2] = {c.water->active_tiles(), c.water->tiles()};
    MPI_Allreduce(MPI_IN_PLACE, tiles, 2, MPI_UNSIGNED_LONG, MPI_SUM, MPI_COMM_WORLD);
    EXPECT_LT(tiles[0], tiles[1]) << "every tile is active: the test does not cover inactive ones";
  });
}

TEST(Checkpoint, SolidsRunContinuesBitwiseFromACheckpoint) {
  CaseRun a(MPI_COMM_WORLD, kSolidsCase, dir("solids_a"));
  ASSERT_EQ(a.driver->run().steps, 60);
  expect_bitwise_continuation(kSolidsCase, a, a.store->prev_path(), dir("solids_b"));
}

TEST(Checkpoint, ContactRunContinuesBitwiseFromACheckpoint) {
  CaseRun a(MPI_COMM_WORLD, kContactCase, dir("contact_a"), 240);
  ASSERT_EQ(a.driver->run().steps, 240);
  if (rank_of(MPI_COMM_WORLD) == 0) {
    rb::io::CheckpointHeader h;
    ASSERT_EQ(rb::io::verify_checkpoint(a.store->prev_path(), &h), "");
    EXPECT_EQ(h.step, 100);
  }
  // The checkpoint of step 100 holds live block–block and block–terrain points with friction
  // history, and the Verlet lists are rebuilt after it.
  std::size_t rebuilds_at_restart = 0;
  expect_bitwise_continuation(kContactCase, a, a.store->prev_path(), dir("contact_b"), 240, [&](const CaseRun& c) {
    if (rank_of(MPI_COMM_WORLD) != 0) return;
    const rb::coupling::ContactStats& st = c.contact->stats();
    EXPECT_GT(st.points_block_block, 0u);
    EXPECT_GT(st.points_block_terrain, 0u);
    EXPECT_GT(c.contact->friction_dissipation(), 0.0);
    EXPECT_GT(c.contact->damping_dissipation(), 0.0);
    rebuilds_at_restart = st.rebuilds;
  });
  if (rank_of(MPI_COMM_WORLD) == 0) {
    EXPECT_GT(a.contact->stats().rebuilds, rebuilds_at_restart);
  }
}

TEST(Checkpoint, WaterBlockCouplingRunContinuesBitwiseFromACheckpoint) {
  CaseRun a(MPI_COMM_WORLD, kFsiCase, dir("fsi_a"));
  ASSERT_EQ(a.driver->run().steps, 60);
  expect_bitwise_continuation(kFsiCase, a, a.store->prev_path(), dir("fsi_b"), 60, [&](const CaseRun& c) {
    // The coupling is pushing at the checkpoint.
    const rb::Vec3 F = c.fsi->force_on_solids();
    EXPECT_GT(std::abs(F[0]) + std::abs(F[1]) + std::abs(F[2]), 0.0);
  });
}

// The same blocks joined by weak cohesive planes: the spin breaks them, and the released pairs
// pass from the cohesive interfaces to contact (coupling/cohesive_contact.hpp) before and after
// the checkpoint, so the contact's excluded pairs and the release hook are part of the restart.
TEST(Checkpoint, BondedBlocksBreakingIntoContactContinueBitwiseFromACheckpoint) {
  std::string bonded = kContactCase;
  bonded.replace(bonded.find("cohesion: false"), 15, "cohesion: true, tensile_strength: 2.0e3, shear_strength: 2.0e3");
  CaseRun a(MPI_COMM_WORLD, bonded.c_str(), dir("bonded_a"), 240);
  ASSERT_EQ(a.driver->run().steps, 240);
  std::int64_t released_at_restart = -1;
  expect_bitwise_continuation(bonded.c_str(), a, a.store->prev_path(), dir("bonded_b"), 240, [&](const CaseRun& c) {
    released_at_restart = c.cohesive->stats().pairs_released;
  });
  if (rank_of(MPI_COMM_WORLD) == 0) {
    std::printf("[bonded] pairs released: %lld at step 100, %lld of %zu at step 240\n",
                (long long)released_at_restart, (long long)a.cohesive->stats().pairs_released,
                a.cohesive->block_pairs().size());
    // Releases before the checkpoint and after it (bonded pairs are left at the checkpoint).
    EXPECT_GT(released_at_restart, 0);
    EXPECT_LT(released_at_restart, std::int64_t(a.cohesive->block_pairs().size()));
    EXPECT_GT(a.cohesive->stats().pairs_released, released_at_restart);
  }
}

TEST(Checkpoint, ACheckpointOfThisRankCountContinuesOnOneRankToRoundOff) {
  if (size_of(MPI_COMM_WORLD) < 2) GTEST_SKIP() << "needs 2 ranks";
  CaseRun a(MPI_COMM_WORLD, kWaterCase, dir("ranks_a"));
  ASSERT_EQ(a.driver->run().steps, 60);
  MPI_Comm self;
  MPI_Comm_split(MPI_COMM_WORLD, rank_of(MPI_COMM_WORLD) == 0 ? 0 : MPI_UNDEFINED, 0, &self);
  if (rank_of(MPI_COMM_WORLD) == 0) {
    const std::string out = dir("ranks_b", self);
    {
      CaseRun c(self, kWaterCase, out);
      c.restart(self, a.store->prev_path());
      EXPECT_EQ(c.driver->run().steps, 60);
    }
    for (const char* d : {"/water/alpha", "/water/density_kg_m3", "/water/pressure_Pa", "/water/velocity_m_s"}) {
      const auto x = read_dataset(a.cfg.output.dir + "/state.h5", d), y = read_dataset(out + "/state.h5", d);
      ASSERT_EQ(x.size(), y.size());
      double scale = 0;
      for (double v : x) scale = std::max(scale, std::abs(v));
      for (std::size_t i = 0; i < x.size(); ++i) ASSERT_NEAR(x[i], y[i], 1e-10 * scale) << d << " entry " << i;
    }
    MPI_Comm_free(&self);
  }
  MPI_Barrier(MPI_COMM_WORLD);
}

TEST(Checkpoint, AFaultWhileCommittingKeepsThePreviousCheckpointWhichRestarts) {
  const std::string out = dir("fault_a");
  {
    CaseRun a(MPI_COMM_WORLD, kWaterCase, out);
    rb::io::inject_checkpoint_commit_failure(2);  // the step-50 checkpoint "crashes" before its rename
    EXPECT_THROW(a.driver->run(), rb::Error);
    rb::io::inject_checkpoint_commit_failure(0);
  }
  if (rank_of(MPI_COMM_WORLD) == 0) {
    rb::io::CheckpointHeader h;
    EXPECT_EQ(rb::io::verify_checkpoint(out + "/checkpoint.h5", &h), "");
    EXPECT_EQ(h.step, 25);
    EXPECT_FALSE(fs::exists(out + "/checkpoint.prev.h5"));  // only one checkpoint ever committed
    bool temp_left = false;  // the interrupted one stays behind under its temporary name
    for (const auto& e : fs::directory_iterator(out))
      temp_left = temp_left || e.path().filename().string().rfind(".checkpoint.h5.tmp", 0) == 0;
    EXPECT_TRUE(temp_left);
  }
  CaseRun ref(MPI_COMM_WORLD, kWaterCase, dir("fault_ref"));
  ASSERT_EQ(ref.driver->run().steps, 60);
  expect_bitwise_continuation(kWaterCase, ref, out + "/checkpoint.h5", out);
}

TEST(Checkpoint, TruncatedCorruptedAndForeignFilesAreRefusedWithOneLine) {
  const std::string out = dir("corrupt");
  CaseRun a(MPI_COMM_WORLD, kWaterCase, out, 30);
  ASSERT_EQ(a.driver->run().steps, 30);
  const std::string good = out + "/checkpoint.h5";
  // Where the data of /euler/m_kg starts in the file (contiguous layout).
  haddr_t data_at = 0;
  if (rank_of(MPI_COMM_WORLD) == 0) {
    const hid_t f = H5Fopen(good.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "/euler/m_kg", H5P_DEFAULT);
    data_at = H5Dget_offset(ds);
    H5Dclose(ds);
    H5Fclose(f);
  }
  MPI_Bcast(&data_at, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  ASSERT_GT(data_at, 0u);
  const std::string bytes = slurp(good);
  struct Bad {
    std::string name, content, expect;
  };
  std::string flipped = bytes, flipped_meta = bytes;
  flipped[std::size_t(data_at) + 8 * 300 + 3] ^= 0x10;  // one bit of one water mass
  flipped_meta[60] ^= 0x01;                             // the superblock / root object header
  const std::vector<Bad> bad = {
      {"truncated.h5", bytes.substr(0, bytes.size() / 2), "truncated"},
      {"truncated_tail.h5", bytes.substr(0, bytes.size() - 100), "truncated"},
      {"empty.h5", "", "empty"},
      {"text.h5", "not a checkpoint\n", "not an HDF5 file"},
      {"bitflip.h5", flipped, "checksum mismatch in /euler/m_kg"},
      {"bitflip_meta.h5", flipped_meta, ""},
  };
  for (const auto& b : bad) {
    const std::string p = out + "/" + b.name;
    if (rank_of(MPI_COMM_WORLD) == 0) std::ofstream(p, std::ios::binary) << b.content;
    MPI_Barrier(MPI_COMM_WORLD);
    try {
      rb::io::CheckpointReader r(MPI_COMM_WORLD, p);
      ADD_FAILURE() << b.name << " was accepted";
    } catch (const rb::InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(p + ": refused as a checkpoint: ", 0), 0u) << m;
      EXPECT_NE(m.find(b.expect), std::string::npos) << b.name << ": " << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << b.name << ": HDF5 objects left open";
  }
  // The good one still loads into a fresh run.
  CaseRun c(MPI_COMM_WORLD, kWaterCase, dir("corrupt_restart"));
  EXPECT_NO_THROW(c.restart(MPI_COMM_WORLD, good));
  // A checkpoint of another grid is refused by name.
  std::string other = kWaterCase;
  other.replace(other.find("[16, 4, 16]"), 11, "[12, 4, 16]");
  CaseRun d(MPI_COMM_WORLD, other.c_str(), dir("corrupt_other"));
  try {
    d.restart(MPI_COMM_WORLD, good);
    ADD_FAILURE() << "a checkpoint of another grid was accepted";
  } catch (const rb::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/euler/m_kg"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, AStopSignalWritesACheckpointAndStopsAndTheRunResumes) {
  const std::string out = dir("signal");
  {
    CaseRun a(MPI_COMM_WORLD, kWaterCase, out);
    if (rank_of(MPI_COMM_WORLD) == 0) rb::set_stop_signal_for_test(SIGTERM);  // one rank is enough
    const rb::RunSummary s = a.driver->run();
    rb::set_stop_signal_for_test(0);
    EXPECT_EQ(s.stop_signal, SIGTERM);
    EXPECT_EQ(s.steps, 1);
    EXPECT_EQ(s.checkpoint, out + "/checkpoint.h5");
  }
  CaseRun ref(MPI_COMM_WORLD, kWaterCase, dir("signal_ref"));
  ASSERT_EQ(ref.driver->run().steps, 60);
  expect_bitwise_continuation(kWaterCase, ref, out + "/checkpoint.h5", out);
}

namespace {
class NoCheckpointModule : public rb::Module {
 public:
  std::string name() const override { return "nockpt"; }
  bool has_dynamics() const override { return true; }
};
}  // namespace

TEST(Checkpoint, AModuleWithoutSupportTurnsCheckpointsOffAndTheRunGoesOn) {
  const std::string out = dir("unsupported");
  CaseRun a(MPI_COMM_WORLD, kWaterCase, out);
  a.driver->add(std::make_shared<NoCheckpointModule>());
  const rb::RunSummary s = a.driver->run();
  EXPECT_EQ(s.steps, 60);
  EXPECT_EQ(s.checkpoint, "");
  if (rank_of(MPI_COMM_WORLD) == 0) {
    EXPECT_FALSE(fs::exists(out + "/checkpoint.h5"));
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST(Checkpoint, TheCaseFingerprintIgnoresOutputAndEndTimeOnly) {
  const rb::CaseConfig a = rb::parse_case(kWaterCase, "<a>");
  std::string longer = kWaterCase;
  longer.replace(longer.find("end_time: 1.0, max_steps: 60"), 28, "end_time: 2.0, max_steps: 90");
  longer.replace(longer.find("field_interval: 0.01"), 20, "field_interval: 0.02");
  std::string other = kWaterCase;
  other.replace(other.find("c0: 30"), 6, "c0: 31");
  EXPECT_EQ(rb::io::case_fingerprint(a), rb::io::case_fingerprint(rb::parse_case(longer, "<b>")));
  EXPECT_NE(rb::io::case_fingerprint(a), rb::io::case_fingerprint(rb::parse_case(other, "<c>")));
}

TEST(Checkpoint, TheWallClockIntervalWritesCheckpointsAndKeepsThePreviousOne) {
  const std::string out = dir("wall");
  CaseRun a(MPI_COMM_WORLD, kWaterCase, out, 10);
  a.cfg.output.checkpoint_step_interval = 0;
  a.cfg.output.checkpoint_wall_interval = 1e-9;  // due after every step
  ASSERT_EQ(a.driver->run().steps, 10);
  if (rank_of(MPI_COMM_WORLD) == 0) {
    rb::io::CheckpointHeader h;
    EXPECT_EQ(rb::io::verify_checkpoint(a.store->path(), &h), "");
    EXPECT_EQ(h.step, 10);
    EXPECT_EQ(rb::io::verify_checkpoint(a.store->prev_path(), &h), "");
    EXPECT_EQ(h.step, 9);
  }
}
