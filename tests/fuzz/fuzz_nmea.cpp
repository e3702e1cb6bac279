// core NMEA 0183 (lazo/link/nmea.hpp): the input is a byte stream through the sentence assembler.
// Properties, for every sentence it reports:
//   * an error names a code and a field, and describe() gives one line;
//   * an accepted body is <= 76 characters and its checksum is the XOR the assembler verified;
//   * an accepted RMC / GGA formatted again (format_rmc / format_gga) is no longer than the
//     original body, passes the assembler again, and parses to the same fields; formatting
//     that gives the same text (the writer is a fixed point);
//   * an RMC with a time gives the Instant of its date and time of day (to_civil agrees).
#include <cstring>

#include "fuzz.hpp"
#include "lazo/link/nmea.hpp"

using namespace lazo;
using namespace lazo::nmea;

namespace {

bool same(const Rmc& a, const Rmc& b) {
  return a.talker == b.talker && a.valid == b.valid && a.has_time_of_day == b.has_time_of_day &&
         a.time_of_day_us == b.time_of_day_us && a.has_date == b.has_date && a.day == b.day &&
         a.month == b.month && a.year == b.year && a.has_time == b.has_time && a.utc == b.utc &&
         a.has_position == b.has_position && a.lat_e7_min == b.lat_e7_min &&
         a.lon_e7_min == b.lon_e7_min && a.has_speed == b.has_speed &&
         a.speed_e4_knots == b.speed_e4_knots && a.has_course == b.has_course &&
         a.course_e4_deg == b.course_e4_deg && a.has_mag_variation == b.has_mag_variation &&
         a.mag_variation_e4_deg == b.mag_variation_e4_deg && a.field_count == b.field_count &&
         a.mode == b.mode && a.nav_status == b.nav_status;
}
bool same(const Gga& a, const Gga& b) {
  return a.talker == b.talker && a.has_time_of_day == b.has_time_of_day &&
         a.time_of_day_us == b.time_of_day_us && a.has_position == b.has_position &&
         a.lat_e7_min == b.lat_e7_min && a.lon_e7_min == b.lon_e7_min && a.quality == b.quality &&
         a.has_satellites == b.has_satellites && a.satellites == b.satellites &&
         a.has_hdop == b.has_hdop && a.hdop_e4 == b.hdop_e4 && a.has_altitude == b.has_altitude &&
         a.altitude_e4_m == b.altitude_e4_m && a.has_geoid == b.has_geoid &&
         a.geoid_separation_e4_m == b.geoid_separation_e4_m && a.has_dgps_age == b.has_dgps_age &&
         a.dgps_age_e4_s == b.dgps_age_e4_s && a.has_dgps_station == b.has_dgps_station &&
         a.dgps_station == b.dgps_station;
}

// The one body the assembler reports for `text` (a whole formatted sentence).
std::size_t reassemble(const char* text, std::size_t n, char* body) {
  SentenceAssembler a;
  std::size_t got = 0, sentences = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ev = a.push(static_cast<std::uint8_t>(text[i]));
    FUZZ_CHECK(ev != SentenceAssembler::Event::kError);
    if (ev == SentenceAssembler::Event::kSentence) {
      ++sentences;
      got = a.body_size();
      std::memcpy(body, a.body(), got);
    }
  }
  FUZZ_CHECK(sentences == 1);
  return got;
}

template <class T, class Parse, class Format>
void round_trip(const T& first, std::size_t original_n, Parse parse, Format format) {
  char text[200], text2[200], body[kMaxBodyChars + 1];
  const std::size_t n = format(first, text, sizeof text);
  FUZZ_CHECK(n > 0);
  FUZZ_CHECK(n - 6 <= original_n);  // "$" body "*hh\r\n": the body is no longer than the original
  const std::size_t bn = reassemble(text, n, body);
  const auto again = parse(body, bn);
  FUZZ_CHECK(again.has_value());
  FUZZ_CHECK(same(first, *again));
  const std::size_t n2 = format(*again, text2, sizeof text2);
  FUZZ_CHECK(n2 == n && std::memcmp(text, text2, n) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  SentenceAssembler a;
  for (std::size_t i = 0; i < size; ++i) {
    const auto ev = a.push(data[i]);
    if (ev == SentenceAssembler::Event::kError) {
      FUZZ_CHECK(a.error().code != NmeaErrorCode::kNone && a.error().field != NmeaField::kNone);
      fuzz::check_describe(a.error());
      continue;
    }
    if (ev != SentenceAssembler::Event::kSentence) continue;
    const char* b = a.body();
    const std::size_t n = a.body_size();
    FUZZ_CHECK(n <= kMaxBodyChars);
    const auto addr = parse_address(b, n);
    if (!addr) {
      fuzz::check_describe(addr.error());
      continue;
    }
    if (addr->type == SentenceType::kRmc) {
      const auto r = parse_rmc(b, n);
      if (!r) {
        FUZZ_CHECK(r.error().code != NmeaErrorCode::kNone && r.error().field != NmeaField::kNone);
        fuzz::check_describe(r.error());
        continue;
      }
      FUZZ_CHECK(!r->valid || (r->has_time && r->has_position));
      if (r->has_time) {
        const CivilTime c = to_civil(r->utc);
        FUZZ_CHECK(c.year == r->year && c.month == r->month && c.day == r->day);
        FUZZ_CHECK(((c.hour * 60 + c.minute) * 60 + c.second) * kMicrosPerSecond + c.micro ==
                   r->time_of_day_us);
      }
      round_trip(*r, n, parse_rmc, format_rmc);
    } else if (addr->type == SentenceType::kGga) {
      const auto g = parse_gga(b, n);
      if (!g) {
        FUZZ_CHECK(g.error().code != NmeaErrorCode::kNone && g.error().field != NmeaField::kNone);
        fuzz::check_describe(g.error());
        continue;
      }
      FUZZ_CHECK(g->quality <= 8);
      round_trip(*g, n, parse_gga, format_gga);
    }
  }
  return 0;
}
