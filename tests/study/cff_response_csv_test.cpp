// cff_response.csv (outputs.hpp, write_cff_response_csv): the header scripts/cff_plots.py reads
// its columns by, one row per frequency, the magnitudes to the last bit; an unwritable folder is
// named.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "ffrig/errors.hpp"
#include "ffrig/study/outputs.hpp"

namespace ffrig::study {
namespace {

TEST(CffResponseCsv, HeaderNamesEveryLineAndTheNumbersReadBackExactly) {
  CffResponse c;
  c.frequency = {1.0, 2.5};
  c.inverse_plant = {197.39753248580118, 0.1};
  c.names = {"theta0", "prop"};
  c.rational = {{197.3975344832642, 1.0 / 3.0}, {2.0, 3.0}};
  c.polynomial = {199.06138567496873, 4.0};
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cff_csv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_cff_response_csv(dir.string(), c);
  std::ifstream f(dir / "cff_response.csv");
  std::string head, row1, row2, more;
  std::getline(f, head);
  std::getline(f, row1);
  std::getline(f, row2);
  EXPECT_EQ(head, "frequency_hz,inverse_plant,rational_theta0,rational_prop,polynomial");
  EXPECT_FALSE(std::getline(f, more)) << "one row per frequency";
  // %.17g: every double back to its bits.
  EXPECT_EQ(std::stod(row1.substr(row1.find(',') + 1)), 197.39753248580118);
  EXPECT_NE(row2.find(",0.33333333333333331,"), std::string::npos) << row2;
  std::filesystem::remove_all(dir);
  EXPECT_THROW(write_cff_response_csv("/nonexistent/folder", c), Error);
}

}  // namespace
}  // namespace ffrig::study
