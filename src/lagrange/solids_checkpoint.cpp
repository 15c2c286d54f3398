// riverblock — the solids' part of a checkpoint (docs/checkpoint.md).
//
// After the step to x(n+1) the solids hold x(n+1), v(n+½) and — for the ledger's state x(n) and
// the next stable step — the forces, the Gershgorin workspace (with the springs other modules
// added into it) and the result of the force evaluation at x(n). All of it is saved, per node in
// rank order (core/state_io.hpp "pieces"), with the cumulative terms in one record per rank
// that holds nodes; the reference mesh, masses and element data are rebuilt from the case.
#include <limits>

#include "core/error.hpp"
#include "lagrange/solids.hpp"

namespace rb::lagrange {

namespace {

constexpr std::size_t kRecord = 11;  // doubles in the per-rank record

}  // namespace

void Solids::save_state(StateWriter& w) const {
  const std::pair<const char*, const std::vector<double>*> node_arrays[] = {
      {"x_m", &mesh_.x},       {"y_m", &mesh_.y},       {"z_m", &mesh_.z},       {"vx_m_s", &vx_},
      {"vy_m_s", &vy_},        {"vz_m_s", &vz_},        {"fx_int_N", &fx_int_},  {"fy_int_N", &fy_int_},
      {"fz_int_N", &fz_int_},  {"fx_ext_N", &fx_ext_},  {"fy_ext_N", &fy_ext_},  {"fz_ext_N", &fz_ext_},
      {"gershgorin_N_m", &g_work_}};
  // The owned nodes (all of the local mesh when not distributed), in id order: every node once
  // over the ranks; the other ranks' copies come back by exchange.
  std::vector<double> own;
  own.reserve(n_owned_nodes_);
  for (const auto& [name, v] : node_arrays) {
    own.clear();
    for_owned_nodes([&](std::size_t n) { own.push_back((*v)[n]); });
    w.pieces(name, std::span<const double>(own));
  }
  std::vector<std::int64_t> fixed;
  for_owned_nodes([&](std::size_t n) { fixed.push_back(fixed_[n]); });
  w.pieces("constraints", std::span<const std::int64_t>(fixed));
  std::vector<double> record;
  if (mesh_.nodes() > 0)
    record = {last_.strain_energy_J,  last_.bulk_viscosity_power_W, last_.max_damping_ratio,
              double(last_.n_inverted), double(last_.first_inverted), potential_n_,
              dt_last_,                bulk_acc_,                   work_acc_,
              bulk_state_,             work_state_};
  w.pieces("state_record", std::span<const double>(record));
  // The equilibrium stage's sums (a dataset of its own: checkpoints without it still load).
  std::vector<double> stage;
  if (mesh_.nodes() > 0) stage = {ramp_acc_, damp_acc_, ramp_state_, damp_state_};
  w.pieces("equilibrium_record", std::span<const double>(stage));
  // The structures' part of the ledger and their support impulse (only with structures).
  if (!structure_names_.empty()) {
    std::vector<double> st;
    if (mesh_.nodes() > 0) {
      st = {potential_structures_n_, strain_structures_n_, impulse_time_, row_impulse_time_};
      st.insert(st.end(), impulse_.begin(), impulse_.end());
      st.insert(st.end(), row_impulse_.begin(), row_impulse_.end());
    }
    w.pieces("structures_record", std::span<const double>(st));
  }
}

void Solids::load_state(StateReader& r) {
  const std::pair<const char*, std::vector<double>*> node_arrays[] = {
      {"x_m", &mesh_.x},       {"y_m", &mesh_.y},       {"z_m", &mesh_.z},       {"vx_m_s", &vx_},
      {"vy_m_s", &vy_},        {"vz_m_s", &vz_},        {"fx_int_N", &fx_int_},  {"fy_int_N", &fy_int_},
      {"fz_int_N", &fz_int_},  {"fx_ext_N", &fx_ext_},  {"fy_ext_N", &fy_ext_},  {"fz_ext_N", &fz_ext_},
      {"gershgorin_N_m", &g_work_}};
  std::vector<double> own(n_owned_nodes_);
  for (const auto& [name, v] : node_arrays) {
    r.pieces(name, std::span<double>(own));
    std::size_t i = 0;
    for_owned_nodes([&](std::size_t n) { (*v)[n] = own[i++]; });
  }
  std::vector<std::int64_t> fixed(n_owned_nodes_);
  r.pieces("constraints", std::span<std::int64_t>(fixed));
  std::size_t i = 0;
  for_owned_nodes([&](std::size_t n) {
    fixed_[n] = std::uint8_t(fixed[i++] & kFixAll);
    mass_step_[n] = fixed_[n] == kFixAll ? std::numeric_limits<double>::infinity() : mass_[n];
  });
  if (distributed_) exchange_owned();  // x and v of the other ranks' nodes
  std::vector<double> record(mesh_.nodes() > 0 ? kRecord : 0);
  r.pieces("state_record", std::span<double>(record));
  if (r.has("equilibrium_record")) {
    std::vector<double> stage(mesh_.nodes() > 0 ? 4 : 0);
    r.pieces("equilibrium_record", std::span<double>(stage));
    if (!stage.empty()) ramp_acc_ = stage[0], damp_acc_ = stage[1], ramp_state_ = stage[2], damp_state_ = stage[3];
  }
  if (!structure_names_.empty()) {
    const std::size_t ns = structure_names_.size();
    std::vector<double> st(mesh_.nodes() > 0 ? 4 + 6 * ns : 0);
    if (!r.has("structures_record")) throw Error("lagrange: the checkpoint has no structures' record, this case has structures");
    r.pieces("structures_record", std::span<double>(st));
    if (!st.empty()) {
      potential_structures_n_ = st[0], strain_structures_n_ = st[1], impulse_time_ = st[2], row_impulse_time_ = st[3];
      impulse_.assign(st.begin() + 4, st.begin() + 4 + long(3 * ns));
      row_impulse_.assign(st.begin() + 4 + long(3 * ns), st.end());
    }
  }
  if (record.empty()) return;
  last_.strain_energy_J = record[0];
  last_.bulk_viscosity_power_W = record[1];
  last_.max_damping_ratio = record[2];
  last_.n_inverted = Index(record[3]);
  last_.first_inverted = Index(record[4]);
  potential_n_ = record[5];
  dt_last_ = record[6];
  bulk_acc_ = record[7];
  work_acc_ = record[8];
  bulk_state_ = record[9];
  work_state_ = record[10];
}

}  // namespace rb::lagrange
