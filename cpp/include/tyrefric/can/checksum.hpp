#pragma once
// Frame checksums and their data: the one implementation the signal supervisor checks with
// and a bus writer (the simulator's) computes with, as opendbc attaches one checksum
// function to the signal that carries it and both its packer and its parser call it.
// Each is a pure noexcept function of the payload; none allocates.
//
//   xor8            XOR of every payload byte except the checksum byte. This is VW PQ's
//                   checksum (opendbc `xor_checksum`: Lenkwinkel_1 LW1_CRC, Bremse_5 ...).
//   crc8_sae_j1850  CRC-8 poly 0x1D, init 0xFF, final XOR 0xFF, over the other bytes in order
//                   (AUTOSAR Crc_CalculateCRC8; check value over "123456789" is 0x4B).
//   autosar_e2e_p1  AUTOSAR E2E profile 1: CRC-8 poly 0x1D over the 16-bit Data ID (both
//                   bytes, low byte, alternating by counter parity, or low byte + zero
//                   "nibble" mode) then the payload without the CRC byte; register starts at
//                   0x00, no final XOR (E2E_P01: Crc_CalculateCRC8 with start value 0xFF and
//                   not-first-call, result XOR 0xFF). Counter 0..14.
//   autosar_e2e_p2  AUTOSAR E2E profile 2: CRC-8H2F (poly 0x2F, init 0xFF, final XOR 0xFF,
//                   check value 0xDF) over the payload without the CRC byte, then one Data ID
//                   byte chosen by the counter from a list of 16 (as VW MQB sends: opendbc
//                   `volkswagen_mqb_checksum`). Counter 0..15.
#include <array>
#include <cstddef>
#include <cstdint>

namespace tyrefric::can {

enum class ChecksumKind : std::uint8_t {
  none = 0,
  xor8 = 1,
  crc8_sae_j1850 = 2,
  autosar_e2e_p1 = 3,
  autosar_e2e_p2 = 4,
};
const char* to_string(ChecksumKind kind) noexcept;

// How E2E profile 1 includes its 16-bit Data ID (E2E_P01DataIDMode).
enum class E2eDataIdMode : std::uint8_t {
  both = 0,    // low byte, then high byte
  alternating = 1,  // low byte for even counters, high byte for odd ones
  low = 2,     // low byte only
  nibble = 3,  // low byte, then a zero byte (the high nibble is sent in the payload)
};

struct ChecksumSpec {
  ChecksumKind kind = ChecksumKind::none;
  std::uint16_t data_id = 0;                      // E2E P1 Data ID
  E2eDataIdMode data_id_mode = E2eDataIdMode::both;  // E2E P1
  std::array<std::uint8_t, 16> data_id_list{};    // E2E P2: Data ID per counter value
};

// CRC-8 register update, MSB first, no reflection: the building block of the CRCs above.
std::uint8_t crc8_update(std::uint8_t poly, std::uint8_t crc, const std::uint8_t* data, std::size_t n) noexcept;

// The simple kinds (xor8, crc8_sae_j1850) over `length` bytes, skipping `skip_byte`.
std::uint8_t compute_checksum(ChecksumKind kind, const std::uint8_t* data, std::size_t length,
                              std::size_t skip_byte) noexcept;

// Any kind: the checksum byte a sender puts into byte `checksum_byte` of a `length`-byte
// payload whose counter is `counter` (E2E profiles use it; the others ignore it).
std::uint8_t expected_checksum(const ChecksumSpec& spec, const std::uint8_t* data, std::size_t length,
                               std::size_t checksum_byte, std::uint8_t counter) noexcept;

// Counter modulus a profile implies: 15 for E2E P1 (0..14), else 2^bits of the counter signal.
std::int64_t counter_modulus(ChecksumKind kind, unsigned counter_bits) noexcept;

}  // namespace tyrefric::can
