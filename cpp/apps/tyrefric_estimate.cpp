// tyrefric_estimate: run the friction estimator over a CSV of physical signals (docs/method.md 1
// column names; header required; wheel_speed_* and stale_signals optional) and write every
// output column as CSV with round-trip precision. The ECU prototype's offline twin of
// tyrefric.Estimator.run, and the C++ side of the cross-language identity test.
//
//   tyrefric_estimate [--config FILE] [INPUT.csv|-] [OUTPUT.csv|-]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/estimator/config.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"
#include "tyrefric/pipeline/estimate_output.hpp"

using namespace tyrefric::estimator;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// The input column's field (estimator/columns.hpp), or nullptr for a column the estimator
// does not read.
double* slot(SensorSample& s, const std::string& name) {
  for (const auto& in : kInputSignals) {
    if (name == in.name) return &(s.*in.member);
  }
  return nullptr;
}

int usage() {
  std::cerr << "usage: tyrefric_estimate [--config FILE] [INPUT.csv|-] [OUTPUT.csv|-]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path = installed_default_config_path();
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (a == "-h" || a == "--help") {
      return usage();
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() > 2) return usage();
  try {
    const EstimatorConfig config = load_config(config_path);
    std::ifstream in_file;
    std::istream* in = &std::cin;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> out_file(nullptr, &std::fclose);
    std::FILE* out = stdout;
    if (!positional.empty() && positional[0] != "-") {
      in_file.open(positional[0]);
      if (!in_file) throw std::runtime_error("cannot open " + positional[0]);
      in = &in_file;
    }
    if (positional.size() == 2 && positional[1] != "-") {
      out_file.reset(std::fopen(positional[1].c_str(), "w"));
      if (!out_file) throw std::runtime_error("cannot open " + positional[1]);
      out = out_file.get();
    }
    std::string line;
    if (!std::getline(*in, line)) throw std::runtime_error("empty input: expected a header line");
    const std::vector<std::string> header = split(line);
    for (const auto& input : kInputSignals) {
      if (input.presence != Presence::required) continue;
      bool found = false;
      for (const auto& h : header) found = found || h == input.name;
      if (!found) throw std::runtime_error(std::string("missing input column '") + input.name + "'");
    }
    FrictionEstimator estimator(config);
    tyrefric::pipeline::CsvEstimateWriter csv(out);
    if (!csv.write_header()) throw std::runtime_error("writing the output failed");
    std::size_t row = 1;
    while (std::getline(*in, line)) {
      ++row;
      if (line.empty()) continue;
      const std::vector<std::string> cells = split(line);
      if (cells.size() != header.size()) {
        throw std::runtime_error("row " + std::to_string(row) + ": expected " + std::to_string(header.size()) +
                                 " cells, got " + std::to_string(cells.size()));
      }
      SensorSample s;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        if (header[c] == "stale_signals") {
          s.stale_signals = static_cast<std::uint32_t>(std::strtoul(cells[c].c_str(), nullptr, 10));
        } else if (double* p = slot(s, header[c])) {
          *p = std::strtod(cells[c].c_str(), nullptr);  // "nan"/"inf" parse too
        }
      }
      if (!csv.write(estimator.step(s))) throw std::runtime_error("writing the output failed");
    }
  } catch (const std::exception& e) {
    std::cerr << "tyrefric_estimate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
