// The lazo native board protocol (docs/protocol.md): COBS-framed messages with a CRC-32,
// 8-bit sequence numbers, one outstanding request at a time, ACK (the response) / NAK and
// retransmission after a timeout. Both ends are pure state machines: bytes and time in, bytes
// and events out, caller-visible fixed buffers. The host (host/io/board_link.cpp), the
// firmware app (firmware/app), the virtual board and the tests share this code.
//
// Frame on the wire:  COBS( type u8 | seq u8 | payload (0..kLinkMaxPayload) | CRC-32 u32 LE ) 00
// The CRC covers type, seq and payload. A response has type = request type | 0x80, the same
// seq, and payload[0] = a LinkStatus. A NAK (type 0x7F, seq of the last good request, payload
// empty) asks for an immediate retransmission of a damaged frame.
//
// Freestanding: no heap, no exceptions, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/result.hpp"

namespace lazo {

inline constexpr std::uint16_t kLinkProtocolVersion = 1;
inline constexpr std::size_t kLinkMaxPayload = 240;
inline constexpr std::size_t kLinkMaxRaw = 2 + kLinkMaxPayload + 4;  // type, seq, CRC
inline constexpr std::size_t kLinkMaxEncoded = kLinkMaxRaw + kLinkMaxRaw / 254 + 2;  // + 00
inline constexpr std::size_t kLinkPlanChunk = 224;  // PLAN_DATA bytes per frame (+ u32 offset)

// ---- COBS (consistent overhead byte stuffing) -------------------------------------------------
// Encodes n bytes into out (no trailing 00); returns the length (<= n + n / 254 + 1) or 0 if
// cap is too small.
std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap);
// Decodes one frame (without its 00 delimiter) into out; returns the length, or SIZE_MAX if
// the data is not valid COBS (a 00 inside, a code running past the end) or cap is too small.
std::size_t cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap);

// ---- Messages ---------------------------------------------------------------------------------
enum class LinkType : std::uint8_t {
  kHello = 0x01,
  kTimeGet = 0x02,
  kTimeSet = 0x03,
  kStatus = 0x04,
  kConfig = 0x05,
  kPlanBegin = 0x10,
  kPlanData = 0x11,
  kPlanCommit = 0x12,
  kStart = 0x20,
  kAbort = 0x21,
  kPark = 0x22,
  kPoint = 0x23,         // move the axes to given axis angles (LinkPoint)
  kRecord = 0x30,        // one element / station / mount record (element_record.hpp)
  kPlanElements = 0x31,  // plan the next pass on the board from the records, store it
  kNak = 0x7F,
};
inline constexpr std::uint8_t kLinkResponseBit = 0x80;
const char* to_string(LinkType t);

enum class LinkStatus : std::uint8_t {
  kOk = 0,
  kBadRequest = 1,  // payload length or a field out of range
  kUnknownType = 2,
  kBusy = 3,            // the board moves (body: u8 its state; PLAN_DATA: after the offset)
  kTooLarge = 4,        // the plan does not fit a storage slot
  kBadOffset = 5,       // PLAN_DATA not at the next expected offset
  kNoTransfer = 6,      // PLAN_DATA / COMMIT without a PLAN_BEGIN
  kCrcMismatch = 7,     // COMMIT: the received bytes do not match the announced CRC
  kBadPlan = 8,         // COMMIT: the plan does not decode (or the app cannot run it)
  kStorageFailed = 9,   // an EEPROM write failed
  kNoPlan = 10,         // START / status: no stored plan
  kClockNotSet = 11,    // the RTC has no valid time: set it first
  kPlanInPast = 12,     // START: the pass is over
  kIncomplete = 13,     // COMMIT before every byte arrived
  kBadRecord = 14,      // RECORD: the record does not decode (body: RecordErrorCode, RecordField)
  kNoRecords = 15,      // PLAN_ELEMENTS before the element, station and mount records arrived
  kNoPass = 16,         // PLAN_ELEMENTS: no complete pass within the board's search window
  kPlanFailed = 17,     // PLAN_ELEMENTS: the on-board planner refused (body: OnboardErrorCode)
  kOutsideLimits = 18,  // POINT: a target (or the present position) outside the soft limits
                        // (body: LinkPointRefusal)
};
const char* to_string(LinkStatus s);
// What a board in STATUS state `state` is doing, for a status-3 (busy) answer: "the board is
// parking", ... (docs/protocol.md 2.4). Unknown values: "the board is busy".
const char* link_busy_text(std::uint8_t state);
// The state a status-3 answer names (its body: u8 state; PLAN_DATA: u32 offset, u8 state), or
// -1 when the body carries none (a board of an older firmware, or busy with a plan transfer).
int link_busy_state(LinkType request, const std::uint8_t* body, std::size_t n);

enum class PlanKind : std::uint8_t {
  kNone = 0,
  kNative = 1,    // lazo native plan v1 (docs/formats.md section 2)
  kLabosat = 2,   // labosat-v1 header + words (docs/protocol.md, "labosat plan over the link")
  kElements = 3,  // a native plan the board made itself from element records (PLAN_ELEMENTS)
};

// Capability bits of HELLO.
inline constexpr std::uint32_t kCapNativePlan = 1u << 0;
inline constexpr std::uint32_t kCapLabosatPlan = 1u << 1;
inline constexpr std::uint32_t kCapTimeSync = 1u << 2;
inline constexpr std::uint32_t kCapResume = 1u << 3;
inline constexpr std::uint32_t kCapLegacyProtocol = 1u << 4;  // also answers labosat-v1
inline constexpr std::uint32_t kCapElements = 1u << 5;        // RECORD + PLAN_ELEMENTS
inline constexpr std::uint32_t kCapPoint = 1u << 6;           // POINT, and the STATUS mount block

// PLAN_ELEMENTS response body (after the status byte) on success: the PLAN_COMMIT body
// (plan id u32, slot seq u32), then AOS, TCA, LOS (i64 us UTC) and the maximum elevation
// (i32 millidegrees).
inline constexpr std::size_t kLinkPlanElementsBytes = 8 + 3 * 8 + 4;

// Little-endian field access.
constexpr void link_put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void link_put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr void link_put_i64(std::uint8_t* p, std::int64_t v) {
  const auto u = static_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(u >> (8 * i));
}
constexpr std::uint16_t link_get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t link_get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
constexpr std::int64_t link_get_i64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}

// HELLO response (after the status byte).
struct LinkHello {
  std::uint16_t protocol_version = kLinkProtocolVersion;
  std::uint32_t board_id = 0;
  std::uint32_t storage_bytes = 0;     // the largest plan a slot holds
  std::uint32_t firmware_version = 0;  // major << 16 | minor << 8 | patch
  std::uint32_t capabilities = 0;
  std::uint16_t max_payload = kLinkMaxPayload;
};
inline constexpr std::size_t kLinkHelloBytes = 18;
void link_encode_hello(const LinkHello& h, std::uint8_t* out);  // kLinkHelloBytes
LinkHello link_decode_hello(const std::uint8_t* in);

// STATUS response (after the status byte).
struct LinkBoardStatus {
  std::uint32_t firmware_version = 0;
  std::uint32_t board_id = 0;
  std::int64_t clock_utc_us = 0;
  std::uint8_t clock_valid = 0;
  std::uint8_t state = 0;              // firmware TrackerState
  std::uint8_t last_error = 0;         // firmware TrackerError
  std::uint8_t plan_kind = 0;          // PlanKind of the stored plan
  std::uint32_t plan_id = 0;           // CRC-32 of the stored plan bytes
  std::uint32_t plan_seq = 0;          // storage sequence number
  std::int64_t pass_start_utc_us = 0;  // the plan's first keyframe / reference time
  std::int64_t pass_end_utc_us = 0;
  std::int64_t alarm_utc_us = 0;  // 0: no alarm armed
  std::uint32_t lead_s = 0;
  std::uint32_t motor_on_ms = 0;  // drivers-on time the stored plan needs (estimate)
  std::int32_t position_usteps[2] = {0, 0};
  std::uint32_t storage_bytes = 0;
};
inline constexpr std::size_t kLinkStatusBytes = 72;
void link_encode_status(const LinkBoardStatus& s, std::uint8_t* out);  // kLinkStatusBytes
LinkBoardStatus link_decode_status(const std::uint8_t* in);

// STATUS, bytes 72..103: the GPS block (docs/protocol.md 2.5), sent by boards with GPS support
// (firmware >= 0.1.0 of the gps branch); a 72-byte STATUS body is a board without it. Old
// hosts read the first 72 bytes and ignore the rest.
struct LinkGpsStatus {
  std::uint8_t state = 0;    // firmware GpsState: 0 none, 1 no data, 2 no fix, 3 fix, 4 disciplined
  std::uint8_t quality = 0;  // GGA fix quality of the last GGA
  std::uint8_t satellites = 0;
  std::uint8_t flags = 0;                  // kGpsFlag*
  std::uint32_t pps_age_ms = 0xFFFFFFFFu;  // since the last PPS edge; 0xFFFFFFFF: none seen
  std::int32_t rtc_ppm_milli =
      INT32_MIN;                   // RTC rate error vs GPS, 1e-3 ppm (+: fast); INT32_MIN: unknown
  std::int32_t last_error_us = 0;  // RTC - GPS at the last edge, before its correction (saturated)
  std::uint32_t pps_edges = 0;     // since boot
  std::int32_t lat_e7_deg = 0;     // the last fix (kGpsFlagPosition)
  std::int32_t lon_e7_deg = 0;
  std::int32_t height_mm = 0;  // ellipsoidal
};
inline constexpr std::uint8_t kGpsFlagPosition = 1;    // lat/lon/height hold a current fix
inline constexpr std::uint8_t kGpsFlagRtcFromGps = 2;  // the RTC was set from the GPS since boot
inline constexpr std::uint8_t kGpsFlagStationFromGps = 4;  // the elements-mode station is the fix
inline constexpr std::size_t kLinkStatusGpsOffset = 72;
inline constexpr std::size_t kLinkStatusGpsBytes = 32;
void link_encode_status_gps(const LinkGpsStatus& g, std::uint8_t* out);  // kLinkStatusGpsBytes
LinkGpsStatus link_decode_status_gps(const std::uint8_t* in);

// STATUS, bytes 104..119: the axes in degrees (docs/protocol.md 2.5), from boards that send
// it; a shorter STATUS body is a board without it. Degrees are the stored mount's (its scale
// and direction): the host cannot convert microsteps without the plan.
struct LinkMotionStatus {
  std::int32_t position_udeg[2] = {0, 0};  // position_usteps as axis angles, 1e-6 deg
  // While tracking a native plan: the plan's commanded axis angles now; kLinkNoAngle otherwise.
  std::int32_t target_udeg[2] = {INT32_MIN, INT32_MIN};
};
inline constexpr std::int32_t kLinkNoAngle = INT32_MIN;
inline constexpr std::size_t kLinkStatusMotionOffset = kLinkStatusGpsOffset + kLinkStatusGpsBytes;
inline constexpr std::size_t kLinkStatusMotionBytes = 16;
void link_encode_status_motion(const LinkMotionStatus& m,
                               std::uint8_t* out);  // kLinkStatusMotionBytes
LinkMotionStatus link_decode_status_motion(const std::uint8_t* in);

// STATUS, bytes 120..143: the board's mount as POINT needs it (docs/protocol.md 2.5), from
// boards with kCapPoint: each axis's soft limits and its microstep, the units POINT and the
// motion block use (the stored plan's mount, else the board's).
struct LinkMountStatus {
  std::int32_t min_udeg[2] = {0, 0};  // soft limits, 1e-6 deg
  std::int32_t max_udeg[2] = {0, 0};
  std::uint32_t microstep_ndeg[2] = {0, 0};  // one microstep, 1e-9 deg (0.05625 deg: 56250000)
};
inline constexpr std::size_t kLinkStatusMountOffset = kLinkStatusMotionOffset +
                                                      kLinkStatusMotionBytes;
inline constexpr std::size_t kLinkStatusMountBytes = 24;
void link_encode_status_mount(const LinkMountStatus& m,
                              std::uint8_t* out);  // kLinkStatusMountBytes
LinkMountStatus link_decode_status_mount(const std::uint8_t* in);

// POINT request: the axis angles to move to, the mount's own (no sky conversion, no turn of the
// azimuth taken: the angle itself, inside the soft limits), 1e-6 deg; kLinkNoAngle leaves that
// axis where it is. The board moves there as for an Easycomm set point, to the nearest
// microstep; the ok answer's body is where it goes (LinkPointTarget).
struct LinkPoint {
  std::int32_t axis_udeg[2] = {kLinkNoAngle, kLinkNoAngle};
};
inline constexpr std::size_t kLinkPointBytes = 8;
void link_encode_point(const LinkPoint& p, std::uint8_t* out);  // kLinkPointBytes
LinkPoint link_decode_point(const std::uint8_t* in);
// POINT ok body: the target of each axis in microsteps and as an angle (1e-6 deg).
struct LinkPointTarget {
  std::int32_t usteps[2] = {0, 0};
  std::int32_t udeg[2] = {0, 0};
};
inline constexpr std::size_t kLinkPointTargetBytes = 16;
void link_encode_point_target(const LinkPointTarget& t, std::uint8_t* out);
LinkPointTarget link_decode_point_target(const std::uint8_t* in);
// POINT status 18 body: which axis, whether its target (0) or its present position (1: after a
// homing timeout the elevation is lost; PARK brings it back) is outside, and that axis's soft
// limits, 1e-6 deg.
struct LinkPointRefusal {
  std::uint8_t axis = 0;
  std::uint8_t position = 0;
  std::int32_t min_udeg = 0;
  std::int32_t max_udeg = 0;
};
inline constexpr std::size_t kLinkPointRefusalBytes = 10;
void link_encode_point_refusal(const LinkPointRefusal& r, std::uint8_t* out);
LinkPointRefusal link_decode_point_refusal(const std::uint8_t* in);

// ---- Frame assembly (both ends) --------------------------------------------------------------
// Builds the wire bytes of one frame (COBS + 00) into out (>= kLinkMaxEncoded); returns the
// length, 0 if n > kLinkMaxPayload.
std::size_t link_build_frame(std::uint8_t type, std::uint8_t seq, const std::uint8_t* payload,
                             std::size_t n, std::uint8_t* out);

struct LinkFrame {
  std::uint8_t type = 0;
  std::uint8_t seq = 0;
  std::uint8_t payload[kLinkMaxPayload] = {};
  std::size_t size = 0;
};

// Collects bytes up to each 00 and checks COBS and CRC.
class LinkReceiver {
 public:
  enum class Result : std::uint8_t { kNone, kFrame, kBadFrame };
  // One byte in; kFrame: frame() holds a valid frame; kBadFrame: a damaged frame ended here.
  Result push(std::uint8_t b);
  [[nodiscard]] const LinkFrame& frame() const { return frame_; }
  void reset() {
    n_ = 0;
    overflow_ = false;
  }
  [[nodiscard]] std::uint32_t bad_frames() const { return bad_; }

 private:
  std::uint8_t buf_[kLinkMaxEncoded] = {};
  std::size_t n_ = 0;
  bool overflow_ = false;
  std::uint32_t bad_ = 0;
  LinkFrame frame_{};
};

// ---- Host end: one request at a time, retransmission -----------------------------------------
struct LinkClientConfig {
  std::int64_t timeout_us = 400000;  // without a response: send again
  std::uint32_t max_tries = 8;       // transmissions of one request before giving up
};

// Why LinkClient::send started no request.
enum class LinkSendError : std::uint8_t {
  kBusy,     // the previous request is not finished
  kTooLong,  // the payload is longer than kLinkMaxPayload
};
const char* to_string(LinkSendError e);

class LinkClient {
 public:
  enum class Event : std::uint8_t { kNone, kResponse, kFailed };
  explicit LinkClient(LinkClientConfig cfg = {}) : cfg_(cfg) {}

  // Starts a request (the previous one must be finished), or why not.
  Result<void, LinkSendError> send(LinkType type, const std::uint8_t* payload, std::size_t n,
                                   std::int64_t now_us);
  // Bytes waiting to go out (after send, a NAK, a timeout); call consume() once written.
  [[nodiscard]] const std::uint8_t* tx_data() const { return tx_; }
  [[nodiscard]] std::size_t tx_size() const { return tx_n_; }
  void consume_tx() { tx_n_ = 0; }
  // Feeds received bytes one at a time; kResponse: response() is the answer to the request.
  Event on_byte(std::uint8_t b, std::int64_t now_us);
  // Checks the timeout; retransmits (tx_size() > 0 afterwards) or gives up (kFailed).
  Event poll(std::int64_t now_us);
  // The deadline of the outstanding request (for a blocking caller's wait).
  [[nodiscard]] std::int64_t deadline_us() const { return sent_at_ + cfg_.timeout_us; }
  [[nodiscard]] bool busy() const { return busy_; }
  [[nodiscard]] const LinkFrame& response() const { return rx_.frame(); }
  // Time from the last transmission of the request to its response (valid after kResponse).
  [[nodiscard]] std::int64_t last_rtt_us() const { return rtt_us_; }
  [[nodiscard]] std::uint32_t retransmissions() const { return retrans_; }
  [[nodiscard]] std::uint32_t naks_received() const { return naks_; }
  [[nodiscard]] std::uint32_t bad_frames() const { return rx_.bad_frames(); }
  // Forget the outstanding request (the connection was replaced).
  void reset_session();

 private:
  void transmit(std::int64_t now_us);
  LinkClientConfig cfg_;
  LinkReceiver rx_;
  std::uint8_t frame_[kLinkMaxEncoded] = {};  // the request, for retransmission
  std::size_t frame_n_ = 0;
  std::uint8_t tx_[1 + kLinkMaxEncoded] = {};  // a leading 00, then the frame
  std::size_t tx_n_ = 0;
  std::uint8_t seq_ = 0;
  std::uint8_t type_ = 0;
  bool busy_ = false;
  std::uint32_t tries_ = 0;
  std::int64_t sent_at_ = 0;
  std::int64_t rtt_us_ = 0;
  std::uint32_t retrans_ = 0;
  std::uint32_t naks_ = 0;
};

// ---- Board end ----------------------------------------------------------------------------------
class LinkServer {
 public:
  enum class Event : std::uint8_t { kNone, kRequest };
  // One byte in. kRequest: request() is a new request; answer it with reply() (later is fine:
  // the host waits up to its timeout). A repeated request (same seq as the last answered one,
  // not a HELLO) is answered from the cache without an event; a damaged frame gets a NAK.
  Event on_byte(std::uint8_t b);
  [[nodiscard]] const LinkFrame& request() const { return req_; }
  // Answers the current request: status byte + body.
  void reply(LinkStatus status, const std::uint8_t* body, std::size_t n);
  [[nodiscard]] bool pending() const { return pending_; }  // a request awaits reply()
  [[nodiscard]] const std::uint8_t* tx_data() const { return tx_ + tx_off_; }
  [[nodiscard]] std::size_t tx_size() const { return tx_n_ - tx_off_; }
  void consume_tx(std::size_t n) {
    tx_off_ += n;
    if (tx_off_ >= tx_n_) tx_off_ = tx_n_ = 0;
  }
  [[nodiscard]] std::uint32_t bad_frames() const { return rx_.bad_frames(); }
  [[nodiscard]] std::uint32_t duplicates() const { return dups_; }

 private:
  void queue(const std::uint8_t* p, std::size_t n);
  LinkReceiver rx_;
  LinkFrame req_{};
  std::uint8_t cache_[kLinkMaxEncoded] = {};  // the last response, for a repeated request
  std::size_t cache_n_ = 0;
  std::uint8_t cache_seq_ = 0;
  bool have_cache_ = false;
  bool pending_ = false;
  std::uint8_t req_type_ = 0;
  std::uint8_t req_seq_ = 0;
  std::uint8_t tx_[2 * kLinkMaxEncoded] = {};
  std::size_t tx_n_ = 0;
  std::size_t tx_off_ = 0;
  std::uint32_t dups_ = 0;
};

}  // namespace lazo
