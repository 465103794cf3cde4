// Golden tables of deterministic outputs (tests/*/expected/*.csv): one row per key, numbers in
// full precision (%.10g), compared with a relative tolerance. The figures come from the same code
// path as at generation (the host library in double, -ffp-contract=off), so a bit-identical
// rebuild reproduces them exactly; kGoldenRelTol only absorbs a different but equivalent
// summation order (e.g. a refactored solver), and any change of a setting or of the model moves
// them by orders of magnitude more (a sigma scaled by 1 + 1e-3 moves the RMSE by ~1e-4 relative).
//
// Regenerate after an intended change:  SIDESLIP_UPDATE_EXPECTED=1 <test binary> --gtest_filter=...
// rewrites each table from the values the test computed (then review the diff and commit it).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace sideslip::test {

inline constexpr double kGoldenRelTol = 1e-6;

inline bool update_expected() {
  const char* e = std::getenv("SIDESLIP_UPDATE_EXPECTED");
  return e != nullptr && std::string(e) == "1";
}

// |got - expected| <= rel_tol * |expected| (an exact 0 must stay 0 to 1e-300).
inline ::testing::AssertionResult near_relative(double got, double expected, double rel_tol) {
  const double bound = std::fabs(expected) > 0.0 ? rel_tol * std::fabs(expected) : 1e-300;
  if (std::isfinite(got) && std::fabs(got - expected) <= bound) {
    return ::testing::AssertionSuccess();
  }
  char buf[200];
  std::snprintf(
      buf, sizeof buf, "got %.10g, expected %.10g (relative difference %.3g > %.1g)", got, expected,
      std::fabs(expected) > 0.0 ? std::fabs(got - expected) / std::fabs(expected) : got, rel_tol);
  return ::testing::AssertionFailure() << buf;
}

// A CSV table "key,v1,v2,..." under SIDESLIP_SOURCE_DIR. check() compares one row and records
// the computed values; the destructor checks that every row of the file was compared (or, in
// update mode, writes the file). Empty cells are "no figure" and must stay empty.
class GoldenTable {
 public:
  GoldenTable(const std::string& relative_path, std::string header)
      : path_(std::filesystem::path(SIDESLIP_SOURCE_DIR) / relative_path),
        header_(std::move(header)) {
    std::ifstream in(path_);
    if (!in) {
      if (!update_expected()) ADD_FAILURE() << path_ << ": expected table missing";
      return;
    }
    std::string line;
    std::getline(in, line);
    if (line != header_ && !update_expected()) {
      ADD_FAILURE() << path_ << ": header '" << line << "', expected '" << header_ << "'";
    }
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      std::stringstream ss(line);
      std::string key;
      std::getline(ss, key, ',');
      std::vector<std::string> cells;
      std::string cell;
      while (std::getline(ss, cell, ',')) cells.push_back(cell);
      if (!line.empty() && line.back() == ',') cells.emplace_back();
      rows_[key] = cells;
      order_.push_back(key);
    }
  }
  GoldenTable(const GoldenTable&) = delete;
  GoldenTable& operator=(const GoldenTable&) = delete;

  ~GoldenTable() {
    if (update_expected()) {
      write();
      return;
    }
    for (const auto& key : order_) {
      if (computed_.count(key) == 0U) ADD_FAILURE() << path_ << ": row '" << key << "' not checked";
    }
  }

  // values: NaN = no figure (an empty cell).
  void check(const std::string& key, const std::vector<double>& values,
             double rel_tol = kGoldenRelTol) {
    computed_[key] = values;
    if (std::find(computed_order_.begin(), computed_order_.end(), key) == computed_order_.end()) {
      computed_order_.push_back(key);
    }
    if (update_expected()) return;
    const auto it = rows_.find(key);
    if (it == rows_.end()) {
      ADD_FAILURE() << path_ << ": no row '" << key << "'";
      return;
    }
    ASSERT_EQ(it->second.size(), values.size()) << path_ << " row " << key;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::string& cell = it->second[i];
      if (cell.empty()) {
        EXPECT_TRUE(std::isnan(values[i])) << path_ << " row " << key << " column " << i + 1;
        continue;
      }
      EXPECT_TRUE(near_relative(values[i], std::stod(cell), rel_tol))
          << path_ << " row " << key << " column " << i + 1;
    }
  }

  // The keys of the checked-in file, in file order (what the test must compute).
  const std::vector<std::string>& keys() const { return order_; }

 private:
  void write() const {
    std::ofstream out(path_);
    out << header_ << '\n';
    for (const auto& key : computed_order_) {
      out << key;
      for (const double v : computed_.at(key)) {
        out << ',';
        if (!std::isnan(v)) {
          char buf[40];
          std::snprintf(buf, sizeof buf, "%.10g", v);
          out << buf;
        }
      }
      out << '\n';
    }
    std::printf("golden table written: %s\n", path_.string().c_str());
  }

  std::filesystem::path path_;
  std::string header_;
  std::map<std::string, std::vector<std::string>> rows_;
  std::vector<std::string> order_;
  std::map<std::string, std::vector<double>> computed_;
  std::vector<std::string> computed_order_;
};

}  // namespace sideslip::test
