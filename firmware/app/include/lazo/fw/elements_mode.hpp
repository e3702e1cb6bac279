// The tracker's elements mode (docs/board.md "Elements mode", core onboard.hpp): the host
// sends the element, station and mount records (RECORD), and PLAN_ELEMENTS has the board plan
// the next pass itself (SGP4 on the board), streaming the plan into the inactive EEPROM slot
// page by page; it is then committed by the native server's PLAN_COMMIT path (checked, made
// active, armed) and its reply carries the pass. Only in images whose TrackerMemory has
// kElementsMode; the others have NoElementsMode, an empty member.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/elements/elements.hpp"
#include "lazo/fw/state_machine.hpp"
#include "lazo/link/link.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/wire/element_record.hpp"

namespace lazo::fw {

template <Board B, class Mem>
class ElementsMode {
 public:
  using Machine = TrackerMachine<B, Mem>;

  // true: the request was an elements-mode request (answered or being answered).
  template <class Server>
  bool handle(const LinkFrame& f, Machine& m, Server& server) {
    if (f.type == static_cast<std::uint8_t>(LinkType::kRecord)) {
      record(f, m, server);
      return true;
    }
    if (f.type != static_cast<std::uint8_t>(LinkType::kPlanElements)) return false;
    plan(f, m, server);
    return true;
  }
  // The station from the GPS fix (GpsConfig::station_from_gps).
  void set_station(const Geodetic& p) {
    station_rec_.station = p;
    have_records_ = static_cast<std::uint8_t>(have_records_ | kHaveStation);
  }

 private:
  static constexpr std::uint8_t kHaveElements = 1, kHaveStation = 2, kHaveMount = 4;

  // RECORD: an element, station or mount record replaces the one held (a bad one: none held).
  template <class Server>
  void record(const LinkFrame& f, const Machine& m, Server& server) {
    const std::uint8_t* p = f.payload;
    if (f.size < kRecordFrameBytes) return server.reply(LinkStatus::kBadRequest);
    if (m.moving()) return server.reply_busy(m.state());
    Result<std::size_t, RecordError> r = fail(RecordError{RecordErrorCode::kWrongKind});
    std::uint8_t bit = 0;
    if (p[3] == kRecordKindElements) {
      r = decode_element_record(p, f.size, &elements_);
      bit = kHaveElements;
    } else if (p[3] == kRecordKindStation) {
      r = decode_station_record(p, f.size, &station_rec_);
      bit = kHaveStation;
    } else if (p[3] == kRecordKindMount) {
      r = decode_mount_record(p, f.size, &mount_rec_);
      bit = kHaveMount;
    } else {
      r = decode_element_record(p, f.size, &elements_);  // reports the magic / kind error
    }
    if (!r || *r != f.size) {
      have_records_ = static_cast<std::uint8_t>(have_records_ & ~bit);
      const std::uint8_t body[2] = {
          static_cast<std::uint8_t>(r ? RecordErrorCode::kLengthMismatch : r.error().code),
          static_cast<std::uint8_t>(r ? RecordField::kNone : r.error().field)};
      return server.reply(LinkStatus::kBadRecord, body, sizeof body);
    }
    have_records_ = static_cast<std::uint8_t>(have_records_ | bit);
    server.reply(LinkStatus::kOk);
  }

  // PLAN_ELEMENTS: the planner streams the plan into the inactive slot, page by page
  // (plan_onboard_stream: no keyframe array, no plan buffer); its windows go to the machine's
  // window array, so the stored plan is reloaded afterwards. Nothing is committed unless the
  // whole plan was written and patched.
  template <class Server>
  void plan(const LinkFrame& f, Machine& m, Server& server) {
    PlanStore<B>& store = m.store();
    if (f.size != 0) return server.reply(LinkStatus::kBadRequest);
    if (m.moving()) return server.reply_busy(m.state());
    if (server.transfer_busy()) return server.reply(LinkStatus::kBusy);
    if (have_records_ != (kHaveElements | kHaveStation | kHaveMount))
      return server.reply(LinkStatus::kNoRecords);
    if (!m.board().rtc_valid()) return server.reply(LinkStatus::kClockNotSet);
    if (!store.begin_stream(PlanKind::kElements)) return server.reply(LinkStatus::kStorageFailed);
    OnboardStreamOutput out;
    out.sink.write = &ElementsMode::sink;
    out.sink.ctx = &m;
    out.windows = m.windows();
    out.window_capacity = Mem::windows;
    const auto r = plan_onboard_stream(elements_, station_rec_, mount_rec_, m.board().rtc_now(),
                                       OnboardSettings{}, &out);
    if (!r) {
      m.load_active();
      if (store.failed()) {
        m.set_error(TrackerError::kStorage);
        return server.reply(LinkStatus::kStorageFailed);
      }
      m.set_error(TrackerError::kElementsPlan);
      const std::uint8_t body[1] = {static_cast<std::uint8_t>(r.error().code)};
      return server.reply(r.error().code == OnboardErrorCode::kNoPass ? LinkStatus::kNoPass
                                                                      : LinkStatus::kPlanFailed,
                          body, sizeof body);
    }
    // The last partial page, then the two length fields the encoder could only know at the end.
    bool stored = store.finish_stream(static_cast<std::uint32_t>(r->plan_bytes)) && wait_store(m);
    for (const PlanPatch& pt : out.patches) {
      stored = stored && store.patch(static_cast<std::uint32_t>(pt.offset), pt.bytes, 4) &&
               wait_store(m);
    }
    if (!stored) {
      m.load_active();
      m.set_error(TrackerError::kStorage);
      return server.reply(LinkStatus::kStorageFailed);
    }
    store.set_crc(store.readback_crc());
    // The commit's reply carries the pass: AOS, TCA, LOS, the maximum elevation in millidegrees.
    std::uint8_t pass[kLinkPlanElementsBytes - 8];
    link_put_i64(pass, r->pass.aos.utc_us);
    link_put_i64(pass + 8, r->pass.tca.utc_us);
    link_put_i64(pass + 16, r->pass.los.utc_us);
    const double mdeg = r->pass.max_elevation_deg * 1000.0;
    link_put_u32(pass + 24, static_cast<std::uint32_t>(
                                static_cast<std::int32_t>(mdeg < 0 ? mdeg - 0.5 : mdeg + 0.5)));
    server.commit_stored(pass, sizeof pass, m);
  }
  // The on-board planner's sink: appends to the new slot and waits for the page writes
  // (Board::idle between polls; the planner runs synchronously anyway).
  static bool wait_store(Machine& m) {
    for (;;) {
      m.store().poll();
      if (m.store().failed()) return false;
      if (!m.store().busy() && !m.board().eeprom_write_busy()) return true;
      m.board().idle(m.board().micros() + 1000);
    }
  }
  static bool sink(void* ctx, const std::uint8_t* data, std::size_t n) {
    auto* m = static_cast<Machine*>(ctx);
    return m->store().append(data, n) && wait_store(*m);
  }

  ElementSet elements_{};
  StationRecord station_rec_{};
  MountConfig mount_rec_{};
  std::uint8_t have_records_ = 0;  // kHaveElements | kHaveStation | kHaveMount
};

// An image without elements mode: RECORD and PLAN_ELEMENTS are unknown requests.
struct NoElementsMode {};

}  // namespace lazo::fw
