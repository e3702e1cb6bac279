// Binary element, station and mount records (element_record.hpp, docs/element-record.md).
#include "lazo/wire/element_record.hpp"

#include <cmath>
#include <cstring>

#include "lazo/base/crc32.hpp"
#include "lazo/base/range.hpp"
#include "lazo/base/text.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo {

namespace {

// ---- Little-endian writer / reader over a caller buffer of known sufficient size ------------
struct Out {
  std::uint8_t* p;
  std::size_t pos = 0;
  void u8(std::uint8_t v) { p[pos++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v, sizeof u);
    u64(u);
  }
  void zeros(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) u8(0);
  }
};

struct In {
  const std::uint8_t* p;
  std::size_t pos = 0;
  std::uint8_t u8() { return p[pos++]; }
  std::uint16_t u16() {
    const auto lo = static_cast<std::uint16_t>(u8());
    return static_cast<std::uint16_t>(lo | static_cast<std::uint16_t>(u8() << 8));
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8()) << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64() {
    const std::uint64_t u = u64();
    double v = 0;
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
};

RecordError error(RecordErrorCode c, RecordField f = RecordField::kNone, std::size_t offset = 0,
                  std::uint64_t value = 0, std::uint8_t axis = 0) {
  RecordError e{c};
  e.field = f;
  e.offset = offset;
  e.value = value;
  e.axis = axis;
  return e;
}

// ---- Frame -------------------------------------------------------------------------------------
void write_frame(Out& o, std::uint8_t kind, std::size_t total,
                 std::uint16_t version = kRecordVersion) {
  for (std::uint8_t b : kRecordMagic) o.u8(b);
  o.u8(kind);
  o.u16(version);
  o.u16(static_cast<std::uint16_t>(total));
  o.u32(0);
}

void write_crc(std::uint8_t* out, std::size_t total) {
  Out o{out, total - kRecordCrcBytes};
  o.u32(crc32_bytes(out, total - kRecordCrcBytes));
}

// Checks the frame and the CRC of a record of `kind` with `total` bytes.
Result<void, RecordError> check_frame(const std::uint8_t* d, std::size_t size, std::uint8_t kind,
                                      std::size_t total, std::uint16_t want = kRecordVersion) {
  if (d == nullptr || size < kRecordFrameBytes) {
    return fail(error(RecordErrorCode::kTruncated, RecordField::kNone, 0, total));
  }
  if (d[0] != kRecordMagic[0] || d[1] != kRecordMagic[1] || d[2] != kRecordMagic[2]) {
    return fail(error(RecordErrorCode::kBadMagic));
  }
  if (d[3] != kind) {
    return fail(error(RecordErrorCode::kWrongKind, RecordField::kNone, 3, d[3]));
  }
  In in{d, 4};
  const std::uint16_t version = in.u16();
  if (version != want) {
    return fail(error(RecordErrorCode::kUnsupportedVersion, RecordField::kNone, 4, version));
  }
  const std::uint16_t length = in.u16();
  if (length != total) {
    return fail(error(RecordErrorCode::kLengthMismatch, RecordField::kNone, 6, length));
  }
  if (size < total) {
    return fail(error(RecordErrorCode::kTruncated, RecordField::kNone, 0, total));
  }
  In crc{d, total - kRecordCrcBytes};
  if (crc.u32() != crc32_bytes(d, total - kRecordCrcBytes)) {
    return fail(error(RecordErrorCode::kCrc, RecordField::kNone, total - kRecordCrcBytes));
  }
  for (std::size_t i = 8; i < kRecordFrameBytes; ++i) {
    if (d[i] != 0) {
      return fail(error(RecordErrorCode::kReservedNotZero, RecordField::kNone, i));
    }
  }
  return {};
}

Result<void, RecordError> check_reserved(const std::uint8_t* d, std::size_t from, std::size_t n) {
  for (std::size_t i = from; i < from + n; ++i) {
    if (d[i] != 0) {
      return fail(error(RecordErrorCode::kReservedNotZero, RecordField::kNone, i));
    }
  }
  return {};
}

// ---- Elements ----------------------------------------------------------------------------------
// Payload offsets (record offset = kRecordFrameBytes + these).
constexpr std::size_t kElCatalog = 0;
constexpr std::size_t kElEpoch = 4;
constexpr std::size_t kElDoubles = 12;  // nine doubles, in RecordField order kMeanMotion..kBstar
constexpr std::size_t kElSetNo = 84;
constexpr std::size_t kElRev = 88;
constexpr std::size_t kElClass = 92;
constexpr std::size_t kElEphType = 93;
constexpr std::size_t kElReserved = 94;  // 2 bytes
constexpr std::size_t kElName = 96;      // kRecordNameBytes
static_assert(kElName + kRecordNameBytes == kElementPayloadBytes);

// Largest |epoch| accepted: year 1900..2200 is far inside, 2^53 us keeps doubles exact.
constexpr std::int64_t kMaxAbsEpochUs = std::int64_t{1} << 53;

// The element checks shared by encoder and decoder; kNone when valid.
RecordField check_elements(const ElementSet& e, const char* name, std::size_t name_len) {
  if (e.norad_id == 0 || e.norad_id > kMaxCatalogNumber) return RecordField::kCatalogNumber;
  if (e.epoch.utc_us > kMaxAbsEpochUs || e.epoch.utc_us < -kMaxAbsEpochUs)
    return RecordField::kEpoch;
  if (!positive(e.mean_motion_rev_day)) return RecordField::kMeanMotion;
  if (!within(e.eccentricity, 0.0, kBelowOne)) return RecordField::kEccentricity;
  if (!within(e.inclination_deg, 0.0, 180.0)) return RecordField::kInclination;
  if (!finite(e.raan_deg)) return RecordField::kRaan;
  if (!finite(e.arg_perigee_deg)) return RecordField::kArgPerigee;
  if (!finite(e.mean_anomaly_deg)) return RecordField::kMeanAnomaly;
  if (!finite(e.mean_motion_dot_rev_day2)) return RecordField::kMeanMotionDot;
  if (!finite(e.mean_motion_ddot_rev_day3)) return RecordField::kMeanMotionDdot;
  if (!finite(e.bstar_per_earth_radii)) return RecordField::kBstar;
  if (e.classification != 'U' && e.classification != 'C' && e.classification != 'S') {
    return RecordField::kClassification;
  }
  if (e.ephemeris_type > 9) return RecordField::kEphemerisType;
  for (std::size_t i = 0; i < name_len; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7F) return RecordField::kName;
  }
  return RecordField::kNone;
}

std::size_t element_field_offset(RecordField f) {
  switch (f) {
    case RecordField::kCatalogNumber: return kRecordFrameBytes + kElCatalog;
    case RecordField::kEpoch: return kRecordFrameBytes + kElEpoch;
    case RecordField::kClassification: return kRecordFrameBytes + kElClass;
    case RecordField::kEphemerisType: return kRecordFrameBytes + kElEphType;
    case RecordField::kName: return kRecordFrameBytes + kElName;
    default:
      return kRecordFrameBytes + kElDoubles +
             8 * static_cast<std::size_t>(static_cast<int>(f) -
                                          static_cast<int>(RecordField::kMeanMotion));
  }
}

std::size_t name_length(const char* s, std::size_t cap) {
  std::size_t n = 0;
  while (n < cap && s[n] != '\0') ++n;
  return n;
}

// ---- Station -----------------------------------------------------------------------------------
constexpr std::size_t kStModel = 0;    // u8, then 7 reserved
constexpr std::size_t kStDoubles = 8;  // lat, lon, height, dut1, pressure, temperature, min el, sun
static_assert(kStDoubles + 8 * 8 == kStationPayloadBytes);

RecordField check_station(const StationRecord& s) {
  const Geodetic& g = s.station;
  if (!within(g.lat_deg, -90.0, 90.0)) return RecordField::kLatitude;
  if (!within(g.lon_deg, -360.0, 360.0)) return RecordField::kLongitude;
  if (!within(g.height_m, kMinStationHeightM, kMaxStationHeightM)) return RecordField::kHeight;
  if (!within(s.dut1_s, -kBelowOne, kBelowOne)) return RecordField::kDut1;
  if (static_cast<std::uint8_t>(s.refraction.model) >
      static_cast<std::uint8_t>(RefractionModel::kCustom)) {
    return RecordField::kRefraction;
  }
  if (!refraction_pressure_ok(s.refraction)) return RecordField::kPressure;
  if (!refraction_temperature_ok(s.refraction)) return RecordField::kTemperature;
  if (!within(s.min_elevation_deg, -5.0, 89.0)) return RecordField::kMinElevation;
  if (!within(s.sun_exclusion_deg, 0.0, 90.0)) return RecordField::kSunExclusion;
  return RecordField::kNone;
}

std::size_t station_field_offset(RecordField f) {
  if (f == RecordField::kRefraction) return kRecordFrameBytes + kStModel;
  return kRecordFrameBytes + kStDoubles +
         8 * static_cast<std::size_t>(
                 static_cast<int>(f) - static_cast<int>(RecordField::kLatitude) -
                 (static_cast<int>(f) > static_cast<int>(RecordField::kRefraction) ? 1 : 0));
}

// ---- Mount: the plan HEAD's encoding (plan_format.cpp write_head, bytes 80..247) -------------
constexpr std::size_t kMtType = 0;       // u8, then 7 reserved
constexpr std::size_t kMtAlignment = 8;  // 4 doubles
constexpr std::size_t kMtAxes = 40;      // 2 x 68
constexpr std::size_t kMtAxisBytes = 68;
static_assert(kMtAxes + 2 * kMtAxisBytes == kMountPayloadBytes);

std::size_t axis_field_offset(PlanField f) {
  switch (f) {
    case PlanField::kFullStepsPerRev: return 0;
    case PlanField::kMicrosteps: return 4;
    case PlanField::kGearRatio: return 8;
    case PlanField::kSoftLimits: return 16;
    case PlanField::kMaxRate: return 32;
    case PlanField::kMaxAccel: return 40;
    case PlanField::kBacklash: return 48;
    case PlanField::kHome: return 56;
    case PlanField::kDirection: return 64;
    default: return 0;
  }
}

PlanField plan_field_of(AxisErrorCode c) {
  switch (c) {
    case AxisErrorCode::kSteps: return PlanField::kFullStepsPerRev;
    case AxisErrorCode::kGearRatio: return PlanField::kGearRatio;
    case AxisErrorCode::kDirection: return PlanField::kDirection;
    case AxisErrorCode::kLimits:
    case AxisErrorCode::kMicrostepRange: return PlanField::kSoftLimits;
    case AxisErrorCode::kRate: return PlanField::kMaxRate;
    case AxisErrorCode::kAccel: return PlanField::kMaxAccel;
    case AxisErrorCode::kBacklash: return PlanField::kBacklash;
    case AxisErrorCode::kHome: return PlanField::kHome;
  }
  return PlanField::kNone;
}

RecordError axis_error(std::uint8_t axis, PlanField f) {
  RecordError e = error(RecordErrorCode::kInvalidField, RecordField::kAxis,
                        kRecordFrameBytes + kMtAxes + kMtAxisBytes * axis + axis_field_offset(f), 0,
                        axis);
  e.plan_field = static_cast<std::uint8_t>(f);
  return e;
}

// The native plan's header rules (validate_plan_header) for a mount of a valid type.
Result<void, RecordError> check_plan_rules(const MountConfig& m) {
  const auto v = validate_plan_mount(m);
  if (v) return {};
  if (v.error().field == PlanField::kAlignment) {
    return fail(error(RecordErrorCode::kInvalidField, RecordField::kAlignment,
                      kRecordFrameBytes + kMtAlignment));
  }
  if (v.error().field == PlanField::kModel) {
    return fail(error(RecordErrorCode::kInvalidField, RecordField::kModel,
                      kRecordFrameBytes + kMountPayloadBytes));
  }
  return fail(axis_error(v.error().axis, v.error().field));
}

// The native plan's header rules and the kinematic model's (tilt range, home inside limits).
Result<void, RecordError> check_mount(const MountConfig& m) {
  if (static_cast<std::uint8_t>(m.type) > static_cast<std::uint8_t>(MountType::kXyEastWest)) {
    return fail(error(RecordErrorCode::kInvalidField, RecordField::kMountType,
                      kRecordFrameBytes + kMtType, static_cast<std::uint8_t>(m.type)));
  }
  if (auto rules = check_plan_rules(m); !rules) return rules;
  const auto model = MountModel::create(m, 0.0);
  if (!model) {
    const MountError& me = model.error();
    if (me.code == MountErrorCode::kAxis)
      return fail(axis_error(me.axis_error.axis, plan_field_of(me.axis_error.code)));
    if (me.code == MountErrorCode::kModel) {
      return fail(error(RecordErrorCode::kInvalidField, RecordField::kModel,
                        kRecordFrameBytes + kMountPayloadBytes));
    }
    return fail(error(RecordErrorCode::kInvalidField, RecordField::kAlignment,
                      kRecordFrameBytes + kMtAlignment));
  }
  return {};
}

}  // namespace

// ---- Elements ----------------------------------------------------------------------------------

Result<std::size_t, RecordError> encode_element_record(const ElementSet& e, std::uint8_t* out,
                                                       std::size_t cap) {
  const std::size_t name_len = name_length(e.name, kRecordNameMax < kNameCapacity ? kRecordNameMax
                                                                                  : kNameCapacity);
  const RecordField bad = check_elements(e, e.name, name_len);
  if (bad != RecordField::kNone) {
    return fail(error(RecordErrorCode::kInvalidField, bad, element_field_offset(bad)));
  }
  if (out == nullptr || cap < kElementRecordBytes) {
    return fail(
        error(RecordErrorCode::kBufferTooSmall, RecordField::kNone, 0, kElementRecordBytes));
  }
  Out o{out};
  write_frame(o, kRecordKindElements, kElementRecordBytes);
  o.u32(e.norad_id);
  o.i64(e.epoch.utc_us);
  o.f64(e.mean_motion_rev_day);
  o.f64(e.eccentricity);
  o.f64(e.inclination_deg);
  o.f64(e.raan_deg);
  o.f64(e.arg_perigee_deg);
  o.f64(e.mean_anomaly_deg);
  o.f64(e.mean_motion_dot_rev_day2);
  o.f64(e.mean_motion_ddot_rev_day3);
  o.f64(e.bstar_per_earth_radii);
  o.u32(e.element_set_no);
  o.u32(e.rev_at_epoch);
  o.u8(static_cast<std::uint8_t>(e.classification));
  o.u8(e.ephemeris_type);
  o.zeros(2);
  for (std::size_t i = 0; i < kRecordNameBytes; ++i) {
    o.u8(i < name_len ? static_cast<std::uint8_t>(e.name[i]) : 0);
  }
  write_crc(out, kElementRecordBytes);
  return kElementRecordBytes;
}

Result<std::size_t, RecordError> decode_element_record(const std::uint8_t* data, std::size_t size,
                                                       ElementSet* out) {
  if (auto frame = check_frame(data, size, kRecordKindElements, kElementRecordBytes); !frame)
    return fail(frame.error());
  if (auto zero = check_reserved(data, kRecordFrameBytes + kElReserved, 2); !zero)
    return fail(zero.error());
  const std::uint8_t* name = data + kRecordFrameBytes + kElName;
  const std::size_t name_len = name_length(reinterpret_cast<const char*>(name), kRecordNameBytes);
  if (name_len == kRecordNameBytes) {
    return fail(
        error(RecordErrorCode::kInvalidField, RecordField::kName, kRecordFrameBytes + kElName));
  }
  if (auto zero = check_reserved(name, name_len, kRecordNameBytes - name_len); !zero) {
    RecordError err = zero.error();
    err.offset += kRecordFrameBytes + kElName;
    return fail(err);
  }
  ElementSet e{};
  In in{data, kRecordFrameBytes};
  e.norad_id = in.u32();
  e.epoch = Instant{in.i64()};
  e.mean_motion_rev_day = in.f64();
  e.eccentricity = in.f64();
  e.inclination_deg = in.f64();
  e.raan_deg = in.f64();
  e.arg_perigee_deg = in.f64();
  e.mean_anomaly_deg = in.f64();
  e.mean_motion_dot_rev_day2 = in.f64();
  e.mean_motion_ddot_rev_day3 = in.f64();
  e.bstar_per_earth_radii = in.f64();
  e.element_set_no = in.u32();
  e.rev_at_epoch = in.u32();
  e.classification = static_cast<char>(in.u8());
  e.ephemeris_type = in.u8();
  for (std::size_t i = 0; i < name_len; ++i) e.name[i] = static_cast<char>(name[i]);
  const RecordField bad = check_elements(e, e.name, name_len);
  if (bad != RecordField::kNone) {
    return fail(error(RecordErrorCode::kInvalidField, bad, element_field_offset(bad)));
  }
  *out = e;
  return kElementRecordBytes;
}

// ---- Station -----------------------------------------------------------------------------------

Result<std::size_t, RecordError> encode_station_record(const StationRecord& s, std::uint8_t* out,
                                                       std::size_t cap) {
  const RecordField bad = check_station(s);
  if (bad != RecordField::kNone) {
    return fail(error(RecordErrorCode::kInvalidField, bad, station_field_offset(bad)));
  }
  if (out == nullptr || cap < kStationRecordBytes) {
    return fail(
        error(RecordErrorCode::kBufferTooSmall, RecordField::kNone, 0, kStationRecordBytes));
  }
  Out o{out};
  write_frame(o, kRecordKindStation, kStationRecordBytes);
  o.u8(static_cast<std::uint8_t>(s.refraction.model));
  o.zeros(7);
  o.f64(s.station.lat_deg);
  o.f64(s.station.lon_deg);
  o.f64(s.station.height_m);
  o.f64(s.dut1_s);
  o.f64(s.refraction.pressure_hpa);
  o.f64(s.refraction.temperature_c);
  o.f64(s.min_elevation_deg);
  o.f64(s.sun_exclusion_deg);
  write_crc(out, kStationRecordBytes);
  return kStationRecordBytes;
}

Result<std::size_t, RecordError> decode_station_record(const std::uint8_t* data, std::size_t size,
                                                       StationRecord* out) {
  if (auto frame = check_frame(data, size, kRecordKindStation, kStationRecordBytes); !frame)
    return fail(frame.error());
  if (auto zero = check_reserved(data, kRecordFrameBytes + kStModel + 1, 7); !zero)
    return fail(zero.error());
  In in{data, kRecordFrameBytes};
  const std::uint8_t model = in.u8();
  if (model > static_cast<std::uint8_t>(RefractionModel::kCustom)) {
    return fail(error(RecordErrorCode::kInvalidField, RecordField::kRefraction,
                      kRecordFrameBytes + kStModel, model));
  }
  in.pos += 7;
  StationRecord s{};
  s.refraction.model = static_cast<RefractionModel>(model);
  s.station.lat_deg = in.f64();
  s.station.lon_deg = in.f64();
  s.station.height_m = in.f64();
  s.dut1_s = in.f64();
  s.refraction.pressure_hpa = in.f64();
  s.refraction.temperature_c = in.f64();
  s.min_elevation_deg = in.f64();
  s.sun_exclusion_deg = in.f64();
  const RecordField bad = check_station(s);
  if (bad != RecordField::kNone) {
    return fail(error(RecordErrorCode::kInvalidField, bad, station_field_offset(bad)));
  }
  *out = s;
  return kStationRecordBytes;
}

// ---- Mount -------------------------------------------------------------------------------------

Result<std::size_t, RecordError> encode_mount_record(const MountConfig& m, std::uint8_t* out,
                                                     std::size_t cap) {
  if (auto ok = check_mount(m); !ok) return fail(ok.error());
  const std::size_t n = mount_record_bytes(m);
  if (out == nullptr || cap < n) {
    return fail(error(RecordErrorCode::kBufferTooSmall, RecordField::kNone, 0, n));
  }
  return encode_mount_record_bytes(m, out);
}

std::size_t mount_record_bytes(const MountConfig& m) {
  return kMountRecordBytes + pointing_model_bytes(m.model);
}

std::size_t encode_mount_record_bytes(const MountConfig& m, std::uint8_t* out) {
  Out o{out};
  const std::size_t n = mount_record_bytes(m);
  write_frame(o, kRecordKindMount, n,
              pointing_model_on_wire(m.model) ? kMountRecordVersionModel : kRecordVersion);
  o.u8(static_cast<std::uint8_t>(m.type));
  o.zeros(7);
  o.f64(m.alignment.az_offset_deg);
  o.f64(m.alignment.el_index_deg);
  o.f64(m.alignment.tilt_north_deg);
  o.f64(m.alignment.tilt_east_deg);
  for (const AxisConfig& a : m.axis) {
    o.u32(a.full_steps_per_rev);
    o.u32(a.microsteps);
    o.f64(a.gear_ratio);
    o.f64(a.min_deg);
    o.f64(a.max_deg);
    o.f64(a.max_rate_deg_s);
    o.f64(a.max_accel_deg_s2);
    o.f64(a.backlash_deg);
    o.f64(a.home_deg);
    o.u8(static_cast<std::uint8_t>(a.direction));
    o.zeros(3);
  }
  encode_pointing_model(m.model, out + o.pos);
  write_crc(out, n);
  return n;
}

namespace {
// The frame, the reserved bytes, the type and the fields; the caller checks the values.
// Version 2 (a model) has the length of its frame, bounded by the smallest and largest model.
// Into *out (every field but the model is read: no default-initialised mount first).
Result<void, RecordError> decode_mount_fields(const std::uint8_t* data, std::size_t size,
                                              std::size_t* total, MountConfig* out) {
  *total = kMountRecordBytes;
  std::uint16_t version = kRecordVersion;
  if (data != nullptr && size >= kRecordFrameBytes &&
      (data[4] | data[5] << 8) == kMountRecordVersionModel) {
    version = kMountRecordVersionModel;
    const std::size_t len = static_cast<std::size_t>(data[6] | data[7] << 8);
    if (len >= kMountRecordBytes + kPointingModelFixedBytes && len <= kMountRecordMaxBytes)
      *total = len;
    else *total = 0;  // check_frame reports the length field
  }
  if (auto frame = check_frame(data, size, kRecordKindMount, *total, version); !frame)
    return fail(frame.error());
  if (auto zero = check_reserved(data, kRecordFrameBytes + kMtType + 1, 7); !zero)
    return fail(zero.error());
  for (std::size_t a = 0; a < 2; ++a) {
    auto zero = check_reserved(data, kRecordFrameBytes + kMtAxes + kMtAxisBytes * a + 65, 3);
    if (!zero) return fail(zero.error());
  }
  In in{data, kRecordFrameBytes};
  MountConfig& m = *out;
  m.model = PointingModel{};
  const std::uint8_t type = in.u8();
  if (type > static_cast<std::uint8_t>(MountType::kXyEastWest)) {
    return fail(error(RecordErrorCode::kInvalidField, RecordField::kMountType,
                      kRecordFrameBytes + kMtType, type));
  }
  m.type = static_cast<MountType>(type);
  in.pos += 7;
  m.alignment.az_offset_deg = in.f64();
  m.alignment.el_index_deg = in.f64();
  m.alignment.tilt_north_deg = in.f64();
  m.alignment.tilt_east_deg = in.f64();
  for (AxisConfig& a : m.axis) {
    a.full_steps_per_rev = in.u32();
    a.microsteps = in.u32();
    a.gear_ratio = in.f64();
    a.min_deg = in.f64();
    a.max_deg = in.f64();
    a.max_rate_deg_s = in.f64();
    a.max_accel_deg_s2 = in.f64();
    a.backlash_deg = in.f64();
    a.home_deg = in.f64();
    a.direction = static_cast<std::int8_t>(in.u8());
    in.pos += 3;
  }
  if (*total > kMountRecordBytes) {
    const std::size_t at = kRecordFrameBytes + kMountPayloadBytes;
    const auto model = decode_pointing_model(data + at, *total - kMountRecordBytes);
    if (!model) {
      const bool flags = model.error().code == PlanFormatErrorCode::kReservedNotZero;
      return fail(error(flags ? RecordErrorCode::kReservedNotZero : RecordErrorCode::kInvalidField,
                        flags ? RecordField::kNone : RecordField::kModel,
                        at + model.error().offset));
    }
    m.model = *model;
  }
  return {};
}
}  // namespace

Result<std::size_t, RecordError> decode_mount_record(const std::uint8_t* data, std::size_t size,
                                                     MountConfig* out) {
  std::size_t total = 0;
  if (auto m = decode_mount_fields(data, size, &total, out); !m) return fail(m.error());
  if (auto ok = check_mount(*out); !ok) return fail(ok.error());
  return total;
}

Result<void, RecordError> decode_mount_record_plan_rules(const std::uint8_t* data, std::size_t size,
                                                         MountConfig* out) {
  std::size_t total = 0;
  if (auto m = decode_mount_fields(data, size, &total, out); !m) return m;
  return check_plan_rules(*out);
}

Result<MountConfig, RecordError> decode_mount_record_plan_rules(const std::uint8_t* data,
                                                                std::size_t size) {
  MountConfig m{};
  if (auto r = decode_mount_record_plan_rules(data, size, &m); !r) return fail(r.error());
  return m;
}

// ---- Text --------------------------------------------------------------------------------------

const char* to_string(RecordErrorCode c) {
  switch (c) {
    case RecordErrorCode::kBufferTooSmall: return "buffer too small";
    case RecordErrorCode::kTruncated: return "truncated record";
    case RecordErrorCode::kBadMagic: return "not a lazo record (bad magic)";
    case RecordErrorCode::kWrongKind: return "record of another kind";
    case RecordErrorCode::kUnsupportedVersion: return "unsupported record version";
    case RecordErrorCode::kLengthMismatch: return "record length mismatch";
    case RecordErrorCode::kReservedNotZero: return "reserved byte not zero";
    case RecordErrorCode::kCrc: return "CRC-32 mismatch";
    case RecordErrorCode::kInvalidField: return "invalid field";
  }
  return "?";
}

const char* to_string(RecordField f) {
  switch (f) {
    case RecordField::kNone: return "none";
    case RecordField::kCatalogNumber: return "catalog number";
    case RecordField::kEpoch: return "epoch";
    case RecordField::kMeanMotion: return "mean motion";
    case RecordField::kEccentricity: return "eccentricity";
    case RecordField::kInclination: return "inclination";
    case RecordField::kRaan: return "RAAN";
    case RecordField::kArgPerigee: return "argument of perigee";
    case RecordField::kMeanAnomaly: return "mean anomaly";
    case RecordField::kMeanMotionDot: return "mean motion dot";
    case RecordField::kMeanMotionDdot: return "mean motion ddot";
    case RecordField::kBstar: return "B*";
    case RecordField::kClassification: return "classification";
    case RecordField::kEphemerisType: return "ephemeris type";
    case RecordField::kName: return "name";
    case RecordField::kLatitude: return "latitude";
    case RecordField::kLongitude: return "longitude";
    case RecordField::kHeight: return "height";
    case RecordField::kDut1: return "UT1-UTC";
    case RecordField::kRefraction: return "refraction model";
    case RecordField::kPressure: return "pressure";
    case RecordField::kTemperature: return "temperature";
    case RecordField::kMinElevation: return "minimum elevation";
    case RecordField::kSunExclusion: return "Sun exclusion cone";
    case RecordField::kMountType: return "mount type";
    case RecordField::kAlignment: return "alignment";
    case RecordField::kAxis: return "axis";
    case RecordField::kModel: return "pointing model";
  }
  return "?";
}

std::size_t describe(const RecordError& e, char* out, std::size_t cap) {
  TextWriter w{out, cap};
  w.put(to_string(e.code));
  if (e.field != RecordField::kNone) {
    w.put(": ").put(to_string(e.field));
    if (e.field == RecordField::kAxis) {
      w.put(' ').put_uint(e.axis).put(' ').put(to_string(static_cast<PlanField>(e.plan_field)));
    }
  }
  w.put(" at offset ").put_uint(e.offset);
  if (e.code == RecordErrorCode::kBufferTooSmall || e.code == RecordErrorCode::kTruncated ||
      e.code == RecordErrorCode::kUnsupportedVersion ||
      e.code == RecordErrorCode::kLengthMismatch || e.code == RecordErrorCode::kWrongKind) {
    w.put(" (").put_uint(e.value).put(')');
  }
  return w.size();
}

}  // namespace lazo
