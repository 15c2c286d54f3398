#include "core/driver.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/stop_signal.hpp"

namespace rb {

namespace {

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = long(s + 0.5);
  return fmt::format("{:02d}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60);
}

// Broadcast a string from `root` to every rank.
std::string bcast_string(MPI_Comm comm, const std::string& s, int root) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  int n = rank == root ? int(s.size()) : 0;
  MPI_Bcast(&n, 1, MPI_INT, root, comm);
  std::string out = rank == root ? s : std::string(std::size_t(n), '\0');
  if (n > 0) MPI_Bcast(out.data(), n, MPI_CHAR, root, comm);
  return out;
}

}  // namespace

Driver::Driver(MPI_Comm comm, const CaseConfig& config, RunOutputs& outputs)
    : comm_(comm), cfg_(config), out_(outputs) {
  MPI_Comm_rank(comm_, &rank_);
  tty_ = rank_ == 0 && isatty(fileno(stderr));
}

void Driver::add(std::shared_ptr<Module> module) { modules_.push_back(std::move(module)); }

StableStep Driver::global_stable_step() const {
  StableStep local;
  for (const auto& m : modules_) {
    StableStep s = m->stable_step();
    if (s.dt < local.dt) local = s;
  }
  struct {
    double dt;
    int rank;
  } in{local.dt, rank_}, res{};
  MPI_Allreduce(&in, &res, 1, MPI_DOUBLE_INT, MPI_MINLOC, comm_);
  StableStep g;
  g.dt = res.dt;
  g.who = bcast_string(comm_, local.who, res.rank);
  g.where = bcast_string(comm_, local.where, res.rank);
  return g;
}

void Driver::check_health(const StepContext& s) {
  std::optional<HealthFault> local;
  for (const auto& m : modules_) {
    local = m->check_health();
    if (local) {
      local->quantity = m->name() + ": " + local->quantity;
      break;
    }
  }
  struct {
    int ok;
    int rank;
  } in{local ? 0 : 1, rank_}, res{};
  MPI_Allreduce(&in, &res, 1, MPI_2INT, MPI_MINLOC, comm_);
  if (res.ok == 1) return;
  std::string msg;
  if (local)
    msg = fmt::format("{} = {:.6g} at {} (x = {:.6g}, {:.6g}, {:.6g} m)", local->quantity, local->value, local->where,
                      local->position[0], local->position[1], local->position[2]);
  msg = bcast_string(comm_, msg, res.rank);
  msg = fmt::format("numerical blow-up at step {}, t = {:.9g} s: {} (rank {})", s.step, s.t, msg, res.rank);
  // Keep the faulty state for diagnosis, beside (never over) the last good frame.
  FieldSink& sink = out_.begin_fault_frame(s.t, s.step);
  for (const auto& m : modules_) m->write_fields(sink);
  out_.end_fault_frame();
  out_.flush();
  const std::string good = out_.last_good_state();
  if (!good.empty()) msg += "; last good state: " + good;
  if (!last_checkpoint_path_.empty())
    msg += fmt::format("; last checkpoint: {} (step {})", last_checkpoint_path_, last_checkpoint_step_);
  throw NumericalError(msg);
}

void Driver::same_count_on_all_ranks(std::size_t n, const char* what) const {
  // The ledger and the history are summed over the ranks by position: every rank must hold the
  // same list (a module that adds its terms on one rank only corrupts the sums silently).
  long c[2] = {long(n), -long(n)};
  MPI_Allreduce(MPI_IN_PLACE, c, 2, MPI_LONG, MPI_MAX, comm_);
  if (c[0] != -c[1])
    throw Error(fmt::format("driver: the ranks hold between {} and {} {} (every module must add the same ones on "
                            "every rank)",
                            -c[1], c[0], what));
}

void Driver::write_history(const StepContext& s) {
  ledger_.clear_values();
  for (const auto& m : modules_) m->energy(ledger_);
  // Sum the ledger over ranks (every rank has the same modules, hence the same terms in order).
  std::vector<double> v;
  for (const auto& t : ledger_.terms()) v.push_back(t.value);
  same_count_on_all_ranks(v.size(), "energy-ledger terms");
  if (!v.empty()) MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_DOUBLE, MPI_SUM, comm_);
  for (std::size_t i = 0; i < v.size(); ++i) ledger_.terms()[i].value = v[i];
  if (s.step == 0) ledger_.set_reference();

  HistoryRow row;
  for (const auto& m : modules_) m->history(row);
  // Reduce the module columns by their own rule.
  std::vector<double> sum, mx, mn;
  for (const auto& c : row.columns())
    (c.reduce == HistoryRow::Reduce::Sum ? sum : c.reduce == HistoryRow::Reduce::Max ? mx : mn).push_back(c.value);
  same_count_on_all_ranks(row.columns().size(), "history columns");
  if (!sum.empty()) MPI_Allreduce(MPI_IN_PLACE, sum.data(), int(sum.size()), MPI_DOUBLE, MPI_SUM, comm_);
  if (!mx.empty()) MPI_Allreduce(MPI_IN_PLACE, mx.data(), int(mx.size()), MPI_DOUBLE, MPI_MAX, comm_);
  if (!mn.empty()) MPI_Allreduce(MPI_IN_PLACE, mn.data(), int(mn.size()), MPI_DOUBLE, MPI_MIN, comm_);
  std::size_t is = 0, ix = 0, in = 0;
  for (auto& c : row.columns())
    c.value = c.reduce == HistoryRow::Reduce::Sum ? sum[is++] : c.reduce == HistoryRow::Reduce::Max ? mx[ix++] : mn[in++];

  HistoryRow full;
  full.set("t_s", s.t);
  full.set("dt_s", s.dt_prev);
  full.set("step", double(s.step));
  for (const auto& c : row.columns()) full.set(c.name, c.value);
  for (const auto& t : ledger_.terms()) full.set(t.name + "_J", t.value);
  full.set("E_total_J", ledger_.total());
  full.set("energy_error_J", ledger_.balance_error());
  const double scale = ledger_.scale();
  full.set("energy_error_rel", scale > 0 ? std::abs(ledger_.balance_error()) / scale : 0.0);
  out_.history_row(full);
}

void Driver::write_frame(const StepContext& s) {
  FieldSink& sink = out_.begin_frame(frame_, s.t, s.step);
  for (const auto& m : modules_) m->write_fields(sink);
  out_.end_frame();
  ++frame_;
  out_.flush();
}

void Driver::progress(const StepContext& s, const StableStep& limit, bool force) {
  if (rank_ != 0) return;
  const double wall = MPI_Wtime() - wall_start_;
  const double frac = cfg_.time.end_time > 0 ? std::min(1.0, s.t / cfg_.time.end_time) : 0.0;
  const double eta = frac > 0 ? wall * (1 - frac) / frac : NAN;
  if (tty_ && (force || wall - last_tty_wall_ >= 0.5)) {
    std::fprintf(stderr, "\rstep %8ld  t %.5e s  dt %.3e s  %5.1f %%  ETA %s  [%s]   ", s.step, s.t, s.dt_prev,
                 100 * frac, hms(eta).c_str(), limit.who.c_str());
    std::fflush(stderr);
    last_tty_wall_ = wall;
  }
  if (force || wall - last_log_wall_ >= cfg_.output.progress_interval) {
    // Plain periodic line for the log file (the console gets the live line above on a terminal).
    spdlog::info("step {} t = {:.6e} s dt = {:.4e} s ({}: {}) {:.1f} % wall {} ETA {}", s.step, s.t, s.dt_prev,
                 limit.who, limit.where, 100 * frac, hms(wall), hms(eta));
    last_log_wall_ = wall;
  }
}

// The driver's own state in a checkpoint: the step context, the output schedule and the
// ledger's memory (E_total(0), scale); the modules' and the outputs' sections follow it.
void Driver::restart(StateReader& r, const std::string& from) {
  r.section("driver");
  start_.step = long(r.integer("step"));
  start_.t = r.scalar("t_s");
  start_.dt_prev = r.scalar("dt_prev_s");
  start_.dt = 0;
  frame_ = int(r.integer("frame"));
  next_history_t_ = r.scalar("next_history_t_s");
  next_field_t_ = r.scalar("next_field_t_s");
  Ledger::Memory mem;
  mem.reference_total = r.scalar("ledger_reference_total_J");
  mem.scale = r.scalar("ledger_scale_J");
  mem.has_reference = r.integer("ledger_has_reference") != 0;
  ledger_.restore(mem);
  std::string mine;
  for (const auto& m : modules_) mine += m->name() + "\n";
  std::string saved = r.text("module_names");
  if (r.integer("modules") != std::int64_t(modules_.size()) || saved != mine) {
    std::replace(saved.begin(), saved.end(), '\n', ' ');
    std::replace(mine.begin(), mine.end(), '\n', ' ');
    throw InputError(from.empty() ? "checkpoint" : from, "/driver/module_names",
                     "the checkpoint holds the modules [ " + saved + "], this run has [ " + mine +
                         "] (a different case?)");
  }
  for (const auto& m : modules_) {
    r.section(m->name());
    m->load_state(r);
  }
  r.section("outputs");
  out_.load_state(r);
  restarted_ = true;
  restart_from_ = from;
  last_checkpoint_step_ = start_.step;  // that state is on disk already
  last_checkpoint_path_ = from;
}

bool Driver::checkpoint(const StepContext& s, RunSummary& summary) {
  if (!store_ || s.step == last_checkpoint_step_) return store_ != nullptr;
  StateWriter& w = store_->begin(s.t, s.step);
  try {
    w.section("driver");
    w.integer("step", s.step);
    w.scalar("t_s", s.t);
    w.scalar("dt_prev_s", s.dt_prev);
    w.integer("frame", frame_);
    w.scalar("next_history_t_s", next_history_t_);
    w.scalar("next_field_t_s", next_field_t_);
    const Ledger::Memory mem = ledger_.memory();
    w.scalar("ledger_reference_total_J", mem.reference_total);
    w.scalar("ledger_scale_J", mem.scale);
    w.integer("ledger_has_reference", mem.has_reference ? 1 : 0);
    w.integer("modules", std::int64_t(modules_.size()));
    std::string names;
    for (const auto& m : modules_) names += m->name() + "\n";
    w.text("module_names", names);
    for (const auto& m : modules_) {
      w.section(m->name());
      m->save_state(w);
    }
    w.section("outputs");
    out_.save_state(w);
  } catch (const Error& e) {
    // Every rank has the same modules, so every rank fails here alike (no collective is half done).
    store_->abandon();
    spdlog::warn("cannot write a checkpoint: {}; checkpoints are off for the rest of this run", e.what());
    store_ = nullptr;
    return false;
  }
  const CheckpointRecord rec = store_->commit();
  last_checkpoint_step_ = s.step;
  last_checkpoint_path_ = rec.path;
  last_checkpoint_wall_ = MPI_Wtime();
  summary.checkpoint = rec.path;
  spdlog::info("checkpoint at step {} t = {:.9g} s: {} ({:.3g} MB in {:.3g} s)", s.step, s.t, rec.path, rec.bytes / 1e6,
               rec.seconds);
  return true;
}

RunSummary Driver::run() {
  RunSummary summary;
  wall_start_ = MPI_Wtime();
  last_checkpoint_wall_ = wall_start_;
  StepContext s = start_;
  const bool dynamic = std::any_of(modules_.begin(), modules_.end(), [](const auto& m) { return m->has_dynamics(); });

  if (restarted_) {
    spdlog::info("restarted at step {}, t = {:.9g} s (frame {} next)", s.step, s.t, frame_);
  } else {
    check_health(s);
    write_history(s);
    write_frame(s);
    next_history_t_ = cfg_.output.history_interval;
    next_field_t_ = cfg_.output.field_interval > 0 ? cfg_.output.field_interval : cfg_.time.end_time;
  }

  if (!dynamic) {
    spdlog::warn("no module in this case evolves in time yet (the solvers that would are not implemented in this "
                 "version): the run wrote the initial state (t = 0) only");
    summary.stop_reason = "no module with dynamics";
    out_.flush();
    return summary;
  }

  const double t_end = cfg_.time.end_time;
  const double t_tol = 1e-12 * t_end;
  StableStep limit;
  summary.stop_reason = "end time reached";
  const double wall_interval = cfg_.output.checkpoint_wall_interval;
  const long step_interval = cfg_.output.checkpoint_step_interval;
  // Each module's share of the loop (compute_forces + advance), measured in this run: the ratios
  // of docs/performance.md (e.g. the coupling's cost against the Euler step's) come from one run.
  std::vector<double> module_wall(modules_.size(), 0.0);
  const double loop_start = MPI_Wtime();
  while (s.t < t_end - t_tol) {
    if (cfg_.time.max_steps > 0 && s.step >= cfg_.time.max_steps) {
      summary.stop_reason = "step limit reached";
      break;
    }
    // 1. stable step
    limit = global_stable_step();
    if (!(limit.dt > 0) || !std::isfinite(limit.dt)) {
      if (std::isinf(limit.dt)) {
        limit.dt = cfg_.time.dt_max / cfg_.time.cfl;
        limit.who = "time.dt_max";
        limit.where = "no module limits the step";
      } else {
        throw NumericalError(fmt::format("stable step {} s from {} at {} is not positive, at step {}, t = {:.9g} s",
                                         limit.dt, limit.who, limit.where, s.step, s.t));
      }
    }
    double dt = cfg_.time.cfl * limit.dt;
    if (s.dt_prev > 0 && dt > cfg_.time.dt_growth * s.dt_prev) {
      dt = cfg_.time.dt_growth * s.dt_prev;
      limit.who = "time.dt_growth";
    }
    if (dt > cfg_.time.dt_max) {
      dt = cfg_.time.dt_max;
      limit.who = "time.dt_max";
    }
    dt = std::min(dt, t_end - s.t);
    s.dt = dt;
    // 2. forces at x(n); 3. v(n+1/2), x(n+1)
    for (std::size_t i = 0; i < modules_.size(); ++i) {
      const double w0 = MPI_Wtime();
      modules_[i]->compute_forces(s);
      module_wall[i] += MPI_Wtime() - w0;
    }
    // The forces of x(n) do not depend on dt(n+1), but the step that integrates them must be
    // stable for them: springs that appeared at x(n) (contact points, docs/contact.md) enter the
    // modules' bounds only in this phase. Without this, a pile of blocks falling onto a slope took
    // its first impact step with the free-flight step, 4 x too long, and gained 12 % of its energy
    // in it. The step can only shrink here.
    {
      const StableStep after = global_stable_step();
      const double dt_after = std::min(cfg_.time.cfl * after.dt, t_end - s.t);
      if (after.dt > 0 && dt_after < s.dt) {
        s.dt = dt = dt_after;
        limit = after;
      }
    }
    if (inject_factor_ > 0 && s.step >= inject_from_) {
      s.dt = dt = inject_factor_ * dt;  // fault injection (tests): a step beyond the stable bound
      limit.who = "injected unstable step";
    }
    for (std::size_t i = 0; i < modules_.size(); ++i) {
      const double w0 = MPI_Wtime();
      modules_[i]->advance(s);
      module_wall[i] += MPI_Wtime() - w0;
    }
    s.t += dt;
    s.dt_prev = dt;
    s.dt = 0;
    ++s.step;
    // 4. blow-up detection on the new state
    check_health(s);
    // 5. outputs
    const bool last = !(s.t < t_end - t_tol) || (cfg_.time.max_steps > 0 && s.step >= cfg_.time.max_steps);
    if (cfg_.output.history_interval == 0 || s.t >= next_history_t_ - t_tol || last) {
      write_history(s);
      if (cfg_.output.history_interval > 0)
        while (next_history_t_ <= s.t + t_tol) next_history_t_ += cfg_.output.history_interval;
    }
    if (s.t >= next_field_t_ - t_tol || last) {
      write_frame(s);
      if (cfg_.output.field_interval > 0)
        while (next_field_t_ <= s.t + t_tol) next_field_t_ += cfg_.output.field_interval;
    }
    progress(s, limit, false);
    // 6. stop request and checkpoint schedule, agreed over the ranks: one allreduce of two ints
    //    per step (no allocation). Signals: any rank's; the wall clock: rank 0's.
    int flags[2] = {stop_signal(), 0};
    if (rank_ == 0 && store_ && wall_interval > 0 && MPI_Wtime() - last_checkpoint_wall_ >= wall_interval) flags[1] = 1;
    MPI_Allreduce(MPI_IN_PLACE, flags, 2, MPI_INT, MPI_MAX, comm_);
    if (flags[0] != 0) {
      summary.stop_signal = flags[0];
      summary.stop_reason = std::string(stop_signal_name(flags[0])) + " received";
      break;
    }
    if (flags[1] != 0 || (step_interval > 0 && s.step % step_interval == 0)) checkpoint(s, summary);
  }
  if (cfg_.output.checkpoint_at_end || summary.stop_signal != 0) checkpoint(s, summary);
  if (summary.stop_signal != 0) {
    if (summary.checkpoint.empty() && last_checkpoint_step_ == s.step && restarted_) summary.checkpoint = restart_from_;
    const bool saved = !summary.checkpoint.empty() && store_ && last_checkpoint_step_ == s.step;
    if (rank_ == 0 && saved)
      spdlog::warn("stopped by {} at step {}, t = {:.9g} s; resume with:  {}", stop_signal_name(summary.stop_signal),
                   s.step, s.t, store_->resume_command(summary.checkpoint));
    else if (rank_ == 0)
      spdlog::error("stopped by {} at step {}, t = {:.9g} s; no checkpoint of this state could be written",
                    stop_signal_name(summary.stop_signal), s.step, s.t);
  }
  progress(s, limit, true);
  if (tty_) std::fprintf(stderr, "\n");
  out_.flush();
  summary.steps = s.step;
  summary.t = s.t;
  summary.wall_s = MPI_Wtime() - wall_start_;
  {
    const double loop = MPI_Wtime() - loop_start;
    double modules_total = 0;
    for (const double w : module_wall) modules_total += w;
    module_wall.push_back(loop - modules_total);
    MPI_Allreduce(MPI_IN_PLACE, module_wall.data(), int(module_wall.size()), MPI_DOUBLE, MPI_MAX, comm_);
    std::string line;
    for (std::size_t i = 0; i < module_wall.size(); ++i) {
      const std::string name = i < modules_.size() ? modules_[i]->name() : "driver";
      summary.module_wall_s.emplace_back(name, module_wall[i]);
      line += fmt::format("{}{} {:.4g} s ({:.1f} %)", i ? ", " : "", name, module_wall[i],
                          loop > 0 ? 100 * module_wall[i] / loop : 0.0);
    }
    if (rank_ == 0 && s.step > start_.step)
      spdlog::info("wall time of the {} steps by module (largest over the ranks): {}", s.step - start_.step, line);
  }
  summary.last_limit = limit;
  const double scale = ledger_.scale();
  summary.energy_error_rel = scale > 0 ? std::abs(ledger_.balance_error()) / scale : 0.0;
  return summary;
}

}  // namespace rb
