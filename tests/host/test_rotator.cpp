// lazo::host rotators: the rotctld extended-reply parser on the replies recorded from Hamlib
// 4.5.4 (Debian's build, and this file's own run), and the client against a live
// `rotctld -m 1`, measuring the dummy's slew rate that the track tests rely on.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "lazo/host/io/errors.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "tools/rotctld_process.hpp"

using lazo::host::parse_rotctld_reply;
using lazo::host::RotctldReply;

TEST(RotctldReply, ParsesTheExtendedRepliesOfHamlib454) {
  RotctldReply r;
  ASSERT_TRUE(parse_rotctld_reply("get_pos:\nAzimuth: 9.62\nElevation: 9.62\nRPRT 0\n", &r));
  EXPECT_EQ(r.echo, "get_pos");
  EXPECT_EQ(r.rprt, 0);
  ASSERT_NE(r.find("Azimuth"), nullptr);
  EXPECT_EQ(*r.find("Azimuth"), "9.62");
  EXPECT_EQ(*r.find("Elevation"), "9.62");
  ASSERT_TRUE(parse_rotctld_reply("set_pos: 90 95\nRPRT -1\n", &r));
  EXPECT_EQ(r.echo, "set_pos");
  EXPECT_EQ(r.rprt, -1);
  EXPECT_STREQ(lazo::host::hamlib_error_name(r.rprt), "EINVAL");
  // As rotctld -m 1 -T 127.0.0.1 answers "+\dump_state" (Hamlib 4.5.4).
  ASSERT_TRUE(parse_rotctld_reply(
      "dump_state:\nrotctld Protocol Ver: 1\nRotor Model: 1\nMinimum Azimuth: -180.000000\n"
      "Maximum Azimuth: 450.000000\nMinimum Elevation: 0.000000\nMaximum Elevation: 90.000000\n"
      "South Zero: 0\nrot_type=AzEl\ndone\nRPRT 0\n",
      &r));
  EXPECT_EQ(*r.find("Minimum Azimuth"), "-180.000000");
  EXPECT_EQ(*r.find("Maximum Elevation"), "90.000000");
  EXPECT_EQ(*r.find("rot_type"), "AzEl");
  EXPECT_NE(r.find("done"), nullptr);
}

TEST(RotctldReply, RejectsIncompleteReplies) {
  RotctldReply r;
  EXPECT_FALSE(parse_rotctld_reply("get_pos:\nAzimuth: 9.62\n", &r));        // no RPRT
  EXPECT_FALSE(parse_rotctld_reply("get_pos:\nAzimuth: 9.62\nRPRT 0", &r));  // no final LF
  EXPECT_FALSE(parse_rotctld_reply("get_pos:\nRPRT x\n", &r));
  EXPECT_FALSE(parse_rotctld_reply("RPRT 0\nAzimuth: 1\n", &r));  // text after RPRT
  EXPECT_STREQ(lazo::host::hamlib_error_name(-22), "EACCESS");
  EXPECT_STREQ(lazo::host::hamlib_error_name(-23), "?");
  EXPECT_STREQ(lazo::host::hamlib_error_name(1), "?");
}

TEST(RotctldClient, LimitsPositionAndTheDummysSlewRate) {
  lazo::test::Rotctld d;
  ASSERT_TRUE(d.up());
  auto rot = lazo::host::open_rotator(d.spec());
  EXPECT_NE(rot->describe().find("Dummy rotator"), std::string::npos) << rot->describe();
  const auto lim = rot->limits();
  EXPECT_EQ(lim.min_az_deg, -180.0);
  EXPECT_EQ(lim.max_az_deg, 450.0);
  EXPECT_EQ(lim.min_el_deg, 0.0);
  EXPECT_EQ(lim.max_el_deg, 90.0);
  const auto p0 = rot->position();
  EXPECT_EQ(p0.az_deg, 0.0);
  EXPECT_EQ(p0.el_deg, 0.0);
  // Slew towards (100, 45) and read back after ~1 s: 6 deg/s on each axis, linear.
  rot->set_position(100, 45);
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto p1 = rot->position();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate_az = p1.az_deg / dt, rate_el = p1.el_deg / dt;
  EXPECT_NEAR(rate_az, 6.0, 0.3) << "measured " << rate_az << " deg/s over " << dt << " s";
  EXPECT_NEAR(rate_el, 6.0, 0.3) << "measured " << rate_el << " deg/s";
  // Out of range: RPRT -1 -> one-line RuntimeError naming the command and EINVAL.
  try {
    rot->set_position(90, 95);
    FAIL() << "no error for el 95";
  } catch (const lazo::host::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("set_pos 90.00 95.00: RPRT -1 (EINVAL)"),
              std::string::npos)
        << e.what();
  }
  rot->stop();
  const auto s1 = rot->position();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto s2 = rot->position();
  EXPECT_NEAR(s1.az_deg, s2.az_deg, 0.011);
  EXPECT_NEAR(s1.el_deg, s2.el_deg, 0.011);
}
