// riverblock — cohesive damage interfaces. Method and equations: cohesive.hpp, docs/cohesive.md.
#include "lagrange/cohesive.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/field_sink.hpp"
#include "core/history.hpp"
#include "core/ledger.hpp"

namespace rb::lagrange {

namespace {

struct V3 {
  double x, y, z;
};
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

}  // namespace

CohesiveLaw cohesive_law(const SourceRockConfig& rock, const SolidMaterial& material, double friction) {
  CohesiveLaw L;
  L.K_Pa_m = rock.cohesive_stiffness > 0 ? rock.cohesive_stiffness : material.E / 2.5;
  L.tn0_Pa = rock.tensile_strength;
  L.ts0_Pa = rock.shear_strength;
  L.delta_d_m = rock.damage_displacement;
  L.friction = friction;
  return L;
}

StableStep estimate_bonded_stable_step(const LagrangeConfig& cfg, const SolidsOptions& options) {
  // Every element face on the block's surface is joined: 2 K h_u h_v / 4 on each of its nodes.
  const auto bonds = [](const SourceRockConfig& s, const SolidMaterial& mat, const BlockMesh&, std::span<double> g) {
    if (!(s.cohesion && s.k > 0)) return std::string();
    const double K = cohesive_law(s, mat, 0.0).K_Pa_m;
    const long n = s.m;
    const double h[3] = {s.size[0] / double(s.k + 1) / double(n), s.size[1] / double(s.k + 1) / double(n),
                         s.size[2] / double(s.k + 1) / double(n)};
    for (std::size_t q = 0; q < g.size(); ++q) {
      const long l[3] = {long(q % std::size_t(n + 1)), long((q / std::size_t(n + 1)) % std::size_t(n + 1)),
                         long(q / std::size_t((n + 1) * (n + 1)))};
      for (int a = 0; a < 3; ++a) {
        if (l[a] != 0 && l[a] != n) continue;  // not on a face normal to axis a
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const double faces = (l[u] > 0 && l[u] < n ? 2.0 : 1.0) * (l[v] > 0 && l[v] < n ? 2.0 : 1.0);
        g[q] += 2.0 * K * faces * 0.25 * h[u] * h[v];
      }
    }
    return std::string("cohesive");
  };
  return estimate_stable_step(cfg, options, bonds);
}

Cohesive::Cohesive(MPI_Comm comm, std::shared_ptr<Solids> solids, std::vector<CohesiveLaw> laws,
                   const CohesiveOptions& options)
    : comm_(comm), solids_(std::move(solids)), laws_(std::move(laws)), opt_(options) {
  RB_CHECK(solids_, "cohesive: no solids");
  for (std::size_t s = 0; s < laws_.size(); ++s) {
    const auto& L = laws_[s];
    RB_CHECK(L.K_Pa_m > 0 && L.tn0_Pa > 0 && L.ts0_Pa > 0 && L.delta_d_m > 0 && L.friction >= 0,
             "cohesive law " << s << ": K = " << L.K_Pa_m << " Pa/m, tn0 = " << L.tn0_Pa << " Pa, ts0 = " << L.ts0_Pa
                             << " Pa, delta_d = " << L.delta_d_m << " m must be > 0 and friction " << L.friction
                             << " >= 0");
  }
  RB_CHECK(opt_.release_slide > 0, "cohesive: release_slide " << opt_.release_slide << " must be > 0");
  // Each law's initiation separations δn0 = tn0 / K, δs0 = ts0 / K (evaluate used to divide per face).
  for (const auto& L : laws_) law_dn0_.push_back(L.tn0_Pa / L.K_Pa_m), law_ds0_.push_back(L.ts0_Pa / L.K_Pa_m);
  const BlockMesh& m = solids_->mesh();
  const std::size_t nf = m.iface_faces();
  face_set_ = m.iface_set;
  node_a_ = m.iface_node_a;
  node_b_ = m.iface_node_b;
  face_pair_.resize(nf);
  face_side_.resize(nf);
  area_.resize(4 * nf);
  std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> index;
  for (std::size_t f = 0; f < nf; ++f) {
    RB_CHECK(face_set_[f] >= 0 && std::size_t(face_set_[f]) < laws_.size(),
             "cohesive: interface face " << f << " belongs to plane set " << face_set_[f] << ", but there are "
                                         << laws_.size() << " laws");
    const auto key = std::make_pair(m.iface_block_a[f], m.iface_block_b[f]);
    auto [it, fresh] = index.try_emplace(key, std::int32_t(pairs_.size()));
    if (fresh) pairs_.push_back(key);
    face_pair_[f] = it->second;
    // Nodal weights A_i = ∫ N_i dA of the reference (bilinear) face, 2×2 Gauss; the shortest edge.
    V3 X[4];
    for (int i = 0; i < 4; ++i) {
      const auto n = std::size_t(node_a_[4 * f + std::size_t(i)]);
      X[i] = {m.X[n], m.Y[n], m.Z[n]};
    }
    const double xi[4] = {-1, 1, 1, -1}, eta[4] = {-1, -1, 1, 1}, gp = 1.0 / std::sqrt(3.0);
    double w[4] = {0, 0, 0, 0};
    for (int g = 0; g < 4; ++g) {
      const double r = xi[g] * gp, s = eta[g] * gp;
      V3 xr{0, 0, 0}, xs{0, 0, 0};
      for (int i = 0; i < 4; ++i) {
        xr = xr + (0.25 * xi[i] * (1 + eta[i] * s)) * X[i];
        xs = xs + (0.25 * eta[i] * (1 + xi[i] * r)) * X[i];
      }
      const V3 c = cross(xr, xs);
      const double J = std::sqrt(dot(c, c));
      for (int i = 0; i < 4; ++i) w[i] += 0.25 * (1 + xi[i] * r) * (1 + eta[i] * s) * J;
    }
    double side = INFINITY;
    for (int i = 0; i < 4; ++i) {
      area_[4 * f + std::size_t(i)] = w[i];
      const V3 e = X[(i + 1) % 4] - X[i];
      side = std::min(side, std::sqrt(dot(e, e)));
    }
    face_side_[f] = side;
  }
  // check_health's threshold: a bonded face pressed deeper than half its side, t_n < −½ side K.
  tn_limit_.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) tn_limit_[f] = -0.5 * face_side_[f] * laws_[std::size_t(face_set_[f])].K_Pa_m;
  const std::size_t np = 4 * nf;
  for (auto* v : {&D_, &sp1_, &sp2_, &an_, &a1_, &a2_, &tn_, &t1_, &t2_}) v->assign(np, 0.0);
  for (auto* v : {&break_t_, &break_x_, &break_y_, &break_z_}) v->assign(nf, std::numeric_limits<double>::quiet_NaN());
  const std::size_t npair = pairs_.size();
  for (auto* v : {&pair_released_, &pair_bonded_, &pair_pressed_, &pair_slid_}) v->assign(npair, 0);
  pair_energy_.assign(npair, 0.0);
  block_damage_.assign(m.blocks(), 0.0);
  block_area_.assign(m.blocks(), 0.0);
  const auto node_block = solids_->node_block();
  for (std::size_t p = 0; p < np; ++p) {
    block_area_[std::size_t(node_block[std::size_t(node_a_[p])])] += area_[p];
    block_area_[std::size_t(node_block[std::size_t(node_b_[p])])] += area_[p];
  }
  elem_damage_.assign(m.elements(), 0.0);
  solids_->add_cell_field("interface_damage", elem_damage_);
  stats_.points = std::int64_t(np);
  stats_.pairs = std::int64_t(npair);
  // The state x(0): stored energy for the first ledger row and the stiffness for the first step.
  evaluate(false);
}

// ---- the kernel -------------------------------------------------------------------------------------

void Cohesive::evaluate(bool update) {
  const auto x = solids_->positions();
  auto f = solids_->external_force();
  auto g = solids_->gershgorin_workspace();
  const std::size_t nf = face_set_.size();
  std::fill(pair_bonded_.begin(), pair_bonded_.end(), std::uint8_t(0));
  std::fill(pair_pressed_.begin(), pair_pressed_.end(), std::uint8_t(0));
  std::fill(pair_slid_.begin(), pair_slid_.end(), std::uint8_t(0));
  std::fill(pair_energy_.begin(), pair_energy_.end(), 0.0);
  const bool stiffen = opt_.stiffness_in_stable_step;
  double stored = 0, d_damage = 0, d_friction = 0, max_damage = 0;
  std::int64_t n_damaged = 0, n_failed = 0, faces_failed = 0;
  bool changed = false;
  // Distributed blocks (Solids::distributed): a rank evaluates the faces of every pair with a block
  // of its own, so a pair across two ranks is evaluated on both, identically; each applies the
  // forces to its own nodes, and the rank owning the pair's first block counts its energy and
  // statistics. Releases are exchanged so that every rank knows every released pair.
  const bool all_own = !solids_->distributed();
  const std::span<const std::uint8_t> owned = solids_->node_owned();
  const auto own_node = [owned](std::size_t j) { return owned[j] != 0; };
  const auto counted = [&](std::size_t q) { return all_own || solids_->owns_block(std::size_t(pairs_[q].first)); };
  for (std::size_t fc = 0; fc < nf; ++fc) {
    const auto pair = std::size_t(face_pair_[fc]);
    if (!evaluates_pair(pair)) continue;
    const bool acc = counted(pair);
    if (pair_released_[pair]) {
      if (acc) n_failed += 4, faces_failed += 1, max_damage = 1;
      continue;
    }
    const auto set = std::size_t(face_set_[fc]);
    const CohesiveLaw& L = laws_[set];
    const double K = L.K_Pa_m, dn0 = law_dn0_[set], ds0 = law_ds0_[set], dd = L.delta_d_m, mu = L.friction;
    const double ds0_sq = ds0 * ds0;
    const double slide = opt_.release_slide * face_side_[fc];
    const std::int64_t* na = &node_a_[4 * fc];
    const std::int64_t* nb = &node_b_[4 * fc];
    V3 xa[4], xb[4], mid[4];
    for (int i = 0; i < 4; ++i) {
      const auto a = std::size_t(na[i]), b = std::size_t(nb[i]);
      xa[i] = {x.x[a], x.y[a], x.z[a]};
      xb[i] = {x.x[b], x.y[b], x.z[b]};
      mid[i] = 0.5 * (xa[i] + xb[i]);
    }
    // Local frame of the current mid-surface.
    V3 n = cross(mid[2] - mid[0], mid[3] - mid[1]);
    n = (1.0 / std::sqrt(dot(n, n))) * n;
    V3 e1 = (mid[1] + mid[2]) - (mid[0] + mid[3]);
    e1 = e1 - dot(e1, n) * n;
    e1 = (1.0 / std::sqrt(dot(e1, e1))) * e1;
    const V3 e2 = cross(n, e1);
    bool bonded = false, pressed = false, slid = false;
    int face_failed_points = 0;
    double e_pair = 0;
    for (int i = 0; i < 4; ++i) {
      const std::size_t p = 4 * fc + std::size_t(i);
      const V3 d = xb[i] - xa[i];
      const double dn = dot(d, n), d1 = dot(d, e1), d2 = dot(d, e2);
      const double A = area_[p];
      const double D_old = D_[p];
      double tn = 0, t1 = 0, t2 = 0, e = 0;
      if (D_old < 1) {
        // Bonded: the bilinear law.
        const double an = std::max(dn, 0.0), ds2 = d1 * d1 + d2 * d2;
        double D = D_old;
        // λ = max(a_n/δn0, |δs|/δs0) ≥ 1 needs a_n ≥ δn0 or |δs|² ≥ δs0²: the square roots and
        // divisions are only taken there (most bonded points are far below initiation).
        if (an >= dn0 || ds2 >= ds0_sq) {
          const double dm = std::sqrt(an * an + ds2);
          const double lambda = std::max(an / dn0, std::sqrt(ds2) / ds0);
          if (lambda >= 1) {
            const double dm0 = dm / lambda, dmf = dm0 + dd;
            D = std::max(D_old, std::min(1.0, dmf * (dm - dm0) / (dm * dd)));
          }
        }
        if (update) {
          // Trapezoidal work of the damaged tractions minus their stored energy's change.
          if (acc && D > D_old) d_damage += 0.5 * K * (an_[p] * an + a1_[p] * d1 + a2_[p] * d2) * (D - D_old) * A;
          an_[p] = an, a1_[p] = d1, a2_[p] = d2;
          if (D > D_old) D_[p] = D, changed = true;
          if (D >= 1) sp1_[p] = d1, sp2_[p] = d2;  // failed: the friction spring starts unstretched
        }
        const double s = 1.0 - D;
        tn = dn < 0 ? K * dn : s * K * dn;
        t1 = s * K * d1, t2 = s * K * d2;
        e = 0.5 * s * K * (an * an + ds2) + (dn < 0 ? 0.5 * K * dn * dn : 0.0);
        bonded = bonded || D < 1;
        pressed = pressed || (D >= 1 && dn < 0);  // failed now, still compressed: not yet contact's
        if (D >= 1) ++face_failed_points, n_failed += acc;
        else if (D > 0) n_damaged += acc;
        if (acc) max_damage = std::max(max_damage, D);
      } else {
        // Failed: compression and Coulomb friction only, until the pair is handed to contact.
        ++face_failed_points, n_failed += acc;
        if (acc) max_damage = 1;
        if (dn < 0) {
          tn = K * dn;
          double r1 = d1 - sp1_[p], r2 = d2 - sp2_[p];
          const double limit = -mu * tn, trial = K * std::sqrt(r1 * r1 + r2 * r2);
          if (trial > limit) {
            const double c = trial > 0 ? limit / trial : 0.0;
            r1 *= c, r2 *= c;
            if (update) {
              if (acc) d_friction += limit * (trial - limit) / K * A;
              sp1_[p] = d1 - r1, sp2_[p] = d2 - r2;
            }
          }
          t1 = K * r1, t2 = K * r2;
          e = 0.5 * K * (dn * dn + r1 * r1 + r2 * r2);
          pressed = true;
          slid = slid || std::sqrt(d1 * d1 + d2 * d2) > slide;
        } else if (update) {
          // Opened: the friction spring's energy is released (the cone closed on it).
          if (acc) d_friction += 0.5 * (t1_[p] * t1_[p] + t2_[p] * t2_[p]) / K * A;
          sp1_[p] = d1, sp2_[p] = d2;
        }
      }
      tn_[p] = tn, t1_[p] = t1, t2_[p] = t2;
      if (acc) stored += e * A;
      e_pair += e * A;
      const auto a = std::size_t(na[i]), b = std::size_t(nb[i]);
      const bool own_a = own_node(a), own_b = own_node(b);
      if (update) {
        // Traction on A towards B (t resists the separation Δ = x_b − x_a), the opposite on B.
        const V3 F = A * (tn * n + t1 * e1 + t2 * e2);
        if (own_a) f.x[a] += F.x, f.y[a] += F.y, f.z[a] += F.z;
        if (own_b) f.x[b] -= F.x, f.y[b] -= F.y, f.z[b] -= F.z;
      }
      if (stiffen) {
        const double k2 = 2.0 * K * A;
        if (own_a) g[a] += k2;
        if (own_b) g[b] += k2;
      }
    }
    if (face_failed_points == 4) {
      faces_failed += acc;
      if (update && std::isnan(break_t_[fc])) {
        const V3 c = 0.25 * (mid[0] + mid[1] + mid[2] + mid[3]);
        break_t_[fc] = t_now_, break_x_[fc] = c.x, break_y_[fc] = c.y, break_z_[fc] = c.z;
      }
    }
    pair_bonded_[pair] |= std::uint8_t(bonded);
    pair_pressed_[pair] |= std::uint8_t(pressed);
    pair_slid_[pair] |= std::uint8_t(slid);
    pair_energy_[pair] += e_pair;
  }
  std::int64_t released = 0;
  bool released_now = false;
  new_releases_.clear();
  if (update)
    for (std::size_t q = 0; q < pairs_.size(); ++q)
      if (evaluates_pair(q) && !pair_released_[q] && !pair_bonded_[q] && (!pair_pressed_[q] || pair_slid_[q]))
        new_releases_.push_back(std::int64_t(q));
  if (update && !all_own) {
    // Every rank's releases (a pair across two ranks is found on both), and whether any rank's
    // damage changed (the block damage is then reduced, collectively).
    int size = 1;
    MPI_Comm_size(comm_, &size);
    int mine[2] = {int(new_releases_.size()), changed ? 1 : 0};
    release_counts_.resize(2 * std::size_t(size));
    MPI_Allgather(mine, 2, MPI_INT, release_counts_.data(), 2, MPI_INT, comm_);
    std::vector<int>& counts = release_rank_counts_;
    std::vector<int>& first = release_rank_first_;
    counts.assign(std::size_t(size), 0), first.assign(std::size_t(size) + 1, 0);
    bool any_changed = false;
    for (int r = 0; r < size; ++r) {
      counts[std::size_t(r)] = release_counts_[2 * std::size_t(r)];
      first[std::size_t(r) + 1] = first[std::size_t(r)] + counts[std::size_t(r)];
      any_changed = any_changed || release_counts_[2 * std::size_t(r) + 1] != 0;
    }
    if (first.back() > 0) {
      all_releases_.resize(std::size_t(first.back()));
      MPI_Allgatherv(new_releases_.data(), mine[0], MPI_INT64_T, all_releases_.data(), counts.data(), first.data(),
                     MPI_INT64_T, comm_);
      std::sort(all_releases_.begin(), all_releases_.end());
      all_releases_.erase(std::unique(all_releases_.begin(), all_releases_.end()), all_releases_.end());
      new_releases_.swap(all_releases_);
    }
    changed = changed || any_changed || first.back() > 0;
  }
  for (const std::int64_t r : new_releases_) {
    const auto q = std::size_t(r);
    // Handed over: the springs of a compressed, slid pair vanish with it (ledger term handover).
    pair_released_[q] = 1;
    released_now = true;
    if (counted(q)) handover_acc_ += pair_energy_[q], stored -= pair_energy_[q];
    changed = true;
    if (release_hook_) release_hook_(pairs_[q].first, pairs_[q].second);
  }
  for (std::size_t q = 0; q < pairs_.size(); ++q) released += counted(q) ? pair_released_[q] : 0;
  if (released_now)
    for (std::size_t p = 0; p < D_.size(); ++p)
      if (pair_released_[std::size_t(face_pair_[p / 4])]) tn_[p] = 0, t1_[p] = 0, t2_[p] = 0;
  if (update) damage_acc_ += d_damage, friction_acc_ += d_friction;
  stats_.points_damaged = n_damaged, stats_.points_failed = n_failed, stats_.faces_failed = faces_failed;
  stats_.pairs_released = released;
  stats_.max_damage = max_damage;
  stats_.stored_J = stored;
  stats_.damage_J = damage_acc_;
  stats_.friction_J = friction_acc_;
  if (changed || damage_changed_) update_block_damage();
  damage_changed_ = false;
}

void Cohesive::update_block_damage() {
  const auto node_block = solids_->node_block();
  std::fill(block_damage_.begin(), block_damage_.end(), 0.0);
  for (std::size_t p = 0; p < D_.size(); ++p) {
    const double w = area_[p] * (pair_released_[std::size_t(face_pair_[p / 4])] ? 1.0 : D_[p]);
    block_damage_[std::size_t(node_block[std::size_t(node_a_[p])])] += w;
    block_damage_[std::size_t(node_block[std::size_t(node_b_[p])])] += w;
  }
  for (std::size_t b = 0; b < block_damage_.size(); ++b)
    block_damage_[b] = block_area_[b] > 0 ? block_damage_[b] / block_area_[b] : 0.0;
  if (solids_->distributed()) {
    // A block's faces are all evaluated on its owner: the owners' values, to every rank.
    for (std::size_t b = 0; b < block_damage_.size(); ++b)
      if (!solids_->owns_block(b)) block_damage_[b] = 0.0;
    MPI_Allreduce(MPI_IN_PLACE, block_damage_.data(), int(block_damage_.size()), MPI_DOUBLE, MPI_SUM, comm_);
  }
  const auto& elem_block = solids_->mesh().elem_block;
  for (std::size_t e = 0; e < elem_damage_.size(); ++e) elem_damage_[e] = block_damage_[std::size_t(elem_block[e])];
}

// ---- the phases ---------------------------------------------------------------------------------------

void Cohesive::compute_forces(const StepContext& s) {
  t_now_ = s.t;
  evaluate(true);
}

void Cohesive::energy(Ledger& ledger) const {
  ledger.add("Es_cohesive", Ledger::Role::Stored, stats_.stored_J);
  ledger.add("damage_cohesive", Ledger::Role::Dissipated, damage_acc_);
  ledger.add("friction_cohesive", Ledger::Role::Dissipated, friction_acc_);
  ledger.add("handover_cohesive", Ledger::Role::Dissipated, handover_acc_);
}

void Cohesive::history(HistoryRow& row) const {
  row.set("cohesive_points_damaged", double(stats_.points_damaged));
  row.set("cohesive_points_failed", double(stats_.points_failed));
  row.set("interfaces_broken", double(stats_.faces_failed));
  row.set("interface_pairs_released", double(stats_.pairs_released));
  row.set("cohesive_max_damage", stats_.max_damage, HistoryRow::Reduce::Max);
  // The first and the last interface face broken so far: time and centroid at its break (NaN
  // before the first). Each rank proposes its own (time, x, y, z); the earliest / latest wins.
  double first[4] = {INFINITY, 0, 0, 0}, last[4] = {-INFINITY, 0, 0, 0};
  for (std::size_t fc = 0; fc < break_t_.size(); ++fc) {
    const double t = break_t_[fc];
    if (std::isnan(t)) continue;
    if (t < first[0]) first[0] = t, first[1] = break_x_[fc], first[2] = break_y_[fc], first[3] = break_z_[fc];
    if (t > last[0]) last[0] = t, last[1] = break_x_[fc], last[2] = break_y_[fc], last[3] = break_z_[fc];
  }
  int size = 1;
  MPI_Comm_size(comm_, &size);
  all_breaks_.resize(8 * std::size_t(size));
  double mine[8] = {first[0], first[1], first[2], first[3], last[0], last[1], last[2], last[3]};
  MPI_Allgather(mine, 8, MPI_DOUBLE, all_breaks_.data(), 8, MPI_DOUBLE, comm_);
  for (int r = 0; r < size; ++r) {
    const double* q = &all_breaks_[8 * std::size_t(r)];
    if (q[0] < first[0]) std::copy(q, q + 4, first);
    if (q[4] > last[0]) std::copy(q + 4, q + 8, last);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool any = std::isfinite(first[0]);
  const char* names[4][2] = {{"interface_first_break_t_s", "interface_last_break_t_s"},
                             {"interface_first_break_x_m", "interface_last_break_x_m"},
                             {"interface_first_break_y_m", "interface_last_break_y_m"},
                             {"interface_first_break_z_m", "interface_last_break_z_m"}};
  // Every rank holds the global values: reduce by Max (the same number on every rank).
  for (int k = 0; k < 4; ++k) {
    row.set(names[k][0], any ? first[k] : nan, HistoryRow::Reduce::Max);
    row.set(names[k][1], any ? last[k] : nan, HistoryRow::Reduce::Max);
  }
}

void Cohesive::write_fields(FieldSink& sink) const {
  const std::size_t nf = face_set_.size();
  if (tri_.size() != 6 * nf) {
    tri_.resize(6 * nf);
    for (auto* v : {&tri_damage_, &tri_released_, &tri_block_a_, &tri_block_b_, &tri_break_t_}) v->resize(2 * nf);
    for (std::size_t fc = 0; fc < nf; ++fc) {
      const std::int64_t* a = &node_a_[4 * fc];
      const std::int64_t t[6] = {a[0], a[1], a[2], a[0], a[2], a[3]};
      std::copy(t, t + 6, tri_.begin() + std::ptrdiff_t(6 * fc));
      for (int k = 0; k < 2; ++k) {
        tri_block_a_[2 * fc + std::size_t(k)] = double(pairs_[std::size_t(face_pair_[fc])].first);
        tri_block_b_[2 * fc + std::size_t(k)] = double(pairs_[std::size_t(face_pair_[fc])].second);
      }
    }
  }
  for (std::size_t fc = 0; fc < nf; ++fc) {
    const bool rel = pair_released_[std::size_t(face_pair_[fc])] != 0;
    const double d = rel ? 1.0 : 0.25 * (D_[4 * fc] + D_[4 * fc + 1] + D_[4 * fc + 2] + D_[4 * fc + 3]);
    tri_damage_[2 * fc] = tri_damage_[2 * fc + 1] = d;
    tri_released_[2 * fc] = tri_released_[2 * fc + 1] = rel ? 1.0 : 0.0;
    tri_break_t_[2 * fc] = tri_break_t_[2 * fc + 1] = std::isnan(break_t_[fc]) ? -1.0 : break_t_[fc];
  }
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (solids_->distributed()) {
    // A face's damage is current on the ranks that evaluate it and never decreases: the largest
    // over the ranks is the current one (its break time too: -1 where it has none). Rank 0 writes.
    for (auto* v : {&tri_damage_, &tri_released_, &tri_break_t_})
      MPI_Allreduce(MPI_IN_PLACE, v->data(), int(v->size()), MPI_DOUBLE, MPI_MAX, comm_);
  }
  const bool write = !solids_->distributed() || rank == 0;
  const auto x = solids_->positions();
  MeshPiece p;
  p.name = "interfaces";
  p.cell_type = MeshPiece::CellType::Triangle;
  const std::span<const double> none;
  if (write) {
    p.x = x.x, p.y = x.y, p.z = x.z;
    p.connectivity = tri_;
    p.cell_data = {{"damage", {tri_damage_}},
                   {"released", {tri_released_}},
                   {"block_a", {tri_block_a_}},
                   {"block_b", {tri_block_b_}},
                   {"break_time_s", {tri_break_t_}}};
  } else {
    p.cell_data = {{"damage", {none}}, {"released", {none}}, {"block_a", {none}}, {"block_b", {none}},
                   {"break_time_s", {none}}};
  }
  sink.mesh(p);
}

// ---- checkpoint ------------------------------------------------------------------------------------

std::optional<HealthFault> Cohesive::check_health() const {
  const std::size_t np = D_.size();
  // Branch-free scan first, then locate. A sum is NaN when a term is NaN or ±Inf (or two opposite
  // infinities meet), so one finite test per point covers its nine values (session 13: the nine
  // compares were 5.6 % of a bonded k = 19 step). Distributed: the faces this rank evaluates; the
  // driver reduces the verdict over the ranks.
  double sum = 0;
  for (std::size_t p = 0; p < np; ++p)
    sum += (D_[p] + sp1_[p] + sp2_[p]) + (an_[p] + a1_[p] + a2_[p]) + (tn_[p] + t1_[p] + t2_[p]);
  const bool bad = !std::isfinite(sum);
  const auto x = solids_->positions();
  auto fault = [&](std::size_t p, const std::string& what, double value) {
    const std::size_t fc = p / 4;
    const auto& [A, B] = pairs_[std::size_t(face_pair_[fc])];
    const auto a = std::size_t(node_a_[p]), b = std::size_t(node_b_[p]);
    return HealthFault{what,
                       fmt::format("interface point {} (face {}, blocks {} and {}, nodes {} and {}), mid-point", p, fc,
                                   A, B, a, b),
                       {0.5 * (x.x[a] + x.x[b]), 0.5 * (x.y[a] + x.y[b]), 0.5 * (x.z[a] + x.z[b])},
                       value};
  };
  if (bad)
    for (std::size_t p = 0; p < np; ++p) {
      const std::pair<const char*, double> v[] = {{"damage", D_[p]},        {"slip", sp1_[p]},    {"slip", sp2_[p]},
                                                  {"separation", an_[p]},   {"separation", a1_[p]},
                                                  {"separation", a2_[p]},   {"traction", tn_[p]}, {"traction", t1_[p]},
                                                  {"traction", t2_[p]}};
      for (const auto& [what, value] : v)
        if (!std::isfinite(value)) return fault(p, std::string("NaN/Inf in interface ") + what, value);
    }
  for (std::size_t p = 0; p < np; ++p) {
    const std::size_t fc = p / 4;
    if (!(tn_[p] < tn_limit_[fc]) || pair_released_[std::size_t(face_pair_[fc])] ||
        !evaluates_pair(std::size_t(face_pair_[fc])))
      continue;
    const double depth = -tn_[p] / laws_[std::size_t(face_set_[fc])].K_Pa_m;
    return fault(p, "bonded faces pressed into each other, depth / face side", depth / face_side_[fc]);
  }
  return std::nullopt;
}

void Cohesive::save_state(StateWriter& w) const {
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"damage", &D_},         {"slip_1_m", &sp1_},      {"slip_2_m", &sp2_},   {"a_n_m", &an_},
      {"a_1_m", &a1_},         {"a_2_m", &a2_},          {"t_n_Pa", &tn_},      {"t_1_Pa", &t1_},
      {"t_2_Pa", &t2_}};
  for (const auto& [name, v] : arrays) w.pieces(name, std::span<const double>(*v));
  std::vector<std::int64_t> rel(pair_released_.begin(), pair_released_.end());
  w.pieces("pair_released", std::span<const std::int64_t>(rel));
  w.per_rank("damage_J", damage_acc_);
  w.per_rank("friction_J", friction_acc_);
  w.per_rank("handover_J", handover_acc_);
  w.per_rank("stored_J", stats_.stored_J);
  w.pieces("break_time_s", std::span<const double>(break_t_));
  w.pieces("break_x_m", std::span<const double>(break_x_));
  w.pieces("break_y_m", std::span<const double>(break_y_));
  w.pieces("break_z_m", std::span<const double>(break_z_));
}

void Cohesive::load_state(StateReader& r) {
  const std::pair<const char*, std::vector<double>*> arrays[] = {
      {"damage", &D_},         {"slip_1_m", &sp1_},      {"slip_2_m", &sp2_},   {"a_n_m", &an_},
      {"a_1_m", &a1_},         {"a_2_m", &a2_},          {"t_n_Pa", &tn_},      {"t_1_Pa", &t1_},
      {"t_2_Pa", &t2_}};
  for (const auto& [name, v] : arrays) r.pieces(name, std::span<double>(*v));
  std::vector<std::int64_t> rel(pair_released_.size());
  r.pieces("pair_released", std::span<std::int64_t>(rel));
  damage_acc_ = r.per_rank_share("damage_J");
  friction_acc_ = r.per_rank_share("friction_J");
  handover_acc_ = r.per_rank_share("handover_J");
  stats_.stored_J = r.per_rank_share("stored_J");
  if (r.has("break_time_s")) {  // checkpoints before session 6 have no breaking sequence
    r.pieces("break_time_s", std::span<double>(break_t_));
    r.pieces("break_x_m", std::span<double>(break_x_));
    r.pieces("break_y_m", std::span<double>(break_y_));
    r.pieces("break_z_m", std::span<double>(break_z_));
  }
  std::int64_t released = 0, failed = 0, damaged = 0;
  double max_damage = 0;
  for (std::size_t q = 0; q < rel.size(); ++q) {
    pair_released_[q] = std::uint8_t(rel[q] != 0);
    released += pair_released_[q];
    // The contact of a restarted run starts with every joined pair excluded: hand back these.
    if (pair_released_[q] && release_hook_) release_hook_(pairs_[q].first, pairs_[q].second);
  }
  for (std::size_t p = 0; p < D_.size(); ++p) {
    const bool rel_p = pair_released_[std::size_t(face_pair_[p / 4])] != 0;
    const double D = rel_p ? 1.0 : D_[p];
    failed += D >= 1, damaged += D > 0 && D < 1;
    max_damage = std::max(max_damage, D);
  }
  stats_.points_failed = failed, stats_.points_damaged = damaged, stats_.pairs_released = released;
  stats_.max_damage = max_damage;
  stats_.damage_J = damage_acc_, stats_.friction_J = friction_acc_;
  update_block_damage();
}

}  // namespace rb::lagrange
