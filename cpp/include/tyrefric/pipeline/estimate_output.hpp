#pragma once
// Where estimates go: CSV lines with the columns of Python's Estimator.run (OUTPUT_COLUMNS:
// the float columns, then flags_fl, flags_fr, vehicle_flags), and CAN frames of the bundled
// estimator_output.dbc (Estimate_FL / Estimate_FR, 50 Hz). Writing is noexcept and
// allocation-free (fixed buffers).
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "tyrefric/can/decoder.hpp"
#include "tyrefric/can/frame.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

namespace tyrefric::pipeline {

inline constexpr std::size_t kFloatColumnCount = 62;
inline constexpr std::size_t kFlagColumnCount = 3;  // flags_fl, flags_fr, vehicle_flags
// Column i of the estimate (0..kFloatColumnCount+kFlagColumnCount-1).
const char* estimate_column_name(std::size_t i) noexcept;
void estimate_values(const estimator::FrictionState& state, double* floats, std::uint32_t* flags) noexcept;

class CsvEstimateWriter {
 public:
  explicit CsvEstimateWriter(std::FILE* out) noexcept : out_(out) {}
  bool write_header() noexcept;
  // One line; round-trip precision (%.17g). False if the write failed.
  bool write(const estimator::FrictionState& state) noexcept;

 private:
  std::FILE* out_;
  char line_[8192];
};

// Encodes a FrictionState into the two output frames with their rolling counters, at the
// output DBC's 20 ms cycle (ticks in between give no frames).
class EstimateFrameEncoder {
 public:
  static constexpr std::int64_t kPeriodNs = 20'000'000;  // GenMsgCycleTime 20 ms in the DBC
  explicit EstimateFrameEncoder(const can::Database& output_dbc);  // throws if signals are missing
  // 0 or 2 frames into out[0..1].
  std::size_t encode(const estimator::FrictionState& state, std::int64_t t_ns, can::Frame* out) noexcept;

 private:
  struct Wheel {
    int message = -1;
    std::size_t count = 0;
    int mu = -1, std = -1, used = -1, lambda = -1, flags = -1, counter = -1, since = -1;
  };
  can::Decoder decoder_;
  Wheel wheels_[2];
  std::uint8_t counter_ = 0;
  std::int64_t next_ns_ = 0;
  bool started_ = false;
  double values_[64] = {};
};

// The bundled output DBC next to the installed config data.
std::string installed_output_dbc_path();

}  // namespace tyrefric::pipeline
