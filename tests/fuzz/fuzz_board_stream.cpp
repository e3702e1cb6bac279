// The board's serial port as a raw byte stream: the firmware app (tracker.hpp) classifies each
// message by its first byte and runs the lazo native protocol, the labosat-v1 upload (board
// side, legacy.hpp, as the state machine it is: stages 1-7, the block boundary after 999 words
// and every 1000 with its hold, the 5 s idle timeout) or Easycomm II (core easycomm.hpp through
// the app: queries, set-point moves, jogs MU/MD/ML/MR, stop, RESET, park). Board booted with a
// stored plan O (board_rig.hpp).
// Input: byte 0 bit 0 set = the RTC is not valid at boot. Then chunks: a control byte c, then
// (c & 63) + 1 bytes fed to the port, then the board runs for 1 ms / 50 ms / 1.2 s / 6 s
// (c >> 6).
// Properties: those of board_rig.hpp (stored plan O or an acknowledged one, RAM = EEPROM, no
// step with the drivers off, drivers off at rest), the axes inside the board's mount but in a
// pass, and: a stream of Easycomm text only (no 00,
// 01 or 8-bit byte) gets only Easycomm reply lines back: "AZa EL e", "AZa", "ELe" with one
// decimal, or "VElazo-0.1.0", each ended by LF.
#include <string>
#include <vector>

#include "board_rig.hpp"

using namespace lazo;

namespace {

bool number_1dp(const std::string& s, std::size_t& i) {
  if (i < s.size() && s[i] == '-') ++i;
  const std::size_t d0 = i;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  if (i == d0 || i + 1 >= s.size() || s[i] != '.' || s[i + 1] < '0' || s[i + 1] > '9') return false;
  i += 2;
  return true;
}

bool easycomm_reply(const std::string& l) {
  if (l == std::string("VE") + fw::kFirmwareVersionText) return true;
  std::size_t i = 2;
  if (l.rfind("AZ", 0) == 0) {
    if (!number_1dp(l, i)) return false;
    if (i == l.size()) return true;
    if (l.compare(i, 3, " EL") != 0) return false;
    i += 3;
    return number_1dp(l, i) && i == l.size();
  }
  return l.rfind("EL", 0) == 0 && number_1dp(l, i) && i == l.size();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > 16384) return 0;
  fuzz::BoardRig rig((data[0] & 1u) == 0);
  bool text_only = true;
  std::size_t i = 1;
  while (i < size) {
    const std::uint8_t c = data[i++];
    const std::size_t n = std::min<std::size_t>((c & 63u) + 1u, size - i);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint8_t b = data[i + k];
      if (b == 0 || b == 1 || b >= 0x80) text_only = false;
    }
    rig.board->feed_input(data + i, n);
    i += n;
    static const std::int64_t kRun[4] = {1'000, 50'000, 1'200'000, 6'000'000};
    rig.run(kRun[c >> 6], c >> 6 >= 2 ? 10'000 : 1'000);
    // The board's mount bounds every move but homing: Easycomm sets, jogs, parks and
    // a labosat-v1 replay never take an axis outside its soft limits (a native pass's executor
    // keeps the plan's, which are the mount's).
    const fw::TrackerState st = rig.tracker->state();
    if (st != fw::TrackerState::kHoming && st != fw::TrackerState::kTracking) {
      for (int a = 0; a < 2; ++a) {
        const AxisConfig& ax = rig.tracker->mount().axis[a];
        const double deg = static_cast<double>(rig.tracker->position()[a]) * ax.deg_per_microstep();
        FUZZ_CHECK(deg >= ax.min_deg - ax.deg_per_microstep() &&
                   deg <= ax.max_deg + ax.deg_per_microstep());
      }
    }
  }
  rig.run(100'000);
  if (text_only) {
    std::string line;
    for (std::uint8_t b : rig.out) {
      if (b != '\n') {
        line.push_back(static_cast<char>(b));
        continue;
      }
      if (!easycomm_reply(line)) {
        std::fprintf(stderr, "lazo fuzz: not an Easycomm reply: \"%s\"\n", line.c_str());
        FUZZ_CHECK(easycomm_reply(line));
      }
      line.clear();
    }
    FUZZ_CHECK(line.empty());  // a reply is one whole line
  }
  rig.check_reboot();
  return 0;
}
