// Writes the fuzz targets' seed corpus into DIR/task_log, DIR/messages and DIR/config: a task
// file as the logger writes it (the paper's config, the rig's own message builders) and a short
// cut-off copy of it, one genuine encoded message of every type, and configs: a small one and
// the ones that crashed toml++ (issue 32: a dotted key ~31,000 levels deep, deep arrays, deep
// inline tables; scripts/fuzz.sh adds config/paper.toml).
//   make_seed_corpus DIR
#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/session_end_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "example_task.hpp"
#include "ffrig/rig/task_log.hpp"

namespace fs = std::filesystem;
using namespace ffrig;
using namespace ffrig::rig;

namespace {

template <class M>
void write_message(const fs::path& dir, const std::string& name, const M& m) {
  std::vector<char> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  std::ofstream(dir / name, std::ios::binary).write(b.data(), static_cast<long>(b.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seed_corpus DIR\n";
    return 2;
  }
  const fs::path root = argv[1];
  const fs::path logs = root / "task_log", messages = root / "messages", configs = root / "config";
  fs::create_directories(logs);
  fs::create_directories(messages);
  fs::create_directories(configs);
  auto write_text = [](const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
  };
  std::string deep_key = "a";
  for (int i = 0; i < 31'000; ++i) deep_key += ".a";
  write_text(configs / "deep_key.toml", deep_key + "=1\n");
  write_text(configs / "deep_array.toml", "x = " + std::string(30'000, '[') + "\n");
  std::string deep_inline = "x = ";
  for (int i = 0; i < 10'000; ++i) deep_inline += "{a=";
  write_text(configs / "deep_inline_table.toml", deep_inline + "1\n");
  write_text(configs / "small.toml",
             "# a comment [with] brackets.and.dots\n[rig]\ntasks = 3\nsamples = 600\n"
             "[tuning]\nmethod = \"m1\" # \"quoted.dots\" and [brackets]\n");

  const RigConfig config = paper_setup();
  testing::ExampleTask task = testing::example_task(config, 0);
  testing::write_task_file((logs / "task_0000.lcmlog").string(), task);
  // A short file the fuzzer mutates quickly: the start, 40 samples, the end.
  testing::ExampleTask cut = task;
  cut.servo.resize(40);
  testing::write_task_file((logs / "task_cut.lcmlog").string(), cut);
  // The logger's way: the servo samples in blocks (one of 40 here).
  testing::write_task_file((logs / "task_cut_blocks.lcmlog").string(), cut,
                           testing::ServoEvents::kBlocks);

  write_message(messages, "task_start", task.start);
  write_message(messages, "servo_sample", task.servo[100]);
  ffrig_lcm::servo_block_t block{};
  block.task = task.start.task;
  for (std::size_t k = 100; k < 110; ++k) block.samples[block.n++] = task.servo[k];
  write_message(messages, "servo_block", block);
  write_message(messages, "task_end", task.end);
  Update u;
  u.task = 0;
  u.theta_prev = u.theta_next = u.delta = u.std = u.ci95_low = u.ci95_high = config.theta_init;
  u.covariance = Eigen::Matrix2d::Identity() * 1e-6;
  u.warnings = {"bootstrap did not settle"};
  write_message(messages, "theta_update", to_message(u, "live"));
  ffrig_lcm::theta_decision_t d{};
  d.reason = "accepted";
  d.n_theta = 2;
  d.theta = to_std(config.theta_init);
  write_message(messages, "theta_decision", d);
  ffrig_lcm::task_file_t f{};
  f.path = "/tmp/session/task_0000.lcmlog";
  f.index = "/tmp/session/index.json";
  f.checksum = "0123456789abcdef";
  write_message(messages, "task_file", f);
  ffrig_lcm::heartbeat_t h{};
  h.process = "ffrig-tuner";
  h.state = "watching";
  h.state_code = ffrig_lcm::heartbeat_t::READY;
  write_message(messages, "heartbeat", h);
  ffrig_lcm::tuner_refusal_t r{};
  r.source = "live";
  r.reason = "k = 10..19 missing";
  write_message(messages, "tuner_refusal", r);
  ffrig_lcm::session_end_t se{};
  se.complete = 1;
  se.n_theta = 2;
  se.final_theta = to_std(config.theta_init);
  write_message(messages, "session_end", se);
  write_message(messages, "plant_input", ffrig_lcm::plant_input_t{});
  write_message(messages, "plant_output", ffrig_lcm::plant_output_t{});
  write_message(messages, "stage_output", ffrig_lcm::stage_output_t{});
  std::cout << "make_seed_corpus: wrote " << root.string() << "\n";
  return 0;
}
