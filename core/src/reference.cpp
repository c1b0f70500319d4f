#include "ffrig/reference.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

SetpointState evaluate(const JerkSegment& s, double t) {
  const double tau = t - s.t0;
  return {s.p0 + tau * (s.v0 + tau * (s.a0 / 2.0 + tau * s.jerk / 6.0)),
          s.v0 + tau * (s.a0 + tau * s.jerk / 2.0), s.a0 + tau * s.jerk, s.jerk};
}

// Phase durations of one symmetric move of length |d|: jerk time tj, constant-acceleration
// time ta and constant-velocity time tv (Lambrechts et al. 2005, Sect. 3).
struct Durations {
  double tj, ta, tv;
};

Durations plan_move(double d, double v, double a, double j) {
  // Largest tj allowed by distance, velocity and acceleration limits.
  double tj = std::min({std::cbrt(d / (2.0 * j)), std::sqrt(v / j), a / j});
  // Constant acceleration time allowed by the velocity limit and by the distance.
  const double ta_v = v / (j * tj) - tj;
  const double ta_d = (-3.0 * tj + std::sqrt(tj * tj + 4.0 * d / (j * tj))) / 2.0;
  const double ta = std::max(0.0, std::min(ta_v, ta_d));
  const double v_peak = j * tj * (tj + ta);
  const double tv = std::max(0.0, (d - v_peak * (2.0 * tj + ta)) / v_peak);
  return {tj, ta, tv};
}

}  // namespace

ThirdOrderSetpoint::ThirdOrderSetpoint(const ReferenceConfig& config) : config_(config) {
  if (!(config.v_max > 0 && config.a_max > 0 && config.j_max > 0))
    throw ConfigError(
        fmt::format("reference limits must be positive (v_max {}, a_max {}, j_max {})",
                    config.v_max, config.a_max, config.j_max));
  if (!(config.start_time >= 0) || !(config.dwell >= 0))
    throw ConfigError("reference start_time and dwell must be >= 0");
  for (double d : config.moves)
    if (!std::isfinite(d)) throw ConfigError("reference move distances must be finite");
  double t = config.start_time;
  double p = config.initial_position;
  segments_.push_back({0.0, p, 0.0, 0.0, 0.0});
  bool first = true;
  for (double d : config.moves) {
    if (d == 0.0) continue;
    if (!first) t += config.dwell;
    first = false;
    append_move(t, p, d);
    p += d;
    t = segments_.back().t0;  // the rest segment appended by append_move starts at move end
  }
  end_time_ = t;
  final_position_ = p;
}

void ThirdOrderSetpoint::append_move(double t_start, double p_start, double distance) {
  const double sign = distance > 0 ? 1.0 : -1.0;
  const Durations d = plan_move(std::abs(distance), config_.v_max, config_.a_max, config_.j_max);
  const double J = sign * config_.j_max;
  // Seven phases: +J, 0, -J, 0 (cruise), -J, 0, +J; zero-length phases are dropped.
  const double durations[7] = {d.tj, d.ta, d.tj, d.tv, d.tj, d.ta, d.tj};
  const double jerks[7] = {J, 0.0, -J, 0.0, -J, 0.0, J};
  // Rest until the move starts.
  segments_.push_back({t_start, p_start, 0.0, 0.0, 0.0});
  double t = t_start;
  SetpointState s{p_start, 0.0, 0.0, 0.0};
  for (int i = 0; i < 7; ++i) {
    if (durations[i] <= 0.0) continue;
    segments_.back().jerk = jerks[i];
    const JerkSegment seg = segments_.back();
    t += durations[i];
    s = evaluate(seg, t);
    segments_.push_back({t, s.p, s.v, s.a, 0.0});
  }
  // The move ends at rest exactly on target: drop the rounding of the analytic integration.
  segments_.back().p0 = p_start + distance;
  segments_.back().v0 = 0.0;
  segments_.back().a0 = 0.0;
}

SetpointState ThirdOrderSetpoint::at(double t) const {
  // Last segment with t0 <= t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double value, const JerkSegment& s) { return value < s.t0; });
  if (it == segments_.begin()) return {config_.initial_position, 0.0, 0.0, 0.0};
  return evaluate(*(it - 1), t);
}

ReferenceSignals sample_reference(const ThirdOrderSetpoint& setpoint, double Ts, std::size_t N) {
  if (!(Ts > 0)) throw ConfigError("sample time Ts must be > 0");
  if (N == 0) throw ConfigError("a task needs at least one sample");
  const double duration = static_cast<double>(N) * Ts;
  if (setpoint.end_time() > duration)
    throw ConfigError(
        fmt::format("the reference ends at t = {:.6g} s but a task of {} samples of "
                    "Ts = {:.6g} s lasts only {:.6g} s",
                    setpoint.end_time(), N, Ts, duration));
  ReferenceSignals out;
  out.Ts = Ts;
  out.r.resize(N);
  out.v.resize(N);
  out.a.resize(N);
  out.j.resize(N);
  out.s.resize(N);
  for (std::size_t k = 0; k < N; ++k) {
    const SetpointState st = setpoint.at(static_cast<double>(k) * Ts);
    out.r[k] = st.p;
    out.v[k] = st.v;
    out.a[k] = st.a;
    out.j[k] = st.j;
    out.s[k] = (st.j - (k ? out.j[k - 1] : 0.0)) / Ts;
  }
  return out;
}

}  // namespace ffrig
