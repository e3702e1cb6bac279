// lazo native board protocol: COBS, frames, host and board state machines. See link.hpp.
#include "lazo/link/link.hpp"

#include "lazo/base/crc32.hpp"

namespace lazo {

namespace {
constexpr std::size_t kBad = static_cast<std::size_t>(-1);
}

std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) {
  if (cap < n + n / 254 + 1) return 0;
  std::size_t code_at = 0;
  std::size_t o = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
      continue;
    }
    out[o++] = in[i];
    if (++code == 0xFF) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    }
  }
  out[code_at] = code;
  return o;
}

std::size_t cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) {
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < n) {
    const std::uint8_t code = in[i++];
    if (code == 0) return kBad;
    for (std::uint8_t k = 1; k < code; ++k) {
      if (i >= n || in[i] == 0 || o >= cap) return kBad;
      out[o++] = in[i++];
    }
    if (code != 0xFF && i < n) {
      if (o >= cap) return kBad;
      out[o++] = 0;
    }
  }
  return o;
}

const char* to_string(LinkType t) {
  switch (t) {
    case LinkType::kHello: return "HELLO";
    case LinkType::kTimeGet: return "TIME_GET";
    case LinkType::kTimeSet: return "TIME_SET";
    case LinkType::kStatus: return "STATUS";
    case LinkType::kConfig: return "CONFIG";
    case LinkType::kPlanBegin: return "PLAN_BEGIN";
    case LinkType::kPlanData: return "PLAN_DATA";
    case LinkType::kPlanCommit: return "PLAN_COMMIT";
    case LinkType::kStart: return "START";
    case LinkType::kAbort: return "ABORT";
    case LinkType::kPark: return "PARK";
    case LinkType::kPoint: return "POINT";
    case LinkType::kRecord: return "RECORD";
    case LinkType::kPlanElements: return "PLAN_ELEMENTS";
    case LinkType::kNak: return "NAK";
  }
  return "unknown";
}

const char* to_string(LinkStatus s) {
  switch (s) {
    case LinkStatus::kOk: return "ok";
    case LinkStatus::kBadRequest: return "bad request";
    case LinkStatus::kUnknownType: return "unknown request type";
    case LinkStatus::kBusy: return "busy";
    case LinkStatus::kTooLarge: return "plan larger than a storage slot";
    case LinkStatus::kBadOffset: return "data not at the expected offset";
    case LinkStatus::kNoTransfer: return "no plan transfer in progress";
    case LinkStatus::kCrcMismatch: return "received plan does not match its CRC";
    case LinkStatus::kBadPlan: return "plan does not decode or cannot be run by this board";
    case LinkStatus::kStorageFailed: return "EEPROM write failed";
    case LinkStatus::kNoPlan: return "no stored plan";
    case LinkStatus::kClockNotSet: return "board clock not set";
    case LinkStatus::kPlanInPast: return "the pass is over";
    case LinkStatus::kIncomplete: return "commit before the whole plan arrived";
    case LinkStatus::kBadRecord: return "record does not decode";
    case LinkStatus::kNoRecords: return "element, station and mount records not all received";
    case LinkStatus::kNoPass: return "no pass within the board's search window";
    case LinkStatus::kPlanFailed: return "the on-board planner cannot plan this pass";
    case LinkStatus::kOutsideLimits: return "outside the mount's soft limits";
  }
  return "unknown status";
}

const char* link_busy_text(std::uint8_t state) {
  switch (state) {
    case 2: return "the board is homing for its pass (ABORT stops it)";
    case 3: return "the board is tracking its pass (ABORT stops it)";
    case 5: return "the board is parking (ABORT stops it)";
    case 8: return "the board is slewing to a set point (ABORT stops it)";
    default: return "the board is busy";
  }
}

int link_busy_state(LinkType request, const std::uint8_t* body, std::size_t n) {
  const std::size_t want = request == LinkType::kPlanData ? 5 : 1;
  return n == want ? body[n - 1] : -1;
}

void link_encode_hello(const LinkHello& h, std::uint8_t* out) {
  link_put_u16(out, h.protocol_version);
  link_put_u32(out + 2, h.board_id);
  link_put_u32(out + 6, h.storage_bytes);
  link_put_u32(out + 10, h.firmware_version);
  link_put_u32(out + 14, h.capabilities);
  // max_payload is fixed by the protocol version; not sent separately in v1.
}

LinkHello link_decode_hello(const std::uint8_t* in) {
  LinkHello h;
  h.protocol_version = link_get_u16(in);
  h.board_id = link_get_u32(in + 2);
  h.storage_bytes = link_get_u32(in + 6);
  h.firmware_version = link_get_u32(in + 10);
  h.capabilities = link_get_u32(in + 14);
  return h;
}

void link_encode_status(const LinkBoardStatus& s, std::uint8_t* out) {
  link_put_u32(out + 0, s.firmware_version);
  link_put_u32(out + 4, s.board_id);
  link_put_i64(out + 8, s.clock_utc_us);
  out[16] = s.clock_valid;
  out[17] = s.state;
  out[18] = s.last_error;
  out[19] = s.plan_kind;
  link_put_u32(out + 20, s.plan_id);
  link_put_u32(out + 24, s.plan_seq);
  link_put_i64(out + 28, s.pass_start_utc_us);
  link_put_i64(out + 36, s.pass_end_utc_us);
  link_put_i64(out + 44, s.alarm_utc_us);
  link_put_u32(out + 52, s.lead_s);
  link_put_u32(out + 56, s.motor_on_ms);
  link_put_u32(out + 60, static_cast<std::uint32_t>(s.position_usteps[0]));
  link_put_u32(out + 64, static_cast<std::uint32_t>(s.position_usteps[1]));
  link_put_u32(out + 68, s.storage_bytes);
}

LinkBoardStatus link_decode_status(const std::uint8_t* in) {
  LinkBoardStatus s;
  s.firmware_version = link_get_u32(in + 0);
  s.board_id = link_get_u32(in + 4);
  s.clock_utc_us = link_get_i64(in + 8);
  s.clock_valid = in[16];
  s.state = in[17];
  s.last_error = in[18];
  s.plan_kind = in[19];
  s.plan_id = link_get_u32(in + 20);
  s.plan_seq = link_get_u32(in + 24);
  s.pass_start_utc_us = link_get_i64(in + 28);
  s.pass_end_utc_us = link_get_i64(in + 36);
  s.alarm_utc_us = link_get_i64(in + 44);
  s.lead_s = link_get_u32(in + 52);
  s.motor_on_ms = link_get_u32(in + 56);
  s.position_usteps[0] = static_cast<std::int32_t>(link_get_u32(in + 60));
  s.position_usteps[1] = static_cast<std::int32_t>(link_get_u32(in + 64));
  s.storage_bytes = link_get_u32(in + 68);
  return s;
}

void link_encode_status_gps(const LinkGpsStatus& g, std::uint8_t* out) {
  out[0] = g.state;
  out[1] = g.quality;
  out[2] = g.satellites;
  out[3] = g.flags;
  link_put_u32(out + 4, g.pps_age_ms);
  link_put_u32(out + 8, static_cast<std::uint32_t>(g.rtc_ppm_milli));
  link_put_u32(out + 12, static_cast<std::uint32_t>(g.last_error_us));
  link_put_u32(out + 16, g.pps_edges);
  link_put_u32(out + 20, static_cast<std::uint32_t>(g.lat_e7_deg));
  link_put_u32(out + 24, static_cast<std::uint32_t>(g.lon_e7_deg));
  link_put_u32(out + 28, static_cast<std::uint32_t>(g.height_mm));
}

LinkGpsStatus link_decode_status_gps(const std::uint8_t* in) {
  LinkGpsStatus g;
  g.state = in[0];
  g.quality = in[1];
  g.satellites = in[2];
  g.flags = in[3];
  g.pps_age_ms = link_get_u32(in + 4);
  g.rtc_ppm_milli = static_cast<std::int32_t>(link_get_u32(in + 8));
  g.last_error_us = static_cast<std::int32_t>(link_get_u32(in + 12));
  g.pps_edges = link_get_u32(in + 16);
  g.lat_e7_deg = static_cast<std::int32_t>(link_get_u32(in + 20));
  g.lon_e7_deg = static_cast<std::int32_t>(link_get_u32(in + 24));
  g.height_mm = static_cast<std::int32_t>(link_get_u32(in + 28));
  return g;
}

void link_encode_status_motion(const LinkMotionStatus& m, std::uint8_t* out) {
  for (int i = 0; i < 2; ++i) {
    link_put_u32(out + 4 * i, static_cast<std::uint32_t>(m.position_udeg[i]));
    link_put_u32(out + 8 + 4 * i, static_cast<std::uint32_t>(m.target_udeg[i]));
  }
}

LinkMotionStatus link_decode_status_motion(const std::uint8_t* in) {
  LinkMotionStatus m;
  for (int i = 0; i < 2; ++i) {
    m.position_udeg[i] = static_cast<std::int32_t>(link_get_u32(in + 4 * i));
    m.target_udeg[i] = static_cast<std::int32_t>(link_get_u32(in + 8 + 4 * i));
  }
  return m;
}

void link_encode_status_mount(const LinkMountStatus& m, std::uint8_t* out) {
  for (int i = 0; i < 2; ++i) {
    link_put_u32(out + 8 * i, static_cast<std::uint32_t>(m.min_udeg[i]));
    link_put_u32(out + 8 * i + 4, static_cast<std::uint32_t>(m.max_udeg[i]));
    link_put_u32(out + 16 + 4 * i, m.microstep_ndeg[i]);
  }
}

LinkMountStatus link_decode_status_mount(const std::uint8_t* in) {
  LinkMountStatus m;
  for (int i = 0; i < 2; ++i) {
    m.min_udeg[i] = static_cast<std::int32_t>(link_get_u32(in + 8 * i));
    m.max_udeg[i] = static_cast<std::int32_t>(link_get_u32(in + 8 * i + 4));
    m.microstep_ndeg[i] = link_get_u32(in + 16 + 4 * i);
  }
  return m;
}

void link_encode_point(const LinkPoint& p, std::uint8_t* out) {
  for (int i = 0; i < 2; ++i) link_put_u32(out + 4 * i, static_cast<std::uint32_t>(p.axis_udeg[i]));
}

LinkPoint link_decode_point(const std::uint8_t* in) {
  LinkPoint p;
  for (int i = 0; i < 2; ++i) p.axis_udeg[i] = static_cast<std::int32_t>(link_get_u32(in + 4 * i));
  return p;
}

void link_encode_point_target(const LinkPointTarget& t, std::uint8_t* out) {
  for (int i = 0; i < 2; ++i) {
    link_put_u32(out + 4 * i, static_cast<std::uint32_t>(t.usteps[i]));
    link_put_u32(out + 8 + 4 * i, static_cast<std::uint32_t>(t.udeg[i]));
  }
}

LinkPointTarget link_decode_point_target(const std::uint8_t* in) {
  LinkPointTarget t;
  for (int i = 0; i < 2; ++i) {
    t.usteps[i] = static_cast<std::int32_t>(link_get_u32(in + 4 * i));
    t.udeg[i] = static_cast<std::int32_t>(link_get_u32(in + 8 + 4 * i));
  }
  return t;
}

void link_encode_point_refusal(const LinkPointRefusal& r, std::uint8_t* out) {
  out[0] = r.axis;
  out[1] = r.position;
  link_put_u32(out + 2, static_cast<std::uint32_t>(r.min_udeg));
  link_put_u32(out + 6, static_cast<std::uint32_t>(r.max_udeg));
}

LinkPointRefusal link_decode_point_refusal(const std::uint8_t* in) {
  LinkPointRefusal r;
  r.axis = in[0];
  r.position = in[1];
  r.min_udeg = static_cast<std::int32_t>(link_get_u32(in + 2));
  r.max_udeg = static_cast<std::int32_t>(link_get_u32(in + 6));
  return r;
}

std::size_t link_build_frame(std::uint8_t type, std::uint8_t seq, const std::uint8_t* payload,
                             std::size_t n, std::uint8_t* out) {
  if (n > kLinkMaxPayload) return 0;
  std::uint8_t raw[kLinkMaxRaw];
  raw[0] = type;
  raw[1] = seq;
  for (std::size_t i = 0; i < n; ++i) raw[2 + i] = payload[i];
  link_put_u32(raw + 2 + n, crc32(raw, 2 + n));
  const std::size_t m = cobs_encode(raw, n + 6, out, kLinkMaxEncoded - 1);
  if (m == 0) return 0;
  out[m] = 0;
  return m + 1;
}

LinkReceiver::Result LinkReceiver::push(std::uint8_t b) {
  if (b != 0) {
    if (n_ < kLinkMaxEncoded) {
      buf_[n_++] = b;
    } else {
      overflow_ = true;
    }
    return Result::kNone;
  }
  const std::size_t n = n_;
  const bool overflow = overflow_;
  n_ = 0;
  overflow_ = false;
  if (n == 0) return Result::kNone;  // delimiters between frames (line idle filler)
  std::uint8_t raw[kLinkMaxRaw + 2];
  const std::size_t m = overflow ? kBad : cobs_decode(buf_, n, raw, sizeof raw);
  if (m == kBad || m < 6 || m > kLinkMaxRaw || crc32(raw, m - 4) != link_get_u32(raw + m - 4)) {
    ++bad_;
    return Result::kBadFrame;
  }
  frame_.type = raw[0];
  frame_.seq = raw[1];
  frame_.size = m - 6;
  for (std::size_t i = 0; i < frame_.size; ++i) frame_.payload[i] = raw[2 + i];
  return Result::kFrame;
}

// ---- client -----------------------------------------------------------------------------------

const char* to_string(LinkSendError e) {
  switch (e) {
    case LinkSendError::kBusy: return "a request is in progress";
    case LinkSendError::kTooLong: return "payload longer than a frame holds";
  }
  return "unknown send error";
}

Result<void, LinkSendError> LinkClient::send(LinkType type, const std::uint8_t* payload,
                                             std::size_t n, std::int64_t now_us) {
  if (busy_) return fail(LinkSendError::kBusy);
  if (n > kLinkMaxPayload) return fail(LinkSendError::kTooLong);
  seq_ = static_cast<std::uint8_t>(seq_ + 1);
  type_ = static_cast<std::uint8_t>(type);
  frame_n_ = link_build_frame(type_, seq_, payload, n, frame_);
  busy_ = true;
  tries_ = 0;
  transmit(now_us);
  return {};
}

void LinkClient::transmit(std::int64_t now_us) {
  if (tries_ > 0) ++retrans_;
  ++tries_;
  // A leading 00 ends any partial frame the other side holds (after a cut or line noise).
  tx_[0] = 0;
  for (std::size_t i = 0; i < frame_n_; ++i) tx_[1 + i] = frame_[i];
  tx_n_ = frame_n_ + 1;
  sent_at_ = now_us;
}

LinkClient::Event LinkClient::on_byte(std::uint8_t b, std::int64_t now_us) {
  const LinkReceiver::Result r = rx_.push(b);
  if (r != LinkReceiver::Result::kFrame || !busy_) return Event::kNone;
  const LinkFrame& f = rx_.frame();
  if (f.type == static_cast<std::uint8_t>(LinkType::kNak)) {
    ++naks_;
    if (tries_ >= cfg_.max_tries) {
      busy_ = false;
      return Event::kFailed;
    }
    transmit(now_us);
    return Event::kNone;
  }
  if (f.type != (type_ | kLinkResponseBit) || f.seq != seq_ || f.size < 1) return Event::kNone;
  busy_ = false;
  rtt_us_ = now_us - sent_at_;
  return Event::kResponse;
}

LinkClient::Event LinkClient::poll(std::int64_t now_us) {
  if (!busy_ || now_us < sent_at_ + cfg_.timeout_us) return Event::kNone;
  if (tries_ >= cfg_.max_tries) {
    busy_ = false;
    return Event::kFailed;
  }
  transmit(now_us);
  return Event::kNone;
}

void LinkClient::reset_session() {
  busy_ = false;
  tx_n_ = 0;
  rx_.reset();
}

// ---- server -----------------------------------------------------------------------------------

void LinkServer::queue(const std::uint8_t* p, std::size_t n) {
  if (tx_off_ > 0 && tx_n_ + n > sizeof tx_) {  // compact
    for (std::size_t i = tx_off_; i < tx_n_; ++i) tx_[i - tx_off_] = tx_[i];
    tx_n_ -= tx_off_;
    tx_off_ = 0;
  }
  if (tx_n_ + n > sizeof tx_) return;  // dropped: the host times out and asks again
  for (std::size_t i = 0; i < n; ++i) tx_[tx_n_ + i] = p[i];
  tx_n_ += n;
}

LinkServer::Event LinkServer::on_byte(std::uint8_t b) {
  const LinkReceiver::Result r = rx_.push(b);
  if (r == LinkReceiver::Result::kBadFrame) {
    std::uint8_t nak[kLinkMaxEncoded];
    const std::size_t n = link_build_frame(static_cast<std::uint8_t>(LinkType::kNak), req_seq_,
                                           nullptr, 0, nak);
    queue(nak, n);
    return Event::kNone;
  }
  if (r != LinkReceiver::Result::kFrame) return Event::kNone;
  const LinkFrame& f = rx_.frame();
  if ((f.type & kLinkResponseBit) != 0 || f.type == static_cast<std::uint8_t>(LinkType::kNak)) {
    return Event::kNone;  // not a request
  }
  const bool hello = f.type == static_cast<std::uint8_t>(LinkType::kHello);
  if (!hello && have_cache_ && f.seq == cache_seq_ && f.type == req_type_ && !pending_) {
    ++dups_;
    queue(cache_, cache_n_);
    return Event::kNone;
  }
  if (pending_) return Event::kNone;  // still working on the previous one: the host will retry
  pending_ = true;
  req_ = f;
  req_type_ = f.type;
  req_seq_ = f.seq;
  return Event::kRequest;
}

void LinkServer::reply(LinkStatus status, const std::uint8_t* body, std::size_t n) {
  if (!pending_) return;
  std::uint8_t payload[kLinkMaxPayload];
  if (n > kLinkMaxPayload - 1) n = kLinkMaxPayload - 1;
  payload[0] = static_cast<std::uint8_t>(status);
  for (std::size_t i = 0; i < n; ++i) payload[1 + i] = body[i];
  cache_n_ = link_build_frame(static_cast<std::uint8_t>(req_type_ | kLinkResponseBit), req_seq_,
                              payload, n + 1, cache_);
  cache_seq_ = req_seq_;
  have_cache_ = true;
  pending_ = false;
  queue(cache_, cache_n_);
}

}  // namespace lazo
