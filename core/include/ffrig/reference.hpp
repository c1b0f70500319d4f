// Third-order (jerk-limited) point-to-point setpoints after Lambrechts, Boerlage and Steinbuch
// (2005): each move is seven phases of piecewise-constant jerk, integrated analytically, so the
// samples are exact and the target is reached exactly.
#pragma once

#include <cstddef>
#include <vector>

namespace ffrig {

struct ReferenceConfig {
  double start_time = 0.1;                  ///< [s] time at which the first move starts
  double dwell = 0.3;                       ///< [s] rest between the end of a move and the next
  std::vector<double> moves = {0.1, -0.1};  ///< [m] relative distance of each move, in order
  double initial_position = 0.0;            ///< [m]
  double v_max = 0.5;                       ///< [m/s]
  double a_max = 10.0;                      ///< [m/s^2]
  double j_max = 1000.0;                    ///< [m/s^3]
};

/// One phase of constant jerk starting at t0 from the state (p0, v0, a0).
struct JerkSegment {
  double t0, p0, v0, a0, jerk;
};

/// Position, velocity, acceleration and jerk at one instant.
struct SetpointState {
  double p, v, a, j;
};

class ThirdOrderSetpoint {
 public:
  /// @throws ConfigError for non-positive limits or a negative start time or dwell.
  explicit ThirdOrderSetpoint(const ReferenceConfig& config);

  /// State at time t [s]: before the first move the initial position, after the last the
  /// final target exactly.
  SetpointState at(double t) const;
  /// [s] time at which the last move ends.
  double end_time() const { return end_time_; }
  double final_position() const { return final_position_; }
  const std::vector<JerkSegment>& segments() const { return segments_; }

 private:
  void append_move(double t_start, double p_start, double distance);

  ReferenceConfig config_;
  std::vector<JerkSegment> segments_;  // ordered by t0; the last one has jerk 0 (rest)
  double end_time_ = 0.0;
  double final_position_ = 0.0;
};

/// r and its derivatives sampled at t_k = k Ts, k = 0..N-1. Jerk is piecewise constant, so its
/// derivative (snap) is a train of impulses; `s` holds its sampled form (j(k) - j(k-1)) / Ts.
struct ReferenceSignals {
  double Ts = 0.0;
  std::vector<double> r, v, a, j, s;
};

/// @throws ConfigError if N Ts does not cover the whole setpoint (the task would cut a move).
ReferenceSignals sample_reference(const ThirdOrderSetpoint& setpoint, double Ts, std::size_t N);

}  // namespace ffrig
