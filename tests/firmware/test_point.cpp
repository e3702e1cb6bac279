// POINT (docs/protocol.md 2.3): the board's axes to given axis angles over the native link, at
// the microstep. Its bytes (request, answer, refusal, the STATUS mount block) against the
// documented layout; the firmware's move and refusals in process on the virtual board; and the
// host rotator (lazo:DEVICE, lazo-tcp:HOST:PORT) against a lazo-board process.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "board_runner.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "lazo/link/link.hpp"
#include "link_rig.hpp"
#include "tools/cli_runner.hpp"

namespace lazo {
namespace {

using test::Rig;
constexpr double kUstep = 0.05625;  // the board's default mount: 400 x 16 per turn

std::vector<std::uint8_t> point_payload(std::int32_t a0, std::int32_t a1) {
  LinkPoint p;
  p.axis_udeg[0] = a0;
  p.axis_udeg[1] = a1;
  std::vector<std::uint8_t> out(kLinkPointBytes);
  link_encode_point(p, out.data());
  return out;
}

// ---- bytes
// ---------------------------------------------------------------------------------------

TEST(Point, BytesAsDocumented) {
  EXPECT_EQ(static_cast<int>(LinkType::kPoint), 0x23);
  EXPECT_STREQ(to_string(LinkType::kPoint), "POINT");
  EXPECT_EQ(static_cast<int>(LinkStatus::kOutsideLimits), 18);
  EXPECT_EQ(kCapPoint, 1u << 6);
  // request: two i32 LE, 1e-6 deg; INT32_MIN: the axis stays
  const std::vector<std::uint8_t> req = point_payload(-100'000'000, kLinkNoAngle);
  EXPECT_EQ(req, (std::vector<std::uint8_t>{0x00, 0x1F, 0x0A, 0xFA, 0x00, 0x00, 0x00, 0x80}));
  const LinkPoint back = link_decode_point(req.data());
  EXPECT_EQ(back.axis_udeg[0], -100'000'000);
  EXPECT_EQ(back.axis_udeg[1], kLinkNoAngle);
  // answer: i32 microsteps x 2, then i32 1e-6 deg x 2
  LinkPointTarget t;
  t.usteps[0] = -1778;
  t.usteps[1] = 356;
  t.udeg[0] = -100'012'500;
  t.udeg[1] = 20'025'000;
  std::uint8_t tb[kLinkPointTargetBytes];
  link_encode_point_target(t, tb);
  EXPECT_EQ(link_get_u32(tb), static_cast<std::uint32_t>(-1778));
  EXPECT_EQ(link_get_u32(tb + 4), 356u);
  EXPECT_EQ(link_get_u32(tb + 8), static_cast<std::uint32_t>(-100'012'500));
  EXPECT_EQ(link_get_u32(tb + 12), 20'025'000u);
  const LinkPointTarget tt = link_decode_point_target(tb);
  EXPECT_EQ(tt.usteps[0], -1778);
  EXPECT_EQ(tt.udeg[1], 20'025'000);
  // refusal: u8 axis, u8 position, i32 min, i32 max
  const LinkPointRefusal r{1, 0, 0, 90'000'000};
  std::uint8_t rb[kLinkPointRefusalBytes];
  link_encode_point_refusal(r, rb);
  EXPECT_EQ(rb[0], 1);
  EXPECT_EQ(rb[1], 0);
  EXPECT_EQ(link_get_u32(rb + 2), 0u);
  EXPECT_EQ(link_get_u32(rb + 6), 90'000'000u);
  const LinkPointRefusal rr = link_decode_point_refusal(rb);
  EXPECT_EQ(rr.axis, 1);
  EXPECT_EQ(rr.max_udeg, 90'000'000);
  // the STATUS mount block: min0 max0 min1 max1 (i32), microstep0 microstep1 (u32, 1e-9 deg)
  LinkMountStatus m;
  m.min_udeg[0] = -270'000'000;
  m.max_udeg[0] = 270'000'000;
  m.min_udeg[1] = 0;
  m.max_udeg[1] = 90'000'000;
  m.microstep_ndeg[0] = m.microstep_ndeg[1] = 56'250'000;
  std::uint8_t mb[kLinkStatusMountBytes];
  link_encode_status_mount(m, mb);
  EXPECT_EQ(kLinkStatusMountOffset, 120u);
  EXPECT_EQ(link_get_u32(mb), static_cast<std::uint32_t>(-270'000'000));
  EXPECT_EQ(link_get_u32(mb + 4), 270'000'000u);
  EXPECT_EQ(link_get_u32(mb + 8), 0u);
  EXPECT_EQ(link_get_u32(mb + 12), 90'000'000u);
  EXPECT_EQ(link_get_u32(mb + 16), 56'250'000u);
  EXPECT_EQ(link_get_u32(mb + 20), 56'250'000u);
  const LinkMountStatus mm = link_decode_status_mount(mb);
  EXPECT_EQ(mm.min_udeg[0], -270'000'000);
  EXPECT_EQ(mm.microstep_ndeg[1], 56'250'000u);
}

// ---- the firmware, in process ------------------------------------------------------------------

// Polls until the move ends (or 60 s of board time).
void settle(Rig& r) {
  for (int i = 0; i < 60'000 && r.tracker->state() == fw::TrackerState::kSlewing; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
  }
}

TEST(Point, MovesToTheMicrostepOfTheAxisAnglesAndAnswersWhere) {
  Rig r;
  LinkClient c;
  std::vector<std::uint8_t> body;
  // 7 microsteps (0.39375 deg: no Easycomm set point, one decimal, can ask for it), and an
  // azimuth of 200 deg, which Easycomm would take the shorter way round, to -160.
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(200'000'000, 393'750), &body),
            LinkStatus::kOk);
  ASSERT_EQ(body.size(), kLinkPointTargetBytes);
  const LinkPointTarget t = link_decode_point_target(body.data());
  EXPECT_EQ(t.usteps[0], 3556);  // 200 / 0.05625 = 3555.6
  EXPECT_EQ(t.usteps[1], 7);
  EXPECT_EQ(t.udeg[0], 200'025'000);
  EXPECT_EQ(t.udeg[1], 393'750);
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
  settle(r);
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kNoPlan);  // back where the move began
  EXPECT_EQ(r.tracker->position()[0], 3556);
  EXPECT_EQ(r.tracker->position()[1], 7);
  // the motors moved as counted (the elevation from where the board booted)
  EXPECT_EQ(r.board->motor_position(0), 3556);
  // One axis only: the other stays; a negative azimuth is the angle itself too.
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(-10'012'500, kLinkNoAngle), &body),
            LinkStatus::kOk);
  settle(r);
  EXPECT_EQ(r.tracker->position()[0], -178);
  EXPECT_EQ(r.tracker->position()[1], 7);
  // STATUS: the position, and the mount block the host converts it with.
  ASSERT_EQ(r.request(c, LinkType::kStatus, {}, &body), LinkStatus::kOk);
  ASSERT_EQ(body.size(), kLinkStatusMountOffset + kLinkStatusMountBytes);
  EXPECT_EQ(link_decode_status(body.data()).position_usteps[0], -178);
  const LinkMountStatus m = link_decode_status_mount(body.data() + kLinkStatusMountOffset);
  EXPECT_EQ(m.min_udeg[0], -270'000'000);
  EXPECT_EQ(m.max_udeg[0], 270'000'000);
  EXPECT_EQ(m.min_udeg[1], 0);
  EXPECT_EQ(m.max_udeg[1], 90'000'000);
  EXPECT_EQ(m.microstep_ndeg[0], 56'250'000u);
  EXPECT_EQ(m.microstep_ndeg[1], 56'250'000u);
  // HELLO says the board has POINT.
  ASSERT_EQ(r.request(c, LinkType::kHello, {1, 0, 0, 0, 0, 0}, &body), LinkStatus::kOk);
  EXPECT_NE(link_decode_hello(body.data()).capabilities & kCapPoint, 0u);
}

TEST(Point, RefusesOutsideTheSoftLimitsAndMalformedRequests) {
  Rig r;
  LinkClient c;
  std::vector<std::uint8_t> body;
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(10'000'000, 90'000'001), &body),
            LinkStatus::kOutsideLimits);
  ASSERT_EQ(body.size(), kLinkPointRefusalBytes);
  LinkPointRefusal f = link_decode_point_refusal(body.data());
  EXPECT_EQ(f.axis, 1);
  EXPECT_EQ(f.position, 0);
  EXPECT_EQ(f.min_udeg, 0);
  EXPECT_EQ(f.max_udeg, 90'000'000);
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(-270'000'001, kLinkNoAngle), &body),
            LinkStatus::kOutsideLimits);
  f = link_decode_point_refusal(body.data());
  EXPECT_EQ(f.axis, 0);
  EXPECT_EQ(f.min_udeg, -270'000'000);
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kNoPlan);  // nothing moved
  EXPECT_EQ(r.tracker->position()[0], 0);
  EXPECT_EQ(r.request(c, LinkType::kPoint, point_payload(kLinkNoAngle, kLinkNoAngle)),
            LinkStatus::kBadRequest);
  EXPECT_EQ(r.request(c, LinkType::kPoint, {1, 2, 3, 4}), LinkStatus::kBadRequest);
  // the limits themselves are inside
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(270'000'000, 90'000'000), &body),
            LinkStatus::kOk);
  EXPECT_EQ(link_decode_point_target(body.data()).usteps[0], 4800);
  EXPECT_EQ(link_decode_point_target(body.data()).usteps[1], 1600);
}

// A POINT during a set-point move: the newer target, once the queued steps have landed.
TEST(Point, ASecondPointDuringTheMoveGoesToTheNewTarget) {
  Rig r;
  LinkClient c;
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(90'000'000, 45'000'000)), LinkStatus::kOk);
  for (int i = 0; i < 300; ++i) {  // 0.3 s into the move
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
  }
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(-45'000'000, 10'012'500)),
            LinkStatus::kOk);
  settle(r);
  EXPECT_EQ(r.tracker->position()[0], -800);
  EXPECT_EQ(r.tracker->position()[1], 178);
}

// POINTs in quick succession (lazo align's jogs over the native link): the second waits for a
// queued step, the third finds the queue empty between two slow steps of the ramp and starts at
// once. The axes must end at the third; the one waiting is older and is dropped.
TEST(Point, APointWaitingForQueuedStepsIsDroppedByANewerOneThatStarts) {
  Rig r;
  LinkClient c;
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(10'012'500, 20'025'000)),
            LinkStatus::kOk);  // microsteps 178 and 356
  settle(r);
  ASSERT_EQ(r.tracker->position()[0], 178);
  const auto until = [&r](auto pred) {
    for (int i = 0; i < 50'000 && !pred(); ++i) {
      r.tracker->poll();
      r.board->advance_to(r.board->micros() + 100);
    }
    return pred();
  };
  const auto slewing = [&r] { return r.tracker->state() == fw::TrackerState::kSlewing; };
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(11'025'000, kLinkNoAngle)),
            LinkStatus::kOk);  // 196
  ASSERT_TRUE(until([&] { return !r.board->step_queue_empty(); }));
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(11'081'250, kLinkNoAngle)),
            LinkStatus::kOk);  // 197: waits for the queued step
  ASSERT_FALSE(r.board->step_queue_empty());
  ASSERT_TRUE(until([&] { return r.board->step_queue_empty(); }));
  ASSERT_TRUE(slewing());
  ASSERT_LT(r.tracker->position()[0], 190);
  ASSERT_EQ(r.request(c, LinkType::kPoint, point_payload(11'193'750, kLinkNoAngle)),
            LinkStatus::kOk);  // 199: starts from here, now
  settle(r);
  EXPECT_EQ(r.tracker->position()[0], 199);
  EXPECT_EQ(r.board->motor_position(0), 199);
  EXPECT_EQ(r.tracker->position()[1], 356);
}

// ---- the host rotator against a lazo-board process ----------------------------------------------

// Reads until the rotator stands at (az, el) to 1e-9 deg, or 30 s.
bool reaches(host::Rotator& rot, double az, double el) {
  for (int i = 0; i < 300; ++i) {
    const host::RotatorPosition p = rot.position();
    if (std::fabs(p.az_deg - az) < 1e-9 && std::fabs(p.el_deg - el) < 1e-9) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

void drive(host::Rotator& rot) {
  EXPECT_NE(rot.describe().find("native link"), std::string::npos) << rot.describe();
  const host::RotatorLimits l = rot.limits();
  EXPECT_DOUBLE_EQ(l.min_az_deg, -270);
  EXPECT_DOUBLE_EQ(l.max_az_deg, 270);
  EXPECT_DOUBLE_EQ(l.min_el_deg, 0);
  EXPECT_DOUBLE_EQ(l.max_el_deg, 90);
  EXPECT_DOUBLE_EQ(rot.setpoint_step_deg(), kUstep);
  // Set and read to the microstep: 12.34567 -> 219 microsteps, 45.6789 -> 812.
  rot.set_position(12.34567, 45.6789);
  EXPECT_TRUE(reaches(rot, 219 * kUstep, 812 * kUstep));
  rot.set_position(-20.0, 0.05625);
  EXPECT_TRUE(reaches(rot, -356 * kUstep, kUstep));
  // A refused set point is an error naming the axis and its limits.
  try {
    rot.set_position(10, 95);
    ADD_FAILURE() << "elevation 95 was accepted";
  } catch (const host::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("axis 1 target (limits 0.000000..90.000000 deg)"),
              std::string::npos)
        << e.what();
  }
  rot.park();
  EXPECT_TRUE(reaches(rot, 0, 0));
  rot.set_position(30, 30);
  rot.stop();  // ABORT: stops where it is
  const host::RotatorPosition p = rot.position();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const host::RotatorPosition q = rot.position();
  EXPECT_EQ(p.az_deg, q.az_deg);
  EXPECT_EQ(p.el_deg, q.el_deg);
}

TEST(PointRotator, SerialLinkOfALazoBoardProcess) {
  test::BoardProcess board({"--speed", "10"}, "point_serial");
  ASSERT_FALSE(board.endpoint().empty()) << board.output();
  const auto rot = host::open_rotator("lazo:" + board.endpoint(), std::chrono::milliseconds(3000));
  drive(*rot);
}

TEST(PointRotator, TcpLinkOfALazoBoardProcess) {
  test::BoardProcess board({"--tcp", "0", "--speed", "10"}, "point_tcp");
  ASSERT_FALSE(board.endpoint().empty()) << board.output();
  const auto rot = host::open_rotator("lazo-tcp:127.0.0.1:" + board.endpoint(),
                                      std::chrono::milliseconds(3000));
  drive(*rot);
}

// lazo track drives the board over its native link like any rotator: planned into the board's
// limits (az -270..270), commanded, read back, parked.
TEST(PointRotator, LazoTrackThroughTheNativeLink) {
  test::BoardProcess board({"--speed", "1"}, "point_track");
  ASSERT_FALSE(board.endpoint().empty()) << board.output();
  const auto r = test::run_lazo(std::string("track --elements ") + LAZO_SOURCE_DIR +
                                "/data/reference.tle --sat 25544 --station 40.4,-3.7,650 "
                                "--pass-at 2022-08-23T07:30:00Z --from 2022-08-23T07:31:00Z "
                                "--to 2022-08-23T07:31:30Z --time-scale 6 --rotator lazo:" +
                                board.endpoint());
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("native link), limits az -270.0..270.0 el 0.0..90.0"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("; parked"), std::string::npos) << r.out;
}

TEST(PointRotator, BadSpecificationsAreInputErrors) {
  for (const char* spec : {"lazo:", "lazo::115200", "lazo:/dev/x:fast", "lazo:/dev/x:1234",
                           "lazo-tcp:", "lazo-tcp:hostonly", "lazo-tcp::4533"}) {
    SCOPED_TRACE(spec);
    EXPECT_THROW(host::open_rotator(spec), host::InputError);
  }
}

}  // namespace
}  // namespace lazo
