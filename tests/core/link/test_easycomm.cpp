// Easycomm II parser/responder (core/link/include/lazo/link/easycomm.hpp). The wire strings marked
// "Hamlib 4.5.4" are what Hamlib 4.5.4 (Debian's rotctl -m 202) was recorded writing to a
// pty (models 202/204); "master" is the split query of Hamlib since Dec 2023; PREDICT's line
// is its documented printf format.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "lazo/link/easycomm.hpp"

using namespace lazo::easycomm;

namespace {

std::vector<Request> feed_all(Parser& p, const std::string& bytes) {
  std::vector<Request> out;
  std::size_t off = 0;
  while (off < bytes.size()) {
    Request r;
    bool ready = false;
    off += p.feed(bytes.data() + off, bytes.size() - off, &r, &ready);
    if (ready) out.push_back(r);
  }
  return out;
}

std::vector<Request> feed_all(const std::string& bytes) {
  Parser p;
  return feed_all(p, bytes);
}

std::string reply(const Request& r, Position pos = {123.44, 45.56}, const char* ve = "lazo-0.1") {
  char buf[kMaxReplyBytes];
  const std::size_t n = format_reply(r, pos, ve, buf, sizeof buf);
  return std::string(buf, n);
}

}  // namespace

TEST(Easycomm, HamlibCombinedQueryGetsOneLineWithBothAxes) {
  const auto rs = feed_all("AZ EL \n");  // Hamlib 4.5.4 get_position
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_TRUE(rs[0].query_az);
  EXPECT_TRUE(rs[0].query_el);
  EXPECT_FALSE(rs[0].set_az || rs[0].set_el);
  EXPECT_EQ(reply(rs[0]), "AZ123.4 EL45.6\n");
}

TEST(Easycomm, HamlibMasterSplitQueriesGetOneAxisEach) {
  const auto rs = feed_all("AZ\nEL\n");
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_EQ(reply(rs[0]), "AZ123.4\n");
  EXPECT_EQ(reply(rs[1]), "EL45.6\n");
}

TEST(Easycomm, HamlibSetPositionIsASetWithNoReply) {
  const auto rs = feed_all("AZ200.5 EL30.2\n");  // Hamlib 4.5.4 for P 200.5 30.25
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_TRUE(rs[0].set_az);
  EXPECT_TRUE(rs[0].set_el);
  EXPECT_DOUBLE_EQ(rs[0].az_deg, 200.5);
  EXPECT_DOUBLE_EQ(rs[0].el_deg, 30.2);
  EXPECT_FALSE(rs[0].query_az || rs[0].query_el);
  EXPECT_EQ(reply(rs[0]), "");
}

TEST(Easycomm, EitherAxisMayBeSetAlone) {
  const auto rs = feed_all("AZ10\nEL-2.5\n");
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_TRUE(rs[0].set_az);
  EXPECT_FALSE(rs[0].set_el);
  EXPECT_DOUBLE_EQ(rs[0].az_deg, 10.0);
  EXPECT_TRUE(rs[1].set_el);
  EXPECT_FALSE(rs[1].set_az);
  EXPECT_DOUBLE_EQ(rs[1].el_deg, -2.5);
}

TEST(Easycomm, StopParkVersion) {
  const auto rs = feed_all(
      "SA SE \nPARK\nVE\nSA\n");  // Hamlib 4.5.4: S -> "SA SE \n", K -> "PARK\n"
  ASSERT_EQ(rs.size(), 4u);
  EXPECT_TRUE(rs[0].stop_az);
  EXPECT_TRUE(rs[0].stop_el);
  EXPECT_EQ(reply(rs[0]), "");
  EXPECT_TRUE(rs[1].park);
  EXPECT_EQ(reply(rs[1]), "");
  EXPECT_TRUE(rs[2].version);
  EXPECT_EQ(reply(rs[2]), "VElazo-0.1\n");
  EXPECT_TRUE(rs[3].stop_az);
  EXPECT_FALSE(rs[3].stop_el);
}

// Hamlib 4.5.4, rotctl -m 202 (observed on a pty): `M 2 50` -> "MU\n", `M 4 50` -> "MD\n",
// `M 8 50` -> "ML\n", `M 16 50` -> "MR\n" (the speed is not sent), `R 1` -> "RESET\n". No reply.
TEST(Easycomm, HamlibMovesAndResetAreRequestsWithNoReply) {
  const auto rs = feed_all("MU\nMD\nML\nMR\nRESET\nmu mr\nMX\n");
  ASSERT_EQ(rs.size(), 7u);
  EXPECT_TRUE(rs[0].move_up && !rs[0].move_down && !rs[0].move_left && !rs[0].move_right);
  EXPECT_TRUE(rs[1].move_down && !rs[1].move_up);
  EXPECT_TRUE(rs[2].move_left && !rs[2].move_right);
  EXPECT_TRUE(rs[3].move_right && !rs[3].move_left);
  EXPECT_TRUE(rs[4].reset && !rs[4].park);
  EXPECT_TRUE(rs[5].move_up && rs[5].move_right);
  EXPECT_FALSE(rs[6].any_action());  // an unknown token is counted, nothing else
  EXPECT_EQ(rs[6].ignored_tokens, 1);
  for (const Request& r : rs) EXPECT_EQ(reply(r), "");
}

TEST(Easycomm, EasycommOneLineAndPredictCrLfAreSetsWithFieldsIgnored) {
  // Hamlib's Easycomm I (model 201) line and PREDICT's "AZ%3.1f EL%3.1f \r\n".
  const auto rs = feed_all("AZ200.5 EL30.2 UP000 XXX DN000 XXX\nAZ 12.0\r\nAZ359.9 EL0.1 \r\n");
  ASSERT_EQ(rs.size(), 3u);
  EXPECT_TRUE(rs[0].set_az && rs[0].set_el);
  EXPECT_EQ(rs[0].ignored_tokens, 4);
  // "AZ 12.0": a query of AZ, then an unknown token (values never follow a blank).
  EXPECT_TRUE(rs[1].query_az);
  EXPECT_EQ(rs[1].ignored_tokens, 1);
  EXPECT_TRUE(rs[2].set_az && rs[2].set_el);
  EXPECT_DOUBLE_EQ(rs[2].az_deg, 359.9);
  EXPECT_DOUBLE_EQ(rs[2].el_deg, 0.1);
}

TEST(Easycomm, CommaDecimalsAndLowerCaseAreAccepted) {
  const auto rs = feed_all("AZ174,4 EL46,0\naz10.5 el20\n");  // Gpredict's comma-locale form
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_DOUBLE_EQ(rs[0].az_deg, 174.4);
  EXPECT_DOUBLE_EQ(rs[0].el_deg, 46.0);
  EXPECT_DOUBLE_EQ(rs[1].az_deg, 10.5);
  EXPECT_DOUBLE_EQ(rs[1].el_deg, 20.0);
}

TEST(Easycomm, BadValuesAreCountedNotApplied) {
  const auto rs = feed_all("AZ12x EL1.2.3\nAZ+5 EL.5\n");
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_FALSE(rs[0].set_az || rs[0].set_el);
  EXPECT_EQ(rs[0].bad_values, 2);
  EXPECT_FALSE(rs[0].any_action());
  EXPECT_EQ(reply(rs[0]), "");
  EXPECT_TRUE(rs[1].set_az);
  EXPECT_DOUBLE_EQ(rs[1].az_deg, 5.0);
  EXPECT_TRUE(rs[1].set_el);
  EXPECT_DOUBLE_EQ(rs[1].el_deg, 0.5);
}

TEST(Easycomm, ByteAtATimeEqualsOneChunkAndLinesStaySeparate) {
  const std::string stream = "AZ EL \nAZ100.0 EL20.0\r\n\r\n\nAZ\nEL\nSA SE \nPARK\nVE\n";
  const auto whole = feed_all(stream);
  Parser p;
  std::vector<Request> bytewise;
  for (char c : stream) {
    Request r;
    bool ready = false;
    EXPECT_EQ(p.feed(&c, 1, &r, &ready), 1u);
    if (ready) bytewise.push_back(r);
  }
  ASSERT_EQ(whole.size(), 7u);  // blank lines and the CR of CR LF are no requests
  ASSERT_EQ(bytewise.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i)
    EXPECT_EQ(reply(whole[i]), reply(bytewise[i])) << i;
  // Each request answers in its own single line: one write per reply.
  EXPECT_EQ(reply(whole[0]), "AZ123.4 EL45.6\n");
  EXPECT_EQ(reply(whole[2]), "AZ123.4\n");
  EXPECT_EQ(reply(whole[3]), "EL45.6\n");
}

TEST(Easycomm, PartialLineIsKeptAcrossFeeds) {
  Parser p;
  Request r;
  bool ready = true;
  EXPECT_EQ(p.feed("AZ12", 4, &r, &ready), 4u);
  EXPECT_FALSE(ready);
  EXPECT_EQ(p.feed("3.4 EL5\nAZ", 10, &r, &ready), 8u);  // stops after the first line
  ASSERT_TRUE(ready);
  EXPECT_DOUBLE_EQ(r.az_deg, 123.4);
  EXPECT_DOUBLE_EQ(r.el_deg, 5.0);
  p.reset();  // the "AZ" left in the caller's buffer is fed again by the caller; reset drops a
              // partial line
  EXPECT_EQ(p.feed("EL\n", 3, &r, &ready), 3u);
  ASSERT_TRUE(ready);
  EXPECT_TRUE(r.query_el);
  EXPECT_FALSE(r.query_az);
}

TEST(Easycomm, OverlongLineIsDiscardedAndTheNextOneParses) {
  const std::string junk(kMaxLineBytes + 10, 'X');
  const auto rs = feed_all(junk + "\nAZ EL\n");
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_TRUE(rs[0].too_long);
  EXPECT_FALSE(rs[0].any_action());
  EXPECT_EQ(reply(rs[0]), "");
  EXPECT_EQ(reply(rs[1]), "AZ123.4 EL45.6\n");
  // Exactly kMaxLineBytes is still a line.
  const std::string pad(kMaxLineBytes - 6, ' ');
  const auto ok = feed_all("AZ1 EL" + pad + "\n");
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_FALSE(ok[0].too_long);
  EXPECT_TRUE(ok[0].query_el);
}

TEST(Easycomm, SetAndQueryOfOneAxisOnOneLineSets) {
  const auto rs = feed_all("AZ10 AZ\n");
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_TRUE(rs[0].set_az);
  EXPECT_FALSE(rs[0].query_az);
  EXPECT_EQ(reply(rs[0]), "");
}

TEST(Easycomm, TenthsAreRoundedHalfAwayFromZero) {
  struct Case {
    double v;
    const char* s;
  };
  for (const Case& c :
       {Case{0.0, "0.0"}, Case{-0.04, "0.0"}, Case{-0.05, "-0.1"}, Case{30.25, "30.3"},
        Case{30.24, "30.2"}, Case{359.96, "360.0"}, Case{-10.55, "-10.6"}, Case{450.0, "450.0"},
        Case{-180.0, "-180.0"}, Case{123456789.04, "123456789.0"}}) {
    char buf[32];
    const std::size_t n = format_tenths(c.v, buf, sizeof buf);
    EXPECT_EQ(std::string(buf, n), c.s) << c.v;
  }
  char buf[4];
  EXPECT_EQ(format_tenths(123.4, buf, sizeof buf), 0u);  // "123.4" needs 5
  EXPECT_EQ(format_tenths(1e9, buf, sizeof buf), 0u);
  EXPECT_EQ(format_tenths(std::numeric_limits<double>::quiet_NaN(), buf, sizeof buf), 0u);
}

TEST(Easycomm, ReplyNeverCut) {
  Request q;
  q.query_az = q.query_el = true;
  char buf[10];
  EXPECT_EQ(format_reply(q, {123.4, 45.6}, "x", buf, sizeof buf), 0u);  // needs 15
  char big[16];
  EXPECT_EQ(format_reply(q, {123.4, 45.6}, "x", big, sizeof big), 15u);
  EXPECT_EQ(std::string(big), "AZ123.4 EL45.6\n");
  EXPECT_EQ(format_reply(q, {-12.34, -0.01}, "x", big, sizeof big), 14u);
  EXPECT_EQ(std::string(big), "AZ-12.3 EL0.0\n");
}

TEST(Easycomm, FirstByteSeparatesProtocols) {
  EXPECT_EQ(classify_first_byte(0x01), FirstByte::kLegacyUpload);
  EXPECT_EQ(classify_first_byte(0x89), FirstByte::kNativeBinary);  // lazo plan magic
  EXPECT_EQ(classify_first_byte(0xFF), FirstByte::kNativeBinary);
  for (char c : std::string("AEPSVaepsv \r\n\t"))
    EXPECT_EQ(classify_first_byte(static_cast<std::uint8_t>(c)), FirstByte::kEasycomm) << c;
  for (int b : {0x00, 0x02, 0x1B, int{'0'}, int{'9'}, int{'+'}, int{'-'}, 0x7F})
    EXPECT_EQ(classify_first_byte(static_cast<std::uint8_t>(b)), FirstByte::kOther) << b;
  // No byte is two protocols at once.
  int counts[4] = {0, 0, 0, 0};
  for (int b = 0; b < 256; ++b)
    ++counts[static_cast<int>(classify_first_byte(static_cast<std::uint8_t>(b)))];
  EXPECT_EQ(counts[0] + counts[1] + counts[2] + counts[3], 256);
  EXPECT_EQ(counts[1], 1);
  EXPECT_EQ(counts[2], 128);
  EXPECT_EQ(counts[0], 52 + 4);
}
