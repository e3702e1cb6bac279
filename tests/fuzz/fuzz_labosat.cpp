// labosat-v1 (core labosat.hpp, docs/formats.md section 1): the board side of the upload
// (stage 4 parameters, stage 5 ASCII fields, stage 6 words), validation and replay, and the
// encoder on tracks made from the input.
// Input: byte 0 bit 0 clear = upload payloads: 4 bytes reference time, 12 bytes stage 4,
// 11 bytes stage 5, then big-endian words. Properties: what parses re-encodes to the same
// header; a valid plan replays without overflow, random access (labosat_position_at) agrees
// with the sequential replay, and the stage-6 payload round-trips.
// Byte 0 bit 0 set = a track: 2 bytes start azimuth, then per sample 3 bytes (time step,
// azimuth and elevation change). Property (labosat.hpp): an encoded track validates, and at
// every sample the replayed angle is within half a step of the track's.
#include <cmath>
#include <vector>

#include "fuzz.hpp"
#include "lazo/wire/labosat.hpp"

using namespace lazo;

namespace {

void payloads(const std::uint8_t* d, std::size_t n) {
  if (n < 4 + kLabosatParamsBytes + kLabosatTextBytes) return;
  LabosatHeader base{};
  base.reference_time_s = get_u32_be(d);
  auto h4 = labosat_parse_params(d + 4, kLabosatParamsBytes, base);
  if (!h4) {
    fuzz::check_describe(h4.error());
    return;
  }
  auto h = labosat_parse_text(d + 4 + kLabosatParamsBytes, kLabosatTextBytes, *h4);
  if (!h) {
    fuzz::check_describe(h.error());
    return;
  }
  // Stage 4 and 5 written back from the header parse to the same header.
  std::uint8_t buf[kLabosatParamsBytes + kLabosatTextBytes];
  FUZZ_CHECK(labosat_params_payload(*h, buf, kLabosatParamsBytes).has_value());
  const auto p4 = labosat_parse_params(buf, kLabosatParamsBytes, base);
  FUZZ_CHECK(p4 && p4->word_count == h->word_count && p4->start_el_steps == h->start_el_steps &&
             p4->culmination_ms == h->culmination_ms);
  const auto t5 = labosat_text_payload(*h, buf, sizeof buf);
  if (t5) {
    const auto p5 = labosat_parse_text(buf, *t5, base);
    FUZZ_CHECK(p5 && p5->az_direction == h->az_direction &&
               p5->start_az_steps == h->start_az_steps);
  }
  const std::uint8_t* w = d + 4 + kLabosatParamsBytes + kLabosatTextBytes;
  const std::size_t nw = (n - 4 - kLabosatParamsBytes - kLabosatTextBytes) / 4;
  std::vector<std::uint32_t> words(nw);
  for (std::size_t i = 0; i < nw; ++i) words[i] = get_u32_be(w + 4 * i);
  h->word_count = static_cast<std::uint32_t>(nw);
  const auto ok = labosat_validate(*h, words.data(), words.size());
  if (!ok) {
    fuzz::check_describe(ok.error());
    return;
  }
  LabosatReplay rp(*h, words.data(), words.size());
  for (std::size_t i = 0; i < nw; ++i) {
    const std::uint32_t t = words[i] >> 8;
    rp.advance(t);
    const LabosatPosition a = rp.position();
    const LabosatPosition b = labosat_position_at(*h, words.data(), words.size(), t);
    FUZZ_CHECK(a.az_steps == b.az_steps && a.el_steps == b.el_steps);
  }
  FUZZ_CHECK(rp.finished());
  std::vector<std::uint8_t> out(4 * nw);
  FUZZ_CHECK(labosat_words_payload(words.data(), 0, nw, out.data(), out.size()).has_value());
  FUZZ_CHECK(nw == 0 || std::memcmp(out.data(), w, out.size()) == 0);
}

double wrap180(double a) {
  while (a > 180.0) a -= 360.0;
  while (a <= -180.0) a += 360.0;
  return a;
}

void track(const std::uint8_t* d, std::size_t n) {
  if (n < 2) return;
  const std::size_t count = std::min<std::size_t>((n - 2) / 3, 4000);
  std::vector<std::int64_t> t(count);
  std::vector<double> az(count), el(count);
  double a = static_cast<double>((d[0] << 8) | d[1]) * (360.0 / 65536.0), e = 5.0;
  std::int64_t ms = 1'661'196'000'000;
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint8_t* s = d + 2 + 3 * k;
    ms += 50 * (1 + s[0] % 40);
    a += static_cast<std::int8_t>(s[1]) * 0.01;
    e += static_cast<std::int8_t>(s[2]) * 0.01;
    t[k] = ms;
    az[k] = a;
    el[k] = e;
  }
  LabosatSettings st;
  std::vector<std::uint32_t> words(count + 1);
  const auto h = labosat_encode(LabosatTrack{t.data(), az.data(), el.data(), count}, st,
                                words.data(), words.size());
  if (!h) {
    fuzz::check_describe(h.error());
    return;
  }
  FUZZ_CHECK(h->word_count <= count);
  FUZZ_CHECK(labosat_validate(*h, words.data(), h->word_count).has_value());
  LabosatReplay rp(*h, words.data(), h->word_count);
  double unwrapped = wrap180(az[0]);
  if (unwrapped == -180.0) unwrapped = 180.0;
  for (std::size_t k = 0; k < count; ++k) {
    if (k > 0) unwrapped += wrap180(az[k] - az[k - 1]);
    rp.advance(
        static_cast<std::uint32_t>(t[k] - 1000 * static_cast<std::int64_t>(h->reference_time_s)));
    const LabosatAngles p = labosat_angles(rp.position(), st);
    FUZZ_CHECK(std::fabs(p.az_deg - unwrapped) <= st.az_deg_per_step * 0.5 + 1e-9);
    FUZZ_CHECK(std::fabs(p.el_deg - el[k]) <= st.el_deg_per_step * 0.5 + 1e-9);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if ((data[0] & 1u) == 0) payloads(data + 1, size - 1);
  else track(data + 1, size - 1);
  return 0;
}
