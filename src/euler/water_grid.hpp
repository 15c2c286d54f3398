// riverblock — the Euler grid and the initial water (DESIGN.md §2.1, "volume fraction tool").
//
// The fixed Cartesian grid of cubic cells (side h) is a PETSc DMDA decomposed over the ranks;
// each rank holds the fields of its owned box as structure-of-arrays (x fastest):
//   alpha  water volume fraction [-], α ∈ [0, 1]
//   rho    water density [kg/m^3] (of the water in the cell, not α-weighted)
//   p      pressure [Pa];  ux, uy, uz  velocity [m/s]
// Initial placement: α from samples³ sub-cell points tested against the union of the case's
// water primitives (box, half-space z < level). The water starts hydrostatic: p = ρ0 |g| d with
// d the depth below the top of the primitive that holds the cell centre, and ρ from the EOS so
// that p(ρ, e = 0) = p.
//
// The time step is the Lagrange-plus-remap scheme of euler/remap.hpp; this class owns the
// PETSc objects, the ghost exchanges (DMLocalToLocal) and the module phases.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <span>
#include <vector>

#include "core/case.hpp"
#include "core/module.hpp"
#include "euler/decomposition.hpp"
#include "euler/remap.hpp"
#include "euler/static_solid.hpp"

typedef struct _p_DM* DM;   // PETSc handles, without PETSc's headers
typedef struct _p_Vec* Vec;

namespace rb::euler {

class WaterGrid final : public Module {
 public:
  /// `solid`: a fixed solid (the terrain) the water cannot enter, or null. It is read only here:
  /// the open volume fraction θ of every cell and the apertures of its faces are sampled with
  /// cfg.samples points per axis (euler/static_solid.hpp, docs/euler.md "Static solid"), and the
  /// initial water fills only the open part.
  WaterGrid(MPI_Comm comm, const EulerConfig& cfg, const Vec3& gravity, const StaticSolid* solid = nullptr);
  ~WaterGrid() override;
  WaterGrid(const WaterGrid&) = delete;
  WaterGrid& operator=(const WaterGrid&) = delete;

  std::string name() const override { return "euler"; }
  bool has_dynamics() const override { return true; }
  StableStep stable_step() const override;
  void advance(const StepContext& s) override;
  std::optional<HealthFault> check_health() const override;
  void energy(Ledger& ledger) const override;
  void history(HistoryRow& row) const override;
  void write_fields(FieldSink& sink) const override;
  /// Checkpoint (euler/water_grid_checkpoint.cpp): m, W, E per cell and u, ub per face as global
  /// arrays in grid index order, the step counter and the cumulative ledger terms.
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;

  /// The rank layout of the grid (euler.decomposition) and, when it was balanced on the water, the
  /// estimated imbalance (most loaded rank / mean) equal boxes would have had, and their layout.
  const RankLayout& layout() const { return layout_; }
  double layout_box_imbalance() const { return layout_box_imbalance_; }
  const std::string& layout_box() const { return layout_box_; }
  /// Cost per step of one ghost-slab cell relative to one active cell (the layout's estimate).
  static constexpr double kLayoutGhostCost = 0.1;
  /// Cost per step of a cell outside every active tile relative to one active cell.
  static constexpr double kLayoutVoidCost = 0.05;

  /// This rank's owned cells [begin, end) per axis.
  Int3 begin() const { return {box_.os[0], box_.os[1], box_.os[2]}; }
  Int3 end() const { return {box_.oe[0], box_.oe[1], box_.oe[2]}; }
  std::size_t local_cells() const;
  /// Water mass removed as traces on this rank so far [kg] (euler.trace_cutoff).
  double local_trace_mass() const { return trace_mass_; }
  /// Water mass on this rank [kg].
  double local_mass() const;
  /// Momentum of the water on this rank [kg m/s]: Σ over owned faces of M_f u_f per axis.
  Vec3 local_momentum() const;
  /// Kinetic energy on this rank [J]: Σ over owned faces of ½ M_f u_f².
  double local_kinetic_energy() const;
  /// Owned-cell values, x fastest (copies; for tests and checks).
  std::vector<double> alpha() const;
  /// Open volume fraction θ = 1 − φs of the owned cells, x fastest (all 1 without a solid).
  std::vector<double> open_fraction() const;
  /// Effective aperture ã of the owned faces of axis d, in the order of face_velocity(d).
  std::vector<double> face_aperture(int d) const;
  /// True if the grid has a static solid (cut cells).
  bool has_solid() const { return !theta_.empty(); }
  /// Open volume of the whole grid, Σ θ V over every cell of every rank [m³].
  double open_volume() const { return solid_open_volume_; }
  std::vector<double> rho() const;
  std::vector<double> pressure() const;
  /// Normal velocity of the owned faces of axis d [m/s], in the order of the owned faces
  /// (lower faces of the owned cells, x fastest, then the grid's upper boundary faces).
  std::vector<double> face_velocity(int d) const;
  /// Largest face speed on this rank [m/s].
  double local_max_speed() const;
  /// Set the normal velocity of every owned face of axis d to u(x_face, d) [m/s] (tests and
  /// initial conditions: uniform advection, pulses).
  void set_face_velocity(const std::function<double(const Vec3&, int)>& u_of_x);
  /// Number of active tiles on this rank and the cells they hold (ghost layers included).
  std::size_t active_tiles() const { return tile_active_.size(); }
  /// Number of tiles on this rank, active or not.
  std::size_t tiles() const { return tile_box_.size(); }
  std::size_t active_cells() const;
  /// The cells [lo, hi) per axis (global indices) spanned by this rank's active tiles — the whole
  /// ghosted box when the grid is not tiled; empty (lo > hi) when no tile is active. Where water
  /// can be this step: the coupling skips blocks outside it.
  std::array<long, 6> active_cell_bounds() const;
  /// Mass that left through open boundaries on this rank since t = 0 [kg].
  double local_outflow_mass() const { return outflow_mass_; }

  // ---- coupling (coupling/fsi.hpp) -----------------------------------------------------------
  /// The local index space, the ghosted fields (valid ghosts between steps) and the solver's
  /// parameters, for the water–structure coupling's interpolation.
  const LocalBox& local_box() const { return box_; }
  FieldPtrs fields() { return acquire(); }
  const SolverParams& solver_params() const { return params_; }
  const EulerConfig& config() const { return cfg_; }
  /// External forces on the faces [N] (stored like u, local ghosted size), added to the faces'
  /// momentum balance in the next advance() as the impulse F Δt_mid (the solids' central-
  /// difference impulse of a force of x(n)), then left scaled by Δt_mid/Δt: the caller resets
  /// what it wrote before writing again. Allocated, zero, at the first call.
  std::array<double*, 3> external_face_force();
  /// The moving solids' volume fraction φ of every cell of the ghosted box (FieldPtrs::phi),
  /// written by the coupling before each advance(). Allocated, zero, at the first call.
  double* solid_fraction();
  /// Remove, from the initial water, solid volume given as samples: a sample (x, dV) in an owned
  /// cell that holds water takes dV of its water volume and the matching mass and internal energy
  /// (the water's density is kept), down to none. Then the stress is recomputed. Collective.
  void remove_initial_water(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                            std::span<const double> dV);

  /// Bytes of field storage per cell (for the memory estimate of `riverblock check`).
  static constexpr double bytes_per_cell = 21 * sizeof(double);  // + 4 with a static solid

 private:
  Vec3 cell_center(long i, long j, long k) const;
  /// True if x lies in one of the initial water's primitives (euler.water), solid or not.
  bool in_initial_water(const Vec3& x) const;
  /// Potential energy per kilogram of water at the centre of cell (i, j, k) [J/kg]: −g·x.
  double potential_per_kg(long i, long j, long k) const;
  /// Sub-cell samples (cfg.samples per axis) of cell (i, j, k): how many lie in the initial water,
  /// outside the solid (all of them without one), and in both; in the water inside the solid.
  struct SampleCounts {
    double total = 0, open = 0, open_wet = 0, rock_wet = 0;  // sample weights (½ on the surface)
  };
  SampleCounts count_samples(long i, long j, long k, const StaticSolid* solid) const;
  void sample_solid(const StaticSolid& solid);
  std::array<double, 2> cut_cell_water(long i, long j, long k, const StaticSolid& solid) const;
  void initial_state(const StaticSolid* solid);
  /// The estimated cost per step of every cell of the whole grid (x fastest) for the rank layout:
  /// 1 in the tiles the initial water makes active (its cells dilated by one tile), kLayoutVoidCost
  /// elsewhere. Each rank samples a share of the tiles; the result is the same on every rank.
  std::vector<float> layout_cost(const StaticSolid* solid, int rank, int size) const;
  void exchange(std::initializer_list<Vec> vecs);
  FieldPtrs acquire();
  void release();
  void compute_stress();
  std::size_t owned_to_local(std::size_t owned) const;
  /// Active tiles (docs/euler.md): after the state changed, the tiles holding water (m > 0 or
  /// W > 0) and their 26 neighbours are active; every field of a tile that stops being active (all
  /// inactive tiles if `zero_all_inactive`) is set to zero, so that an inactive tile is exact void
  /// at rest and the kernels may skip it.
  void update_tiles(bool zero_all_inactive);
  /// Trace removal (euler.trace_cutoff, docs/euler.md "Traces"): empties every owned cell whose
  /// water is below the cutoff and whose 26 neighbours' water is too; books its mass, its
  /// internal and potential energy and the kinetic energy of its faces (from ke_before, the
  /// kinetic energy of the state before). Collective (one exchange).
  void remove_traces(double ke_before);

  MPI_Comm comm_;
  EulerConfig cfg_;
  Vec3 gravity_;
  Eos eos_;
  SolverParams params_;
  DM da_ = nullptr;
  LocalBox box_;
  Vec m_ = nullptr, W_ = nullptr, E_ = nullptr, P_ = nullptr;
  std::array<Vec, 3> u_{}, ub_{};
  FieldPtrs ptr_{};
  bool acquired_ = false;
  std::vector<double> p_, c_, fm_, fw_, fe_, m_old_, pre_;  ///< local (ghosted) scratch and EOS output
  /// Per-cell scratch of the kernels: the volume fraction of the viscous stresses, then the
  /// pre-sweep α of each remap sweep (whose ρ = m/W and e = E/m go to p_ and c_: free between the
  /// predictor and compute_stress(), which rewrites them after the remap), and at the end of each
  /// sweep the new face velocities of the third momentum component (with fw_ and fe_ for the
  /// first two).
  std::vector<double> alpha_;
  std::array<std::vector<double>, 3> fext_;  ///< external face forces (coupling), empty if none
  std::vector<double> phi_;                  ///< moving solids' volume fraction, empty if none
  StressResult stress_;
  // Ghost exchange with the neighbouring ranks (DMDA box stencil: up to 26 neighbours): the
  // owned slab next to each neighbour (ghost width 3) is sent, its ghost slab received; every
  // field of one exchange() travels in one message per neighbour.
  struct Halo {
    int rank = -1, send_tag = 0, recv_tag = 0;
    std::array<long, 3> s_lo{}, s_hi{}, r_lo{}, r_hi{};  ///< sent owned cells, received ghost cells
    std::size_t cells = 0, offset = 0;                   ///< cells per field; offset in the buffers (cells)
  };
  MPI_Comm halo_comm_ = MPI_COMM_NULL;
  std::vector<Halo> halo_;
  std::vector<double> halo_send_, halo_recv_;  ///< room for every field of an exchange
  std::vector<MPI_Request> halo_req_;
  // Active tiles: the ghosted local box cut into tiles of kTile cells (x, y, z).
  static constexpr std::array<long, 3> kTile{16, 4, 4};
  std::array<long, 3> tile_n_{};          ///< tiles per axis
  std::vector<TileBox> tile_box_;          ///< every tile
  std::vector<std::uint8_t> tile_on_, tile_wet_, tile_edge_;  ///< active; holds water; touches the ghost layer
  std::vector<TileBox> tile_active_;       ///< the active tiles (capacity: every tile; no allocation per step)
  double remap_dissipation_ = 0;  ///< J, cumulative kinetic energy lost in the remap
  double viscous_dissipation_ = 0;  ///< J, cumulative work of the viscous forces (−Σ F·u Δt)
  double outflow_mass_ = 0, outflow_energy_ = 0;
  double free_surface_work_ = 0;  ///< J, cumulative kinetic energy given by the free-surface condition
  double trace_mass_ = 0, trace_energy_ = 0;  ///< kg, J: cumulative traces removed (euler.trace_cutoff)
  std::vector<std::array<long, 3>> trace_cells_;  ///< scratch of remove_traces (capacity kept)
  double solid_open_volume_ = 0;  ///< m³, open volume Σ θ V of the whole grid (all ranks)
  // Static solid (empty without one): θ per cell and ã per face of the ghosted box (remap.hpp).
  std::vector<double> theta_;
  std::array<std::vector<double>, 3> ap_;
  std::vector<double> fill0_, share0_;  ///< per cell of the ghosted box (remap.hpp FieldPtrs)
  long step_ = 0;
  RankLayout layout_;
  double layout_box_imbalance_ = 0;
  std::string layout_box_;
};

}  // namespace rb::euler
