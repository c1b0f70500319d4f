// A finished session as an MCAP file for Foxglove and PlotJuggler: JSON messages, each topic
// with its JSON Schema, read from the session folder the way ffrig-report reads it (session.lcmlog
// strictly, every task file through the tuner's strict reader, signatures checked with a key).
// The topics (the manual's MCAP section says what each holds):
//   /ffrig/theta      each update of the tuner: theta before and after, its 95 % interval, std
//   /ffrig/decision   each decision of the controller on an update (accepted or why not)
//   /ffrig/refusal    each task the tuner refused, and why
//   /ffrig/task       each task's end: theta it ran with, rms(e), the loop's counters
//   /ffrig/servo      every servo sample of every task: r, y, e, u, u_ff, u_fb, late
//   /ffrig/log        foxglove.Log lines: each decision, refusal and unusable task, in words
//   /ffrig/heartbeat  every process's heartbeats: state, counters, last error
// Log (and publish) times are the messages' own utime, in ns.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::import {

/// Messages written per topic.
using TopicCounts = std::map<std::string, std::uint64_t>;

/// Writes the session in `folder` to `out` (through `out`.partial, renamed when whole: a
/// refused export leaves nothing behind). @throws ImportError naming the file and what is wrong
/// (session.lcmlog unreadable or with events that do not verify or decode, a task without its
/// file, a task file that is truncated, unauthentic or incomplete), McapError (cannot write).
TopicCounts export_session_mcap(const std::string& folder, const rig::LoadedConfig& config,
                                const rig::AuthSettings& auth, const std::string& out);

}  // namespace ffrig::import
