// Checksums (see checksum.hpp for the definitions and where each comes from).
#include "tyrefric/can/checksum.hpp"

namespace tyrefric::can {

const char* to_string(ChecksumKind kind) noexcept {
  switch (kind) {
    case ChecksumKind::none: return "none";
    case ChecksumKind::xor8: return "xor8";
    case ChecksumKind::crc8_sae_j1850: return "crc8_sae_j1850";
    case ChecksumKind::autosar_e2e_p1: return "autosar_e2e_p1";
    case ChecksumKind::autosar_e2e_p2: return "autosar_e2e_p2";
  }
  return "unknown";
}

std::uint8_t crc8_update(std::uint8_t poly, std::uint8_t crc, const std::uint8_t* data, std::size_t n) noexcept {
  for (std::size_t k = 0; k < n; ++k) {
    crc ^= data[k];
    for (int b = 0; b < 8; ++b) crc = static_cast<std::uint8_t>((crc & 0x80) ? (crc << 1) ^ poly : crc << 1);
  }
  return crc;
}

namespace {

constexpr std::uint8_t kPolyJ1850 = 0x1D;
constexpr std::uint8_t kPoly8H2F = 0x2F;

// The payload without the checksum byte, through the CRC register.
std::uint8_t crc_skipping(std::uint8_t poly, std::uint8_t crc, const std::uint8_t* data, std::size_t length,
                          std::size_t skip) noexcept {
  for (std::size_t k = 0; k < length; ++k) {
    if (k != skip) crc = crc8_update(poly, crc, data + k, 1);
  }
  return crc;
}

}  // namespace

std::uint8_t compute_checksum(ChecksumKind kind, const std::uint8_t* data, std::size_t length,
                              std::size_t skip_byte) noexcept {
  switch (kind) {
    case ChecksumKind::xor8: {
      std::uint8_t acc = 0;
      for (std::size_t k = 0; k < length; ++k) {
        if (k != skip_byte) acc ^= data[k];
      }
      return acc;
    }
    case ChecksumKind::crc8_sae_j1850:
      return static_cast<std::uint8_t>(crc_skipping(kPolyJ1850, 0xFF, data, length, skip_byte) ^ 0xFF);
    default:
      return 0;
  }
}

std::uint8_t expected_checksum(const ChecksumSpec& spec, const std::uint8_t* data, std::size_t length,
                               std::size_t checksum_byte, std::uint8_t counter) noexcept {
  switch (spec.kind) {
    case ChecksumKind::none: return 0;
    case ChecksumKind::xor8:
    case ChecksumKind::crc8_sae_j1850: return compute_checksum(spec.kind, data, length, checksum_byte);
    case ChecksumKind::autosar_e2e_p1: {
      const std::uint8_t lo = static_cast<std::uint8_t>(spec.data_id & 0xFF);
      const std::uint8_t hi = static_cast<std::uint8_t>(spec.data_id >> 8);
      const std::uint8_t zero = 0;
      std::uint8_t crc = 0x00;
      switch (spec.data_id_mode) {
        case E2eDataIdMode::both:
          crc = crc8_update(kPolyJ1850, crc, &lo, 1);
          crc = crc8_update(kPolyJ1850, crc, &hi, 1);
          break;
        case E2eDataIdMode::alternating: crc = crc8_update(kPolyJ1850, crc, counter % 2 == 0 ? &lo : &hi, 1); break;
        case E2eDataIdMode::low: crc = crc8_update(kPolyJ1850, crc, &lo, 1); break;
        case E2eDataIdMode::nibble:
          crc = crc8_update(kPolyJ1850, crc, &lo, 1);
          crc = crc8_update(kPolyJ1850, crc, &zero, 1);
          break;
      }
      return crc_skipping(kPolyJ1850, crc, data, length, checksum_byte);
    }
    case ChecksumKind::autosar_e2e_p2: {
      std::uint8_t crc = crc_skipping(kPoly8H2F, 0xFF, data, length, checksum_byte);
      crc = crc8_update(kPoly8H2F, crc, &spec.data_id_list[counter & 0x0F], 1);
      return static_cast<std::uint8_t>(crc ^ 0xFF);
    }
  }
  return 0;
}

std::int64_t counter_modulus(ChecksumKind kind, unsigned counter_bits) noexcept {
  if (kind == ChecksumKind::autosar_e2e_p1) return 15;
  return std::int64_t{1} << (counter_bits > 32 ? 32 : counter_bits);
}

}  // namespace tyrefric::can
