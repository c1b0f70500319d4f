// The imported task file is a task file like the logger's: the tuner's strict reader takes it
// back whole with the bus key (and refuses it with another key); nothing is left on a failed
// write; the export to CSV and .mat reads back bit for bit.
#include "ffrig/import/task_file_writer.hpp"

#include <random>

#include "ffrig/import/csv_recording.hpp"
#include "ffrig/import/export.hpp"
#include "ffrig/import/mat_recording.hpp"
#include "ffrig/rig/task_log.hpp"
#include "import_fixture.hpp"

namespace ffrig::import::testing {
namespace {

rig::AuthSettings test_key(std::uint8_t fill, std::uint64_t session) {
  rig::AuthSettings a;
  rig::AuthKey k;
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(fill + i);
  a.key = k;
  a.session = session;
  return a;
}

using TaskFile = ImportTest;

TEST_F(TaskFile, TheTunersReaderTakesItBackWithTheKey) {
  const ImportedTask t = check_recording(read_csv_recording(write_csv("rec.csv", columns_), {}),
                                         settings_, config_, "paper.toml");
  const rig::AuthSettings auth = test_key(1, 0x5e55);
  const std::string out = path("task.lcmlog");
  write_task_file(out, t, config_, auth, "rec.csv");
  const TaskData back = rig::read_task_file(out, config_, {}, &auth);
  EXPECT_EQ(back.r, t.data.r);
  EXPECT_EQ(back.y, t.data.y);
  EXPECT_EQ(back.e, t.data.e);
  EXPECT_EQ(back.theta, t.data.theta);
  EXPECT_EQ(back.task, 0);

  const rig::AuthSettings other = test_key(2, 0x5e55);
  const std::string why = [&] {
    try {
      rig::read_task_file(out, config_, {}, &other);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(why.find("fails authentication"), std::string::npos) << why;
}

TEST_F(TaskFile, ASourceNameTooLongForTheTaskStartIsCutNotRefused) {
  const ImportedTask t = check_recording(read_csv_recording(write_csv("rec.csv", columns_), {}),
                                         settings_, config_, "paper.toml");
  const std::string out = path("task.lcmlog");
  write_task_file(out, t, config_, {}, std::string(5000, 'x'));
  EXPECT_EQ(rig::read_task_file(out, config_, {}, nullptr).y, t.data.y);
}

TEST_F(TaskFile, AFailedWriteLeavesNothing) {
  const ImportedTask t = check_recording(read_csv_recording(write_csv("rec.csv", columns_), {}),
                                         settings_, config_, "paper.toml");
  const std::string out = path("no-such-folder/task.lcmlog");
  const std::string why = error_of([&] { write_task_file(out, t, config_, {}, "rec.csv"); });
  EXPECT_EQ(why.rfind(out + ".part: cannot write", 0), 0u) << why;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".part"));
}

// Doubles of every magnitude and sign the signals may hold: the decimal text of the CSV and
// the .mat's IEEE bytes both give back the same bits.
TEST_F(TaskFile, ExportReadsBackBitForBit) {
  TaskData d;
  d.task = 7;
  d.theta = config_.theta_init;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 3);
  for (int k = 0; k < 2000; ++k) {
    for (auto* v : {&d.r, &d.y, &d.e, &d.u}) v->push_back(std::ldexp(mantissa(rng), exponent(rng)));
  }
  auto check = [&](const Recording& rec) {
    EXPECT_EQ(rec.r.values, d.r);
    EXPECT_EQ(rec.y.values, d.y);
    EXPECT_EQ(rec.e.values, d.e);
    EXPECT_EQ(rec.u.values, d.u);
    ASSERT_EQ(rec.t.values.size(), d.r.size());
    EXPECT_EQ(rec.t.values[1999], 1999 * config_.Ts);
  };
  export_csv(path("x.csv"), d, config_.Ts);
  check(read_csv_recording(path("x.csv"), {}));
  export_mat(path("x5.mat"), d, config_.Ts, MatVersion::kV5);
  check(read_mat_recording(path("x5.mat"), {}));
  export_mat(path("x73.mat"), d, config_.Ts, MatVersion::kV73);
  check(read_mat_recording(path("x73.mat"), {}));
}

}  // namespace
}  // namespace ffrig::import::testing
