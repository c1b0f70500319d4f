// The checks between a recording and the task data: each bad case refused naming the file, the
// column or variable and the row; a good recording gives exactly its values.
#include "ffrig/import/recording_check.hpp"

#include <cmath>

#include "ffrig/import/csv_recording.hpp"
#include "import_fixture.hpp"

namespace ffrig::import::testing {
namespace {

class RecordingCheck : public ImportTest {
 protected:
  ImportedTask import(const Columns& c, const SignalNames& names = {}) {
    return check_recording(read_csv_recording(write_csv("rec.csv", c), names), settings_, config_,
                           "paper.toml");
  }
  std::string refusal(const Columns& c, const SignalNames& names = {}) {
    return error_of([&] { import(c, names); });
  }
  std::string file() const { return path("rec.csv"); }
};

TEST_F(RecordingCheck, AGoodRecordingIsTheTaskDataBitForBit) {
  const ImportedTask t = import(columns_);
  EXPECT_EQ(t.data.r, columns_.values[1]);
  EXPECT_EQ(t.data.y, columns_.values[2]);
  EXPECT_EQ(t.data.e, columns_.values[3]);
  EXPECT_EQ(t.data.theta, config_.theta_init);
  EXPECT_EQ(t.Ts, config_.Ts);
  EXPECT_TRUE(t.config_reference);
  EXPECT_TRUE(t.warnings.empty());
}

TEST_F(RecordingCheck, WithoutERecordedEIsRMinusY) {
  Columns c = columns_;
  c.names.pop_back();
  c.values.pop_back();
  const ImportedTask t = import(c);
  for (std::size_t k = 0; k < t.data.samples(); ++k)
    ASSERT_EQ(t.data.e[k], t.data.r[k] - t.data.y[k]) << k;
}

TEST_F(RecordingCheck, ANonUniformTimeColumnIsRefusedWhereItJumps) {
  Columns c = columns_;
  for (auto& v : c.values) v.erase(v.begin() + 1234);  // one sample lost: t jumps by 2 Ts
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 't', row 1235 (line 1236): the time steps by 0.001 s"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("not uniform"), std::string::npos) << why;
}

TEST_F(RecordingCheck, TimeGoingBackwardsIsRefused) {
  Columns c = columns_;
  c.values[0][11] = c.values[0][10];  // a repeated time stamp
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 't', row 12 (line 13): the time steps by 0 s"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("time goes backwards"), std::string::npos) << why;
}

TEST_F(RecordingCheck, ATsOtherThanTheConfigsIsRefused) {
  Columns c = columns_;
  for (std::size_t k = 0; k < c.values[0].size(); ++k) c.values[0][k] = 1e-3 * k;
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 't': Ts is 0.001 s, paper.toml has [rig] Ts = 0.0005 s"),
            std::string::npos)
      << why;
}

TEST_F(RecordingCheck, NoTimeColumnNeedsTs) {
  Columns c = columns_;
  c.names[0] = "time_s";
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": no time column 't': give Ts with --ts"), std::string::npos) << why;
  settings_.Ts = 5e-4;
  EXPECT_EQ(import(c).data.r, columns_.values[1]);
  settings_.Ts = 1e-3;
  EXPECT_NE(refusal(c).find(file() + ": --ts: Ts is 0.001 s, paper.toml has [rig] Ts = 0.0005 s"),
            std::string::npos);
}

TEST_F(RecordingCheck, AnEThatIsNotRMinusYIsRefusedAtItsRow) {
  Columns c = columns_;
  c.values[3][100] += 1e-4;
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 'e', row 101 (line 102): e = "), std::string::npos) << why;
  EXPECT_NE(why.find("but r - y = "), std::string::npos) << why;
}

TEST_F(RecordingCheck, AnEOfTheOtherSignIsRefusedWithTheHint) {
  Columns c = columns_;
  for (double& e : c.values[3]) e = -e;
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 'e', row "), std::string::npos) << why;
  EXPECT_NE(why.find("e looks like y - r"), std::string::npos) << why;
  settings_.e_scale = -1;
  EXPECT_EQ(import(c).data.e, columns_.values[3]);
}

TEST_F(RecordingCheck, AnEInMicrometresIsRefusedWithTheHint) {
  Columns c = columns_;
  for (double& e : c.values[3]) e *= 1e6;
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 'e', row "), std::string::npos) << why;
  EXPECT_NE(why.find("e is 1e+06 times r - y at every row (other units): give --e-scale 1e-06"),
            std::string::npos)
      << why;
}

TEST_F(RecordingCheck, YInMillimetresAgainstRInMetresIsRefused) {
  Columns c = columns_;
  for (double& y : c.values[2]) y *= 1e3;
  c.names.pop_back();  // e would be refused first
  c.values.pop_back();
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 'y', row "), std::string::npos) << why;
  EXPECT_NE(why.find("'y' is about 1000 times 'r'"), std::string::npos) << why;
  EXPECT_NE(why.find("--y-scale 0.001"), std::string::npos) << why;
  settings_.y_scale = 1e-3;  // what the message suggests: accepted, y back in metres
  const ImportedTask t = import(c);
  for (std::size_t k = 0; k < t.data.samples(); ++k)
    ASSERT_NEAR(t.data.y[k], columns_.values[2][k], 1e-15) << k;
}

TEST_F(RecordingCheck, RAndYOfSomewhatDifferentScalesGiveAWarning) {
  Columns c = columns_;
  for (double& y : c.values[2]) y *= 3;
  c.names.pop_back();
  c.values.pop_back();
  const ImportedTask t = import(c);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find(file() + ": column 'y' and r: rms(y) / rms(r) = 3"),
            std::string::npos)
      << t.warnings[0];
}

TEST_F(RecordingCheck, AReferenceOtherThanTheConfigsIsRefusedWhenAskedFor) {
  Columns c = columns_;
  c.values[1][2000] += 1e-3;
  c.values[3][2000] += 1e-3;  // e = r - y still
  const ImportedTask recorded = import(c);
  EXPECT_FALSE(recorded.config_reference);
  EXPECT_NE(recorded.reference_text.find("recorded: " + file() + " (column 'r')"),
            std::string::npos);
  settings_.reference = ReferenceRule::kConfig;
  const std::string why = refusal(c);
  EXPECT_NE(why.find(file() + ": column 'r', row 2001 (line 2002): r = "), std::string::npos)
      << why;
  EXPECT_NE(why.find("not the config's reference"), std::string::npos) << why;
  EXPECT_TRUE(import(columns_).config_reference);
}

TEST_F(RecordingCheck, ThetaMustFitTheBasis) {
  settings_.theta = Eigen::Vector3d(1, 2, 3);
  const std::string why = refusal(columns_);
  EXPECT_NE(why.find("--theta has 3 entries, the basis of paper.toml has 2 (a, s)"),
            std::string::npos)
      << why;
}

TEST_F(RecordingCheck, ZeroReferenceIsRefused) {
  Columns c = columns_;
  for (auto* v : {&c.values[1], &c.values[3]}) std::fill(v->begin(), v->end(), 0.0);
  for (std::size_t k = 0; k < c.values[2].size(); ++k) c.values[3][k] = -c.values[2][k];
  EXPECT_NE(refusal(c).find(file() + ": column 'r': zero at every row"), std::string::npos);
}

TEST(NumberList, ExactAndStrict) {
  const Eigen::VectorXd t = parse_number_list("16,1e-05", "--theta");
  EXPECT_EQ(t[0], 16.0);
  EXPECT_EQ(t[1], 1e-05);
  EXPECT_EQ(parse_number_list("22.000011796157942", "x")[0], 22.000011796157942);
  EXPECT_EQ(error_of([] { parse_number_list("16,,1", "--theta"); }),
            "--theta entry 2: '' is not a number");
  EXPECT_EQ(error_of([] { parse_number_list("16,nan", "--theta"); }),
            "--theta entry 2: 'nan' is not finite");
}

}  // namespace
}  // namespace ffrig::import::testing
