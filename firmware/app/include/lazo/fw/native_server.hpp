// The tracker's native server: the lazo link protocol (docs/protocol-native.md, core link.hpp)
// over the board's serial port. HELLO, TIME_GET / TIME_SET, STATUS, CONFIG, the plan transfer
// (PLAN_BEGIN, PLAN_DATA into the inactive EEPROM slot page by page, resumable after a
// disconnect; PLAN_COMMIT: read-back CRC, the plan opened, the slot header written, armed),
// START, ABORT, PARK and POINT (the axes to given angles: an Easycomm set point's move), acted on
// through the state machine (state_machine.hpp). The frames' bytes come from the tracker
// (tracker.hpp), which decides which bytes of the port are native.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/fw/state_machine.hpp"
#include "lazo/link/link.hpp"

namespace lazo::fw {

template <Board B, class Mem>
class NativeServer {
 public:
  using Machine = TrackerMachine<B, Mem>;

  // ---- frames in and out (the tracker's serial port) ----------------------------------------
  // A request awaits its reply; further bytes stay queued.
  [[nodiscard]] bool pending() const { return link_.pending(); }
  // The next byte of a frame; true: a request is complete (handle() it).
  bool on_byte(std::uint8_t byte) { return link_.on_byte(byte) == LinkServer::Event::kRequest; }
  [[nodiscard]] const LinkFrame& request() const { return link_.request(); }
  [[nodiscard]] const std::uint8_t* tx_data() const { return link_.tx_data(); }
  [[nodiscard]] std::size_t tx_size() const { return link_.tx_size(); }
  void consume_tx(std::size_t n) { link_.consume_tx(n); }

  void reply(LinkStatus st, const std::uint8_t* body = nullptr, std::size_t n = 0) {
    link_.reply(st, body, n);
  }
  void reply_u32(LinkStatus st, std::uint32_t v) {
    std::uint8_t b[4];
    link_put_u32(b, v);
    reply(st, b, 4);
  }
  // Status 3 names what the board is doing: body u8 state (PLAN_DATA: after its u32 offset).
  void reply_busy(TrackerState s) {
    const std::uint8_t b[1] = {static_cast<std::uint8_t>(s)};
    reply(LinkStatus::kBusy, b, 1);
  }

  // The request (request()); gps: the tracker's GPS part (STATUS, a clock set).
  template <class Gps>
  void handle(Machine& m, Gps& gps) {
    const LinkFrame& f = link_.request();
    const std::uint8_t* p = f.payload;
    B& b = m.board();
    switch (static_cast<LinkType>(f.type)) {
      case LinkType::kHello: return hello(m);
      case LinkType::kTimeGet: {
        std::uint8_t body[9];
        link_put_i64(body, b.rtc_now().utc_us);
        body[8] = b.rtc_valid() ? 1 : 0;
        return reply(LinkStatus::kOk, body, sizeof body);
      }
      case LinkType::kTimeSet: {
        if (f.size != 8) return reply(LinkStatus::kBadRequest);
        if (m.moving()) return reply_busy(m.state());
        b.rtc_set(Instant{link_get_i64(p)});
        gps.rtc_changed();
        m.clock_changed();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kStatus: {
        std::uint8_t body[kLinkStatusMountOffset + kLinkStatusMountBytes];
        link_encode_status(m.status(), body);
        link_encode_status_gps(gps.status(b), body + kLinkStatusGpsOffset);
        link_encode_status_motion(m.motion_status(), body + kLinkStatusMotionOffset);
        link_encode_status_mount(mount_status(m), body + kLinkStatusMountOffset);
        return reply(LinkStatus::kOk, body, sizeof body);
      }
      case LinkType::kConfig: {
        if (f.size != 4) return reply(LinkStatus::kBadRequest);
        const std::uint32_t lead = link_get_u32(p);
        if (lead < 5 || lead > 3600) return reply(LinkStatus::kBadRequest);
        if (m.moving()) return reply_busy(m.state());
        m.set_lead_s(lead);
        return reply(LinkStatus::kOk);
      }
      case LinkType::kPlanBegin: return plan_begin(f, m);
      case LinkType::kPlanData: return plan_data(f, m);
      case LinkType::kPlanCommit: return plan_commit(m);
      case LinkType::kStart: return start(m);
      case LinkType::kAbort: {
        m.abort();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kPark: {
        if (m.in_pass()) return reply_busy(m.state());
        m.start_park();
        return reply(LinkStatus::kOk);
      }
      case LinkType::kPoint: return point(f, m);
      default: return reply(LinkStatus::kUnknownType);
    }
  }

  // ---- the plan transfer (every poll)
  // ------------------------------------------------------------ PLAN_DATA's pages being written:
  // replied when they are.
  void poll_transfer(Machine& m) {
    if (transfer_writing_) service_transfer(m);
  }
  // PLAN_COMMIT (or PLAN_ELEMENTS) in progress.
  void poll_commit(Machine& m) {
    if (commit_stage_ != 0) service_commit(m);
  }
  // A transfer or a commit is in progress (PLAN_ELEMENTS waits).
  [[nodiscard]] bool transfer_busy() const { return transfer_ || commit_stage_ != 0; }
  // The plan written into the new slot by the board itself (elements mode), its CRC set: the
  // PLAN_COMMIT path (read-back CRC, opened, header written, armed), whose ok reply carries
  // `extra` after the plan's id and sequence number.
  void commit_stored(const std::uint8_t* extra, std::size_t n, Machine& m) {
    for (std::size_t i = 0; i < n && i < sizeof commit_tail_; ++i) commit_tail_[i] = extra[i];
    transfer_ = true;
    commit_tail_n_ = n < sizeof commit_tail_ ? n : sizeof commit_tail_;
    commit_stage_ = 1;
    service_commit(m);
  }

 private:
  void hello(const Machine& m) {
    LinkHello h;
    h.board_id = m.board().board_id();
    h.storage_bytes = m.store().slot_data_capacity();
    h.firmware_version = kFirmwareVersion;
    h.capabilities = kCapNativePlan | kCapLabosatPlan | kCapTimeSync | kCapResume |
                     kCapLegacyProtocol | kCapPoint | (Mem::elements_mode ? kCapElements : 0u);
    std::uint8_t body[kLinkHelloBytes];
    link_encode_hello(h, body);
    reply(LinkStatus::kOk, body, sizeof body);
  }
  void start(Machine& m) {
    B& b = m.board();
    if (m.moving()) return reply_busy(m.state());
    if (m.plan_kind() == PlanKind::kNone) return reply(LinkStatus::kNoPlan);
    if (!b.rtc_valid()) return reply(LinkStatus::kClockNotSet);
    if (b.rtc_now() >= m.pass_end()) return reply(LinkStatus::kPlanInPast);
    m.start_stored_plan();
    reply(LinkStatus::kOk);
  }

  // An angle in 1e-6 deg (saturating: every soft limit is far inside the int32 range).
  static std::int32_t udeg(double deg) {
    const double u = deg * 1e6;
    return u >= 2147483647.0    ? INT32_MAX
           : u <= -2147483647.0 ? -INT32_MAX
                                : static_cast<std::int32_t>(u < 0 ? u - 0.5 : u + 0.5);
  }
  // STATUS bytes 120..143: the soft limits and microsteps POINT works in.
  static LinkMountStatus mount_status(const Machine& m) {
    LinkMountStatus s;
    for (int i = 0; i < 2; ++i) {
      const AxisConfig& a = m.mount().axis[i];
      s.min_udeg[i] = udeg(a.min_deg);
      s.max_udeg[i] = udeg(a.max_deg);
      const double n = a.deg_per_microstep() * 1e9 + 0.5;
      s.microstep_ndeg[i] = n < 4294967295.0 ? static_cast<std::uint32_t>(n) : 0xFFFFFFFFu;
    }
    return s;
  }
  // POINT: the axis angles as a set point (SetPoint::axes, start_slew's move: the executor's
  // pre-positioning at 80 % of the axis limits, a set point during a move waits for its end).
  // Refused during a pass (busy), with an angle outside the soft limits or an axis standing
  // outside them (status 18), with no axis given (bad request). A microstep outside the limit
  // by rounding goes to the last one inside.
  void point(const LinkFrame& f, Machine& m) {
    if (f.size != kLinkPointBytes) return reply(LinkStatus::kBadRequest);
    const LinkPoint p = link_decode_point(f.payload);
    if (p.axis_udeg[0] == kLinkNoAngle && p.axis_udeg[1] == kLinkNoAngle)
      return reply(LinkStatus::kBadRequest);
    if (m.in_pass()) return reply_busy(m.state());
    SetPoint sp;
    sp.axes = true;
    LinkPointTarget t;
    for (int i = 0; i < 2; ++i) {
      const AxisConfig& a = m.mount().axis[i];
      LinkPointRefusal r{static_cast<std::uint8_t>(i), 1, udeg(a.min_deg), udeg(a.max_deg)};
      const std::int32_t at = m.position()[i];
      bool outside = at < m.limit_usteps(i, false) || at > m.limit_usteps(i, true);
      t.usteps[i] = at;
      if (!outside && p.axis_udeg[i] != kLinkNoAngle) {
        sp.set[i] = true;
        sp.deg[i] = static_cast<double>(p.axis_udeg[i]) * 1e-6;
        r.position = 0;
        outside = !(sp.deg[i] >= a.min_deg && sp.deg[i] <= a.max_deg);
        t.usteps[i] = m.setpoint_usteps(i, sp.deg[i]);
      }
      if (outside) {
        std::uint8_t body[kLinkPointRefusalBytes];
        link_encode_point_refusal(r, body);
        return reply(LinkStatus::kOutsideLimits, body, sizeof body);
      }
      t.udeg[i] = udeg(static_cast<double>(t.usteps[i]) * a.deg_per_microstep());
    }
    m.set_point(sp);
    std::uint8_t body[kLinkPointTargetBytes];
    link_encode_point_target(t, body);
    reply(LinkStatus::kOk, body, sizeof body);
  }

  void plan_begin(const LinkFrame& f, Machine& m) {
    PlanStore<B>& store = m.store();
    const std::uint8_t* p = f.payload;
    if (f.size != 9) return reply(LinkStatus::kBadRequest);
    if (m.moving()) return reply_busy(m.state());
    const std::uint32_t len = link_get_u32(p), crc = link_get_u32(p + 4);
    const auto kind = static_cast<PlanKind>(p[8]);
    if (kind != PlanKind::kNative && kind != PlanKind::kLabosat)
      return reply(LinkStatus::kBadRequest);
    if (len > store.slot_data_capacity()) return reply(LinkStatus::kTooLarge);
    // The same plan again after a disconnect: resume where the acknowledged data ended.
    if (transfer_ && store.length() == len && store.crc() == crc && store.kind() == kind &&
        !store.failed()) {
      return reply_u32(LinkStatus::kOk, acked_);
    }
    if (!store.begin(len, crc, kind)) return reply(LinkStatus::kTooLarge);
    transfer_ = true;
    acked_ = 0;
    reply_u32(LinkStatus::kOk, 0);
  }
  void plan_data(const LinkFrame& f, Machine& m) {
    PlanStore<B>& store = m.store();
    const std::uint8_t* p = f.payload;
    if (!transfer_) return reply(LinkStatus::kNoTransfer);
    if (f.size < 5) return reply(LinkStatus::kBadRequest);
    // The running plan is read from the EEPROM: no page writes while it executes.
    if (m.streaming()) {
      std::uint8_t b[5];
      link_put_u32(b, acked_);
      b[4] = static_cast<std::uint8_t>(m.state());
      return reply(LinkStatus::kBusy, b, sizeof b);
    }
    const std::uint32_t off = link_get_u32(p);
    const std::size_t n = f.size - 4;
    if (off != acked_ || off + n > store.length()) return reply_u32(LinkStatus::kBadOffset, acked_);
    if (!store.append(p + 4, n)) return reply_u32(LinkStatus::kBadOffset, acked_);
    transfer_writing_ = true;
    data_n_ = static_cast<std::uint32_t>(n);
    service_transfer(m);  // replied when the pages are written
  }
  void plan_commit(Machine& m) {
    if (!transfer_) return reply(LinkStatus::kNoTransfer);
    // Loading the new plan replaces the one in RAM: never while it is being executed (the
    // bytes stay in the other slot; commit again after the pass or an abort).
    if (m.moving()) return reply_busy(m.state());
    if (acked_ != m.store().length()) return reply_u32(LinkStatus::kIncomplete, acked_);
    commit_stage_ = 1;
    service_commit(m);
  }

  void service_transfer(Machine& m) {
    PlanStore<B>& store = m.store();
    store.poll();
    if (store.failed()) {
      transfer_writing_ = false;
      transfer_ = false;
      m.set_error(TrackerError::kStorage);
      return reply_u32(LinkStatus::kStorageFailed, acked_);
    }
    if (store.busy() && store.received() != store.length()) return;
    if (store.received() == store.length() && !store.all_written()) {
      store.poll();
      if (!store.all_written()) return;
    }
    transfer_writing_ = false;
    acked_ += data_n_;
    reply_u32(LinkStatus::kOk, acked_);
  }

  void service_commit(Machine& m) {
    PlanStore<B>& store = m.store();
    if (commit_stage_ == 1) {
      if (!store.all_written()) {
        store.poll();
        if (store.failed()) return commit_fail(LinkStatus::kStorageFailed);
        return;
      }
      if (store.readback_crc() != store.crc()) return commit_fail(LinkStatus::kCrcMismatch);
      // The plan must also load: decode it from the new slot before making it active.
      if (!m.load_from(false)) {
        m.load_active();  // back to the stored plan
        return commit_fail(LinkStatus::kBadPlan);
      }
      if (!store.write_header()) {
        m.load_active();  // RAM holds the new plan decoded above: back to the stored one
        m.set_error(TrackerError::kStorage);
        return commit_fail(LinkStatus::kStorageFailed);
      }
      commit_stage_ = 2;
      return;
    }
    const int d = store.header_done();
    if (d == 0) return;
    commit_stage_ = 0;
    transfer_ = false;
    if (d < 0) {
      m.load_active();
      m.set_error(TrackerError::kStorage);
      return reply(LinkStatus::kStorageFailed);
    }
    m.set_error(TrackerError::kNone);
    m.load_active();  // a native plan carries the mount: it becomes the board's (EEPROM)
    m.arm_new_plan();
    std::uint8_t body[8 + sizeof commit_tail_];
    link_put_u32(body, store.active_header().crc);
    link_put_u32(body + 4, store.active_header().seq);
    for (std::size_t i = 0; i < commit_tail_n_; ++i) body[8 + i] = commit_tail_[i];
    reply(LinkStatus::kOk, body, 8 + commit_tail_n_);
    commit_tail_n_ = 0;
  }
  void commit_fail(LinkStatus st) {
    commit_stage_ = 0;
    commit_tail_n_ = 0;
    transfer_ = false;
    reply(st);
  }

  LinkServer link_;
  bool transfer_ = false;
  bool transfer_writing_ = false;
  int commit_stage_ = 0;  // 1: checking the new slot, 2: its header being written
  std::uint32_t acked_ = 0;
  std::uint32_t data_n_ = 0;
  std::uint8_t commit_tail_[kLinkPlanElementsBytes - 8] = {};  // extra PLAN_COMMIT reply bytes
  std::size_t commit_tail_n_ = 0;
};

}  // namespace lazo::fw
