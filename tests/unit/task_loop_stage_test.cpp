// TaskLoop of a multi-axis rig's controller (axis y of the decoupled H-drive, mimo_setup.hpp: its
// row has the paper's two functions, as the one-axis view's basis here) on memq://
// with a stand-in plant answering on FFRIG_STAGE_Y, every axis's y(k) in one message: the loop
// takes its own entry and no other; a message without an entry for it is not taken (the loop
// sends u(k) again); an unsigned message, one larger than the channel's bound and one of another
// stage's number of axes are refused, counted and named, and the task's data are the genuine
// answers'. On the realtime clock the loop may wait for its answer on the CPU
// (TaskLoop::spin_for_answers, what it does at SCHED_FIFO) with the same data and resends.
#include <gtest/gtest.h>
#include <ffrig_lcm/stage_output_t.hpp>

#include <functional>
#include <vector>

#include "controller_parts.hpp"
#include "mimo_setup.hpp"
#include "task_loop.hpp"

namespace ffrig::rig {
namespace {

using Stage = ffrig_lcm::stage_output_t;

constexpr std::size_t kAxis = 1;       // y
constexpr std::size_t kSamples = 200;  // of the H-drive's references
// theta of axis y's row (v[y,y], a[y,y]): zero, the loop's data do not depend on it here
const Eigen::VectorXd kRowTheta = Eigen::VectorXd::Zero(2);

MimoAxisSetup axis_y() {
  ffrig::test::HDrive h = ffrig::test::hdrive(false);
  MimoAxisSetup s;
  s.model = h.model;
  s.axis = kAxis;
  s.reference = h.reference;
  for (auto& r : s.reference) r.resize(kSamples);
  return s;
}

double y_of(std::int64_t k) { return 1e-6 * static_cast<double>(k % 11); }

// The controller's parts for axis y, its loop on FFRIG_STAGE_Y, and a stand-in plant whose
// answer to u(k) is given by `answer` (called with u(k) and a stage answer with both entries).
struct StageRig : test::PartPorts {
  using Answer = std::function<void(const ffrig_lcm::plant_input_t&, Stage&, test::StandIn&)>;
  StageRig(const LoadedConfig& c, Answer answer)
      : PartPorts(c),
        setup(axis_y()),
        blocks(bus, auth),
        loop(axis_ports(), auth, blocks, kept),
        plant(lcm, auth, "plant stand-in") {
    bus.direct(channel::kStageOutput, setup.stage_bus_url)
        .subscribe<TaskLoop, &TaskLoop::on_stage_output>(&loop, 1000);
    plant.on<ffrig_lcm::plant_input_t>(channel::kPlantInput, [this, answer](const auto& u) {
      Stage m{};
      m.task = u.task;
      m.k = u.k;
      m.n_axes = 2;
      m.answered[0] = m.answered[1] = 1;
      m.y[0] = 99.0;  // axis x's: never axis y's
      m.y[1] = y_of(u.k);
      answer(u, m, plant);
    });
    loop.warm_up();
  }
  ControllerPorts axis_ports() {
    ControllerPorts p = ports();
    p.axis = &setup;
    return p;
  }
  MimoAxisSetup setup;
  KeptTask kept;
  ServoBlocks blocks;
  TaskLoop loop;
  test::StandIn plant;
};

LoadedConfig stage_config() {
  return test::part_config("wait_for = []\nresend_after = 0.002\nplant_timeout = 60\n", kSamples);
}

void expect_genuine_samples(const StageRig& r, const TaskResult& result) {
  EXPECT_EQ(result.end.status, 0);
  EXPECT_EQ(result.end.samples_closed, static_cast<std::int64_t>(kSamples));
  ASSERT_EQ(r.kept.samples.size(), kSamples);
  for (std::size_t k = 0; k < kSamples; ++k)
    EXPECT_EQ(r.kept.samples[k].y, y_of(static_cast<std::int64_t>(k))) << k;  // its entry's y
}

TEST(TaskLoopStage, TheLoopTakesItsOwnEntry) {
  StageRig r(stage_config(), [](const auto&, Stage& m, test::StandIn& plant) {
    plant.publish(channel::kStageOutput, m);
  });
  const TaskResult result = r.loop.run(0, kRowTheta, -1);
  expect_genuine_samples(r, result);
  // memq loses nothing; a resend comes only of a slow run (resend_after is 2 ms, and sanitizers
  // are slow): each answer past the first of its u(k) is stale, and only those.
  EXPECT_LE(result.end.stale_y, result.end.resends);
}

TEST(TaskLoopStage, AnAnswerForAnotherAxisIsNotTaken) {
  // The first answer to u(k) of the first 20 samples is axis x's alone (a repeat for x): the loop
  // waits and sends u(k) again; the answer to the resend has its entry.
  StageRig r(stage_config(), [](const auto& u, Stage& m, test::StandIn& plant) {
    if (u.k < 20 && u.resend == 0) m.answered[1] = 0;
    plant.publish(channel::kStageOutput, m);
  });
  const TaskResult result = r.loop.run(0, kRowTheta, -1);
  expect_genuine_samples(r, result);
  // At least one resend for each of the 20; a slow run (sanitizers) resends more. Every answer
  // with this axis's entry past the first of its u(k) is stale: at most (samples - 20) +
  // resends answers have it, and kSamples are taken. Counting the 20 answers without it would
  // break this bound: another axis's entry is not an answer of this one's.
  EXPECT_GE(result.end.resends, 20);
  EXPECT_LE(result.end.stale_y, result.end.resends - 20);
}

TEST(TaskLoopStage, ForgedOversizedAndForeignAnswersAreRefusedAndNamed) {
  StageRig* rig = nullptr;
  StageRig r(stage_config(), [&rig](const auto& u, Stage& m, test::StandIn& plant) {
    if (u.k == 10 && u.resend == 0) {
      Stage forged = m;
      forged.y[1] = 77.0;
      test::StandIn unsigned_sender(rig->lcm, AuthSettings{}, "forger");
      unsigned_sender.publish(channel::kStageOutput, forged);  // no trailer
      std::vector<std::uint8_t> big(static_cast<std::size_t>(forged.getEncodedSize()) + 100);
      forged.encode(big.data(), 0, forged.getEncodedSize());
      plant.publish_bytes(channel::kStageOutput, big);  // signed, over the channel's bound
      Stage other = forged;
      other.n_axes = 3;
      plant.publish(channel::kStageOutput, other);  // signed, another stage's shape
    }
    plant.publish(channel::kStageOutput, m);
  });
  rig = &r;
  testing::internal::CaptureStderr();
  const TaskResult result = r.loop.run(0, kRowTheta, -1);
  const std::string err = testing::internal::GetCapturedStderr();
  expect_genuine_samples(r, result);
  EXPECT_EQ(r.verifier.refused(), 2);  // the unsigned and the oversized one
  EXPECT_EQ(r.heartbeat.decode_errors(), 3);
  EXPECT_NE(err.find("on FFRIG_STAGE_Y: no authentication trailer"), std::string::npos) << err;
  EXPECT_NE(err.find("on FFRIG_STAGE_Y: larger than any message of the channel"), std::string::npos)
      << err;
  EXPECT_NE(err.find("refused a message on FFRIG_STAGE_Y: it answers 3 axes, the stage has 2 "
                     "(task 0, k = 10)"),
            std::string::npos)
      << err;
}

TEST(TaskLoopStage, WaitingOnTheCpuKeepsTheDataAndTheResends) {
  // The realtime clock, the loop waiting for y(k) on its CPU (as at SCHED_FIFO; here for up to
  // 1 s, so that a slow run, under sanitizers, takes every answer there too) and, to compare,
  // asleep in ppoll. The first answers to u(k) of k = 30..39 are lost: u(k) is sent again after
  // resend_after (2 ms) while the loop waits on its CPU.
  const LoadedConfig c = test::part_config(
      "wait_for = []\nresend_after = 0.002\nplant_timeout = 60\nclock = \"realtime\"\n", kSamples);
  auto lossy = [](const auto& u, Stage& m, test::StandIn& plant) {
    if (u.k >= 30 && u.k < 40 && u.resend == 0) return;
    plant.publish(channel::kStageOutput, m);
  };
  StageRig asleep(c, lossy);
  asleep.loop.spin_for_answers(0);
  const TaskResult slept = asleep.loop.run(0, kRowTheta, -1);
  StageRig spinning(c, lossy);
  spinning.loop.spin_for_answers(1'000'000'000);
  const TaskResult spun = spinning.loop.run(0, kRowTheta, -1);
  expect_genuine_samples(asleep, slept);
  expect_genuine_samples(spinning, spun);
  EXPECT_EQ(asleep.loop.answers_while_spinning(), 0);
  EXPECT_EQ(spinning.loop.answers_while_spinning(), static_cast<std::int64_t>(kSamples));
  EXPECT_GE(spun.end.resends, 10);
  for (std::size_t k = 0; k < kSamples; ++k) {
    EXPECT_EQ(spinning.kept.samples[k].u, asleep.kept.samples[k].u) << k;
    EXPECT_EQ(spinning.kept.samples[k].e, asleep.kept.samples[k].e) << k;
  }
}

}  // namespace
}  // namespace ffrig::rig
