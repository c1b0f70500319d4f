// The .mat reader (libmatio): v5 and v7.3 read back bit for bit; each bad variable refused naming
// the file, the variable and the row.
#include "ffrig/import/mat_recording.hpp"

#include <cmath>
#include <limits>

#include "import_fixture.hpp"

namespace ffrig::import::testing {
namespace {

class MatRecording : public ImportTest, public ::testing::WithParamInterface<mat_ft> {};

TEST_P(MatRecording, ReadsTheNamedVariablesBitForBit) {
  const std::string p = write_mat("rec.mat", columns_, GetParam());
  ASSERT_TRUE(looks_like_mat_file(p));
  const Recording rec = read_mat_recording(p, {});
  expect_example_columns(rec);
  const ImportedTask t = check_recording(rec, settings_, config_, "paper.toml");
  EXPECT_EQ(t.data.y, columns_.values[2]);
}

TEST_P(MatRecording, NaNIsRefusedAtItsRow) {
  Columns c = columns_;
  c.values[2][16] = std::numeric_limits<double>::quiet_NaN();
  const std::string p = write_mat("rec.mat", c, GetParam());
  EXPECT_EQ(error_of([&] { read_mat_recording(p, {}); }),
            p + ": variable 'y', row 17: NaN is not finite");
}

TEST_P(MatRecording, InfIsRefusedAtItsRow) {
  Columns c = columns_;
  c.values[0][5999] = std::numeric_limits<double>::infinity();
  const std::string p = write_mat("rec.mat", c, GetParam());
  EXPECT_EQ(error_of([&] { read_mat_recording(p, {}); }),
            p + ": variable 't', row 6000: Inf is not finite");
}

TEST_P(MatRecording, VariablesOfDifferentLengthsAreRefusedAtTheFirstMissingRow) {
  const std::string p = write_mat("rec.mat", columns_, GetParam(), 3);  // e one short
  const Recording rec = read_mat_recording(p, {});
  const std::string why = error_of([&] { check_recording(rec, settings_, config_, "paper.toml"); });
  EXPECT_EQ(why, p + ": variable 'e', row 6000: no value ('e' has 5999 rows, 'r' has 6000): the "
                     "variables have different lengths");
}

TEST_P(MatRecording, AMissingVariableIsNamed) {
  Columns c = columns_;
  c.names[1] = "ref";
  const std::string p = write_mat("rec.mat", c, GetParam());
  EXPECT_EQ(error_of([&] { read_mat_recording(p, {}); }),
            p + ": no variable 'r'; name it with --r-name");
  SignalNames names;
  names.r = "ref";
  EXPECT_EQ(read_mat_recording(p, names).r.values, columns_.values[1]);
}

TEST_P(MatRecording, AMatrixOrAnIntegerVariableIsRefused) {
  const std::string p = path("bad.mat");
  mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, GetParam());
  ASSERT_NE(mat, nullptr);
  std::vector<double> m(2 * 6000, 0.1);
  std::size_t dims[2] = {2, 6000};
  matvar_t* v = Mat_VarCreate("r", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, m.data(), 0);
  Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
  Mat_VarFree(v);
  std::vector<std::int32_t> counts(6000, 7);
  std::size_t col[2] = {6000, 1};
  v = Mat_VarCreate("y", MAT_C_INT32, MAT_T_INT32, 2, col, counts.data(), 0);
  Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
  Mat_VarFree(v);
  Mat_Close(mat);
  EXPECT_EQ(error_of([&] { read_mat_recording(p, {}); }),
            p + ": variable 'r': is a 2 x 6000 matrix; a signal must be a vector (save each "
                "signal as its own variable)");
  SignalNames names;
  names.r = "y";  // the integer one as r: refused by class
  EXPECT_EQ(error_of([&] { read_mat_recording(p, names); }),
            p + ": variable 'y': is int32, not a vector of doubles (or singles)");
}

TEST_P(MatRecording, AVariableLongerThanMaxSamplesIsRefusedFromItsHeader) {
  const std::string p = write_mat("rec.mat", columns_, GetParam());
  EXPECT_EQ(error_of([&] { read_mat_recording(p, {}, {1000}); }),
            p + ": variable 'r': 6000 elements, more than 1000 ([lcm] max_samples)");
}

INSTANTIATE_TEST_SUITE_P(V5AndV73, MatRecording, ::testing::Values(MAT_FT_MAT5, MAT_FT_MAT73),
                         [](const auto& info) {
                           return std::string(info.param == MAT_FT_MAT5 ? "v5" : "v73");
                         });

TEST_F(ImportTest, NotAMatFileIsRefusedByName) {
  const std::string p = write_csv("rec.mat", columns_);
  EXPECT_FALSE(looks_like_mat_file(p));
  const std::string why = error_of([&] { read_mat_recording(p, {}); });
  EXPECT_EQ(why.rfind(p + ": not a MATLAB .mat file libmatio can read", 0), 0u) << why;
  EXPECT_EQ(error_of([&] { read_mat_recording(path("none.mat"), {}); }),
            path("none.mat") + ": cannot open: No such file or directory");
}

}  // namespace
}  // namespace ffrig::import::testing
