// Binary element / station / mount records (element_record.hpp, docs/element-record.md):
// bit-exact round trips on Vallado's verification set and on random element sets, every
// corruption (CRC, frame, reserved bytes, fields) rejected with its field and offset, and the
// mount record's bytes identical to the native plan HEAD's mount encoding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "lazo/base/crc32.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/wire/element_record.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo {
namespace {

std::uint64_t bits(double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

void expect_same_elements(const ElementSet& a, const ElementSet& b) {
  EXPECT_EQ(a.norad_id, b.norad_id);
  EXPECT_EQ(a.epoch.utc_us, b.epoch.utc_us);
  EXPECT_EQ(bits(a.mean_motion_rev_day), bits(b.mean_motion_rev_day));
  EXPECT_EQ(bits(a.eccentricity), bits(b.eccentricity));
  EXPECT_EQ(bits(a.inclination_deg), bits(b.inclination_deg));
  EXPECT_EQ(bits(a.raan_deg), bits(b.raan_deg));
  EXPECT_EQ(bits(a.arg_perigee_deg), bits(b.arg_perigee_deg));
  EXPECT_EQ(bits(a.mean_anomaly_deg), bits(b.mean_anomaly_deg));
  EXPECT_EQ(bits(a.mean_motion_dot_rev_day2), bits(b.mean_motion_dot_rev_day2));
  EXPECT_EQ(bits(a.mean_motion_ddot_rev_day3), bits(b.mean_motion_ddot_rev_day3));
  EXPECT_EQ(bits(a.bstar_per_earth_radii), bits(b.bstar_per_earth_radii));
  EXPECT_EQ(a.classification, b.classification);
  EXPECT_EQ(a.ephemeris_type, b.ephemeris_type);
  EXPECT_EQ(a.element_set_no, b.element_set_no);
  EXPECT_EQ(a.rev_at_epoch, b.rev_at_epoch);
  EXPECT_EQ(std::string(a.name).substr(0, kRecordNameMax), std::string(b.name));
}

std::vector<ElementSet> vallado_sets() {
  std::vector<ElementSet> out;
  std::ifstream f("/usr/lib/python3/dist-packages/sgp4/SGP4-VER.TLE");
  if (!f) return out;
  std::string line, l1;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("1 ", 0) == 0) l1 = line.substr(0, 69);
    if (line.rfind("2 ", 0) == 0 && !l1.empty()) {
      const std::string l2 = line.substr(0, 69);
      const auto e = parse_tle(l1.c_str(), l1.size(), l2.c_str(), l2.size());
      if (e) out.push_back(*e);
      l1.clear();
    }
  }
  return out;
}

ElementSet iss() {
  const char* l1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
  const char* l2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";
  auto e = parse_tle(l1, std::strlen(l1), l2, std::strlen(l2));
  EXPECT_TRUE(e.has_value());
  ElementSet s = *e;
  std::strcpy(s.name, "ISS (ZARYA)");
  return s;
}

TEST(ElementRecord, VerificationSetRoundTripsBitExact) {
  const auto sets = vallado_sets();
  if (sets.empty()) GTEST_SKIP() << "python3-sgp4's SGP4-VER.TLE not installed";
  EXPECT_GE(sets.size(), 30u);
  for (const ElementSet& e : sets) {
    std::uint8_t buf[kElementRecordBytes + 8];
    const auto n = encode_element_record(e, buf, sizeof buf);
    ASSERT_TRUE(n.has_value()) << e.norad_id;
    EXPECT_EQ(*n, kElementRecordBytes);
    ElementSet back{};
    const auto m = decode_element_record(buf, *n, &back);
    ASSERT_TRUE(m.has_value()) << e.norad_id;
    EXPECT_EQ(*m, kElementRecordBytes);
    expect_same_elements(e, back);
  }
}

TEST(ElementRecord, RandomSetsRoundTripBitExact) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    ElementSet e{};
    e.norad_id = 1 + static_cast<std::uint32_t>(rng() % kMaxCatalogNumber);
    e.epoch = Instant{static_cast<std::int64_t>(rng() % (std::uint64_t{1} << 52)) -
                      (std::int64_t{1} << 51)};
    e.mean_motion_rev_day = 0.05 + 17.0 * u01(rng);
    e.eccentricity = u01(rng) * 0.999;
    e.inclination_deg = 180.0 * u01(rng);
    e.raan_deg = 360.0 * u01(rng);
    e.arg_perigee_deg = 360.0 * u01(rng);
    e.mean_anomaly_deg = 360.0 * u01(rng);
    e.mean_motion_dot_rev_day2 = (u01(rng) - 0.5) * 1e-3;
    e.mean_motion_ddot_rev_day3 = (u01(rng) - 0.5) * 1e-9;
    e.bstar_per_earth_radii = (u01(rng) - 0.5) * 1e-2;
    // Full-width random bit patterns (finite) for the angles that accept any finite value.
    std::uint64_t b = rng() & ~(std::uint64_t{0x7FF} << 52);
    std::memcpy(&e.raan_deg, &b, sizeof b);
    e.classification = "UCS"[rng() % 3];
    e.ephemeris_type = static_cast<std::uint8_t>(rng() % 10);
    e.element_set_no = static_cast<std::uint32_t>(rng());
    e.rev_at_epoch = static_cast<std::uint32_t>(rng());
    const std::size_t len = rng() % 40;  // longer than the record keeps: truncated
    for (std::size_t k = 0; k < len; ++k) e.name[k] = static_cast<char>(0x20 + rng() % 95);
    std::uint8_t buf[kElementRecordBytes];
    ASSERT_TRUE(encode_element_record(e, buf, sizeof buf).has_value()) << i;
    ElementSet back{};
    ASSERT_TRUE(decode_element_record(buf, sizeof buf, &back).has_value()) << i;
    expect_same_elements(e, back);
  }
}

TEST(ElementRecord, SixDigitCatalogNumbers) {
  ElementSet e = iss();
  for (std::uint32_t id : {100000u, 339999u, 999999u, 123456789u, kMaxCatalogNumber}) {
    e.norad_id = id;
    std::uint8_t buf[kElementRecordBytes];
    ASSERT_TRUE(encode_element_record(e, buf, sizeof buf).has_value());
    ElementSet back{};
    ASSERT_TRUE(decode_element_record(buf, sizeof buf, &back).has_value());
    EXPECT_EQ(back.norad_id, id);
  }
  e.norad_id = kMaxCatalogNumber + 1;
  std::uint8_t buf[kElementRecordBytes];
  const auto r = encode_element_record(e, buf, sizeof buf);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().field, RecordField::kCatalogNumber);
}

// Re-seals a record after a deliberate field change (so that only the field check can catch it).
void reseal(std::uint8_t* d, std::size_t n) {
  const std::uint32_t c = crc32_bytes(d, n - 4);
  for (std::size_t i = 0; i < 4; ++i) d[n - 4 + i] = static_cast<std::uint8_t>(c >> (8 * i));
}
void put_f64(std::uint8_t* p, double v) {
  const std::uint64_t u = bits(v);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(u >> (8 * i));
}

TEST(ElementRecord, CorruptionIsRejectedWithContext) {
  const ElementSet e = iss();
  std::uint8_t good[kElementRecordBytes];
  ASSERT_TRUE(encode_element_record(e, good, sizeof good).has_value());
  ElementSet out{};
  // Every single-bit flip anywhere is caught (CRC, frame or field).
  for (std::size_t i = 0; i < sizeof good; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::uint8_t d[kElementRecordBytes];
      std::memcpy(d, good, sizeof d);
      d[i] = static_cast<std::uint8_t>(d[i] ^ (1u << bit));
      EXPECT_FALSE(decode_element_record(d, sizeof d, &out).has_value()) << i << ":" << bit;
    }
  }
  std::uint8_t d[kElementRecordBytes];
  std::memcpy(d, good, sizeof d);
  d[40] ^= 1;
  auto r = decode_element_record(d, sizeof d, &out);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, RecordErrorCode::kCrc);
  EXPECT_EQ(r.error().offset, kElementRecordBytes - 4);

  EXPECT_EQ(decode_element_record(good, sizeof good - 1, &out).error().code,
            RecordErrorCode::kTruncated);
  EXPECT_EQ(decode_element_record(good, 3, &out).error().code, RecordErrorCode::kTruncated);
  std::uint8_t st[kStationRecordBytes];
  ASSERT_TRUE(encode_station_record(StationRecord{}, st, sizeof st).has_value());
  EXPECT_EQ(decode_element_record(st, sizeof st, &out).error().code, RecordErrorCode::kWrongKind);

  // A field out of range with a valid CRC: the field and its offset are named.
  struct Case {
    std::size_t at;
    double v;
    RecordField f;
  };
  const Case cases[] = {
      {kRecordFrameBytes + 12, -1.0, RecordField::kMeanMotion},
      {kRecordFrameBytes + 20, 1.0, RecordField::kEccentricity},
      {kRecordFrameBytes + 28, 181.0, RecordField::kInclination},
      {kRecordFrameBytes + 36, NAN, RecordField::kRaan},
      {kRecordFrameBytes + 76, INFINITY, RecordField::kBstar},
  };
  for (const Case& c : cases) {
    std::memcpy(d, good, sizeof d);
    put_f64(d + c.at, c.v);
    reseal(d, sizeof d);
    r = decode_element_record(d, sizeof d, &out);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, RecordErrorCode::kInvalidField);
    EXPECT_EQ(r.error().field, c.f);
    EXPECT_EQ(r.error().offset, c.at);
  }
  std::memcpy(d, good, sizeof d);
  d[kRecordFrameBytes + 94] = 7;  // reserved
  reseal(d, sizeof d);
  r = decode_element_record(d, sizeof d, &out);
  EXPECT_EQ(r.error().code, RecordErrorCode::kReservedNotZero);
  EXPECT_EQ(r.error().offset, kRecordFrameBytes + 94);
  std::memcpy(d, good, sizeof d);
  d[4] = 2;  // version
  reseal(d, sizeof d);
  r = decode_element_record(d, sizeof d, &out);
  EXPECT_EQ(r.error().code, RecordErrorCode::kUnsupportedVersion);
  EXPECT_EQ(r.error().value, 2u);
  char text[128];
  std::memcpy(d, good, sizeof d);
  put_f64(d + kRecordFrameBytes + 20, 1.5);
  reseal(d, sizeof d);
  r = decode_element_record(d, sizeof d, &out);
  describe(r.error(), text, sizeof text);
  EXPECT_STREQ(text, "invalid field: eccentricity at offset 32");
  std::memcpy(d, good, sizeof d);
  put_f64(d + kRecordFrameBytes + 20, 1.0);  // 0 <= e < 1, open at 1
  reseal(d, sizeof d);
  EXPECT_EQ(decode_element_record(d, sizeof d, &out).error().field, RecordField::kEccentricity);
  EXPECT_EQ(encode_element_record(e, good, 10).error().code, RecordErrorCode::kBufferTooSmall);
}

TEST(StationRecord, RoundTripAndFieldErrors) {
  StationRecord s{};
  s.station = Geodetic{-34.587353, -58.520116, 25.0};
  s.dut1_s = -0.0214;
  s.refraction = RefractionSettings{RefractionModel::kCustom, 1013.25, 18.5};
  s.min_elevation_deg = 10.0;
  s.sun_exclusion_deg = 25.0;
  std::uint8_t d[kStationRecordBytes];
  ASSERT_EQ(*encode_station_record(s, d, sizeof d), kStationRecordBytes);
  StationRecord b{};
  ASSERT_TRUE(decode_station_record(d, sizeof d, &b).has_value());
  EXPECT_EQ(bits(b.station.lat_deg), bits(s.station.lat_deg));
  EXPECT_EQ(bits(b.station.lon_deg), bits(s.station.lon_deg));
  EXPECT_EQ(bits(b.station.height_m), bits(s.station.height_m));
  EXPECT_EQ(bits(b.dut1_s), bits(s.dut1_s));
  EXPECT_EQ(b.refraction.model, s.refraction.model);
  EXPECT_EQ(bits(b.refraction.pressure_hpa), bits(s.refraction.pressure_hpa));
  EXPECT_EQ(bits(b.refraction.temperature_c), bits(s.refraction.temperature_c));
  EXPECT_EQ(bits(b.min_elevation_deg), bits(s.min_elevation_deg));
  EXPECT_EQ(bits(b.sun_exclusion_deg), bits(s.sun_exclusion_deg));

  struct Case {
    std::size_t at;
    double v;
    RecordField f;
  };
  const Case cases[] = {
      {kRecordFrameBytes + 8, 91.0, RecordField::kLatitude},
      {kRecordFrameBytes + 16, 400.0, RecordField::kLongitude},
      {kRecordFrameBytes + 24, 2e5, RecordField::kHeight},
      {kRecordFrameBytes + 8, std::nan(""), RecordField::kLatitude},
      {kRecordFrameBytes + 32, 1.5, RecordField::kDut1},
      {kRecordFrameBytes + 32, 1.0, RecordField::kDut1},  // |DUT1| < 1 s, open
      {kRecordFrameBytes + 32, -1.0, RecordField::kDut1},
      {kRecordFrameBytes + 40, -0.5, RecordField::kPressure},
      {kRecordFrameBytes + 40, 5000.0, RecordField::kPressure},
      {kRecordFrameBytes + 48, 99.0, RecordField::kTemperature},
      {kRecordFrameBytes + 56, 90.0, RecordField::kMinElevation},
      {kRecordFrameBytes + 64, -1.0, RecordField::kSunExclusion},
  };
  for (const Case& c : cases) {
    std::uint8_t x[kStationRecordBytes];
    std::memcpy(x, d, sizeof x);
    put_f64(x + c.at, c.v);
    reseal(x, sizeof x);
    const auto r = decode_station_record(x, sizeof x, &b);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().field, c.f);
    EXPECT_EQ(r.error().offset, c.at);
  }
  // The closed bounds pass.
  for (const Case& c : {Case{kRecordFrameBytes + 8, 90.0, RecordField::kNone},
                        Case{kRecordFrameBytes + 16, -360.0, RecordField::kNone},
                        Case{kRecordFrameBytes + 32, -0.9999999, RecordField::kNone},
                        Case{kRecordFrameBytes + 56, 89.0, RecordField::kNone}}) {
    std::uint8_t y[kStationRecordBytes];
    std::memcpy(y, d, sizeof y);
    put_f64(y + c.at, c.v);
    reseal(y, sizeof y);
    EXPECT_TRUE(decode_station_record(y, sizeof y, &b).has_value()) << c.at;
  }
  std::uint8_t x[kStationRecordBytes];
  std::memcpy(x, d, sizeof x);
  x[kRecordFrameBytes] = 9;
  reseal(x, sizeof x);
  EXPECT_EQ(decode_station_record(x, sizeof x, &b).error().field, RecordField::kRefraction);
}

TEST(MountRecord, SameBytesAsThePlanHeadAndFieldErrors) {
  MountConfig m = reference_mount_config();
  m.type = MountType::kAzElFlip;
  m.axis[1].max_deg = 180.0;
  m.alignment.az_offset_deg = 1.25;
  m.axis[0].gear_ratio = 3.5;
  m.axis[1].direction = -1;
  std::uint8_t d[kMountRecordBytes];
  ASSERT_EQ(*encode_mount_record(m, d, sizeof d), kMountRecordBytes);
  MountConfig b{};
  ASSERT_TRUE(decode_mount_record(d, sizeof d, &b).has_value());
  EXPECT_EQ(b.type, m.type);
  EXPECT_EQ(bits(b.alignment.az_offset_deg), bits(1.25));
  EXPECT_EQ(bits(b.axis[0].gear_ratio), bits(3.5));
  EXPECT_EQ(b.axis[1].direction, -1);
  EXPECT_EQ(bits(b.axis[1].max_deg), bits(180.0));

  // The native plan's HEAD block carries the same mount bytes: payload 8..175 == HEAD 80..247,
  // type == HEAD 20.
  PlanView v{};
  v.header.mount = m;
  const Keyframe kf{0, {0, 0}, {0.0f, 0.0f}};
  v.keyframes = &kf;
  v.keyframe_count = 1;
  std::uint8_t plan[512];
  ASSERT_TRUE(encode_plan(v, plan, sizeof plan).has_value());
  const std::size_t head = kPlanPreambleBytes + 6;  // HEAD payload after type u16 + length u32
  EXPECT_EQ(d[kRecordFrameBytes], plan[head + 20]);
  EXPECT_EQ(std::memcmp(d + kRecordFrameBytes + 8, plan + head + 80, 168), 0);

  // Field errors name the axis field.
  std::uint8_t x[kMountRecordBytes];
  std::memcpy(x, d, sizeof x);
  put_f64(x + kRecordFrameBytes + 40 + 68 + 32, -3.0);  // axis 1 max rate
  reseal(x, sizeof x);
  auto r = decode_mount_record(x, sizeof x, &b);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().field, RecordField::kAxis);
  EXPECT_EQ(r.error().axis, 1);
  EXPECT_EQ(r.error().plan_field, static_cast<std::uint8_t>(PlanField::kMaxRate));
  EXPECT_EQ(r.error().offset, kRecordFrameBytes + 40 + 68 + 32);
  char text[128];
  describe(r.error(), text, sizeof text);
  EXPECT_NE(std::string(text).find("axis 1"), std::string::npos) << text;
  std::memcpy(x, d, sizeof x);
  put_f64(x + kRecordFrameBytes + 8 + 16, 20.0);  // tilt north 20 deg > 10
  reseal(x, sizeof x);
  EXPECT_EQ(decode_mount_record(x, sizeof x, &b).error().field, RecordField::kAlignment);
  std::memcpy(x, d, sizeof x);
  x[kRecordFrameBytes] = 7;
  reseal(x, sizeof x);
  EXPECT_EQ(decode_mount_record(x, sizeof x, &b).error().field, RecordField::kMountType);
  std::memcpy(x, d, sizeof x);
  x[kRecordFrameBytes + 40 + 65] = 1;  // axis 0 reserved
  reseal(x, sizeof x);
  EXPECT_EQ(decode_mount_record(x, sizeof x, &b).error().code, RecordErrorCode::kReservedNotZero);
  std::memcpy(x, d, sizeof x);
  put_f64(x + kRecordFrameBytes + 40 + 56, 300.0);  // axis 0 home outside -270..270
  reseal(x, sizeof x);
  r = decode_mount_record(x, sizeof x, &b);
  EXPECT_EQ(r.error().plan_field, static_cast<std::uint8_t>(PlanField::kHome));
}

// The board's EEPROM copy of its mount (firmware plan_store.hpp): the unchecked
// encoder writes the same bytes as the checked one, and the plan-rules decoder reads them back,
// refusing a bad CRC, a bad frame and a mount the plan header refuses (min >= max).
TEST(MountRecord, BoardCopyCodecIsTheRecordWithThePlanRules) {
  MountConfig m = reference_mount_config();
  m.axis[0].min_deg = -200;
  m.axis[1].max_deg = 80;
  m.axis[1].direction = -1;
  std::uint8_t a[kMountRecordBytes], b[kMountRecordBytes];
  ASSERT_TRUE(encode_mount_record(m, a, sizeof a));
  encode_mount_record_bytes(m, b);
  EXPECT_TRUE(std::equal(a, a + sizeof a, b));
  const auto back = decode_mount_record_plan_rules(b, sizeof b);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->axis[0].min_deg, -200);
  EXPECT_EQ(back->axis[1].max_deg, 80);
  EXPECT_EQ(back->axis[1].direction, -1);
  b[100] ^= 1;  // CRC
  const auto crc = decode_mount_record_plan_rules(b, sizeof b);
  ASSERT_FALSE(crc);
  EXPECT_EQ(crc.error().code, RecordErrorCode::kCrc);
  const auto short_record = decode_mount_record_plan_rules(a, sizeof a - 1);
  ASSERT_FALSE(short_record);
  EXPECT_EQ(short_record.error().code, RecordErrorCode::kTruncated);
  std::uint8_t ff[kMountRecordBytes];
  std::fill(ff, ff + sizeof ff, 0xFF);  // an erased EEPROM
  EXPECT_FALSE(decode_mount_record_plan_rules(ff, sizeof ff));
  MountConfig bad = m;
  bad.axis[1].min_deg = 90;
  bad.axis[1].max_deg = 10;
  encode_mount_record_bytes(bad, b);
  const auto limits = decode_mount_record_plan_rules(b, sizeof b);
  ASSERT_FALSE(limits);  // the plan header's rules: the same error as decode_mount_record's
  EXPECT_EQ(limits.error().code, RecordErrorCode::kInvalidField);
  EXPECT_EQ(limits.error().field, RecordField::kAxis);
  EXPECT_EQ(limits.error().axis, 1);
}

// A mount with a pointing model: record version 2, the version-1 payload byte for byte, then
// the model as the plan's version-3 HEAD carries it; both decoders read it back bit for bit.
// Without a model the record stays version 1, 192 bytes (whatever the unused values hold).
// The primary home switch (PointingModel::flags) is on the wire with the model: a mount with the
// switch and no term is a version-2 record with the 4 fixed model bytes (present 0, flags 1);
// the same mount without it is the version-1 record, byte for byte. Both decoders keep it.
TEST(MountRecord, PrimaryHomeSwitchFlagRoundTrips) {
  MountConfig m = reference_mount_config();
  m.axis[1].min_deg = 0;
  m.axis[1].max_deg = 90;
  std::uint8_t v1[kMountRecordMaxBytes];
  ASSERT_EQ(*encode_mount_record(m, v1, sizeof v1), kMountRecordBytes);
  MountConfig sw = m;
  sw.model.flags = kModelFlagPrimaryHomeSwitch;
  std::uint8_t v2[kMountRecordMaxBytes];
  const std::size_t n = kMountRecordBytes + 4;
  ASSERT_EQ(*encode_mount_record(sw, v2, sizeof v2), n);
  EXPECT_EQ(v2[4] | v2[5] << 8, 2);
  EXPECT_EQ(std::memcmp(v1 + 8, v2 + 8, kRecordFrameBytes - 8 + kMountPayloadBytes), 0);
  const std::uint8_t* model = v2 + kRecordFrameBytes + kMountPayloadBytes;
  EXPECT_EQ(model[0] | model[1] << 8, 0);
  EXPECT_EQ(model[2] | model[3] << 8, 1);
  MountConfig back{};
  ASSERT_EQ(*decode_mount_record(v2, sizeof v2, &back), n);
  EXPECT_TRUE(back.model.empty());
  EXPECT_TRUE(back.model.primary_home_switch());
  const auto board = decode_mount_record_plan_rules(v2, n);
  ASSERT_TRUE(board);
  EXPECT_TRUE(board->model.primary_home_switch());
  // with terms too
  sw.model.set(PointingTerm::kIndex0, 1.3);
  std::uint8_t v3[kMountRecordMaxBytes];
  ASSERT_EQ(*encode_mount_record(sw, v3, sizeof v3), n + 4);
  ASSERT_EQ(*decode_mount_record(v3, sizeof v3, &back), n + 4);
  EXPECT_TRUE(back.model.primary_home_switch());
  EXPECT_EQ(back.model.get(PointingTerm::kIndex0), static_cast<double>(1.3F));
  // present 0 and flags 0 in a version-2 record: no model, refused
  std::uint8_t x[kMountRecordMaxBytes];
  std::memcpy(x, v2, n);
  x[kRecordFrameBytes + kMountPayloadBytes + 2] = 0;
  reseal(x, n);
  EXPECT_FALSE(decode_mount_record(x, n, &back));
}

TEST(MountRecord, AModelIsVersionTwoAfterTheVersionOnePayload) {
  MountConfig m = reference_mount_config();
  m.axis[1].min_deg = 0;
  m.axis[1].max_deg = 90;
  std::uint8_t v1[kMountRecordMaxBytes];
  ASSERT_EQ(*encode_mount_record(m, v1, sizeof v1), kMountRecordBytes);
  EXPECT_EQ(v1[4], 1);
  MountConfig cal = m;
  cal.model.set(PointingTerm::kIndex0, 1.3);
  cal.model.set(PointingTerm::kTilt1, -0.15);
  cal.model.set(PointingTerm::kNonPerp, 0.03);
  std::uint8_t v2[kMountRecordMaxBytes];
  const std::size_t n = kMountRecordBytes + 4 + 3 * 4;
  ASSERT_EQ(*encode_mount_record(cal, v2, sizeof v2), n);
  EXPECT_EQ(v2[4] | v2[5] << 8, 2);
  EXPECT_EQ(v2[6] | v2[7] << 8, static_cast<int>(n));
  EXPECT_EQ(std::memcmp(v1 + 8, v2 + 8, kRecordFrameBytes - 8 + kMountPayloadBytes), 0);
  std::uint8_t model[kPointingModelMaxBytes];
  encode_pointing_model(cal.model, model);
  EXPECT_EQ(std::memcmp(v2 + kRecordFrameBytes + kMountPayloadBytes, model, 16), 0);
  EXPECT_EQ(mount_record_bytes(cal), n);
  std::uint8_t raw[kMountRecordMaxBytes];
  EXPECT_EQ(encode_mount_record_bytes(cal, raw), n);
  EXPECT_EQ(std::memcmp(raw, v2, n), 0);
  MountConfig back{};
  ASSERT_EQ(*decode_mount_record(v2, sizeof v2, &back), n);  // consumes the record only
  EXPECT_EQ(back.model.present, cal.model.present);
  EXPECT_EQ(std::memcmp(back.model.value, cal.model.value, sizeof back.model.value), 0);
  const auto board = decode_mount_record_plan_rules(v2, n);
  ASSERT_TRUE(board);
  EXPECT_EQ(board->model.present, cal.model.present);
  EXPECT_FALSE(decode_mount_record_plan_rules(v2, n - 1));  // truncated
  // a term beyond the format's range, the reserved u16, a length its mask disagrees with
  std::uint8_t x[kMountRecordMaxBytes];
  std::memcpy(x, v2, n);
  const float big = 12.0F;
  std::memcpy(x + kRecordFrameBytes + kMountPayloadBytes + 8, &big, 4);
  reseal(x, n);
  auto r = decode_mount_record(x, n, &back);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field, RecordField::kModel);
  EXPECT_EQ(r.error().offset, kRecordFrameBytes + kMountPayloadBytes + 8);
  std::memcpy(x, v2, n);
  x[kRecordFrameBytes + kMountPayloadBytes + 2] = 2;  // a flag bit with no meaning
  reseal(x, n);
  EXPECT_EQ(decode_mount_record(x, n, &back).error().code, RecordErrorCode::kReservedNotZero);
  std::memcpy(x, v2, n);
  x[kRecordFrameBytes + kMountPayloadBytes] = 0x0F;  // four terms, twelve bytes of values
  reseal(x, n);
  EXPECT_EQ(decode_mount_record(x, n, &back).error().field, RecordField::kModel);
  std::memcpy(x, v1, kMountRecordBytes);
  x[4] = 2;  // version 2 of the version-1 length: no model
  reseal(x, kMountRecordBytes);
  EXPECT_EQ(decode_mount_record(x, kMountRecordBytes, &back).error().code,
            RecordErrorCode::kLengthMismatch);
  // the encoder refuses what the decoder refuses
  MountConfig bad = cal;
  bad.model.set(PointingTerm::kFlexure, std::nan(""));
  EXPECT_EQ(encode_mount_record(bad, v2, sizeof v2).error().field, RecordField::kModel);
  // an empty model: version 1, the same bytes as a mount without one
  MountConfig none = m;
  none.model.value[3] = 2.0F;
  std::uint8_t v0[kMountRecordMaxBytes];
  ASSERT_EQ(*encode_mount_record(none, v0, sizeof v0), kMountRecordBytes);
  EXPECT_EQ(std::memcmp(v0, v1, kMountRecordBytes), 0);
}

}  // namespace
}  // namespace lazo
