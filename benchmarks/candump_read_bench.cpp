// Per-frame cost of the C++ candump path without Python: newline counting (the lower bound
// of any reader), CandumpReader::next alone, and next + Decoder::decode into reused buffers.
// Medians of 5 runs, CPU time of this process. Run by hand (can_decode_bench.py is the
// benchmark of record):
//   build/cpp/benchmarks/candump_read_bench LOG DBC
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "tyrefric/can/candump_log.hpp"
#include "tyrefric/can/dbc.hpp"
#include "tyrefric/can/decoder.hpp"

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <class F>
double median_seconds(F&& f) {
  std::vector<double> t;
  for (int k = 0; k < 5; ++k) {
    const double start = cpu_seconds();
    f();
    t.push_back(cpu_seconds() - start);
  }
  std::sort(t.begin(), t.end());
  return t[2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: candump_read_bench LOG DBC\n");
    return 2;
  }
  const std::string path = argv[1];
  const tyrefric::can::Decoder decoder(tyrefric::can::load_dbc(argv[2]));
  std::uint64_t lines = 0, frames = 0, decoded = 0;
  const double count_s = median_seconds([&] {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    std::vector<char> buf(1 << 18);
    lines = 0;
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), f)) > 0;) {
      for (const char *p = buf.data(), *end = p + n; (p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)))); ++p) ++lines;
    }
    std::fclose(f);
  });
  const double read_s = median_seconds([&] {
    tyrefric::can::CandumpReader reader(path);
    tyrefric::can::CandumpRecord r;
    frames = 0;
    while (reader.next(r)) frames += r.status == tyrefric::can::LineStatus::frame;
  });
  std::vector<double> values(decoder.max_signal_count());
  std::vector<std::uint8_t> present(decoder.max_signal_count());
  double sum = 0;
  const double decode_s = median_seconds([&] {
    tyrefric::can::CandumpReader reader(path);
    tyrefric::can::CandumpRecord r;
    decoded = 0;
    while (reader.next(r)) {
      if (decoder.decode(r.frame, values.data(), present.data()).message >= 0) ++decoded, sum += values[0];
    }
  });
  auto row = [&](const char* what, double s, std::uint64_t n) {
    std::printf("%-34s %8.1f ns/frame %7.2f M/s\n", what, 1e9 * s / static_cast<double>(n), 1e-6 * static_cast<double>(n) / s);
  };
  std::printf("%llu lines, %llu frames, %llu decoded (checksum %g); CPU time, medians of 5\n",
              static_cast<unsigned long long>(lines), static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(decoded), sum);
  row("count newlines (fread + memchr)", count_s, lines);
  row("CandumpReader::next", read_s, frames);
  row("next + Decoder::decode", decode_s, decoded);
  return 0;
}
