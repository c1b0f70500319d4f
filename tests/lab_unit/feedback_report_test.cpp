// session.json's "feedback": infinite margins as null with a note (JSON has no infinity), the
// warnings, and the outcome line saying there are some; loop.csv's columns.
#include "ffrig/lab/feedback_report.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace ffrig::lab {
namespace {

TEST(FeedbackReport, InfiniteMarginsAreNullWithANote) {
  // L = 0.5: no crossover at all.
  const FeedbackChecks c =
      feedback_checks(TransferFunction({0.5}, {1.0}), TransferFunction(), 1e-3);
  const nlohmann::json j = feedback_checks_json(c);
  EXPECT_TRUE(j["gain_margin"].is_null());
  EXPECT_TRUE(j["phase_margin_deg"].is_null());
  EXPECT_TRUE(j["f_gain_margin_hz"].is_null());
  EXPECT_NE(j["gain_margin_note"].get<std::string>().find("infinite"), std::string::npos);
  EXPECT_NE(j["phase_margin_note"].get<std::string>().find("infinite"), std::string::npos);
  EXPECT_DOUBLE_EQ(j["max_sensitivity"].get<double>(), 1 / 1.5);
  EXPECT_TRUE(j["warnings"].empty());
  records::SessionRecord report;
  report.outcome = "complete: 2 tasks";
  add_feedback_checks(report, c);
  EXPECT_EQ(report.outcome, "complete: 2 tasks");  // nothing to warn about: unchanged
}

TEST(FeedbackReport, WarningsReachTheOutcomeLine) {
  // L = 1.8 / (z - 1): max|S| = 10, GM 0.9 dB, PM 25.8 deg (loop_analysis_test.cpp).
  const FeedbackChecks c = feedback_checks(TransferFunction({0.0, 1.0}, {1.0, -1.0}),
                                           TransferFunction({1.8}, {1.0}), 1e-3);
  records::SessionRecord report;
  report.outcome = "complete: 2 tasks";
  add_feedback_checks(report, c);
  EXPECT_EQ(report.outcome, "complete: 2 tasks; 3 feedback warnings (see session.json feedback)");
  ASSERT_TRUE(report.feedback.has_value());
  const nlohmann::json& feedback = *report.feedback;
  ASSERT_EQ(feedback["warnings"].size(), 3u);
  EXPECT_NEAR(feedback["gain_margin"].get<double>(), 2 / 1.8, 1e-12);
  EXPECT_DOUBLE_EQ(feedback["f_gain_margin_hz"].get<double>(), 500.0);
  EXPECT_EQ(feedback["lines"].size(), 5u);  // two summary lines, three warnings
}

TEST(FeedbackReport, LoopCsvHasOneRowPerGridFrequencyAboveZero) {
  const RigConfig config = paper_setup();
  std::istringstream csv(loop_csv(config));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "f_hz,abs_L,phase_L_deg,re_L,im_L,abs_S,abs_T");
  std::size_t rows = 0;
  double last_f = 0;
  while (std::getline(csv, line)) {
    const double f = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(f, last_f) << line;
    last_f = f;
    ++rows;
  }
  EXPECT_EQ(rows, loop_frequency_grid(config.Ts).size() - 1);
  EXPECT_DOUBLE_EQ(last_f, 1000.0);
}

}  // namespace
}  // namespace ffrig::lab
