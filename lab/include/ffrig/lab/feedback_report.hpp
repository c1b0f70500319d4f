// The feedback checks of a config (core/loop_analysis.hpp) as the lab tools show them:
// session.json's "feedback" object (ffrig-report), ffrig-config's --json and --feedback, and the
// frequency response behind loop.png (loop.csv).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "ffrig/loop_analysis.hpp"
#include "ffrig/records/session.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::lab {

/// The checks of L = P Cfb with the config's plant (true_plant: the emulator's P, or [plant]
/// custom: your model of the stage) and [feedback] Cfb.
FeedbackChecks config_feedback_checks(const RigConfig& config);

/// {"closed_loop_stable", "max_sensitivity", "max_sensitivity_db", "f_max_sensitivity_hz",
/// "modulus_margin", "max_complementary", ..., "gain_margin", "gain_margin_db",
/// "f_gain_margin_hz", "phase_margin_deg", "f_phase_margin_hz", "gain_crossovers",
/// "phase_crossovers", "limits", "grid", "warnings", "lines"}. An infinite margin is null with
/// a "..._note" saying there is no crossover up to Nyquist (JSON has no infinity).
nlohmann::json feedback_checks_json(const FeedbackChecks& checks);

/// session.json's "feedback" (feedback_checks_json); when a check warns, the outcome line ends
/// with "; N feedback warnings (see session.json feedback)".
void add_feedback_checks(records::SessionRecord& report, const FeedbackChecks& checks);

/// loop.csv: f_hz, abs_L, phase_L_deg, re_L, im_L, abs_S, abs_T on the config's grid (f > 0).
std::string loop_csv(const RigConfig& config);

}  // namespace ffrig::lab
