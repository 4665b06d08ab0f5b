// Checksums against published check values and hand-worked frames. The E2E profile frames
// are recomputed independently (crcmod, opendbc semantics) in tests/python/test_vw_pq.py.
#include <gtest/gtest.h>

#include "tyrefric/can/checksum.hpp"

using namespace tyrefric::can;

TEST(Checksum, Crc8CheckValuesOfTheAutosarCrcSpecification) {
  // AUTOSAR SWS CRC library check values over "123456789".
  const std::uint8_t digits[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(static_cast<std::uint8_t>(crc8_update(0x1D, 0xFF, digits, 9) ^ 0xFF), 0x4B);  // CRC8 SAE J1850
  EXPECT_EQ(static_cast<std::uint8_t>(crc8_update(0x2F, 0xFF, digits, 9) ^ 0xFF), 0xDF);  // CRC8H2F
}

TEST(Checksum, VwPqXorIsTheXorOfTheOtherBytes) {
  // Lenkwinkel_1: LW1_CRC is byte 7 (start bit 56); opendbc xor_checksum skips only that byte.
  const std::uint8_t d[8] = {0x10, 0x80, 0x00, 0x00, 0x55, 0x00, 0x07, 0x00};
  EXPECT_EQ(compute_checksum(ChecksumKind::xor8, d, 8, 7), 0x10 ^ 0x80 ^ 0x55 ^ 0x07);
}

TEST(Checksum, AutosarE2eProfile2UsesTheDataIdOfTheCounter) {
  // Byte 0 CRC, byte 1 low nibble counter; CRC8H2F over bytes 1..7, then DataIDList[counter].
  ChecksumSpec spec;
  spec.kind = ChecksumKind::autosar_e2e_p2;
  for (int k = 0; k < 16; ++k) spec.data_id_list[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(0x10 + k);
  const std::uint8_t d[8] = {0x00, 0x03, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  const std::uint8_t with_id[8] = {0x03, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x13};
  const auto want = static_cast<std::uint8_t>(crc8_update(0x2F, 0xFF, with_id, 8) ^ 0xFF);
  EXPECT_EQ(expected_checksum(spec, d, 8, 0, 3), want);
  EXPECT_NE(expected_checksum(spec, d, 8, 0, 4), want);  // another counter, another Data ID
}

TEST(Checksum, AutosarE2eProfile1DataIdModes) {
  ChecksumSpec spec;
  spec.kind = ChecksumKind::autosar_e2e_p1;
  spec.data_id = 0x1234;
  const std::uint8_t d[4] = {0x00, 0x05, 0xAA, 0xBB};
  auto reg = [](std::initializer_list<std::uint8_t> bytes) {
    std::uint8_t crc = 0x00;  // E2E P1: register from 0x00, no final XOR
    for (std::uint8_t b : bytes) crc = crc8_update(0x1D, crc, &b, 1);
    return crc;
  };
  EXPECT_EQ(expected_checksum(spec, d, 4, 0, 5), reg({0x34, 0x12, 0x05, 0xAA, 0xBB}));
  spec.data_id_mode = E2eDataIdMode::low;
  EXPECT_EQ(expected_checksum(spec, d, 4, 0, 5), reg({0x34, 0x05, 0xAA, 0xBB}));
  spec.data_id_mode = E2eDataIdMode::alternating;
  EXPECT_EQ(expected_checksum(spec, d, 4, 0, 5), reg({0x12, 0x05, 0xAA, 0xBB}));  // odd counter: high byte
  EXPECT_EQ(expected_checksum(spec, d, 4, 0, 4), reg({0x34, 0x05, 0xAA, 0xBB}));
  spec.data_id_mode = E2eDataIdMode::nibble;
  EXPECT_EQ(expected_checksum(spec, d, 4, 0, 5), reg({0x34, 0x00, 0x05, 0xAA, 0xBB}));
  EXPECT_EQ(counter_modulus(ChecksumKind::autosar_e2e_p1, 4), 15);
  EXPECT_EQ(counter_modulus(ChecksumKind::autosar_e2e_p2, 4), 16);
}
