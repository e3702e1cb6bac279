// The board side of the lazo native protocol: the firmware app's request handling (firmware/app
// tracker.hpp over core LinkServer) on the virtual board, booted with a stored plan O
// (board_rig.hpp). Input: records (link_stream.hpp): frames with arbitrary type / seq / payload
// (valid, damaged) and raw bytes, and events (record kind 3, argument a):
//   a % 16:  0 run 2 ms     1 run 50 ms     2 run 1.5 s    3 run 65 s (alarm, homing, pass)
//            4 HELLO        5 PLAN_BEGIN A  6 PLAN_BEGIN B  7 PLAN_DATA: the next chunk of the
//            plan begun     8 PLAN_DATA at the chunk a/16 (out of order)   9 PLAN_COMMIT
//           10 STATUS      11 START        12 ABORT        13 PARK
//           14 TIME_SET kBoot + (a/16) h   15 the same request as the previous event (repeat)
// The well-formed requests use the host's own sequence numbering, so uploads of plans A and B
// run through with duplicated, dropped, reordered and damaged frames mixed in.
// Properties (board_rig.hpp): the stored plan is always plan O or one whose commit the board
// acknowledged, RAM and EEPROM agree (a reboot loads the same plan), no step with the drivers
// off, the drivers off when nothing moves.
#include <vector>

#include "board_rig.hpp"
#include "link_stream.hpp"

using namespace lazo;

namespace {

struct Host {
  std::uint8_t seq = 0;
  std::vector<std::uint8_t> last;  // wire bytes of the last well-formed request
  const std::vector<std::uint8_t>* plan = nullptr;
  std::uint32_t next_chunk = 0;

  void request(std::vector<std::uint8_t>& out, LinkType t, const std::vector<std::uint8_t>& p) {
    seq = static_cast<std::uint8_t>(seq + 1);
    last.clear();
    fuzz::append_frame(last, static_cast<std::uint8_t>(t), seq, p.data(), p.size());
    out.insert(out.end(), last.begin(), last.end());
  }
  void begin(std::vector<std::uint8_t>& out, const std::vector<std::uint8_t>& p) {
    plan = &p;
    next_chunk = 0;
    std::vector<std::uint8_t> b(9);
    link_put_u32(b.data(), static_cast<std::uint32_t>(p.size()));
    link_put_u32(b.data() + 4, crc32(p.data(), p.size()));
    b[8] = static_cast<std::uint8_t>(PlanKind::kNative);
    request(out, LinkType::kPlanBegin, b);
  }
  void data(std::vector<std::uint8_t>& out, std::uint32_t chunk) {
    if (plan == nullptr) return;
    const std::size_t off = static_cast<std::size_t>(chunk) * kLinkPlanChunk;
    if (off >= plan->size()) return;
    const std::size_t n = std::min(kLinkPlanChunk, plan->size() - off);
    std::vector<std::uint8_t> p(4 + n);
    link_put_u32(p.data(), static_cast<std::uint32_t>(off));
    std::copy(plan->begin() + static_cast<std::ptrdiff_t>(off),
              plan->begin() + static_cast<std::ptrdiff_t>(off + n), p.begin() + 4);
    request(out, LinkType::kPlanData, p);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;  // a few hundred requests is plenty; keeps each run short
  fuzz::BoardRig rig;
  Host host;
  fuzz::StreamReader r{data, size};
  std::vector<std::uint8_t> in;
  std::uint8_t a = 0;
  int events = 0;
  for (int k; (k = fuzz::next_record(r, in, &a)) >= 0;) {
    if (k == 3) {
      if (++events > 400) break;
      switch (a % 16) {
        case 0: rig.run(2'000); break;
        case 1: rig.run(50'000); break;
        case 2: rig.run(1'500'000, 5'000); break;
        case 3: rig.run(65'000'000, 20'000); break;
        case 4: host.request(in, LinkType::kHello, {1, 0, 0, 1, 0, 0}); break;
        case 5: host.begin(in, fuzz::plan_a()); break;
        case 6: host.begin(in, fuzz::plan_b()); break;
        case 7: host.data(in, host.next_chunk++); break;
        case 8: host.data(in, static_cast<std::uint32_t>(a / 16)); break;
        case 9: host.request(in, LinkType::kPlanCommit, {}); break;
        case 10: host.request(in, LinkType::kStatus, {}); break;
        case 11: host.request(in, LinkType::kStart, {}); break;
        case 12: host.request(in, LinkType::kAbort, {}); break;
        case 13: host.request(in, LinkType::kPark, {}); break;
        case 14: {
          std::vector<std::uint8_t> p(8);
          link_put_i64(p.data(), (fuzz::kBoardBoot +
                                  static_cast<std::int64_t>(a / 16) * 3600 * kMicrosPerSecond)
                                     .utc_us);
          host.request(in, LinkType::kTimeSet, p);
          break;
        }
        default: in.insert(in.end(), host.last.begin(), host.last.end()); break;
      }
    }
    if (!in.empty()) {
      rig.board->feed_input(in.data(), in.size());
      in.clear();
      rig.run(20'000);
    }
  }
  rig.run(200'000);
  rig.check_reboot();
  return 0;
}
