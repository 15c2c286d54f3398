// Numerical faults (docs/robustness.md, "Numerical faults"): each module's blow-up check, provoked,
// stops the run through the driver with one line naming the module, the quantity and its value,
// where (cell / interface point, with its position) and when (step, time). Here the faults that
// a short run does not reach by itself are put into the state through the modules' own checkpoint
// interface (save_state, change one value, load_state): water inside the terrain beyond the
// tolerance, a non-finite cohesive damage, bonded faces pressed into each other. The faults that
// runs reach by themselves (a step beyond the stable bound, an inverted element, a block pressed
// through another) are end-to-end tests of the command line, tests/app/fault_cli.sh, which also
// restart from the last checkpoint before the fault.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <regex>

#include "app/terrain_setup.hpp"
#include "core/case.hpp"
#include "core/driver.hpp"
#include "core/error.hpp"
#include "coupling/fsi.hpp"
#include "coupling/terrain_solid.hpp"
#include "euler/water_grid.hpp"
#include "lagrange/cohesive.hpp"
#include "lagrange/solids.hpp"
#include "../support/test_helpers.hpp"

namespace {

int rank_of() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// What this rank wrote, read back by this rank: the same layout on any rank count, so a module's
// state can be changed between its save_state and load_state.
class Loopback final : public rb::StateWriter, public rb::StateReader {
 public:
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> ints;
  std::map<std::string, std::string> texts;

  void section(const std::string& name) override { prefix_ = name + "/"; }
  void scalar(const std::string& n, double v) override { reals[prefix_ + n] = {v}; }
  void integer(const std::string& n, std::int64_t v) override { ints[prefix_ + n] = {v}; }
  void text(const std::string& n, const std::string& v) override { texts[prefix_ + n] = v; }
  void array(const std::string& n, std::span<const double> v) override { reals[prefix_ + n].assign(v.begin(), v.end()); }
  void pieces(const std::string& n, std::span<const double> v) override { array(n, v); }
  void pieces(const std::string& n, std::span<const std::int64_t> v) override {
    ints[prefix_ + n].assign(v.begin(), v.end());
  }
  void per_rank(const std::string& n, double v) override { scalar(n, v); }
  void box(const std::string& n, const std::array<long, 3>&, const std::array<long, 3>&, const std::array<long, 3>&,
           std::span<const double> v) override {
    array(n, v);
  }

  bool has(const std::string& n) const override { return reals.count(prefix_ + n) || ints.count(prefix_ + n); }
  double scalar(const std::string& n) const override { return reals.at(prefix_ + n).at(0); }
  std::int64_t integer(const std::string& n) const override { return ints.at(prefix_ + n).at(0); }
  std::string text(const std::string& n) const override { return texts.at(prefix_ + n); }
  std::vector<double> array(const std::string& n) const override { return reals.at(prefix_ + n); }
  void pieces(const std::string& n, std::span<double> out) const override { copy(reals.at(prefix_ + n), out); }
  void pieces(const std::string& n, std::span<std::int64_t> out) const override { copy(ints.at(prefix_ + n), out); }
  double per_rank_share(const std::string& n) const override { return scalar(n); }
  void box(const std::string& n, const std::array<long, 3>&, const std::array<long, 3>&, const std::array<long, 3>&,
           std::span<double> out) const override {
    copy(reals.at(prefix_ + n), out);
  }
  int saved_ranks() const override {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
  }

 private:
  template <class T>
  static void copy(const std::vector<T>& in, std::span<T> out) {
    ASSERT_EQ(in.size(), out.size());
    std::copy(in.begin(), in.end(), out.begin());
  }
  std::string prefix_;
};

// Change a module's state: save it, let `edit` change the saved values, load them back.
void edit_state(rb::Module& m, const std::function<void(Loopback&)>& edit) {
  Loopback lb;
  lb.section(m.name());
  m.save_state(lb);
  edit(lb);
  lb.section(m.name());
  m.load_state(lb);
}

rb::CaseConfig case_of(const char* yaml) {
  rb::CaseConfig c = rb::parse_case(yaml, "<test>");
  c.output.progress_interval = 1e9;
  return c;
}

// The driver's one-line diagnostic of a run of `modules` that fails its first health check.
std::string first_fault(const rb::CaseConfig& cfg, const std::vector<std::shared_ptr<rb::Module>>& modules) {
  rb::test::MemoryOutputs out;
  rb::Driver d(MPI_COMM_WORLD, cfg, out);
  for (const auto& m : modules) d.add(m);
  try {
    d.run();
  } catch (const rb::NumericalError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the run did not stop with a numerical fault";
  return "";
}

// Water at rest over a 17° plane that cuts the grid: cut cells full of water along it.
const char* kWaterTerrainCase = R"(
case: {name: fault_water_terrain}
time: {end_time: 1.0}
euler:
  origin: [0, 0, 0]
  cells: [8, 4, 8]
  h: 0.1
  material: {c0: 30}
  water:
    - {type: box, min: [0, 0, 0], max: [0.8, 0.4, 0.5]}
terrain:
  - {type: plane, point: [0.4, 0.2, 0.15], normal: [0.3, 0, 1], half_length_u: 2, half_length_v: 2}
)";

// Eight 0.5 m blocks joined by cohesive planes (a 1 m cube cut once per axis), in free flight.
const char* kBondedCase = R"(
case: {name: fault_cohesive}
time: {end_time: 1.0}
lagrange:
  materials:
    - {name: rock, E: 1.0e9, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [1, 1, 1], center: [0, 0, 5], k: 1, m: 1}
)";

std::shared_ptr<rb::lagrange::Cohesive> cohesive_of(const rb::CaseConfig& cfg,
                                                    const std::shared_ptr<rb::lagrange::Solids>& solids) {
  std::vector<rb::lagrange::CohesiveLaw> laws;
  for (const auto& r : cfg.lagrange->source_rocks)
    laws.push_back(rb::lagrange::cohesive_law(r, cfg.lagrange->materials[std::size_t(r.material)], 0.2));
  return std::make_shared<rb::lagrange::Cohesive>(MPI_COMM_WORLD, solids, std::move(laws));
}

const std::string kNum = R"(-?[0-9.]+(e[-+]?[0-9]+)?)";

}  // namespace

TEST(NumericalFaults, WaterInsideTheTerrainIsReportedWithItsCellPositionStepAndTime) {
  const rb::CaseConfig cfg = case_of(kWaterTerrainCase);
  const rb::lagrange::TerrainMesh terrain = rb::build_terrain(cfg);
  const rb::coupling::TerrainSolid solid(terrain, cfg.euler->h);
  auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, *cfg.euler, cfg.gravity, &solid);
  ASSERT_FALSE(water->check_health()) << "the initial state is already faulty";
  // One cut cell full of water (α = θ) on each rank that has one: 20 % more water, at the same
  // density and specific energy (the EOS is content), so α = 1.2 θ > θ + 1e-9.
  const std::vector<double> theta = water->open_fraction(), alpha = water->alpha();
  const rb::Int3 lo = water->begin(), hi = water->end();
  const long nx = hi[0] - lo[0], ny = hi[1] - lo[1];
  long mine[3] = {-1, -1, -1};
  std::size_t q = 0;
  for (; q < theta.size(); ++q)
    if (theta[q] > 0.1 && theta[q] < 0.8 && std::abs(alpha[q] - theta[q]) < 1e-12) break;
  if (q < theta.size()) {
    mine[0] = lo[0] + long(q) % nx, mine[1] = lo[1] + (long(q) / nx) % ny, mine[2] = lo[2] + long(q) / (nx * ny);
    edit_state(*water, [&](Loopback& lb) {
      for (const char* f : {"euler/m_kg", "euler/W_m3", "euler/E_J"}) lb.reals.at(f).at(q) *= 1.2;
    });
  } else {
    edit_state(*water, [](Loopback&) {});  // collective: every rank loads
  }
  // The fault the driver reports is that of the lowest rank with one.
  int first = q < theta.size() ? rank_of() : 1 << 30;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  ASSERT_LT(first, 1 << 30) << "no cut cell full of water";
  MPI_Bcast(mine, 3, MPI_LONG, first, MPI_COMM_WORLD);
  const std::string msg = first_fault(cfg, {water});
  if (rank_of() == 0) std::printf("[water inside the terrain] %s\n", msg.c_str());
  const std::string cell = "cell (" + std::to_string(mine[0]) + ", " + std::to_string(mine[1]) + ", " +
                           std::to_string(mine[2]) + ")";
  const double h = cfg.euler->h;
  EXPECT_TRUE(std::regex_search(msg, std::regex("^numerical blow-up at step 0, t = 0 s: euler: water inside the terrain "
                                                "\\(volume fraction alpha above the open fraction 1 - phi_s\\) = " +
                                                kNum + " at " + std::regex_replace(cell, std::regex("[()]"), "\\$&") +
                                                " \\(x = " + kNum + ", " + kNum + ", " + kNum + " m\\) \\(rank " +
                                                std::to_string(first) + "\\)$")))
      << msg;
  // The value is α − θ = 0.2 θ and the position the cell's centre.
  char centre[96];
  std::snprintf(centre, sizeof centre, "(x = %.6g, %.6g, %.6g m)", (double(mine[0]) + 0.5) * h,
                (double(mine[1]) + 0.5) * h, (double(mine[2]) + 0.5) * h);
  EXPECT_NE(msg.find(centre), std::string::npos) << msg << " (expected " << centre << ")";
}

TEST(NumericalFaults, ANonFiniteCohesiveDamageIsReportedWithItsInterfacePoint) {
  const rb::CaseConfig cfg = case_of(kBondedCase);
  auto solids = std::make_shared<rb::lagrange::Solids>(MPI_COMM_WORLD, *cfg.lagrange, rb::lagrange::solids_options(cfg));
  auto cohesive = cohesive_of(cfg, solids);
  ASSERT_FALSE(cohesive->check_health());
  const std::size_t p = 13;  // face 3, its second point
  edit_state(*cohesive, [&](Loopback& lb) {
    auto& D = lb.reals.at("cohesive/damage");
    if (!D.empty()) D.at(p) = std::numeric_limits<double>::quiet_NaN();
  });
  const std::string msg = first_fault(cfg, {solids, cohesive});
  if (rank_of() == 0) std::printf("[cohesive damage] %s\n", msg.c_str());
  if (rank_of() != 0) return;  // the blocks, and the message's reference, are rank 0's
  const auto a = std::size_t(cohesive->node_a()[p]), b = std::size_t(cohesive->node_b()[p]);
  EXPECT_TRUE(std::regex_search(
      msg, std::regex("^numerical blow-up at step 0, t = 0 s: cohesive: NaN/Inf in interface damage = -?nan at "
                      "interface point 13 \\(face 3, blocks [0-9]+ and [0-9]+, nodes " +
                      std::to_string(a) + " and " + std::to_string(b) + "\\), mid-point \\(x = " + kNum + ", " + kNum +
                      ", " + kNum + " m\\) \\(rank 0\\)$")))
      << msg;
}

// A 0.1 m block half in the water of a small tank (the water-block coupling, coupling/fsi.hpp).
const char* kFsiCase = R"(
case: {name: fault_fsi}
time: {end_time: 1.0}
euler:
  origin: [0, 0, 0]
  cells: [8, 4, 8]
  h: 0.05
  material: {c0: 30}
  water:
    - {type: box, min: [0, 0, 0], max: [0.4, 0.2, 0.2]}
lagrange:
  materials:
    - {name: rock, E: 1.0e8, nu: 0.25, rho: 2500}
  source_rock:
    - {name: src, material: rock, size: [0.1, 0.1, 0.1], center: [0.2, 0.1, 0.2], k: 0, m: 1}
)";

TEST(NumericalFaults, ANonFiniteOrTooDeepCouplingPenetrationIsReported) {
  const rb::CaseConfig cfg = case_of(kFsiCase);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), 0.06}) {
    auto water = std::make_shared<rb::euler::WaterGrid>(MPI_COMM_WORLD, *cfg.euler, cfg.gravity);
    auto solids = std::make_shared<rb::lagrange::Solids>(MPI_COMM_WORLD, *cfg.lagrange, rb::lagrange::solids_options(cfg));
    auto fsi = std::make_shared<rb::coupling::FsiCoupling>(MPI_COMM_WORLD, water, solids,
                                                           rb::coupling::fsi_options(&*cfg.coupling));
    ASSERT_FALSE(fsi->check_health());
    // Point 5 is on the block's first exterior face, the bottom (smallest node ids), at the
    // centre of its (1, 1) sub-square of a 4 x 4 split: 3/8 of the way along both edges from
    // the corner (0.15, 0.05, 0.15) m, so at (0.1875, 0.0875, 0.15) m.
    edit_state(*fsi, [&](Loopback& lb) { lb.reals.at("fsi/penetration_m").at(5) = bad; });
    const std::string msg = first_fault(cfg, {water, solids, fsi});
    if (rank_of() == 0) std::printf("[fsi penetration] %s\n", msg.c_str());
    const std::string what = std::isnan(bad) ? "NaN/Inf in coupling penetration = -?nan"
                                             : "coupling penetration deeper than one Euler cell = 0.06";
    EXPECT_TRUE(std::regex_search(msg, std::regex("^numerical blow-up at step 0, t = 0 s: fsi: " + what +
                                                  " at coupling point 5 \\(block face nodes [0-9, ]+\\) \\(x = 0.1875, 0.0875, 0.15 m\\) \\(rank 0\\)$")))
        << msg;
  }
}

TEST(NumericalFaults, BondedFacesPressedIntoEachOtherAreReported) {
  const rb::CaseConfig cfg = case_of(kBondedCase);
  auto solids = std::make_shared<rb::lagrange::Solids>(MPI_COMM_WORLD, *cfg.lagrange, rb::lagrange::solids_options(cfg));
  auto cohesive = cohesive_of(cfg, solids);
  const double K = rb::lagrange::cohesive_law(cfg.lagrange->source_rocks[0], cfg.lagrange->materials[0], 0.2).K_Pa_m;
  // A compressive traction of 0.4 and then 0.6 face sides (0.5 m) of overlap: only the second
  // is beyond half the face's side.
  for (const double overlap : {0.4, 0.6}) {
    edit_state(*cohesive, [&](Loopback& lb) {
      auto& tn = lb.reals.at("cohesive/t_n_Pa");
      if (!tn.empty()) tn.at(6) = -K * overlap * 0.5;
    });
    if (overlap < 0.5) {
      EXPECT_FALSE(cohesive->check_health());
      continue;
    }
    const std::string msg = first_fault(cfg, {solids, cohesive});
    if (rank_of() == 0) std::printf("[cohesive overlap] %s\n", msg.c_str());
    EXPECT_TRUE(std::regex_search(
        msg, std::regex("^numerical blow-up at step 0, t = 0 s: cohesive: bonded faces pressed into each other, depth / "
                        "face side = 0\\.6 at interface point 6 \\(face 1, blocks [0-9]+ and [0-9]+, nodes [0-9]+ and "
                        "[0-9]+\\), mid-point \\(x = " +
                        kNum + ", " + kNum + ", " + kNum + " m\\) \\(rank 0\\)$")))
        << msg;
  }
}
