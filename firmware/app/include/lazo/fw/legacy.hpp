// The board side of the labosat-v1 upload (reference design, "Upload"; docs/protocol.md
// section 3), byte for byte, as a pure state machine: bytes in, "the app must do X" out, the
// acknowledgement byte to send back. The app (tracker.hpp) performs the actions (set the RTC,
// store a block, commit) and calls done(ok); the machine then offers the reply byte.
//
//   host 01            -> board 01                       (start(): the tracker saw a lone 01)
//   host u32 now       -> [kSetClock] board 01
//   host u32 reference -> board 01
//   host 3 x u32       -> board 01                       (points, start el, culmination)
//   host 4 + 7 text    -> [kBegin] board 01 (also when it cannot store the plan: 02 at the end;
//                         02 now if stages 4-5 do not parse: > 32768 words, a bad text field)
//   host 999 words     -> [kWords] hold, board 01        (the reference host waits here)
//   host 1000 words    -> [kWords] hold, board 01        (and after every 1000 further words)
//   ... last word      -> [kWords] [kFinish] board 01 stored / 02 EEPROM failure
//
// The block boundary, for both kinds of host (docs/protocol.md section 3): the reference host
// counts its points from 1 and waits for 01 before its 1000th, 2000th, ... point, i.e. after
// 999 words and then after every 1000 (labosat_host_waits_before()). A host that sends full
// 1000-word blocks sends the 1000th word without waiting. So after word 999 (0-based index
// 998, then 1998, ...; any boundary that is not the last word) the board stores the block and
// HOLDS: it sends the 01 only when the block is in EEPROM, at least the hold time
// (kLegacyHoldUs) after that word, and only if no byte came meanwhile. A byte
// before that 01 cannot come from a host that waits for it: it is the first byte of the
// other host's 1000th word; the board takes that word as well and answers the 01 after it
// (that host's own boundary), or, when it was the plan's last word, only the final byte. The
// next boundary is counted the same way (words 1999, 2999, ... of the plan). Either host's
// words are stored exactly once, in order; the block buffer never holds more than 1000 words.
// A session that cannot go on answers 02, never silence: at stage 5 when stages 4-5 do not
// parse; at the end when a well-formed plan cannot be stored (refused at stage 5, or a store
// failure on the way: the words are received and dropped); when the host goes silent
// mid-session (time_out()).
//
// All u32 big-endian. Freestanding: no heap, no exceptions, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lazo/wire/labosat.hpp"

namespace lazo::fw {

// The hold at a block boundary: the 01 after word 999, 1999, ... goes out no earlier than this
// after that word (and only once the block is in EEPROM); a byte before it marks a host of full
// 1000-word blocks. 100 ms: far beyond a host's pause between two words of one write, and shorter
// than the reference board's own EEPROM write of a block (about 63 page writes of 5 ms).
inline constexpr std::int64_t kLegacyHoldUs = 100'000;

class LegacyBoard {
 public:
  static constexpr std::size_t kBlockBytes = 4 * kLabosatWordsPerBlock;
  // The 4000-byte RAM block (the original board's buffer) is lent by the app.
  void use_buffer(std::uint8_t* block) { block_ = block; }
  enum class Need : std::uint8_t { kNothing, kSetClock, kBegin, kWords, kFinish };

  void start();                  // a lone 0x01 arrived: the session begins
  void on_byte(std::uint8_t b);  // the next byte from the host
  // The host went silent mid-session: the session ends with a 02 (the original had no timeout
  // and hung; a host waiting for a byte learns that the upload failed).
  void time_out() {
    stage_ = Stage::kOff;
    need_ = Need::kNothing;
    reply_ = kLabosatStoreFailed;
  }
  // At a block boundary: the block is stored and no byte has come since; the app calls
  // hold_over() once the hold time has passed, and the board answers 01.
  [[nodiscard]] bool holding() const { return stage_ == Stage::kHold; }
  void hold_over();
  [[nodiscard]] bool active() const { return stage_ != Stage::kOff; }
  [[nodiscard]] bool waiting_for_app() const { return need_ != Need::kNothing; }
  [[nodiscard]] Need need() const { return need_; }
  void done(bool ok);  // the app finished need()
  // The byte to send now (0x01 / 0x02), or -1; reply_sent() once it is queued.
  [[nodiscard]] int reply_byte() const { return reply_; }
  void reply_sent() { reply_ = -1; }

  [[nodiscard]] std::uint32_t clock_s() const { return clock_s_; }
  [[nodiscard]] const LabosatHeader& header() const { return h_; }
  // kWords: the received block (big-endian words as they arrived).
  [[nodiscard]] const std::uint8_t* words_bytes() const { return block_; }
  [[nodiscard]] std::size_t words_size() const { return block_n_; }
  [[nodiscard]] std::uint32_t words_received() const { return words_; }
  [[nodiscard]] bool failed() const { return failed_; }
  // Words of the session that came during a boundary's hold (a host of full 1000-word blocks).
  [[nodiscard]] std::uint32_t early_words() const { return early_words_; }

 private:
  enum class Stage : std::uint8_t { kOff, kClock, kAlarm, kParams, kText, kWords, kHold, kFinal };
  void expect(Stage s, std::size_t n);
  Stage stage_ = Stage::kOff;
  Need need_ = Need::kNothing;
  int reply_ = -1;
  bool failed_ = false;
  bool early_ = false;  // a word came during the hold: the 01 follows that word
  std::uint8_t field_[16] = {};
  std::uint16_t early_words_ = 0;  // (in padding: the CB image has 12 bytes of RAM to spare)
  std::size_t field_n_ = 0;
  std::size_t field_want_ = 0;
  std::uint32_t clock_s_ = 0;
  LabosatHeader h_{};
  std::uint8_t* block_ = nullptr;
  std::size_t block_n_ = 0;
  std::uint32_t words_ = 0;
};

}  // namespace lazo::fw
