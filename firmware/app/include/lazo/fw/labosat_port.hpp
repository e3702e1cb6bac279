// The tracker's labosat-v1 port: the reference design's upload (docs/protocol.md; the byte
// protocol in legacy.hpp's LegacyBoard), opened by a host's lone 0x01 outside a native frame.
// The clock it sends sets the RTC; its words are written into the inactive EEPROM slot as they
// arrive (no page writes while a native plan runs from the EEPROM), checked (read-back CRC,
// parse) and committed, and the plan armed by the state machine (state_machine.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/base/crc32.hpp"
#include "lazo/fw/legacy.hpp"
#include "lazo/fw/state_machine.hpp"
#include "lazo/link/link.hpp"

namespace lazo::fw {

template <Board B, class Mem>
class LabosatPort {
 public:
  using Machine = TrackerMachine<B, Mem>;
  static_assert(Mem::plan_bytes >= LegacyBoard::kBlockBytes,
                "the legacy upload's block buffer is the plan buffer");

  LabosatPort() { legacy_.use_buffer(block_); }
  LabosatPort(const LabosatPort&) = delete;
  LabosatPort& operator=(const LabosatPort&) = delete;

  [[nodiscard]] const LegacyBoard& legacy() const { return legacy_; }
  [[nodiscard]] bool active() const { return legacy_.active(); }
  // A session waits for the app (a clock to set, words to store): no byte is read meanwhile.
  [[nodiscard]] bool waiting() const { return legacy_.waiting_for_app(); }
  // The end of a block boundary's hold, or none (false).
  [[nodiscard]] bool hold_end(std::int64_t* end_us) const {
    if (!legacy_.holding()) return false;
    *end_us = last_us_ + kLegacyHoldUs;
    return true;
  }

  // The 0x01 that opens a session.
  void start(std::int64_t now_us) {
    legacy_.start();
    last_us_ = now_us;
    emit();
  }
  // The next byte of the session; true: the session waits for the app (read no further).
  template <class Gps>
  bool on_byte(std::uint8_t byte, Machine& m, Gps& gps) {
    last_us_ = m.board().micros();
    legacy_.on_byte(byte);
    emit();
    if (!legacy_.waiting_for_app()) return false;
    handle(m, gps);
    return legacy_.waiting_for_app();
  }
  // Every poll: a boundary's hold ends after the input that came meanwhile was read; the
  // storing goes on; a silent host ends the session.
  void poll(Machine& m) {
    B& b = m.board();
    if (legacy_.holding() && b.micros() - last_us_ >= kLegacyHoldUs) {
      legacy_.hold_over();
      emit();
    }
    if (legacy_.active() && legacy_.waiting_for_app()) service(m);
    // The original protocol has no timeout; ours ends a session whose host went silent (with a
    // 02, so that a host waiting for a byte learns it failed), so that line noise that looked
    // like a labosat-v1 start never locks the native protocol out.
    if (legacy_.active() && !legacy_.waiting_for_app() &&
        b.micros() - last_us_ > m.config().legacy_idle_timeout_us) {
      legacy_.time_out();
      emit();
    }
  }

  // The reply bytes not yet written to the port.
  [[nodiscard]] const std::uint8_t* tx_data() const { return tx_ + tx_pos_; }
  [[nodiscard]] std::size_t tx_size() const { return tx_n_ - tx_pos_; }
  void consume_tx(std::size_t n) {
    tx_pos_ += n;
    if (tx_pos_ >= tx_n_) tx_pos_ = tx_n_ = 0;
  }

 private:
  void emit() {
    if (legacy_.reply_byte() >= 0 && tx_n_ < sizeof tx_) {
      tx_[tx_n_++] = static_cast<std::uint8_t>(legacy_.reply_byte());
      legacy_.reply_sent();
    }
  }
  // Starts the action legacy_.need() asks for; service() completes it.
  template <class Gps>
  void handle(Machine& m, Gps& gps) {
    PlanStore<B>& store = m.store();
    w_pos_ = 0;
    switch (legacy_.need()) {
      case LegacyBoard::Need::kSetClock:
        m.board().rtc_set(Instant::from_unix_s(legacy_.clock_s()));
        gps.rtc_changed();
        legacy_.done(true);
        break;
      case LegacyBoard::Need::kBegin: {
        const LabosatHeader& h = legacy_.header();
        const std::uint32_t len = kLabosatSlotHeaderBytes + 4 * h.word_count;
        bool ok = !legacy_.failed() && len <= store.slot_data_capacity() && !m.moving() &&
                  store.begin(len, 0, PlanKind::kLabosat);
        crc_ = crc32_init();
        if (ok) {
          encode_labosat_slot_header(h, w_hdr_);
          crc_ = crc32_update(crc_, w_hdr_, sizeof w_hdr_);
        }
        ok_ = ok;
        w_src_ = ok ? w_hdr_ : nullptr;
        w_n_ = ok ? sizeof w_hdr_ : 0;
        break;
      }
      case LegacyBoard::Need::kWords:
        if (m.streaming()) ok_ = false;  // no page writes while a plan runs from the EEPROM
        w_src_ = legacy_.words_bytes();
        w_n_ = ok_ ? legacy_.words_size() : 0;
        if (ok_) crc_ = crc32_update(crc_, w_src_, w_n_);
        break;
      case LegacyBoard::Need::kFinish:
        w_n_ = 0;
        w_commit_ = 0;
        break;
      default: break;
    }
    service(m);
  }
  void service(Machine& m) {
    if (!legacy_.waiting_for_app()) return emit();
    const LegacyBoard::Need need = legacy_.need();
    if (need == LegacyBoard::Need::kBegin || need == LegacyBoard::Need::kWords)
      return store_words(m.store());
    if (need == LegacyBoard::Need::kFinish) finish(m);
  }
  // kBegin / kWords: the slot header or the block's words appended, page by page.
  void store_words(PlanStore<B>& store) {
    if (!ok_) {
      legacy_.done(false);
      return emit();
    }
    for (;;) {
      store.poll();
      if (store.failed()) {
        ok_ = false;
        legacy_.done(false);
        return emit();
      }
      if (store.busy()) return;
      if (w_pos_ >= w_n_) break;
      const std::size_t k = w_n_ - w_pos_ < kLinkMaxPayload ? w_n_ - w_pos_ : kLinkMaxPayload;
      if (!store.append(w_src_ + w_pos_, k)) {
        ok_ = false;
        legacy_.done(false);
        return emit();
      }
      w_pos_ += k;
    }
    legacy_.done(true);
    emit();
  }
  // kFinish: the last pages written, the plan checked and its slot header written; then armed.
  void finish(Machine& m) {
    PlanStore<B>& store = m.store();
    if (w_commit_ == 0) {
      if (ok_) {
        store.poll();
        if (store.failed()) ok_ = false;
        else if (!store.all_written()) return;
      }
      if (m.moving()) ok_ = false;  // the alarm fired during the upload: keep the running plan
      if (ok_) {
        // The CRC of the stored bytes was computed on the way; verify the read-back and the
        // parse, then commit.
        store.set_crc(crc32_final(crc_));
        if (store.readback_crc() != store.crc() || !m.load_from(false)) {
          ok_ = false;
          m.load_active();
        } else if (!store.write_header()) {
          ok_ = false;
          m.load_active();
        }
      }
      if (!ok_) {
        legacy_.done(false);
        return emit();
      }
      w_commit_ = 1;
    }
    const int d = store.header_done();
    if (d == 0) return;
    w_commit_ = 0;
    m.load_active();
    if (d > 0) {
      m.set_error(TrackerError::kNone);
      m.arm_new_plan();
    } else {
      m.set_error(TrackerError::kStorage);
    }
    legacy_.done(d > 0);
    emit();
  }

  LegacyBoard legacy_;
  std::uint8_t tx_[16] = {};
  std::size_t tx_n_ = 0;
  std::size_t tx_pos_ = 0;
  std::uint32_t crc_ = 0;
  std::int64_t last_us_ = 0;
  bool ok_ = false;
  std::uint8_t w_hdr_[kLabosatSlotHeaderBytes] = {};
  const std::uint8_t* w_src_ = nullptr;
  std::size_t w_n_ = 0;
  std::size_t w_pos_ = 0;
  int w_commit_ = 0;
  std::uint8_t block_[Mem::plan_bytes] = {};  // the 4000-byte block (free while nothing moves)
};

}  // namespace lazo::fw
