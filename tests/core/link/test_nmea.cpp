// NMEA 0183 assembler and RMC / GGA parsers (core/link/include/lazo/link/nmea.hpp). The sentences
// are written here in the receivers' formats (u-blox 8 NMEA 4.1 with nav status, a NMEA 2.0
// 12-field RMC, GN/GL/GA/BD talkers); the checksums are computed by this test's own XOR.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "lazo/link/nmea.hpp"

using namespace lazo;
using namespace lazo::nmea;

namespace {

std::string with_checksum(const std::string& body) {
  unsigned x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char hex[4];
  std::snprintf(hex, sizeof hex, "%02X", x);
  return "$" + body + "*" + hex + "\r\n";
}

struct Fed {
  std::vector<std::string> bodies;
  std::vector<NmeaError> errors;
};
Fed feed(const std::string& bytes) {
  SentenceAssembler a;
  Fed out;
  for (char c : bytes) {
    const auto ev = a.push(static_cast<std::uint8_t>(c));
    if (ev == SentenceAssembler::Event::kSentence) out.bodies.emplace_back(a.body(), a.body_size());
    if (ev == SentenceAssembler::Event::kError) out.errors.push_back(a.error());
  }
  return out;
}

NmeaError rmc_error(const std::string& body) {
  const auto r = parse_rmc(body.data(), body.size());
  EXPECT_FALSE(r.has_value()) << body;
  return r ? NmeaError{} : r.error();
}
NmeaError gga_error(const std::string& body) {
  const auto r = parse_gga(body.data(), body.size());
  EXPECT_FALSE(r.has_value()) << body;
  return r ? NmeaError{} : r.error();
}
void expect_error(NmeaError e, NmeaErrorCode c, NmeaField f) {
  EXPECT_EQ(e.code, c) << to_string(e.code) << " in " << to_string(e.field);
  EXPECT_EQ(e.field, f) << to_string(e.code) << " in " << to_string(e.field);
}

const std::string kRmc = "GPRMC,123519.00,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,A,V";
const std::string kGga = "GNGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,";

}  // namespace

TEST(Nmea, ChecksumOfKnownSentence) {
  // The NMEA 0183 standard's example body; our XOR and the test's agree.
  const std::string b = "GPGLL,4916.45,N,12311.12,W,225444,A";
  EXPECT_EQ(with_checksum(b).substr(b.size() + 2, 2), "31");
  EXPECT_EQ(checksum(b.data(), b.size()), 0x31);
}

TEST(Nmea, AssemblerAcceptsSentencesWithAnyLineEnd) {
  const std::string s = with_checksum(kRmc);
  std::string crlf_lf_cr = s + "noise" + s.substr(0, s.size() - 2) + "\n" +
                           s.substr(0, s.size() - 2) + "\r";
  const Fed f = feed(crlf_lf_cr);
  ASSERT_EQ(f.bodies.size(), 3u);
  EXPECT_TRUE(f.errors.empty());
  for (const auto& b : f.bodies) EXPECT_EQ(b, kRmc);
  // lower-case hex is accepted
  std::string lower = s;
  for (char& c : lower)
    if (c >= 'A' && c <= 'F' && &c > &lower[lower.size() - 5]) c = static_cast<char>(c - 'A' + 'a');
  EXPECT_EQ(feed(lower).bodies.size(), 1u);
}

TEST(Nmea, AssemblerErrorPaths) {
  const std::string good = with_checksum(kGga);
  auto one_error = [](const std::string& bytes, NmeaErrorCode c, NmeaField fld) {
    const Fed f = feed(bytes);
    ASSERT_EQ(f.errors.size(), 1u) << bytes;
    expect_error(f.errors[0], c, fld);
    EXPECT_TRUE(f.bodies.empty());
  };
  // checksum off by one
  std::string bad = good;
  bad[bad.size() - 3] = bad[bad.size() - 3] == '0' ? '1' : '0';
  one_error(bad, NmeaErrorCode::kChecksumMismatch, NmeaField::kChecksum);
  // a flipped payload bit
  bad = good;
  bad[10] = static_cast<char>(bad[10] ^ 1);
  one_error(bad, NmeaErrorCode::kChecksumMismatch, NmeaField::kChecksum);
  one_error("$" + kGga + "\r\n", NmeaErrorCode::kNoChecksum, NmeaField::kChecksum);
  one_error("$" + kGga + "*4G\r\n", NmeaErrorCode::kBadChecksum, NmeaField::kChecksum);
  one_error("$" + kGga + "*4\r\n", NmeaErrorCode::kBadChecksum, NmeaField::kChecksum);
  one_error(good.substr(0, good.size() - 2) + "7\r\n", NmeaErrorCode::kBadChecksum,
            NmeaField::kChecksum);
  one_error(
      "$GPGGA,1\x01"
      "2*00\r\n",
      NmeaErrorCode::kBadCharacter, NmeaField::kSentence);
  one_error("$GPGGA,\xC3\xA9*00\r\n", NmeaErrorCode::kBadCharacter, NmeaField::kSentence);
  // 82 characters are allowed, 83 are not
  const std::string body76 = "GPTXT," + std::string(70, 'x');
  ASSERT_EQ(with_checksum(body76).size(), 82u);
  EXPECT_EQ(feed(with_checksum(body76)).bodies.size(), 1u);
  one_error(with_checksum(body76 + "x"), NmeaErrorCode::kTooLong, NmeaField::kSentence);
  // a new '$' cuts the previous sentence, which is reported; the new one is read
  const Fed f = feed("$GPGGA,12" + good);
  ASSERT_EQ(f.errors.size(), 1u);
  expect_error(f.errors[0], NmeaErrorCode::kInterrupted, NmeaField::kSentence);
  ASSERT_EQ(f.bodies.size(), 1u);
  EXPECT_EQ(f.bodies[0], kGga);
  // after an error the next sentence is read (skip to the line end / next '$')
  const Fed g = feed("$GP\x02xx yy zz" + good + "$GPGGA*ZZ" + good);
  EXPECT_EQ(g.bodies.size(), 2u);
  EXPECT_EQ(g.errors.size(), 2u);
}

TEST(Nmea, Address) {
  for (const char* t : {"GP", "GN", "GL", "GA", "BD"}) {
    const std::string b = std::string(t) + "RMC,,V,,,,,,,,,,N";
    const auto a = parse_address(b.data(), b.size());
    ASSERT_TRUE(a.has_value()) << t;
    EXPECT_STREQ(to_string(a->talker), t);
    EXPECT_EQ(a->type, SentenceType::kRmc);
  }
  const std::string gsv = "GPGSV,3,1,11,03,03,111,00";
  ASSERT_TRUE(parse_address(gsv.data(), gsv.size()).has_value());
  EXPECT_EQ(parse_address(gsv.data(), gsv.size())->type, SentenceType::kOther);
  for (const char* b : {"PUBX,00", "GPRM,x", "GPRMCX,", "gprmc,", ""}) {
    const auto a = parse_address(b, std::char_traits<char>::length(b));
    ASSERT_FALSE(a.has_value()) << b;
    expect_error(a.error(), NmeaErrorCode::kBadAddress, NmeaField::kAddress);
  }
  const std::string qz = "QZRMC,,V,,,,,,,,,,N";
  expect_error(parse_address(qz.data(), qz.size()).error(), NmeaErrorCode::kUnknownTalker,
               NmeaField::kAddress);
  expect_error(rmc_error(kGga), NmeaErrorCode::kWrongSentence, NmeaField::kAddress);
  expect_error(gga_error(kRmc), NmeaErrorCode::kWrongSentence, NmeaField::kAddress);
}

TEST(Nmea, RmcFields) {
  const auto r = parse_rmc(kRmc.data(), kRmc.size());
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->valid);
  ASSERT_TRUE(r->has_time);
  // 1994-03-23T12:35:19Z
  EXPECT_EQ(r->utc, *parse_iso8601("1994-03-23T12:35:19Z", 20));
  ASSERT_TRUE(r->has_position);
  EXPECT_EQ(r->lat_e7_min, (48 * 60 + 7) * 10'000'000LL + 380'000);  // 48 deg 07.038'
  EXPECT_NEAR(r->lat_deg(), 48.0 + 7.038 / 60, 1e-12);
  EXPECT_NEAR(r->lon_deg(), 11.0 + 31.0 / 60, 1e-12);
  EXPECT_EQ(r->speed_e4_knots, 224000);
  EXPECT_EQ(r->course_e4_deg, 844000);
  EXPECT_EQ(r->mag_variation_e4_deg, -31000);  // west
  EXPECT_EQ(r->mode, 'A');
  EXPECT_EQ(r->nav_status, 'V');
  EXPECT_EQ(r->field_count, 13);

  // South / west, fractional seconds, a 2.0 sentence (12 fields), the year pivot
  const std::string b = "GNRMC,235959.250,A,3435.2411812,S,05831.2069600,W,0.0,,311299,,";
  const auto s = parse_rmc(b.data(), b.size());
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->utc, *parse_iso8601("1999-12-31T23:59:59.25Z", 23));
  EXPECT_NEAR(s->lat_deg(), -(34 + 35.2411812 / 60), 1e-12);
  EXPECT_NEAR(s->lon_deg(), -(58 + 31.20696 / 60), 1e-12);
  EXPECT_FALSE(s->has_course);
  EXPECT_FALSE(s->has_mag_variation);
  EXPECT_EQ(s->field_count, 11);
  const std::string y79 = "GPRMC,000000,A,0000.0,N,00000.0,E,,,010179,,,A";
  EXPECT_EQ(parse_rmc(y79.data(), y79.size())->year, 2079);
  const std::string y80 = "GPRMC,000000,A,0000.0,N,00000.0,E,,,060180,,,A";
  EXPECT_EQ(parse_rmc(y80.data(), y80.size())->utc, *parse_iso8601("1980-01-06T00:00:00Z", 20));

  // A receiver without a fix: everything empty, status V
  const std::string v = "GPRMC,,V,,,,,,,,,,N";
  const auto nofix = parse_rmc(v.data(), v.size());
  ASSERT_TRUE(nofix.has_value());
  EXPECT_FALSE(nofix->valid);
  EXPECT_FALSE(nofix->has_time);
  EXPECT_FALSE(nofix->has_position);
  // time but no date (V): no instant
  const std::string t_only = "GPRMC,101010,V,,,,,,,,,,N";
  const auto to = parse_rmc(t_only.data(), t_only.size());
  ASSERT_TRUE(to.has_value());
  EXPECT_TRUE(to->has_time_of_day);
  EXPECT_FALSE(to->has_time);
}

TEST(Nmea, RmcErrorPaths) {
  using C = NmeaErrorCode;
  using F = NmeaField;
  const std::string p = "GPRMC,";
  const std::string tail = ",A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,A";
  expect_error(rmc_error(p + "12351" + tail), C::kBadField, F::kTime);
  expect_error(rmc_error(p + "12a519" + tail), C::kBadField, F::kTime);
  expect_error(rmc_error(p + "123519." + tail), C::kBadField, F::kTime);
  expect_error(rmc_error(p + "123519.1234567" + tail), C::kBadField, F::kTime);
  expect_error(rmc_error(p + "243519" + tail), C::kFieldRange, F::kTime);
  expect_error(rmc_error(p + "126019" + tail), C::kFieldRange, F::kTime);
  expect_error(rmc_error(p + "123561" + tail), C::kFieldRange, F::kTime);
  expect_error(rmc_error(p + "235960" + tail), C::kLeapSecond, F::kTime);
  expect_error(rmc_error("GPRMC,123519,X,4807.038,N,01131.000,E,,,230394,,,A"), C::kBadField,
               F::kStatus);
  expect_error(rmc_error("GPRMC,123519,,4807.038,N,01131.000,E,,,230394,,,A"), C::kMissingField,
               F::kStatus);
  expect_error(rmc_error("GPRMC,123519,A,480.038,N,01131.000,E,,,230394,,,A"), C::kBadField,
               F::kLatitude);
  expect_error(rmc_error("GPRMC,123519,A,4860.000,N,01131.000,E,,,230394,,,A"), C::kFieldRange,
               F::kLatitude);
  expect_error(rmc_error("GPRMC,123519,A,9000.001,N,01131.000,E,,,230394,,,A"), C::kFieldRange,
               F::kLatitude);
  expect_error(rmc_error("GPRMC,123519,A,4807.03812345,N,01131.000,E,,,230394,,,A"), C::kBadField,
               F::kLatitude);
  expect_error(rmc_error("GPRMC,123519,A,-807.038,N,01131.000,E,,,230394,,,A"), C::kBadField,
               F::kLatitude);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,X,01131.000,E,,,230394,,,A"), C::kBadField,
               F::kLatHemisphere);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,,01131.000,E,,,230394,,,A"), C::kMissingField,
               F::kLatHemisphere);
  expect_error(rmc_error("GPRMC,123519,A,,N,01131.000,E,,,230394,,,A"), C::kMissingField,
               F::kLatitude);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,,E,,,230394,,,A"), C::kMissingField,
               F::kLongitude);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,1131.000,E,,,230394,,,A"), C::kBadField,
               F::kLongitude);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,18000.001,E,,,230394,,,A"), C::kFieldRange,
               F::kLongitude);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,,,,230394,,,A"), C::kMissingField,
               F::kLonHemisphere);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,N,,,230394,,,A"), C::kBadField,
               F::kLonHemisphere);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,-1,,230394,,,A"), C::kBadField,
               F::kSpeed);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,1,36O,230394,,,A"), C::kBadField,
               F::kCourse);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,1,360.0,230394,,,A"),
               C::kFieldRange, F::kCourse);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,23039,,,A"), C::kBadField,
               F::kDate);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,2303a4,,,A"), C::kBadField,
               F::kDate);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,231394,,,A"), C::kFieldRange,
               F::kDate);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,290201,,,A"), C::kFieldRange,
               F::kDate);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,000101,,,A"), C::kFieldRange,
               F::kDate);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,3.x,W,A"), C::kBadField,
               F::kMagVariation);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,181,W,A"), C::kFieldRange,
               F::kMagVariation);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,3.1,,A"), C::kMissingField,
               F::kMagHemisphere);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,3.1,S,A"), C::kBadField,
               F::kMagHemisphere);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,,,X"), C::kBadField,
               F::kMode);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,,,A,X"), C::kBadField,
               F::kNavStatus);
  const std::string v20 =
      "GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,,";  // a valid 2.0 sentence
  EXPECT_TRUE(parse_rmc(v20.data(), v20.size()).has_value());
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,"), C::kFieldCount,
               F::kSentence);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,230394,,,A,V,"), C::kFieldCount,
               F::kSentence);
  expect_error(rmc_error("GPRMC,,A,4807.038,N,01131.000,E,,,230394,,,A"), C::kMissingField,
               F::kTime);
  expect_error(rmc_error("GPRMC,123519,A,4807.038,N,01131.000,E,,,,,,A"), C::kMissingField,
               F::kDate);
  expect_error(rmc_error("GPRMC,123519,A,,,,,,,230394,,,A"), C::kMissingField, F::kLatitude);
}

TEST(Nmea, GgaFieldsAndEllipsoidalHeight) {
  const auto g = parse_gga(kGga.data(), kGga.size());
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->talker, Talker::kGN);
  EXPECT_EQ(g->time_of_day_us, ((9 * 60 + 27) * 60 + 50) * 1'000'000LL);
  EXPECT_NEAR(g->lat_deg(), 53 + 21.6802 / 60, 1e-12);
  EXPECT_NEAR(g->lon_deg(), -(6 + 30.3372 / 60), 1e-12);
  EXPECT_EQ(g->quality, 1);
  EXPECT_EQ(g->satellites, 8);
  EXPECT_EQ(g->hdop_e4, 10300);
  EXPECT_EQ(g->altitude_e4_m, 617000);
  EXPECT_EQ(g->geoid_separation_e4_m, 552000);
  ASSERT_TRUE(g->has_ellipsoid_height());
  EXPECT_DOUBLE_EQ(g->ellipsoid_height_m(), 116.9);  // h = H + N
  EXPECT_FALSE(g->has_dgps_age);
  // Negative separation (San Martin, Argentina: N ~ +14 m; Sri Lanka ~ -100 m), DGPS fields
  const std::string b = "GAGGA,001122.5,0655.5000,N,07951.0000,E,2,12,0.7,5.2,M,-102.3,M,2.5,0123";
  const auto d = parse_gga(b.data(), b.size());
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->quality, 2);
  EXPECT_NEAR(d->ellipsoid_height_m(), 5.2 - 102.3, 1e-9);
  EXPECT_EQ(d->dgps_age_e4_s, 25000);
  EXPECT_EQ(d->dgps_station, 123);
  // No fix
  const std::string nf = "GPGGA,,,,,,0,00,99.99,,,,,,";
  const auto n = parse_gga(nf.data(), nf.size());
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(n->quality, 0);
  EXPECT_FALSE(n->has_position);
  EXPECT_FALSE(n->has_ellipsoid_height());
}

TEST(Nmea, GgaErrorPaths) {
  using C = NmeaErrorCode;
  using F = NmeaField;
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,,8,1.03,61.7,M,55.2,M,,"),
               C::kMissingField, F::kFixQuality);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,x,8,1.03,61.7,M,55.2,M,,"),
               C::kBadField, F::kFixQuality);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,11,8,1.03,61.7,M,55.2,M,,"),
               C::kBadField, F::kFixQuality);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,9,8,1.03,61.7,M,55.2,M,,"),
               C::kFieldRange, F::kFixQuality);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,123,1.03,61.7,M,55.2,M,,"),
               C::kBadField, F::kSatellites);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.0.3,61.7,M,55.2,M,,"),
               C::kBadField, F::kHdop);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,6 1.7,M,55.2,M,,"),
               C::kBadField, F::kAltitude);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,F,55.2,M,,"),
               C::kBadField, F::kAltitudeUnit);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,,55.2,M,,"),
               C::kMissingField, F::kAltitudeUnit);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,--5,M,,"),
               C::kBadField, F::kGeoidSeparation);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,m,,"),
               C::kBadField, F::kGeoidUnit);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,,,"),
               C::kMissingField, F::kGeoidUnit);
  expect_error(gga_error(
                   "GPGGA,092750,5321.6802,N,00630.3372,W,2,8,1.03,61.7,M,55.2,M,1.23456,0001"),
               C::kBadField, F::kDgpsAge);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,2,8,1.03,61.7,M,55.2,M,1,1024"),
               C::kFieldRange, F::kDgpsStation);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,2,8,1.03,61.7,M,55.2,M,1,12a"),
               C::kBadField, F::kDgpsStation);
  expect_error(gga_error("GPGGA,,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"),
               C::kMissingField, F::kTime);
  expect_error(gga_error("GPGGA,092750,,,,,1,8,1.03,61.7,M,55.2,M,,"), C::kMissingField,
               F::kLatitude);
  expect_error(gga_error("GPGGA,092760,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"),
               C::kLeapSecond, F::kTime);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,"),
               C::kFieldCount, F::kSentence);
  expect_error(gga_error("GPGGA,092750,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,,"),
               C::kFieldCount, F::kSentence);
  expect_error(gga_error("GPGGA" + std::string(40, ',')), C::kFieldCount, F::kSentence);
}

TEST(Nmea, RoundTripThroughTheWriters) {
  for (const std::string& b :
       {kRmc, std::string("GNRMC,235959.250,A,3435.2411812,S,05831.2069600,W,0.0,,311299,,"),
        std::string("GPRMC,,V,,,,,,,,,,N"),
        std::string("BDRMC,000001,V,0000.0000,S,00000.0,W,,,290224,0.5,E,N")}) {
    const auto r = parse_rmc(b.data(), b.size());
    ASSERT_TRUE(r.has_value()) << b;
    char out[128];
    const std::size_t n = format_rmc(*r, out, sizeof out);
    ASSERT_GT(n, 0u);
    const Fed f = feed(std::string(out, n));
    ASSERT_EQ(f.bodies.size(), 1u) << out;
    EXPECT_LE(n, with_checksum(b).size());
    const auto again = parse_rmc(f.bodies[0].data(), f.bodies[0].size());
    ASSERT_TRUE(again.has_value()) << out;
    EXPECT_EQ(again->utc, r->utc);
    EXPECT_EQ(again->time_of_day_us, r->time_of_day_us);
    EXPECT_EQ(again->lat_e7_min, r->lat_e7_min);
    EXPECT_EQ(again->lon_e7_min, r->lon_e7_min);
    EXPECT_EQ(again->speed_e4_knots, r->speed_e4_knots);
    EXPECT_EQ(again->mag_variation_e4_deg, r->mag_variation_e4_deg);
    EXPECT_EQ(again->mode, r->mode);
    EXPECT_EQ(again->nav_status, r->nav_status);
    EXPECT_EQ(again->field_count, r->field_count);
    EXPECT_EQ(again->valid, r->valid);
  }
  // The writer's own text for the standard example (shortest decimals, checksum)
  const auto r = parse_rmc(kRmc.data(), kRmc.size());
  char out[128];
  ASSERT_GT(format_rmc(*r, out, sizeof out), 0u);
  EXPECT_EQ(std::string(out),
            with_checksum("GPRMC,123519,A,4807.038,N,01131,E,22.4,84.4,230394,3.1,W,A,V"));
  for (const std::string& b :
       {kGga,
        std::string("GAGGA,001122.5,0655.5000,N,07951.0000,E,2,12,0.7,5.2,M,-102.3,M,2.5,0123"),
        std::string("GPGGA,,,,,,0,00,99.99,,,,,,")}) {
    const auto g = parse_gga(b.data(), b.size());
    ASSERT_TRUE(g.has_value()) << b;
    const std::size_t n = format_gga(*g, out, sizeof out);
    ASSERT_GT(n, 0u);
    const Fed f = feed(std::string(out, n));
    ASSERT_EQ(f.bodies.size(), 1u) << out;
    const auto again = parse_gga(f.bodies[0].data(), f.bodies[0].size());
    ASSERT_TRUE(again.has_value()) << out;
    EXPECT_EQ(again->lat_e7_min, g->lat_e7_min);
    EXPECT_EQ(again->altitude_e4_m, g->altitude_e4_m);
    EXPECT_EQ(again->geoid_separation_e4_m, g->geoid_separation_e4_m);
    EXPECT_EQ(again->satellites, g->satellites);
    EXPECT_EQ(again->hdop_e4, g->hdop_e4);
    EXPECT_EQ(again->dgps_station, g->dgps_station);
  }
  EXPECT_EQ(format_gga(*parse_gga(kGga.data(), kGga.size()), out, 20), 0u);  // too small
  char msg[64];
  EXPECT_GT(describe(NmeaError{NmeaErrorCode::kChecksumMismatch, NmeaField::kChecksum}, msg,
                     sizeof msg),
            0u);
  EXPECT_STREQ(msg, "checksum-mismatch in checksum");
}
