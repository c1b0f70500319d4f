#include "ffrig/study/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "ffrig/errors.hpp"
#include "ffrig/session.hpp"
#include "ffrig/study/update_warnings.hpp"
#include "ffrig/superposed_loop.hpp"

namespace ffrig::study {

int updates_at(const StudySettings& s, Method method, int iteration) {
  return s.count_tasks ? iteration / tasks_per_update(method) : iteration;
}

std::int64_t tasks_at(const StudySettings& s, Method method, int iteration) {
  return s.count_tasks ? iteration
                       : static_cast<std::int64_t>(iteration) * tasks_per_update(method);
}

void check_settings(const StudySettings& s) {
  if (s.methods.empty()) throw ConfigError("study: no methods");
  for (std::size_t i = 0; i < s.methods.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (s.methods[i] == s.methods[j])
        throw ConfigError(std::string("study: method ") + method_name(s.methods[i]) +
                          " given twice");
  if (s.iterations < 1) throw ConfigError("study: iterations must be >= 1");
  if (s.realization_end <= s.realization_begin)
    throw ConfigError("study: the realization range is empty");
  if (s.threads < 0) throw ConfigError("study: threads must be >= 0");
  if (s.lockstep < 0) throw ConfigError("study: lockstep must be >= 0 (0: automatic)");
}

namespace {

// Sessions for `lockstep` realizations of every method, reused over the realizations a worker
// runs (restart() instead of new sessions: no re-validation and no re-allocation).
class Worker {
 public:
  // diagnose: the per-update model-set diagnostics on, and every update's warnings logged
  // (set_log); the study's own run has them off.
  Worker(const RigConfig& rig, const StudySettings& settings, bool diagnose = false)
      : settings_(settings), lanes_(static_cast<std::size_t>(settings.lockstep)) {
    if (settings.loop == LoopSource::kSuperposed) loop_ = std::make_unique<SuperposedLoop>(rig);
    for (std::size_t b = 0; b < lanes_; ++b)
      for (Method m : settings.methods) {
        RigConfig c = rig;
        c.estimator.method = m;
        // The per-update residual tests (residual_diagnostics.hpp) cost about twice the
        // update itself; the study measures coverage and instruments' disagreement over the
        // realizations instead (disagreement.hpp). The noise colour for the covariance stays.
        c.estimator.diagnostics.enabled = diagnose;
        sessions_.push_back(std::make_unique<InProcessSession>(c, settings.realization_begin));
      }
    unforced_.resize(lanes_);
  }

  std::size_t lanes() const { return lanes_; }
  void set_log(std::vector<UpdateWarnings>* log) { log_ = log; }

  // Realizations first .. first + count - 1 (count <= lanes()), in lockstep: every round runs
  // the next task of each session that still has one this iteration, then their updates,
  // batched by method. out[b] receives realization first + b's rows. Each session's numbers
  // are those it would give alone.
  void run(std::uint64_t first, std::size_t count, std::vector<ThetaRow>* out) {
    const std::size_t m = settings_.methods.size();
    const std::size_t total = count * m;
    const Eigen::Index n = sessions_.front()->theta().size();
    const Eigen::VectorXd no_std =
        Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
    rows_.resize(total);
    current_.assign(total, ThetaRow{});
    for (std::size_t s = 0; s < total; ++s) {
      InProcessSession& session = *sessions_[s];
      session.restart(first + s / m);
      ThetaRow& row = current_[s];
      row.method = settings_.methods[s % m];
      row.realization = session.realization();
      row.theta = session.theta();
      row.data_std = no_std;
      rows_[s].clear();
      rows_[s].push_back(row);
    }
    for (auto& slots : unforced_)
      for (UnforcedSlot& slot : slots) slot.task = -1;
    InProcessSession* active[InProcessSession::kMaxInterleaved];
    std::size_t index[InProcessSession::kMaxInterleaved];
    const std::vector<double>* unforced_of[InProcessSession::kMaxInterleaved];
    TaskOutcome outcomes[InProcessSession::kMaxInterleaved];
    for (int k = 1; k <= settings_.iterations; ++k) {
      for (std::size_t s = 0; s < total; ++s) {
        current_[s].failed = false;
        current_[s].refused_theta.resize(0);
        current_[s].refused_std.resize(0);
      }
      if (loop_) prepare_unforced(first, count, k);
      // Run the tasks this iteration stands for; an update is due after the last of them
      // (m2's pairs never straddle an iteration: both count modes align them).
      for (std::size_t s = 0;;) {
        std::size_t c = 0;
        for (; s < total && c < InProcessSession::kMaxInterleaved; ++s) {
          InProcessSession& session = *sessions_[s];
          if (session.next_task() >= tasks_at(settings_, settings_.methods[s % m], k)) continue;
          active[c] = &session;
          unforced_of[c] = loop_ ? &unforced(s / m, session.next_task()) : nullptr;
          index[c++] = s;
        }
        if (c == 0) {
          // Every session is through this round; another round if any has a task left
          // (m2's second task of an update).
          bool more = false;
          for (std::size_t q = 0; q < total; ++q)
            more = more ||
                   sessions_[q]->next_task() < tasks_at(settings_, settings_.methods[q % m], k);
          if (!more) break;
          s = 0;
          continue;
        }
        if (loop_)
          InProcessSession::run_next_tasks(active, c, *loop_, unforced_of, outcomes);
        else
          InProcessSession::run_next_tasks(active, c, outcomes);
        for (std::size_t i = 0; i < c; ++i) {
          const TaskOutcome& t = outcomes[i];
          ThetaRow& row = current_[index[i]];
          if (!t.update_due) continue;
          if (log_) log_update(settings_.methods[index[i] % m], *sessions_[index[i]], t);
          if (t.converged) row.converged_after = t.task;
          if (t.theta_kept) {
            row.data_std = no_std;  // theta stays theta^j: no interval of this update
          } else if (t.update && t.decision.accepted) {
            row.data_std = t.update->std;
          } else {
            row.failed = true;
            row.data_std = no_std;
            if (t.update) {  // computed, then refused: the statistics count where it landed
              row.refused_theta = t.update->theta_next;
              row.refused_std = t.update->std;
            }
          }
        }
      }
      for (std::size_t s = 0; s < total; ++s) {
        ThetaRow& row = current_[s];
        row.iteration = k;
        row.tasks = sessions_[s]->next_task();
        row.updates = updates_at(settings_, settings_.methods[s % m], k);
        row.theta = sessions_[s]->theta();
        rows_[s].push_back(row);
      }
    }
    for (std::size_t s = 0; s < total; ++s)
      out[s / m].insert(out[s / m].end(), rows_[s].begin(), rows_[s].end());
  }

 private:
  // The unforced error of one task of one lane (SuperposedLoop::unforced_error).
  struct UnforcedSlot {
    std::int64_t task = -1;
    std::vector<double> e;
  };

  // Computes the unforced errors of the tasks iteration k runs, just before they are used
  // (each is read by every method within the iteration, while it is still in cache), into the
  // slots of tasks no longer needed: a few per lane instead of one per task of the realization.
  void prepare_unforced(std::uint64_t first, std::size_t count, int k) {
    needed_.clear();
    for (Method method : settings_.methods)
      for (std::int64_t t = tasks_at(settings_, method, k - 1); t < tasks_at(settings_, method, k);
           ++t)
        if (std::find(needed_.begin(), needed_.end(), t) == needed_.end()) needed_.push_back(t);
    auto is_needed = [&](std::int64_t t) {
      return std::find(needed_.begin(), needed_.end(), t) != needed_.end();
    };
    for (std::size_t b = 0; b < count; ++b) {
      std::vector<UnforcedSlot>& slots = unforced_[b];
      for (std::int64_t t : needed_) {
        auto has = [&](const UnforcedSlot& slot) { return slot.task == t; };
        if (std::any_of(slots.begin(), slots.end(), has)) continue;
        auto free = std::find_if(slots.begin(), slots.end(),
                                 [&](const UnforcedSlot& slot) { return !is_needed(slot.task); });
        UnforcedSlot& slot = free != slots.end() ? *free : slots.emplace_back();
        slot.task = t;
        loop_->unforced_error(first + b, t, slot.e);
      }
    }
  }

  const std::vector<double>& unforced(std::size_t lane, std::int64_t task) const {
    for (const UnforcedSlot& slot : unforced_[lane])
      if (slot.task == task) return slot.e;
    throw Error("study: the unforced error of task " + std::to_string(task) +
                " was not prepared (a bug in the worker)");
  }

  void log_update(Method method, const InProcessSession& session, const TaskOutcome& t) {
    UpdateWarnings u;
    u.method = method;
    u.realization = session.realization();
    u.task = t.task;
    if (t.update) {
      u.diagnostics = t.update->diagnostics;
      u.warnings = t.update->warnings;
    }
    if (!t.estimator_error.empty())
      u.warnings.push_back(std::string(method_name(method)) +
                           ": update failed: " + t.estimator_error);
    log_->push_back(std::move(u));
  }

  const StudySettings& settings_;
  std::vector<UpdateWarnings>* log_ = nullptr;
  std::size_t lanes_;
  std::unique_ptr<SuperposedLoop> loop_;  // null for LoopSource::kSimulated
  // lanes_ x methods sessions, realization-major: session s runs method s % m of lane s / m.
  std::vector<std::unique_ptr<InProcessSession>> sessions_;
  std::vector<std::vector<UnforcedSlot>> unforced_;  // [lane]: the tasks of this iteration
  std::vector<std::int64_t> needed_;                 // tasks of the current iteration
  std::vector<std::vector<ThetaRow>> rows_;          // per session, for this batch
  std::vector<ThetaRow> current_;
};

}  // namespace

void sort_rows(std::vector<ThetaRow>& rows, const std::vector<Method>& methods) {
  auto rank = [&](Method m) {
    return std::find(methods.begin(), methods.end(), m) - methods.begin();
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const ThetaRow& a, const ThetaRow& b) {
    const auto ra = rank(a.method), rb = rank(b.method);
    if (ra != rb) return ra < rb;
    if (a.realization != b.realization) return a.realization < b.realization;
    return a.iteration < b.iteration;
  });
}

std::vector<ThetaRow> run_realization(const RigConfig& rig, const StudySettings& settings,
                                      std::uint64_t realization) {
  check_settings(settings);
  StudySettings one = settings;
  one.lockstep = 1;
  Worker w(rig, one);
  std::vector<ThetaRow> rows;
  w.run(realization, 1, &rows);
  return rows;
}

std::vector<UpdateWarnings> diagnose_realizations(const RigConfig& rig,
                                                  const StudySettings& settings,
                                                  std::uint64_t first, std::size_t count) {
  check_settings(settings);
  StudySettings one = settings;
  one.lockstep = 1;
  Worker w(rig, one, true);
  std::vector<UpdateWarnings> log;
  w.set_log(&log);
  std::vector<ThetaRow> rows;
  for (std::size_t i = 0; i < count; ++i) w.run(first + i, 1, &rows);
  const auto rank = [&](Method m) {
    return std::find(settings.methods.begin(), settings.methods.end(), m) -
           settings.methods.begin();
  };
  std::stable_sort(log.begin(), log.end(), [&](const UpdateWarnings& a, const UpdateWarnings& b) {
    if (rank(a.method) != rank(b.method)) return rank(a.method) < rank(b.method);
    if (a.realization != b.realization) return a.realization < b.realization;
    return a.task < b.task;
  });
  return log;
}

std::vector<ThetaRow> run_study(const RigConfig& rig, const StudySettings& settings,
                                const ProgressFn& progress) {
  check_settings(settings);
  validate(rig);
  const std::size_t total = settings.realization_end - settings.realization_begin;
  unsigned threads = settings.threads > 0 ? static_cast<unsigned>(settings.threads)
                                          : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, total));
  // Lockstep batches no larger than a fair share, so that a small study still uses every thread.
  StudySettings run = settings;
  const int lockstep = settings.lockstep > 0                      ? settings.lockstep
                       : settings.loop == LoopSource::kSuperposed ? 4
                                                                  : 1;
  run.lockstep = static_cast<int>(std::max<std::size_t>(
      1,
      std::min<std::size_t>(static_cast<std::size_t>(lockstep), (total + threads - 1) / threads)));

  // Each realization's rows go to its own slot: the result does not depend on which thread ran
  // it or when.
  std::vector<std::vector<ThetaRow>> per_realization(total);
  std::atomic<std::size_t> next{0}, done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&]() {
    try {
      Worker w(rig, run);
      const std::size_t lanes = w.lanes();
      for (std::size_t i; (i = next.fetch_add(lanes)) < total;) {
        const std::size_t count = std::min(lanes, total - i);
        w.run(settings.realization_begin + i, count, &per_realization[i]);
        const std::size_t d = done.fetch_add(count) + count;
        if (progress) progress(d, total);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = total;  // stop the others
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<ThetaRow> rows;
  rows.reserve(total * settings.methods.size() * static_cast<std::size_t>(settings.iterations + 1));
  for (auto& r : per_realization)
    for (auto& row : r) rows.push_back(std::move(row));
  sort_rows(rows, settings.methods);
  return rows;
}

}  // namespace ffrig::study
