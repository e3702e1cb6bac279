// Host regressions of bugs found by the fuzz targets (tests/fuzz, docs/reliability.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "lazo/host/io/board_link.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/transport.hpp"
#include "lazo/link/link.hpp"

using namespace lazo;
using namespace lazo::host;

// fuzz_omm_xml: an OBJECT_ID of 9 bytes with 4 invalid UTF-8 bytes was written as U+FFFD each
// (17 bytes) and lazo refused the file it had written ("expected at most 15 characters"). The
// writers now put '?' for every byte of a designator that is not printable ASCII.
TEST(FuzzRegression, OmmWritersKeepADamagedDesignatorReadable) {
  ElementSet e;
  e.norad_id = 25544;
  std::strcpy(e.name, "ISS (ZARYA)");
  std::strcpy(e.intl_designator, "\xCF\xC6\xC6\xC6-067A");
  e.epoch = Instant::from_unix_s(1'661'196'000);
  e.mean_motion_rev_day = 15.5;
  const std::vector<ElementSet> sets = {e};
  for (const auto& [format, text] :
       {std::pair{"csv", format_omm_csv(sets)}, std::pair{"json", format_omm_json(sets)},
        std::pair{"xml", format_omm_xml(sets)}}) {
    std::vector<ElementSet> back;
    ASSERT_NO_THROW(back = read_elements_text(text, format)) << format;
    ASSERT_EQ(back.size(), 1u);
    EXPECT_STREQ(back[0].intl_designator, "?\?\?\?-067A") << format;  // (escaped: no trigraph)
  }
}

// fuzz_elements, after the TLE reader began refusing control and non-ASCII bytes in columns
// 10-17: an OMM OBJECT_ID "1998-0\x9A7A" written as a TLE put the raw byte into the designator
// columns and lazo refused the TLE it had written. The TLE writer now puts '?' there too.
TEST(FuzzRegression, TleWriterKeepsADamagedDesignatorReadable) {
  ElementSet e;
  e.norad_id = 25544;
  std::strcpy(e.intl_designator,
              "1998-0\x9A"
              "7A");
  e.epoch = Instant::from_unix_s(1'661'196'000);
  e.mean_motion_rev_day = 15.5;
  const std::vector<ElementSet> sets = {e};
  std::vector<ElementSet> back;
  ASSERT_NO_THROW(back = read_elements_text(format_tle_text(sets), "tle"));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_STREQ(back[0].intl_designator, "980?7A");
}

// fuzz_elements (found by the CI fuzz smoke): an OMM name holding a line break (legal in
// OMM XML) was written raw as a TLE name line, so lazo's own TLE file had a stray line and was no
// longer detected as a TLE. The writer puts '?' for CR and LF; a name the reader would take for
// line 1 or 2, or whose "0 " it strips, is written in the "0 NAME" form and reads back as itself.
TEST(FuzzRegression, TleNameLinesKeepTheFileATleAndReadBack) {
  ElementSet e;
  e.norad_id = 25544;
  std::strcpy(e.intl_designator, "98067A");
  e.epoch = Instant::from_unix_s(1'661'196'000);
  e.mean_motion_rev_day = 15.5;
  const std::pair<const char*, const char*> cases[] = {
      {"ISS (Z\n  \"OBJECT_ID\": \"199", "ISS (Z?  \"OBJECT_ID\": \"199"},
      {"A\r\nB", "A??B"},
      {"1 STRAY", "1 STRAY"},
      {"2 STRAY", "2 STRAY"},
      {"0 ZERO", "0 ZERO"},
      {"<NORAD_CAT_ID>25544<",
       "<NORAD_CAT_ID>25544<"},  // 10-minute run of fuzz_elements, 01:00 UTC
      {"[ISS]", "[ISS]"},
      {"{ISS}", "{ISS}"},
      {"OBJECT_NAME,OBJECT_ID,EPOCH,MEAN_MOTION", "OBJECT_NAME,OBJECT_ID,EPOCH,MEAN_MOTION"},
      {"ISS", "ISS"}};
  for (const auto& [name, read_back] : cases) {
    std::strcpy(e.name, name);
    const std::string text = format_tle_text(std::vector<ElementSet>{e});
    EXPECT_EQ(detect_element_format(text), ElementFormat::kTle) << text;
    std::vector<ElementSet> back;
    ASSERT_NO_THROW(back = read_elements_text(text, "tle")) << text;
    ASSERT_EQ(back.size(), 1u) << text;
    EXPECT_STREQ(back[0].name, read_back) << text;
  }
}

// fuzz_host_link: a board answering PLAN_DATA "ok" with a next offset that is not the end of
// the chunk just sent (here 0xFFFFFFFF) made BoardSession::upload jump past the data (progress
// 4294967295 of 3000 bytes) and go on to the commit. It is now a RuntimeError naming both
// offsets, one line (lazo upload exits 1).
namespace {

// A scripted board: answers each request frame with respond(frame).
class ScriptedBoard : public Transport {
 public:
  explicit ScriptedBoard(std::function<std::vector<std::uint8_t>(const LinkFrame&)> respond)
      : respond_(std::move(respond)) {}
  void write_all(const std::uint8_t* data, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i) {
      if (rx_.push(data[i]) != LinkReceiver::Result::kFrame) continue;
      const LinkFrame& f = rx_.frame();
      const std::vector<std::uint8_t> p = respond_(f);
      std::uint8_t w[kLinkMaxEncoded];
      const std::size_t m = link_build_frame(static_cast<std::uint8_t>(f.type | kLinkResponseBit),
                                             f.seq, p.data(), p.size(), w);
      pending_.push_back(0);
      pending_.insert(pending_.end(), w, w + m);
    }
  }
  std::size_t read_some(std::uint8_t* buf, std::size_t cap, std::int64_t) override {
    if (pending_.empty()) throw RuntimeError("scripted board: connection closed");
    const std::size_t n = std::min(cap, pending_.size());
    std::memcpy(buf, pending_.data(), n);
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
  void discard_input() override { pending_.clear(); }
  [[nodiscard]] const std::string& name() const override { return name_; }

 private:
  std::function<std::vector<std::uint8_t>(const LinkFrame&)> respond_;
  LinkReceiver rx_;
  std::vector<std::uint8_t> pending_;
  std::string name_ = "scripted";
};

}  // namespace

TEST(FuzzRegression, UploadRefusesADataAcknowledgementBeyondTheChunk) {
  const std::vector<std::uint8_t> plan(3000, 0x5A);
  int data_frames = 0;
  ScriptedBoard board([&](const LinkFrame& f) {
    std::vector<std::uint8_t> p(5, 0);  // status ok, u32
    if (f.type == static_cast<std::uint8_t>(LinkType::kPlanData)) {
      ++data_frames;
      link_put_u32(p.data() + 1, 0xFFFFFFFFu);
    }
    return p;
  });
  BoardSession s(board);
  std::size_t seen = 0;
  try {
    (void)s.upload(plan, PlanKind::kNative,
                   [&](std::size_t done, std::size_t) { seen = std::max(seen, done); });
    FAIL() << "an acknowledgement past the plan was accepted";
  } catch (const RuntimeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("next offset 4294967295, expected 224"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_EQ(data_frames, 1);
  EXPECT_LE(seen, plan.size());
}

// fuzz_host_link (UBSan): a TIME_GET answer of -9223371989610135553 us made the clock offset
// board - host overflow int64 (lazo upload's and lazo board sync's clock sync; lazo board status
// did the same with STATUS). A board clock beyond +-2^62 us is now a RuntimeError, one line.
TEST(FuzzRegression, ClockSyncRefusesABoardClockThatWouldOverflow) {
  ScriptedBoard board([&](const LinkFrame& f) {
    std::vector<std::uint8_t> p(1, 0);
    if (f.type == static_cast<std::uint8_t>(LinkType::kTimeGet)) {
      p.resize(10);
      link_put_i64(p.data() + 1, -9223371989610135553LL);
      p[9] = 1;
    }
    return p;
  });
  BoardSession s(board);
  try {
    (void)s.sync_clock(2);
    FAIL() << "an impossible board clock was accepted";
  } catch (const RuntimeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the board clock reads -9223371989610135553 us, not a time"),
              std::string::npos)
        << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}
