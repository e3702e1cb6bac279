// Non-template parts of the firmware app: slot headers, the stored labosat header, the legacy
// upload state machine, names.
#include "lazo/base/crc32.hpp"
#include "lazo/fw/legacy.hpp"
#include "lazo/fw/plan_store.hpp"
#include "lazo/fw/tracker.hpp"

namespace lazo::fw {

void encode_slot_header(const SlotHeader& h, std::uint8_t* out) {
  for (int i = 0; i < 4; ++i) out[i] = kSlotMagic[i];
  link_put_u32(out + 4, h.seq);
  link_put_u32(out + 8, h.length);
  link_put_u32(out + 12, h.crc);
  out[16] = static_cast<std::uint8_t>(h.kind);
  out[17] = out[18] = out[19] = 0;
  link_put_u32(out + 20, crc32(out, 20));
}

bool decode_slot_header(const std::uint8_t* in, SlotHeader* h) {
  for (int i = 0; i < 4; ++i) {
    if (in[i] != kSlotMagic[i]) return false;
  }
  if (crc32(in, 20) != link_get_u32(in + 20)) return false;
  h->seq = link_get_u32(in + 4);
  h->length = link_get_u32(in + 8);
  h->crc = link_get_u32(in + 12);
  h->kind = static_cast<PlanKind>(in[16]);
  return h->kind == PlanKind::kNative || h->kind == PlanKind::kLabosat ||
         h->kind == PlanKind::kElements;
}

// Stored labosat plan: reference u32, words u32, start el i32, culmination u32, direction i32,
// start az i32 (big-endian, like the words), then the words.
void encode_labosat_slot_header(const LabosatHeader& h, std::uint8_t* out) {
  put_u32_be(h.reference_time_s, out);
  put_u32_be(h.word_count, out + 4);
  put_u32_be(static_cast<std::uint32_t>(h.start_el_steps), out + 8);
  put_u32_be(h.culmination_ms, out + 12);
  put_u32_be(static_cast<std::uint32_t>(static_cast<std::int32_t>(h.az_direction)), out + 16);
  put_u32_be(static_cast<std::uint32_t>(h.start_az_steps), out + 20);
}

bool parse_labosat_slot_header(const std::uint8_t* in, std::uint32_t length, LabosatHeader* h) {
  if (length < kLabosatSlotHeaderBytes) return false;
  LabosatHeader v;
  v.reference_time_s = get_u32_be(in);
  v.word_count = get_u32_be(in + 4);
  v.start_el_steps = static_cast<std::int32_t>(get_u32_be(in + 8));
  v.culmination_ms = get_u32_be(in + 12);
  const auto dir = static_cast<std::int32_t>(get_u32_be(in + 16));
  v.start_az_steps = static_cast<std::int32_t>(get_u32_be(in + 20));
  if (dir != 1 && dir != -1) return false;
  v.az_direction = static_cast<std::int8_t>(dir);
  if (length != kLabosatSlotHeaderBytes + 4u * v.word_count) return false;
  if (v.start_el_steps < 0) return false;
  *h = v;
  return true;
}

const char* to_string(TrackerState s) {
  switch (s) {
    case TrackerState::kNoPlan: return "no-plan";
    case TrackerState::kArmed: return "armed";
    case TrackerState::kHoming: return "homing";
    case TrackerState::kTracking: return "tracking";
    case TrackerState::kDone: return "done";
    case TrackerState::kParking: return "parking";
    case TrackerState::kError: return "error";
    case TrackerState::kAborted: return "aborted";
    case TrackerState::kSlewing: return "slewing";
  }
  return "unknown";
}

const char* to_string(TrackerError e) {
  switch (e) {
    case TrackerError::kNone: return "none";
    case TrackerError::kHomeTimeout: return "home-timeout";
    case TrackerError::kStorage: return "storage";
    case TrackerError::kBadStoredPlan: return "bad-stored-plan";
    case TrackerError::kClockNotSet: return "clock-not-set";
    case TrackerError::kExecutor: return "executor";
    case TrackerError::kPassMissed: return "pass-missed";
    case TrackerError::kElementsPlan: return "elements-plan";
  }
  return "unknown";
}

// ---- legacy upload ----------------------------------------------------------------------------

void LegacyBoard::expect(Stage s, std::size_t n) {
  stage_ = s;
  field_n_ = 0;
  field_want_ = n;
}

void LegacyBoard::start() {
  h_ = LabosatHeader{};
  failed_ = false;
  words_ = 0;
  block_n_ = 0;
  early_ = false;
  early_words_ = 0;
  need_ = Need::kNothing;
  reply_ = kLabosatAck;
  expect(Stage::kClock, kLabosatU32Bytes);
}

void LegacyBoard::on_byte(std::uint8_t b) {
  if (need_ != Need::kNothing || stage_ == Stage::kOff || block_ == nullptr) return;
  if (stage_ == Stage::kHold) {
    // A byte before our 01: this host did not wait for it (it sends full 1000-word blocks).
    // The byte starts its 1000th word; the 01 follows that word.
    stage_ = Stage::kWords;
    early_ = true;
    early_words_ = static_cast<std::uint16_t>(early_words_ + 1);
  }
  if (stage_ == Stage::kWords) {
    block_[block_n_++] = b;
    if (block_n_ % 4 == 0) {
      ++words_;
      if (words_ == h_.word_count) {
        need_ = Need::kWords;  // the last block (then kFinish: the final byte, no 01 before it)
      } else if (early_) {
        early_ = false;
        reply_ = kLabosatAck;  // that host's boundary (the word is in RAM, stored with its block)
      } else if (labosat_host_waits_before(words_) || block_n_ == kBlockBytes) {
        need_ = Need::kWords;  // the reference host waits before the next word: store, then hold
      }
    }
    return;
  }
  field_[field_n_++] = b;
  if (field_n_ < field_want_) return;
  switch (stage_) {
    case Stage::kClock:
      clock_s_ = get_u32_be(field_);
      need_ = Need::kSetClock;
      break;
    case Stage::kAlarm:
      h_.reference_time_s = get_u32_be(field_);
      reply_ = kLabosatAck;
      expect(Stage::kParams, kLabosatParamsBytes);
      break;
    case Stage::kParams: {
      const auto r = labosat_parse_params(field_, field_n_, h_);
      if (r) h_ = *r;
      failed_ = failed_ || !r || h_.word_count > kLabosatMaxWords;
      reply_ = kLabosatAck;  // the original acknowledges regardless; errors end at stage 7
      expect(Stage::kText, kLabosatTextBytes);
      break;
    }
    case Stage::kText: {
      const auto r = labosat_parse_text(field_, field_n_, h_);
      if (r) h_ = *r;
      failed_ = failed_ || !r;
      need_ = Need::kBegin;
      break;
    }
    default: break;
  }
}

void LegacyBoard::hold_over() {
  if (stage_ != Stage::kHold) return;
  stage_ = Stage::kWords;
  reply_ = kLabosatAck;  // the host waits for it before the next word
}

void LegacyBoard::done(bool ok) {
  const Need was = need_;
  need_ = Need::kNothing;
  switch (was) {
    case Need::kSetClock:
      reply_ = kLabosatAck;
      expect(Stage::kAlarm, kLabosatU32Bytes);
      break;
    case Need::kBegin:
      if (failed_) {
        // Stages 4-5 do not parse (more than 32768 words, a bad text field): not a plan but
        // line noise or a broken host. 02 now and the port is native again at once.
        reply_ = kLabosatStoreFailed;
        stage_ = Stage::kOff;
        break;
      }
      // A well-formed plan this board cannot store (larger than a slot, the board moving) is
      // still received to its end: the reference host waits for 01 at every stage and learns of
      // a failure only from its final byte. So 01 now, the words are dropped, 02 at stage 7.
      failed_ = !ok;
      reply_ = kLabosatAck;
      stage_ = Stage::kWords;
      block_n_ = 0;
      if (h_.word_count == 0) need_ = Need::kFinish;
      break;
    case Need::kWords:
      failed_ = failed_ || !ok;  // the session goes on (the host is told at the end: 02)
      block_n_ = 0;
      if (words_ == h_.word_count) {
        need_ = Need::kFinish;
      } else {
        stage_ = Stage::kHold;  // the 01 comes from hold_over(), or after the next word
      }
      break;
    case Need::kFinish:
      reply_ = ok && !failed_ ? kLabosatStoredOk : kLabosatStoreFailed;
      stage_ = Stage::kOff;
      break;
    case Need::kNothing: break;
  }
}

}  // namespace lazo::fw
