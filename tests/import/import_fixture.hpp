// Recordings for the importer's tests: the paper's reference and a made-up response (y = r one
// sample late, so e = r - y is not zero), written as CSV or .mat in a temporary folder, with
// one value or column changed per bad case.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "../rig_unit/temp_folder.hpp"
#include "../unit/error_message.hpp"
#include "ffrig/import/recording_check.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::import::testing {

struct Columns {
  std::vector<std::string> names = {"t", "r", "y", "e"};
  std::vector<std::vector<double>> values;  // per column
};

inline Columns example_columns(const RigConfig& c) {
  const std::vector<double> r = reference_signal(c);
  Columns out;
  out.values.assign(4, std::vector<double>(r.size()));
  for (std::size_t k = 0; k < r.size(); ++k) {
    out.values[0][k] = static_cast<double>(k) * c.Ts;
    out.values[1][k] = r[k];
    out.values[2][k] = k > 0 ? r[k - 1] : 0.0;
    out.values[3][k] = r[k] - out.values[2][k];
  }
  return out;
}

class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = paper_setup();
    columns_ = example_columns(config_);
    settings_.theta = config_.theta_init;
  }

  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  /// `rec` holds the example's t, r, y and e bit for bit, and no u.
  void expect_example_columns(const Recording& rec) const {
    EXPECT_EQ(rec.t.values, columns_.values[0]);
    EXPECT_EQ(rec.r.values, columns_.values[1]);
    EXPECT_EQ(rec.y.values, columns_.values[2]);
    EXPECT_EQ(rec.e.values, columns_.values[3]);
    EXPECT_FALSE(rec.u.present);
  }

  /// Writes `c` as CSV; `text` overrides the cell (row, column) (data row, 0-based).
  std::string write_csv(
      const std::string& name, const Columns& c,
      const std::vector<std::tuple<std::size_t, std::size_t, std::string>>& override_cells = {},
      std::size_t drop_last_cells_of = ~std::size_t{0}) const {
    const std::string p = path(name);
    std::ofstream f(p);
    for (std::size_t j = 0; j < c.names.size(); ++j) f << (j ? "," : "") << c.names[j];
    f << "\n";
    const std::size_t n = c.values[0].size();
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t j = 0; j < c.names.size(); ++j) {
        std::string cell = fmt::format("{}", c.values[j][k]);
        for (const auto& [row, col, text] : override_cells)
          if (row == k && col == j) cell = text;
        if (j == drop_last_cells_of && k + 3 >= n) cell = "";  // the column ends 3 rows early
        f << (j ? "," : "") << cell;
      }
      f << "\n";
    }
    return p;
  }

  /// Writes `c` as a .mat file with libmatio (each column a variable, N x 1 double).
  std::string write_mat(const std::string& name, const Columns& c, mat_ft version = MAT_FT_MAT5,
                        std::size_t shorten = std::size_t{~0u}) const {
    const std::string p = path(name);
    mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, version);
    EXPECT_NE(mat, nullptr) << p;
    for (std::size_t j = 0; j < c.names.size(); ++j) {
      std::vector<double> v = c.values[j];
      if (j == shorten) v.pop_back();
      std::size_t dims[2] = {v.size(), 1};
      matvar_t* var =
          Mat_VarCreate(c.names[j].c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, v.data(), 0);
      EXPECT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
      Mat_VarFree(var);
    }
    Mat_Close(mat);
    return p;
  }

  rig::test::TempFolder folder_{"ffrig-import-test"};
  std::string dir_ = folder_.path().string();
  RigConfig config_;
  Columns columns_;
  ImportSettings settings_;
};

/// The message of the ImportError `f` throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  return ffrig::test::error_message<ImportError>(std::forward<F>(f));
}

}  // namespace ffrig::import::testing
