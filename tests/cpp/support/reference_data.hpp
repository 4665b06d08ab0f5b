#pragma once
// Reads the small numeric CSV tables of tests/data/reference, the thesis' reference data
// (provenance in tests/data/reference/README.md; comment lines start with '#').
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tyrefric::testing {

inline std::vector<std::vector<double>> read_numeric_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<std::vector<double>> rows;
  std::string line;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) { header_seen = true; continue; }
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

inline std::string reference_path(const std::string& name) {
  return std::string(TYREFRIC_TEST_DATA_DIR) + "/reference/" + name;
}

}  // namespace tyrefric::testing
