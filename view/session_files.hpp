// `ffrig-view --session DIR` (scripts/rig view): a finished session from its folder, through the
// same listener as the bus: session.lcmlog (the control traffic: tasks, theta, decisions,
// refusals, heartbeats) and the last two task files (their servo samples: the e(t) and r(t) of
// the last task and of the one before). Each event is checked as the session's tools check a
// log (rig::LogVerifier with the session's key); one that fails is listed on the page, not used.
#pragma once

#include <cstdint>
#include <string>

#include "ffrig/rig/auth.hpp"
#include "view_listener.hpp"

namespace ffrig::view {

/// Plays the folder into `listener` (and `model`, for what fails). Returns [ns] the last
/// event's time (the heartbeats' "now" on the page). @throws ffrig::Error if session.lcmlog
/// cannot be read.
std::int64_t play_session(const std::string& dir, ViewListener& listener, ViewModel& model,
                          const rig::AuthSettings& auth);

}  // namespace ffrig::view
