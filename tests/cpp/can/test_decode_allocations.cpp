// Reading and decoding a candump log allocates nothing per frame once the reader is open and
// every interface name has been seen (the fixed-layout path and the general grammar alike).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "allocation_counter.hpp"  // the counting operator new (tests/cpp/support/)
#include "tyrefric/can/candump_log.hpp"
#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/decoder.hpp"

using namespace tyrefric::can;

TEST(CandumpDecode, NoAllocationPerFrame) {
  const std::string path = ::testing::TempDir() + "/alloc_can.log";
  {
    std::ofstream f(path, std::ios::binary);
    f << "(1700000000.000000) can0 086#0102030405060708\n(1700000000.000001) vcan1 101#01\n";
    for (int k = 0; k < 5000; ++k) {
      char line[128];
      const unsigned id = k % 3 == 0 ? 0x086 : k % 3 == 1 ? 0x101 : 0x102;
      std::snprintf(line, sizeof line, "(%010d.%06d) %s %03X#%016llX%s\n", 1700000000 + k / 1000, k % 1000 * 1000,
                    k % 7 == 0 ? " can0" : "can0", id, 0x1122334455667788ull * static_cast<unsigned>(k), k % 11 == 0 ? " R" : "");
      f << line;
      if (k % 101 == 0) f << "(1700000001.000000) vcan1 18FEF100##1" << std::string(24, '5') << "\r\n# note\n";
    }
  }
  const Database db = load_dbc(std::string(TYREFRIC_SOURCE_DIR) + "/python/tyrefric/data/dbc/vehicle_esc.dbc");
  const Decoder decoder(db);
  CandumpReader reader(path);
  std::vector<double> values(decoder.max_signal_count());
  std::vector<std::uint8_t> present(decoder.max_signal_count());
  CandumpRecord r;
  ASSERT_TRUE(reader.next(r));  // start-up: both names registered
  ASSERT_TRUE(reader.next(r));
  const long before = tyrefric::testing::allocation_count();
  std::uint64_t decoded = 0;
  while (reader.next(r)) {
    if (r.status == LineStatus::frame && decoder.decode(r.frame, values.data(), present.data()).status == DecodeStatus::ok) ++decoded;
  }
  const long during = tyrefric::testing::allocation_count() - before;
  std::remove(path.c_str());
  EXPECT_EQ(during, 0) << "heap allocations while reading and decoding";
  EXPECT_EQ(decoded, 5000u);
  EXPECT_EQ(reader.stats().bad_lines, 0u);
  EXPECT_EQ(reader.stats().comment_lines, 50u);
}
