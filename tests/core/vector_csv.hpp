// The test-vector CSV that scripts/gen_*_vectors.py write (tests/data/<folder>/*.csv): lines
// starting with '#' are provenance comments, the first other line names the columns. Shared by
// the frames, passes and Sun tests.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lazo::test {

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  [[nodiscard]] std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

// Comma-separated cells; a trailing comma is a last, empty cell.
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// tests/data/<folder>/<name> of the source tree.
inline Csv read_vector_csv(const std::string& folder, const std::string& name) {
  Csv csv;
  std::ifstream in(std::string(LAZO_SOURCE_DIR) + "/tests/data/" + folder + "/" + name);
  EXPECT_TRUE(in.good()) << "cannot open " << folder << "/" << name;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (csv.columns.empty()) {
      csv.columns = split_csv_line(line);
    } else {
      csv.rows.push_back(split_csv_line(line));
    }
  }
  return csv;
}

// Cell i of a row as a number.
inline double num(const std::vector<std::string>& row, std::size_t i) {
  return std::strtod(row[i].c_str(), nullptr);
}

// An angle difference folded into [-180, 180] deg.
inline double wrap180(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d < -180.0) d += 360.0;
  return d;
}

}  // namespace lazo::test
