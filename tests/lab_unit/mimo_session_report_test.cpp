// session.json of a multi-axis rig session (lab/src/mimo_session_report.cpp): lateness stays
// per axis. Each axis's controller counts its own late ticks; the stacked record keeps every
// axis's count per task in "axes" and gives the stage's task the sum, not axis 0's alone.
#include "ffrig/lab/mimo_session_report.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace ffrig::lab {
namespace {

// One axis's one-axis record: `overruns` late ticks in task j, one parameter.
records::SessionRecord axis_record(const std::vector<std::int64_t>& overruns, double theta) {
  records::SessionRecord r;
  r.outcome = "tuned";
  r.final_theta = {theta};
  for (std::size_t j = 0; j < overruns.size(); ++j) {
    records::SessionTask t;
    t.task = static_cast<std::int64_t>(j);
    t.theta = {theta};
    t.end.status = ffrig_lcm::task_end_t::STATUS_COMPLETE;
    t.end.samples = t.end.samples_closed = 3000;
    t.end.overruns = overruns[j];
    t.end.error_rms = 3e-8;
    r.tasks.push_back(t);
  }
  return r;
}

TEST(MimoSessionReport, LateTicksPerAxisAndTheStagesSum) {
  MimoReportContext c;
  c.theta_names = {"a[x,x]", "a[y,y]"};
  c.theta0 = Eigen::Vector2d(22.0, 14.0);
  c.axis_names = {"x", "y"};
  c.lambda = {2.5e-8, 4e-8};
  c.axis_parameters = {{0}, {1}};
  const records::SessionRecord r =
      mimo_session_record({axis_record({3, 0}, 22.0), axis_record({5, 7}, 14.0)}, c);
  ASSERT_TRUE(r.axes);
  ASSERT_EQ(r.axes->size(), 2u);
  EXPECT_EQ(r.axes->at(0).overruns, (std::vector<std::int64_t>{3, 0}));
  EXPECT_EQ(r.axes->at(1).overruns, (std::vector<std::int64_t>{5, 7}));
  ASSERT_EQ(r.tasks.size(), 2u);
  EXPECT_EQ(r.tasks[0].end.overruns, 8);
  EXPECT_EQ(r.tasks[1].end.overruns, 7);
  // The file spells it so, and reads back the same.
  const std::string text = records::session_text(r);
  EXPECT_EQ(records::session_text(records::parse_session(text, "session.json")), text);
}

}  // namespace
}  // namespace ffrig::lab
