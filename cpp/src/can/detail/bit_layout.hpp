#pragma once
// Where a DBC signal's bits sit in the payload, as a list of per-byte segments, so that
// decoding is a fixed loop of shifts and masks (no per-bit work, no allocation).
//
// Intel (@1): the start bit is the LSB; bit k of the signal is payload bit start+k
//   (payload bit b = byte b/8, bit b%8 counted from the byte's LSB).
// Motorola (@0): the start bit is the MSB in DBC "sawtooth" numbering; moving towards
//   the LSB goes down within a byte and then to bit 7 of the next byte.
#include <array>
#include <cstdint>
#include <cstring>

#include "tyrefric/can/dbc.hpp"

namespace tyrefric::can::detail {

struct BitSegment {
  std::uint8_t byte = 0;       // payload byte index
  std::uint8_t shift = 0;      // right shift applied to that byte
  std::uint8_t mask = 0;       // mask applied after the shift
  std::uint8_t out_shift = 0;  // where the bits land in the raw value
};

struct BitLayout {
  std::array<BitSegment, 9> segments{};  // a 64-bit field touches at most 9 bytes
  std::uint8_t count = 0;
  std::uint8_t last_byte = 0;            // highest byte index used
};

// Builds the layout; false if the signal does not fit in `length` bytes.
inline bool make_layout(unsigned start_bit, unsigned size, ByteOrder order, unsigned length, BitLayout& out) {
  out = BitLayout{};
  if (size == 0 || size > 64) return false;
  const unsigned total_bits = length * 8;
  if (order == ByteOrder::little_endian) {
    if (start_bit + size > total_bits) return false;
    unsigned bit = start_bit, done = 0;
    while (done < size) {
      const unsigned in_byte = bit % 8;
      const unsigned take = (8 - in_byte) < (size - done) ? (8 - in_byte) : (size - done);
      BitSegment& s = out.segments[out.count++];
      s.byte = static_cast<std::uint8_t>(bit / 8);
      s.shift = static_cast<std::uint8_t>(in_byte);
      s.mask = static_cast<std::uint8_t>((1u << take) - 1u);
      s.out_shift = static_cast<std::uint8_t>(done);
      if (s.byte > out.last_byte) out.last_byte = s.byte;
      bit += take;
      done += take;
    }
    return true;
  }
  // Motorola: walk from the MSB downwards, one byte-run at a time.
  if (start_bit >= total_bits) return false;
  unsigned byte = start_bit / 8;
  int hi = static_cast<int>(start_bit % 8);  // highest bit of the current run
  unsigned remaining = size;
  while (remaining > 0) {
    if (byte >= length) return false;
    const unsigned avail = static_cast<unsigned>(hi) + 1;
    const unsigned take = avail < remaining ? avail : remaining;
    BitSegment& s = out.segments[out.count++];
    s.byte = static_cast<std::uint8_t>(byte);
    s.shift = static_cast<std::uint8_t>(hi + 1 - static_cast<int>(take));
    s.mask = static_cast<std::uint8_t>((1u << take) - 1u);
    remaining -= take;
    s.out_shift = static_cast<std::uint8_t>(remaining);
    if (s.byte > out.last_byte) out.last_byte = s.byte;
    ++byte;
    hi = 7;
  }
  return true;
}

inline bool signal_fits(unsigned start_bit, unsigned size, ByteOrder order, unsigned length) {
  BitLayout layout;
  return make_layout(start_bit, size, order, length, layout);
}

inline std::uint64_t extract(const BitLayout& layout, const std::uint8_t* data) noexcept {
  std::uint64_t raw = 0;
  for (unsigned k = 0; k < layout.count; ++k) {
    const BitSegment& s = layout.segments[k];
    raw |= static_cast<std::uint64_t>((data[s.byte] >> s.shift) & s.mask) << s.out_shift;
  }
  return raw;
}

// The same field read from the first 8 payload bytes as one word: Intel signals from the
// little-endian word, Motorola ones from the big-endian word (payload byte 0 in the top
// byte, so a sawtooth run is contiguous). Only for fields within bytes 0..7.
struct WordLayout {
  std::uint64_t mask = 0;     // size low bits
  std::uint8_t shift = 0;     // the field's LSB in the word
  bool big_endian = false;    // read from the big-endian word
};

// Builds the word layout; false if the field reaches beyond byte 7 (then use BitLayout).
inline bool make_word_layout(unsigned start_bit, unsigned size, ByteOrder order, WordLayout& out) {
  out = WordLayout{};
  if (size == 0 || size > 64) return false;
  out.mask = size == 64 ? ~0ull : (1ull << size) - 1;
  if (order == ByteOrder::little_endian) {
    if (start_bit + size > 64) return false;
    out.shift = static_cast<std::uint8_t>(start_bit);
    return true;
  }
  if (start_bit >= 64) return false;
  // Sawtooth bit b (byte b/8, bit b%8) sits at (7 - b/8)*8 + b%8 of the big-endian word.
  const int msb = (7 - static_cast<int>(start_bit / 8)) * 8 + static_cast<int>(start_bit % 8);
  const int lsb = msb - static_cast<int>(size) + 1;
  if (lsb < 0) return false;
  out.shift = static_cast<std::uint8_t>(lsb);
  out.big_endian = true;
  return true;
}

inline std::uint64_t load_le_word(const std::uint8_t* data) noexcept {
  std::uint64_t v;
  std::memcpy(&v, data, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;
}

inline std::uint64_t load_be_word(const std::uint8_t* data) noexcept {
  std::uint64_t v;
  std::memcpy(&v, data, 8);
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;
}

inline std::uint64_t extract_word(const WordLayout& w, std::uint64_t le, std::uint64_t be) noexcept {
  return ((w.big_endian ? be : le) >> w.shift) & w.mask;
}

inline void insert(const BitLayout& layout, std::uint64_t raw, std::uint8_t* data) noexcept {
  for (unsigned k = 0; k < layout.count; ++k) {
    const BitSegment& s = layout.segments[k];
    const auto bits = static_cast<std::uint8_t>((raw >> s.out_shift) & s.mask);
    data[s.byte] = static_cast<std::uint8_t>((data[s.byte] & ~(s.mask << s.shift)) | (bits << s.shift));
  }
}

}  // namespace tyrefric::can::detail
