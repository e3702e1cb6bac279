// Binary records for the board's elements mode: one orbital element set, the station
// and the mount, each a fixed little-endian layout with a version and a CRC-32, encoded into and
// decoded from caller buffers. Byte-by-byte specification: docs/element-record.md.
//
//   frame     12 bytes: magic "LZR" + kind (u8: 'E' elements, 'S' station, 'M' mount),
//             version u16 = 1, total length u16 (frame + payload + CRC), reserved u32 = 0
//   payload   fixed per kind (kElementPayloadBytes, kStationPayloadBytes, kMountPayloadBytes)
//   CRC-32    u32 of every byte before it (crc32.hpp)
//
// The element record carries the SGP4 mean elements and drag terms exactly as ElementSet holds
// them (IEEE-754 binary64 bit patterns: the round trip is bit-exact), the catalog number as a
// u32 (6-digit and larger numbers), the epoch as int64 microseconds UTC and a short name
// (at most kRecordNameMax characters; longer names are truncated by the encoder). The mount
// record reuses the native plan's HEAD encoding of the mount (plan_format.hpp, docs/formats.md
// 2.3): its payload bytes 8..175 are byte for byte HEAD bytes 80..247 (alignment, both axes).
// A mount with a pointing model (a term, or a flag such as the azimuth home switch) is a mount
// record of version 2: the version-1 payload, then the model as plan format version 3 carries it
// (4 + 4 bytes per term); a mount without one is written as version 1, byte for byte as before.
// Decoders take both.
//
// Freestanding: no heap, no exceptions, no I/O. Errors are values naming the field, the axis and
// the byte offset.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"
#include "lazo/elements/elements.hpp"
#include "lazo/plan/plan.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo {

inline constexpr std::uint8_t kRecordMagic[3] = {'L', 'Z', 'R'};
inline constexpr std::uint8_t kRecordKindElements = 'E';
inline constexpr std::uint8_t kRecordKindStation = 'S';
inline constexpr std::uint8_t kRecordKindMount = 'M';
inline constexpr std::uint16_t kRecordVersion = 1;
inline constexpr std::uint16_t kMountRecordVersionModel = 2;  // a mount with a pointing model
inline constexpr std::size_t kRecordFrameBytes = 12;
inline constexpr std::size_t kRecordCrcBytes = 4;
inline constexpr std::size_t kRecordNameBytes = 24;  // NUL-padded field
inline constexpr std::size_t kRecordNameMax = kRecordNameBytes - 1;
inline constexpr std::size_t kElementPayloadBytes = 120;
inline constexpr std::size_t kStationPayloadBytes = 72;
inline constexpr std::size_t kMountPayloadBytes = 176;
inline constexpr std::size_t kElementRecordBytes = kRecordFrameBytes + kElementPayloadBytes +
                                                   kRecordCrcBytes;  // 136
inline constexpr std::size_t kStationRecordBytes = kRecordFrameBytes + kStationPayloadBytes +
                                                   kRecordCrcBytes;  // 88
inline constexpr std::size_t kMountRecordBytes = kRecordFrameBytes + kMountPayloadBytes +
                                                 kRecordCrcBytes;  // 192 (version 1)
inline constexpr std::size_t kMountRecordMaxBytes =
    kMountRecordBytes + kPointingModelMaxBytes;  // 248: version 2 with every term
inline constexpr std::uint32_t kMaxCatalogNumber = 999'999'999;

// The station and the emission rules of the elements mode.
struct StationRecord {
  Geodetic station;
  double dut1_s = 0.0;              // UT1 - UTC, |dut1| < 1 s
  RefractionSettings refraction{};  // kNone, kStandard or kCustom (pressure, temperature)
  double min_elevation_deg = 0.0;   // the pass threshold and minimum emission elevation
  double sun_exclusion_deg = 30.0;  // half-angle of the Sun cone; 0 disables
};

enum class RecordErrorCode : std::uint8_t {
  kBufferTooSmall,      // encoder: needs `value` bytes
  kTruncated,           // decoder: fewer bytes than the record (`value` needed)
  kBadMagic,            // not "LZR"
  kWrongKind,           // a record of another kind (`value` = the kind byte found)
  kUnsupportedVersion,  // version `value`
  kLengthMismatch,      // the length field (`value`) is not this kind's length
  kReservedNotZero,     // a reserved byte at `offset` is not 0
  kCrc,                 // CRC-32 mismatch
  kInvalidField,        // `field` (axis `axis`) out of range / not finite
};
const char* to_string(RecordErrorCode c);

enum class RecordField : std::uint8_t {
  kNone,
  kCatalogNumber,
  kEpoch,
  kMeanMotion,
  kEccentricity,
  kInclination,
  kRaan,
  kArgPerigee,
  kMeanAnomaly,
  kMeanMotionDot,
  kMeanMotionDdot,
  kBstar,
  kClassification,
  kEphemerisType,
  kName,
  kLatitude,
  kLongitude,
  kHeight,
  kDut1,
  kRefraction,
  kPressure,
  kTemperature,
  kMinElevation,
  kSunExclusion,
  kMountType,
  kAlignment,
  kAxis,   // an axis field (the plan-header field in `plan_field`)
  kModel,  // the pointing model (mount record version 2)
};
const char* to_string(RecordField f);

struct RecordError {
  RecordErrorCode code;
  RecordField field = RecordField::kNone;
  std::uint8_t axis = 0;
  std::uint8_t plan_field = 0;  // kAxis: the PlanField (plan_format.hpp) of the axis value
  std::size_t offset = 0;       // byte offset of the field / reserved byte in the record
  std::uint64_t value = 0;
};
// One line of text into out (NUL-terminated); returns its length.
std::size_t describe(const RecordError& e, char* out, std::size_t cap);

// Encoders: check the values (the decoder's rules) and write exactly k*RecordBytes bytes.
Result<std::size_t, RecordError> encode_element_record(const ElementSet& e, std::uint8_t* out,
                                                       std::size_t cap);
Result<std::size_t, RecordError> encode_station_record(const StationRecord& s, std::uint8_t* out,
                                                       std::size_t cap);
Result<std::size_t, RecordError> encode_mount_record(const MountConfig& m, std::uint8_t* out,
                                                     std::size_t cap);
// The mount record's size for m: kMountRecordBytes, plus the model's bytes when it has one.
std::size_t mount_record_bytes(const MountConfig& m);

// Decoders: frame, CRC, reserved bytes and every field checked; return the bytes consumed
// (*out is unspecified on error).
// Element records fill every ElementSet field they carry; intl_designator comes back empty.
Result<std::size_t, RecordError> decode_element_record(const std::uint8_t* data, std::size_t size,
                                                       ElementSet* out);
Result<std::size_t, RecordError> decode_station_record(const std::uint8_t* data, std::size_t size,
                                                       StationRecord* out);
Result<std::size_t, RecordError> decode_mount_record(const std::uint8_t* data, std::size_t size,
                                                     MountConfig* out);

// The mount record without the kinematic model's check (MountModel::create: trigonometry, ~13 kB
// of Thumb-2 code the STM32 C8 image has no room for). For the board's EEPROM copy of a mount it
// already accepted in a native plan (firmware plan_store.hpp): the encoder writes
// mount_record_bytes(m) (<= kMountRecordMaxBytes) into out unchecked and returns that size; the
// decoder checks the frame, CRC, reserved bytes, the type and the plan header's rules
// (validate_plan_header), as the board checks a plan's mount.
std::size_t encode_mount_record_bytes(const MountConfig& m, std::uint8_t* out);
Result<MountConfig, RecordError> decode_mount_record_plan_rules(const std::uint8_t* data,
                                                                std::size_t size);
// The same into the caller's mount (the board's EEPROM copy: no mount through a Result); *out
// is unspecified on error.
Result<void, RecordError> decode_mount_record_plan_rules(const std::uint8_t* data, std::size_t size,
                                                         MountConfig* out);

}  // namespace lazo
