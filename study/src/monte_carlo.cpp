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

namespace ffrig::study {

int updates_at(const StudySettings& s, Method method, int iteration) {
  return s.count_tasks ? iteration / tasks_per_update(method) : iteration;
}

std::int64_t tasks_at(const StudySettings& s, Method method, int iteration) {
  return s.count_tasks ? iteration
                       : static_cast<std::int64_t>(iteration) * tasks_per_update(method);
}

namespace {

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
}

// One session per method, reused over the realizations a worker runs (restart() instead of a
// new session: no re-validation and no re-allocation per realization).
class Worker {
 public:
  Worker(const RigConfig& rig, const StudySettings& settings) : settings_(settings) {
    for (Method m : settings.methods) {
      RigConfig c = rig;
      c.estimator.method = m;
      sessions_.push_back(std::make_unique<InProcessSession>(c, settings.realization_begin));
    }
  }

  // The methods' sessions advance together, one task each per round (m2's second task of an
  // update in a round of its own), their closed loops interleaved: each session's numbers are
  // those it would give alone.
  void run(std::uint64_t realization, std::vector<ThetaRow>& out) {
    const std::size_t m = sessions_.size();
    const Eigen::Index n = sessions_.front()->theta().size();
    const Eigen::VectorXd no_std =
        Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
    rows_.resize(m);
    current_.assign(m, ThetaRow{});
    tasks_.assign(m, 0);
    for (std::size_t mi = 0; mi < m; ++mi) {
      sessions_[mi]->restart(realization);
      ThetaRow& row = current_[mi];
      row.method = settings_.methods[mi];
      row.realization = realization;
      row.theta = sessions_[mi]->theta();
      row.data_std = no_std;
      rows_[mi].clear();
      rows_[mi].push_back(row);
    }
    InProcessSession* active[InProcessSession::kMaxInterleaved];
    std::size_t index[InProcessSession::kMaxInterleaved];
    TaskOutcome outcomes[InProcessSession::kMaxInterleaved];
    for (int k = 1; k <= settings_.iterations; ++k) {
      for (std::size_t mi = 0; mi < m; ++mi) current_[mi].failed = false;
      // Run the tasks this iteration stands for; an update is due after the last of them
      // (m2's pairs never straddle an iteration: both count modes align them).
      for (;;) {
        std::size_t count = 0;
        for (std::size_t mi = 0; mi < m && count < InProcessSession::kMaxInterleaved; ++mi)
          if (tasks_[mi] < tasks_at(settings_, settings_.methods[mi], k)) {
            active[count] = sessions_[mi].get();
            index[count++] = mi;
          }
        if (count == 0) break;
        InProcessSession::run_next_tasks(active, count, outcomes);
        for (std::size_t i = 0; i < count; ++i) {
          const TaskOutcome& t = outcomes[i];
          ThetaRow& row = current_[index[i]];
          ++tasks_[index[i]];
          if (!t.update_due) continue;
          if (t.update && t.decision.accepted) {
            row.data_std = t.update->std;
          } else {
            row.failed = true;
            row.data_std = no_std;
          }
        }
      }
      for (std::size_t mi = 0; mi < m; ++mi) {
        ThetaRow& row = current_[mi];
        row.iteration = k;
        row.tasks = tasks_[mi];
        row.updates = updates_at(settings_, settings_.methods[mi], k);
        row.theta = sessions_[mi]->theta();
        rows_[mi].push_back(row);
      }
    }
    for (auto& r : rows_) out.insert(out.end(), r.begin(), r.end());
  }

 private:
  const StudySettings& settings_;
  std::vector<std::unique_ptr<InProcessSession>> sessions_;
  std::vector<std::vector<ThetaRow>> rows_;  // per method, for this realization
  std::vector<ThetaRow> current_;
  std::vector<std::int64_t> tasks_;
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
  Worker w(rig, settings);
  std::vector<ThetaRow> rows;
  w.run(realization, rows);
  return rows;
}

std::vector<ThetaRow> run_study(const RigConfig& rig, const StudySettings& settings,
                                const ProgressFn& progress) {
  check_settings(settings);
  validate(rig);
  const std::size_t total = settings.realization_end - settings.realization_begin;
  unsigned threads = settings.threads > 0 ? static_cast<unsigned>(settings.threads)
                                          : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, total));

  // Each realization's rows go to its own slot: the result does not depend on which thread ran
  // it or when.
  std::vector<std::vector<ThetaRow>> per_realization(total);
  std::atomic<std::size_t> next{0}, done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&]() {
    try {
      Worker w(rig, settings);
      for (std::size_t i; (i = next.fetch_add(1)) < total;) {
        w.run(settings.realization_begin + i, per_realization[i]);
        const std::size_t d = done.fetch_add(1) + 1;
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
