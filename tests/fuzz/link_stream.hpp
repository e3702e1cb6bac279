// Byte streams for the link targets (fuzz_link, fuzz_board_link). Random bytes almost never
// carry a right CRC, so a target may read its input as records that build frames:
//   ctl byte, low 2 bits:
//     0  a valid frame: type u8, seq u8, n u8, then n payload bytes (n clamped to the input and
//        to kLinkMaxPayload)
//     1  raw bytes: n u8, then n bytes as they are (noise, cut frames, delimiters)
//     2  like 0, then one byte of the wire form (chosen by the next input byte) XORed with the
//        one after it (a damaged frame; the 00 delimiter is never hit)
//     3  an event for the target (the other 6 bits of ctl are its argument)
// Every record appends to `out` (a record cut by the end of the input is dropped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lazo/link/link.hpp"

namespace lazo::fuzz {

struct StreamReader {
  const std::uint8_t* d;
  std::size_t n;
  std::size_t i = 0;
  bool take(std::uint8_t* b) {
    if (i >= n) return false;
    *b = d[i++];
    return true;
  }
};

// Appends the wire bytes of one frame (with the leading 00 a host sends).
inline void append_frame(std::vector<std::uint8_t>& out, std::uint8_t type, std::uint8_t seq,
                         const std::uint8_t* p, std::size_t len) {
  std::uint8_t wire[kLinkMaxEncoded];
  const std::size_t m = link_build_frame(type, seq, p, len, wire);
  out.push_back(0);
  out.insert(out.end(), wire, wire + m);
}

// Reads one record; returns -1 at the end of the input, 3 for an event (*arg = its argument),
// else the record kind (bytes appended to out).
inline int next_record(StreamReader& r, std::vector<std::uint8_t>& out, std::uint8_t* arg) {
  std::uint8_t ctl = 0;
  if (!r.take(&ctl)) return -1;
  const int kind = ctl & 3;
  if (kind == 3) {
    *arg = static_cast<std::uint8_t>(ctl >> 2);
    return 3;
  }
  if (kind == 1) {
    std::uint8_t len = 0;
    if (!r.take(&len)) return -1;
    for (std::size_t k = 0; k < len; ++k) {
      std::uint8_t b = 0;
      if (!r.take(&b)) return -1;
      out.push_back(b);
    }
    return 1;
  }
  std::uint8_t type = 0, seq = 0, len = 0;
  if (!r.take(&type) || !r.take(&seq) || !r.take(&len)) return -1;
  std::uint8_t p[kLinkMaxPayload];
  std::size_t n = len < kLinkMaxPayload ? len : kLinkMaxPayload;
  for (std::size_t k = 0; k < n; ++k)
    if (!r.take(&p[k])) return -1;
  const std::size_t at = out.size();
  append_frame(out, type, seq, p, n);
  if (kind == 2) {
    std::uint8_t where = 0, x = 0;
    if (!r.take(&where) || !r.take(&x)) return -1;
    const std::size_t body = out.size() - at - 2;  // between the leading and the trailing 00
    if (body > 0 && x != 0) {
      std::uint8_t& b = out[at + 1 + where % body];
      b = static_cast<std::uint8_t>(b ^ x);
      if (b == 0) b = 1;  // a 00 would end the frame early: that is a raw-bytes record's job
    }
  }
  return kind;
}

}  // namespace lazo::fuzz
