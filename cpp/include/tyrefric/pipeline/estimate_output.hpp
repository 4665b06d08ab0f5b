#pragma once
// Where estimates go: CSV lines with the columns of estimator/columns.hpp (kOutputColumns, the
// same as Python's Estimator.run OUTPUT_COLUMNS), and CAN frames of the bundled
// estimator_output.dbc (Estimate_FL / Estimate_FR, 50 Hz). Writing is noexcept and
// allocation-free (fixed buffers).
#include <cstdint>
#include <cstdio>
#include <string>

#include "tyrefric/can/decoder.hpp"
#include "tyrefric/can/frame.hpp"
#include "tyrefric/estimator/columns.hpp"
#include "tyrefric/estimator/flags.hpp"
#include "tyrefric/estimator/friction_estimator.hpp"

namespace tyrefric::pipeline {

class CsvEstimateWriter {
 public:
  explicit CsvEstimateWriter(std::FILE* out) noexcept : out_(out) {}
  bool write_header() noexcept;
  // One line; each value as the shortest text that parses back to the same double
  // (std::to_chars), flag words as integers. False if the write failed.
  bool write(const estimator::FrictionState& state) noexcept;

 private:
  // Each column's last value (its bits) and text: most values repeat from one sample to the
  // next (92 % in a replay of the bundled drive), and the same double gives the same text.
  struct LastText {
    std::uint64_t bits = 0;
    std::uint8_t size = 0;  // 0: nothing written yet
    char text[31] = {};
  };
  std::FILE* out_;
  char line_[16384];
  LastText last_[estimator::kOutputColumnCount];
};

// Encodes a FrictionState into the two output frames with their rolling counters, at the
// output DBC's 20 ms cycle (ticks in between give no frames). Per wheel W (FL, FR) the frame
// carries every wheel column whose schema row names a CAN signal (W_<can_signal>: fused mu,
// its sigma, mu_used, lambda, time since update) and a summary of the flag word:
//   W_Flags  flag bits 0 .. kBusFlagBits-1 (why this sample did or did not update the estimate)
//   W_Valid  1 = estimate_invalid clear: the fused mu may be used
//   W_Fault  1 = a fault flag is set (the configured fault set, FrictionEstimator::fault_flags())
//   W_Counter rolling counter (the DBC's width)
// The constructor checks the DBC against this: every signal present, unsigned, unscaled
// where it carries bits, W_Flags exactly kBusFlagBits wide.
class EstimateFrameEncoder {
 public:
  static constexpr std::int64_t kPeriodNs = 20'000'000;  // GenMsgCycleTime 20 ms in the DBC
  static constexpr unsigned kBusFlagBits = 12;           // insufficient_excitation .. half_length_learned
  // Throws std::invalid_argument naming the DBC and the missing or mismatching signal.
  explicit EstimateFrameEncoder(const can::Database& output_dbc,
                                std::uint32_t fault_flags = estimator::kFaultFlags);
  // 0 or 2 frames into out[0..1].
  std::size_t encode(const estimator::FrictionState& state, std::int64_t t_ns, can::Frame* out) noexcept;

 private:
  static constexpr std::size_t kMaxValues = 16;
  struct Wheel {
    int message = -1;
    std::size_t count = 0;
    std::size_t value_count = 0;
    int value_signal[kMaxValues] = {};
    const estimator::OutputColumn* value_column[kMaxValues] = {};
    int flags = -1, valid = -1, fault = -1, counter = -1;
  };
  can::Decoder decoder_;
  Wheel wheels_[2];
  std::uint32_t fault_flags_;
  std::uint32_t counter_mask_ = 0x0F;
  std::uint32_t counter_ = 0;
  std::int64_t next_ns_ = 0;
  bool started_ = false;
  double values_[64] = {};
};

// The bundled output DBC next to the installed config data.
std::string installed_output_dbc_path();

}  // namespace tyrefric::pipeline
