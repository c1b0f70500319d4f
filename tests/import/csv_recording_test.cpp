// The CSV reader: named columns in any order, bit-exact numbers, and every malformed file
// refused naming the file, the column, the row and the line.
#include "ffrig/import/csv_recording.hpp"

#include "import_fixture.hpp"

namespace ffrig::import::testing {
namespace {

using CsvRecording = ImportTest;

TEST_F(CsvRecording, ReadsTheNamedColumnsBitForBit) {
  const std::string p = write_csv("rec.csv", columns_);
  const Recording rec = read_csv_recording(p, {});
  expect_example_columns(rec);
  ASSERT_EQ(rec.lines.size(), columns_.values[0].size());
  EXPECT_EQ(rec.lines.front(), 2);  // line 1 is the header
}

TEST_F(CsvRecording, OtherNamesOrderExtraColumnsAndDelimiter) {
  const std::string p = path("lab.csv");
  std::ofstream(p) << "\xEF\xBB\xBF"
                      "sample; \"pos ref\" ;time;pos;note\n"
                   << "0;0.5;0;0.25;a\n\n"
                   << "1;0.75;0.001;0.5;\"b;c\"\r\n";
  SignalNames names;
  names.t = "time";
  names.r = "pos ref";
  names.y = "pos";
  const Recording rec = read_csv_recording(p, names, {';'});
  EXPECT_EQ(rec.r.values, (std::vector<double>{0.5, 0.75}));
  EXPECT_EQ(rec.y.values, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(rec.t.values, (std::vector<double>{0, 0.001}));
  EXPECT_EQ(rec.lines, (std::vector<long>{2, 4}));  // the empty line 3 is skipped
  EXPECT_FALSE(rec.e.present);
}

TEST_F(CsvRecording, AMissingColumnIsNamedWithTheHeader) {
  Columns c = columns_;
  c.names[2] = "pos";
  const std::string p = write_csv("rec.csv", c);
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": no column 'y' in the header (line 1: t, r, pos, e)"), std::string::npos)
      << why;
  EXPECT_NE(why.find("--y-name"), std::string::npos) << why;
}

TEST_F(CsvRecording, NaNIsRefusedAtItsRowAndLine) {
  const std::string p = write_csv("rec.csv", columns_, {{16, 2, "NaN"}});
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": column 'y', row 17 (line 18): 'NaN' is not finite"), std::string::npos)
      << why;
}

TEST_F(CsvRecording, InfIsRefusedAtItsRowAndLine) {
  const std::string p = write_csv("rec.csv", columns_, {{4999, 1, "-inf"}});
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": column 'r', row 5000 (line 5001): '-inf' is not finite"),
            std::string::npos)
      << why;
}

TEST_F(CsvRecording, AColumnThatEndsEarlyIsRefusedAtItsFirstMissingRow) {
  const std::string p = write_csv("rec.csv", columns_, {}, 3);  // e ends 3 rows early
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": column 'e', row 5998 (line 5999): no value (the columns have "
                         "different lengths"),
            std::string::npos)
      << why;
}

TEST_F(CsvRecording, ARowWithTooFewFieldsNamesTheColumnWithoutAValue) {
  const std::string p = path("short.csv");
  std::ofstream(p) << "t,r,y\n0,0,0\n0.0005,0\n";
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": column 'y', row 2 (line 3): no value: the row has 2 fields, the "
                         "header 3"),
            std::string::npos)
      << why;
}

TEST_F(CsvRecording, ARowWithTooManyFieldsIsRefused) {
  const std::string p = path("long.csv");
  std::ofstream(p) << "t,r,y\n0,0,0\n0.0005,0,0,7\n";
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": line 3 (row 2) has 4 fields, the header (line 1) names 3"),
            std::string::npos)
      << why;
}

TEST_F(CsvRecording, TextWhereANumberBelongsIsRefused) {
  const std::string p = write_csv("rec.csv", columns_, {{99, 3, "0.1mm"}});
  const std::string why = error_of([&] { read_csv_recording(p, {}); });
  EXPECT_NE(why.find(p + ": column 'e', row 100 (line 101): '0.1mm' is not a number"),
            std::string::npos)
      << why;
}

TEST_F(CsvRecording, AnUnterminatedQuoteAndAnEmptyFileAreRefused) {
  const std::string q = path("quote.csv");
  std::ofstream(q) << "t,r,y\n0,\"0,0\n";
  EXPECT_NE(error_of([&] { read_csv_recording(q, {}); }).find(q + ": line 2:"), std::string::npos);
  const std::string empty = path("empty.csv");
  std::ofstream(empty) << "";
  EXPECT_EQ(error_of([&] { read_csv_recording(empty, {}); }), empty + ": the file is empty");
  const std::string header = path("header.csv");
  std::ofstream(header) << "t,r,y\n";
  EXPECT_EQ(error_of([&] { read_csv_recording(header, {}); }),
            header + ": no data rows after the header");
}

TEST_F(CsvRecording, MoreRowsThanMaxSamplesAreRefusedAtTheFirstOneBeyond) {
  const std::string p = write_csv("rec.csv", columns_);
  const std::string why = error_of([&] { read_csv_recording(p, {}, {',', 100}); });
  EXPECT_NE(why.find(p + ": line 102: more than 100 data rows ([lcm] max_samples)"),
            std::string::npos)
      << why;
}

}  // namespace
}  // namespace ffrig::import::testing
