// The LABOSAT1 plan file and whole-file byte reads (labosat_file.hpp).
#include "lazo/host/io/labosat_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "lazo/base/crc32.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::host {
namespace {

void put_f64_be(double v, std::uint8_t* out) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  put_u32_be(static_cast<std::uint32_t>(b >> 32), out);
  put_u32_be(static_cast<std::uint32_t>(b), out + 4);
}
double get_f64_be(const std::uint8_t* in) {
  const std::uint64_t b = (static_cast<std::uint64_t>(get_u32_be(in)) << 32) | get_u32_be(in + 4);
  double v = 0;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace

std::vector<std::uint8_t> encode_labosat_file(const LabosatFile& f) {
  std::vector<std::uint8_t> out(kLabosatFileHeaderBytes + 4 * f.words.size() +
                                kLabosatFileTrailerBytes);
  std::memcpy(out.data(), kLabosatFileMagic, 8);
  std::uint8_t* p = out.data() + 8;
  put_u32_be(f.header.reference_time_s, p);
  put_u32_be(f.header.word_count, p + 4);
  put_u32_be(static_cast<std::uint32_t>(f.header.start_el_steps), p + 8);
  put_u32_be(f.header.culmination_ms, p + 12);
  put_u32_be(static_cast<std::uint32_t>(static_cast<std::int32_t>(f.header.az_direction)), p + 16);
  put_u32_be(static_cast<std::uint32_t>(f.header.start_az_steps), p + 20);
  put_f64_be(f.settings.az_deg_per_step, p + 24);
  put_f64_be(f.settings.el_deg_per_step, p + 32);
  put_u32_be(f.dt_ms, p + 40);
  put_u32_be(f.norad_id, p + 44);
  std::uint8_t* w = out.data() + kLabosatFileHeaderBytes;
  for (std::size_t i = 0; i < f.words.size(); ++i) put_u32_be(f.words[i], w + 4 * i);
  const std::size_t body = out.size() - kLabosatFileTrailerBytes;
  put_u32_be(crc32(out.data(), body), out.data() + body);
  return out;
}

LabosatFile decode_labosat_file(const std::vector<std::uint8_t>& d, const std::string& name) {
  if (d.size() < kLabosatFileHeaderBytes + kLabosatFileTrailerBytes ||
      std::memcmp(d.data(), kLabosatFileMagic, 8) != 0)
    throw InputError(name + ": not a labosat-v1 file");
  LabosatFile f;
  const std::uint8_t* p = d.data() + 8;
  f.header.reference_time_s = get_u32_be(p);
  f.header.word_count = get_u32_be(p + 4);
  f.header.start_el_steps = static_cast<std::int32_t>(get_u32_be(p + 8));
  f.header.culmination_ms = get_u32_be(p + 12);
  const auto dir = static_cast<std::int32_t>(get_u32_be(p + 16));
  f.header.start_az_steps = static_cast<std::int32_t>(get_u32_be(p + 20));
  f.settings.az_deg_per_step = get_f64_be(p + 24);
  f.settings.el_deg_per_step = get_f64_be(p + 32);
  f.dt_ms = get_u32_be(p + 40);
  f.norad_id = get_u32_be(p + 44);
  if (get_u32_be(p + 48) != 0 || get_u32_be(p + 52) != 0)
    throw InputError(name + ":56: reserved bytes are not zero");
  const std::size_t expect = kLabosatFileHeaderBytes +
                             4 * static_cast<std::size_t>(f.header.word_count) +
                             kLabosatFileTrailerBytes;
  if (d.size() != expect)
    throw InputError(fmt::format("{}: {} bytes, but {} words need {} bytes", name, d.size(),
                                 f.header.word_count, expect));
  const std::size_t body = d.size() - kLabosatFileTrailerBytes;
  if (crc32(d.data(), body) != get_u32_be(d.data() + body))
    throw InputError(fmt::format("{}:{}: CRC-32 mismatch (file damaged)", name, body));
  if (dir != 1 && dir != -1)
    throw InputError(fmt::format("{}:24: azimuth direction {} is not +1 or -1", name, dir));
  f.header.az_direction = static_cast<std::int8_t>(dir);
  for (double s : {f.settings.az_deg_per_step, f.settings.el_deg_per_step})
    if (!std::isfinite(s) || s <= 0 || s > 90)
      throw InputError(fmt::format("{}:32: step size {} deg is not usable", name, s));
  f.words.resize(f.header.word_count);
  for (std::size_t i = 0; i < f.words.size(); ++i)
    f.words[i] = get_u32_be(d.data() + kLabosatFileHeaderBytes + 4 * i);
  const auto ok = labosat_validate(f.header, f.words.data(), f.words.size());
  if (!ok) {
    char text[256];
    describe(ok.error(), text, sizeof text);
    throw InputError(fmt::format("{}: {}", name, text));
  }
  return f;
}

}  // namespace lazo::host
