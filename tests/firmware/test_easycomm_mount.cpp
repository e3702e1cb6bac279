// The mount over Easycomm, in process (virtual board, simulated clock): Easycomm reaches the whole
// sky (an azimuth of any turn goes to its equivalent inside the soft limits nearest the
// present position, replies in 0..360), the board always has a mount (the last one given, kept
// in the EEPROM, or the reference mount) and never leaves its limits, Hamlib's moves (MU MD ML
// MR) jog and stop, RESET stops, and Easycomm answers 2 s after a native session on an armed
// board (not ~3 s).
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "board_runner.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/wire/element_record.hpp"
#include "link_rig.hpp"

namespace lazo {
namespace {

using test::make_plan;
using test::Rig;
using vboard::VirtualBoardOptions;

constexpr double kDeg = 0.05625;  // the reference mount's microstep

std::string say(Rig& r, const std::string& line, int polls = 20) {
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(line.data()), line.size());
  std::string out;
  for (int i = 0; i < polls; ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
    for (std::uint8_t b : r.board->take_output()) out.push_back(static_cast<char>(b));
  }
  return out;
}

bool moving(const Rig& r) {
  const fw::TrackerState s = r.tracker->state();
  return s == fw::TrackerState::kSlewing || s == fw::TrackerState::kParking;
}

// Runs until the move ends (at most max_s simulated seconds), as the board's main loop does.
void settle(Rig& r, double max_s = 120) {
  const std::int64_t end = r.board->micros() + static_cast<std::int64_t>(max_s * 1e6);
  while (moving(r) && r.board->micros() < end) {
    r.tracker->poll();
    std::int64_t next = r.tracker->next_deadline_us();
    if (next > r.board->micros() + 1000) next = r.board->micros() + 1000;
    r.board->advance_to(next <= r.board->micros() ? r.board->micros() + 1 : next);
  }
  r.tracker->poll();
}

void run_for(Rig& r, double s) {
  const std::int64_t end = r.board->micros() + static_cast<std::int64_t>(s * 1e6);
  while (r.board->micros() < end) {
    r.tracker->poll();
    std::int64_t next = r.tracker->next_deadline_us();
    if (next > end) next = end;
    r.board->advance_to(next <= r.board->micros() ? r.board->micros() + 1 : next);
  }
  r.tracker->poll();
}

// A native plan (make_plan's trajectory) with a given mount.
std::vector<std::uint8_t> plan_with_mount(Instant start, const MountConfig& m) {
  std::vector<Keyframe> kf(5);
  for (std::size_t i = 0; i < kf.size(); ++i) {
    const double k = static_cast<double>(i);
    kf[i] =
        Keyframe{static_cast<std::int64_t>(i) * 1'000'000, {400.0 + k, 400.0 + k}, {1.0f, 1.0f}};
  }
  PlanView v{};
  v.header.start = start;
  v.header.norad_id = 25544;
  v.header.elements_epoch = start;
  v.header.station = Geodetic{-34.587353, -58.520116, 25};
  v.header.mount = m;
  v.keyframes = kf.data();
  v.keyframe_count = kf.size();
  const auto size = encoded_plan_size(v);
  EXPECT_TRUE(size.has_value());
  std::vector<std::uint8_t> out(*size);
  EXPECT_TRUE(encode_plan(v, out.data(), out.size()).has_value());
  return out;
}

// A mount unlike the default: elevation 0..80, azimuth -200..200, slower.
MountConfig odd_mount() {
  MountConfig m = reference_mount_config();
  m.axis[0].min_deg = -200;
  m.axis[0].max_deg = 200;
  m.axis[1].min_deg = 0;
  m.axis[1].max_deg = 80;
  m.axis[0].max_rate_deg_s = 20;
  return m;
}

bool same_mount(const MountConfig& a, const MountConfig& b) {
  std::uint8_t ra[kMountRecordMaxBytes], rb[kMountRecordMaxBytes];
  const auto na = encode_mount_record(a, ra, sizeof ra), nb = encode_mount_record(b, rb, sizeof rb);
  if (!na || !nb || *na != *nb) return false;
  return std::equal(ra, ra + *na, rb);
}

// Writes a labosat-v1 plan (kind labosat, the tracker's slot format) as the newest plan of an
// EEPROM image, in slot s: by default a few zero-step words starting an hour after boot.
void put_labosat_slot(std::vector<std::uint8_t>& mem, int s, std::uint32_t seq,
                      LabosatHeader h = {}, std::vector<std::uint32_t> words = {}) {
  if (h.reference_time_s == 0) {
    h.reference_time_s = static_cast<std::uint32_t>(test::kBoot.utc_us / kMicrosPerSecond + 3600);
    h.az_direction = 1;
  }
  if (words.empty())
    words = {labosat_pack(0, 0, 0), labosat_pack(1000, 0, 0), labosat_pack(2000, 0, 0)};
  h.word_count = static_cast<std::uint32_t>(words.size());
  std::vector<std::uint8_t> data(fw::kLabosatSlotHeaderBytes + 4 * h.word_count, 0);
  fw::encode_labosat_slot_header(h, data.data());
  for (std::uint32_t i = 0; i < h.word_count; ++i)
    put_u32_be(words[i], data.data() + fw::kLabosatSlotHeaderBytes + 4 * i);
  const std::uint32_t slot = static_cast<std::uint32_t>(mem.size() / 2) / 64 * 64;
  fw::SlotHeader sh{seq, static_cast<std::uint32_t>(data.size()), crc32(data.data(), data.size()),
                    PlanKind::kLabosat};
  const std::size_t at = static_cast<std::size_t>(s) * slot;
  std::fill(mem.begin() + static_cast<std::ptrdiff_t>(at),
            mem.begin() + static_cast<std::ptrdiff_t>(at + 64), 0xFF);
  fw::encode_slot_header(sh, mem.data() + at);
  std::copy(data.begin(), data.end(), mem.begin() + static_cast<std::ptrdiff_t>(at + 64));
}

// ---- the whole sky --------------------------------------------------------------------------

TEST(EasycommMount, AzimuthOfAnyTurnGoesToTheNearestEquivalentInsideTheLimits) {
  Rig r;  // fresh board: the default mount, az -270..270
  struct Step {
    const char* line;
    double axis_deg;    // where the axis goes (the nearest equivalent inside -270..270)
    const char* reply;  // "AZ EL" afterwards: the azimuth in 0..360
  } steps[] = {
      {"AZ295 EL10\n", -65, "AZ295.0 EL10.0\n"},  // NW quadrant: was ignored (270..360)
      {"AZ10\n", 10, "AZ10.0 EL10.0\n"},          // from -65: +75, not -285
      {"AZ200\n", -160, "AZ200.0 EL10.0\n"},      // SW, from 10: -160 (170 deg), not +200
      {"AZ350\n", -10, "AZ350.0 EL10.0\n"},       // from -160: +150
      {"AZ-90\n", -90, "AZ270.0 EL10.0\n"},       // rotctld -C min_az=-180: negative values
      {"AZ180\n", -180, "AZ180.0 EL10.0\n"},      // from -90: -180 and +180 both 90 away
      {"AZ90\n", -270, "AZ90.0 EL10.0\n"},        // from -180: -270 is 90 away, +90 is 270
      {"AZ725\n", 5, "AZ5.0 EL10.0\n"},           // two turns
      {"AZ359.99\n", 0, "AZ0.0 EL10.0\n"},        // written 0.0, never 360.0
      {"AZ170\n", 170, "AZ170.0 EL10.0\n"},
      {"AZ250\n", 250, "AZ250.0 EL10.0\n"},  // from 170: +80 (inside the wrap)
      {"AZ300\n", -60, "AZ300.0 EL10.0\n"},  // 300 is outside: the long way, 310 deg
  };
  double prev = 0;
  for (const Step& s : steps) {
    SCOPED_TRACE(s.line);
    EXPECT_EQ(say(r, s.line), "");
    settle(r);
    const double at = static_cast<double>(r.tracker->position()[0]) * kDeg;
    EXPECT_NEAR(at, s.axis_deg, kDeg);
    EXPECT_LE(std::abs(at - prev), 360.0);  // never a sweep of more than a turn
    prev = at;
    EXPECT_EQ(say(r, "AZ EL\n"), s.reply);
  }
  EXPECT_FALSE(r.board->drivers());
  EXPECT_EQ(r.board->steps_while_off(), 0u);
  // The motors are where the app counted.
  EXPECT_EQ(r.board->motor_position(0), r.tracker->position()[0]);
}

// ---- the board's mount ------------------------------------------------------------------------

TEST(EasycommMount, DefaultMountIsTheReferenceMount) {
  Rig r;
  EXPECT_TRUE(same_mount(r.tracker->mount(), reference_mount_config()));
}

TEST(EasycommMount, FreshBoardRefusesElevationOutside0To90) {
  Rig r;  // nothing stored: el 100 and el -5 used to be executed
  const std::int32_t el0 = r.board->motor_position(1);
  EXPECT_EQ(say(r, "EL100\n"), "");
  EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
  EXPECT_EQ(say(r, "EL-5\n"), "");
  EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
  EXPECT_EQ(say(r, "AZ10 EL95\n"), "");  // the azimuth moves, the elevation does not
  settle(r);
  EXPECT_EQ(r.tracker->position()[1], 0);
  EXPECT_EQ(say(r, "EL\n"), "EL0.0\n");
  EXPECT_EQ(say(r, "EL90\n"), "");
  settle(r);
  EXPECT_EQ(r.tracker->position()[1], 1600);
  EXPECT_EQ(r.board->motor_position(1) - el0, 1600);  // the motor started above its switch
}

TEST(EasycommMount, NativePlanMountIsKeptInEepromForALaterLabosatPlan) {
  Rig r;
  LinkClient c;
  const MountConfig m = odd_mount();
  ASSERT_TRUE(r.upload(c, plan_with_mount(test::kBoot + 7200 * kMicrosPerSecond, m)));
  EXPECT_TRUE(same_mount(r.tracker->mount(), m));
  EXPECT_EQ(say(r, "EL85\n"), "");  // outside the plan's 0..80
  EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);

  // A labosat-v1 plan replaces it (slot 1, newer): no mount comes with it; the board keeps m.
  std::vector<std::uint8_t> mem = r.board->eeprom();
  put_labosat_slot(mem, 1, 2);
  VirtualBoardOptions o;
  o.eeprom_initial = mem;
  Rig r2(o);
  ASSERT_EQ(r2.tracker->plan_kind(), PlanKind::kLabosat);
  EXPECT_TRUE(same_mount(r2.tracker->mount(), m));
  EXPECT_EQ(say(r2, "EL85\n"), "");
  EXPECT_NE(r2.tracker->state(), fw::TrackerState::kSlewing);
  EXPECT_EQ(say(r2, "AZ210\n"), "");  // -150 is inside -200..200, +210 is not
  settle(r2);
  EXPECT_NEAR(static_cast<double>(r2.tracker->position()[0]) * kDeg, -150, kDeg);
  EXPECT_EQ(say(r2, "ML\n"), "");  // jog to the azimuth limit, -200
  settle(r2, 30);
  EXPECT_EQ(r2.tracker->position()[0], -3555);  // ceil(-200 / 0.05625) = -3555.5 -> -3555
  EXPECT_EQ(r2.board->motor_position(0), -3555);

  // The same labosat plan on a layout-1 board (no mount area: erased): the default mount.
  std::vector<std::uint8_t> old(mem.size(), 0xFF);
  put_labosat_slot(old, 0, 1);
  VirtualBoardOptions o3;
  o3.eeprom_initial = old;
  Rig r3(o3);
  ASSERT_EQ(r3.tracker->plan_kind(), PlanKind::kLabosat);
  EXPECT_TRUE(same_mount(r3.tracker->mount(), reference_mount_config()));
}

TEST(EasycommMount, MountAreaCopyAOrBSurvivesACutInTheOther) {
  Rig r;
  LinkClient c;
  const MountConfig m = odd_mount();
  ASSERT_TRUE(r.upload(c, plan_with_mount(test::kBoot + 7200 * kMicrosPerSecond, m)));
  std::vector<std::uint8_t> mem = r.board->eeprom();
  put_labosat_slot(mem, 1, 2);
  // Copy A damaged (a cut in its write): copy B still holds the mount.
  const std::size_t area = mem.size() - 2 * 192;
  mem[area + 100] ^= 0x55;
  VirtualBoardOptions o;
  o.eeprom_initial = mem;
  Rig r2(o);
  EXPECT_TRUE(same_mount(r2.tracker->mount(), m));
  // Both damaged: the default.
  mem[area + 192 + 100] ^= 0x55;
  VirtualBoardOptions o2;
  o2.eeprom_initial = mem;
  Rig r3(o2);
  EXPECT_TRUE(same_mount(r3.tracker->mount(), reference_mount_config()));
}

// A mount with a pointing model (a longer record, version 2): kept across a reboot into a
// labosat-v1 plan, with copy A at its usual place and copy B at the end of the first slot's
// region, each surviving damage to the other. A plan without a model afterwards writes the
// area as before (A and B in the second region) and makes the model's copy B invalid, so that
// the old model never comes back. A board that never had a model never writes the first region's
// tail.
TEST(EasycommMount, AModelMountIsKeptInEitherCopyAndDroppedByAMountWithout) {
  Rig r;
  LinkClient c;
  ASSERT_TRUE(r.upload(c, plan_with_mount(test::kBoot + 7200 * kMicrosPerSecond, odd_mount())));
  const std::size_t b2 = 65536 - 2 * 192;  // the model's copy B: the first region's tail
  std::vector<std::uint8_t> plain = r.board->eeprom();
  for (std::size_t i = b2; i < 65536; ++i) ASSERT_EQ(plain[i], 0xFF) << i;
  MountConfig cal = odd_mount();
  cal.model.set(PointingTerm::kIndex0, 1.3);
  cal.model.set(PointingTerm::kIndex1, -0.4);
  cal.model.set(PointingTerm::kTilt0, 0.2);
  cal.model.set(PointingTerm::kFlexure, 0.02);
  ASSERT_TRUE(r.upload(c, plan_with_mount(test::kBoot + 7300 * kMicrosPerSecond, cal)));
  EXPECT_TRUE(same_mount(r.tracker->mount(), cal));
  std::vector<std::uint8_t> mem = r.board->eeprom();
  put_labosat_slot(mem, 0, 9);  // newest: a labosat-v1 plan, the board's mount is the area's
  const auto boot = [](const std::vector<std::uint8_t>& image) {
    VirtualBoardOptions o;
    o.eeprom_initial = image;
    Rig rig(o);
    EXPECT_EQ(rig.tracker->plan_kind(), PlanKind::kLabosat);
    return rig.tracker->mount();
  };
  EXPECT_TRUE(same_mount(boot(mem), cal));
  const std::size_t area = mem.size() - 2 * 192;
  std::vector<std::uint8_t> cut_a = mem;
  cut_a[area + 100] ^= 0x55;
  EXPECT_TRUE(same_mount(boot(cut_a), cal));  // copy B of the first region
  std::vector<std::uint8_t> cut_b = mem;
  cut_b[b2 + 100] ^= 0x55;
  EXPECT_TRUE(same_mount(boot(cut_b), cal));  // copy A
  cut_a[b2 + 100] ^= 0x55;
  EXPECT_TRUE(same_mount(boot(cut_a), reference_mount_config()));  // both: the default
  // The model dropped: A and B of the second region as before, the model's B no longer a record.
  ASSERT_TRUE(r.upload(c, plan_with_mount(test::kBoot + 7400 * kMicrosPerSecond, odd_mount())));
  std::vector<std::uint8_t> later = r.board->eeprom();
  EXPECT_EQ(later[b2], 0xFF);
  for (std::size_t i = area; i < later.size(); ++i) ASSERT_EQ(later[i], plain[i]) << i;
  put_labosat_slot(later, 0, 20);
  EXPECT_TRUE(same_mount(boot(later), odd_mount()));
  later[area + 100] ^= 0x55;
  EXPECT_TRUE(same_mount(boot(later), odd_mount()));  // copy B, not the old model
}

// A labosat-v1 plan carries no limits: its words are driver steps. The board's mount bounds
// them too: a plan that asks for the elevation below 0 (steps down from the start, at el 0)
// and the azimuth past +270 deg (5000 steps from a start at 4700) stops at the limits.
TEST(EasycommMount, LabosatReplayStaysInsideTheBoardsMount) {
  LabosatHeader h{};
  h.reference_time_s = static_cast<std::uint32_t>(test::kBoot.utc_us / kMicrosPerSecond + 120);
  h.az_direction = 1;
  h.start_el_steps = 0;
  h.start_az_steps = 4700;  // 264.4 deg: inside -270..270 (4800)
  h.culmination_ms = 0;     // every elevation step goes down
  std::vector<std::uint32_t> words;
  for (std::uint32_t i = 0; i < 20; ++i) words.push_back(labosat_pack(100 * i, 15, 15));
  std::vector<std::uint8_t> mem(4 * 32768, 0xFF);
  put_labosat_slot(mem, 0, 1, h, words);
  VirtualBoardOptions o;
  o.eeprom_initial = mem;
  Rig r(o);
  ASSERT_EQ(r.tracker->plan_kind(), PlanKind::kLabosat);
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kArmed);
  const std::int32_t el0 = r.board->motor_position(1);
  std::int32_t el_min = 0, az_max = 0;
  for (int i = 0; i < 400000 && r.tracker->passes_done() == 0; ++i) {
    r.tracker->poll();
    el_min = std::min(el_min, r.board->motor_position(1));  // homing comes down to the switch, 0
    az_max = std::max(az_max, r.board->motor_position(0));
    std::int64_t next = r.tracker->next_deadline_us();
    if (next > r.board->micros() + 1000) next = r.board->micros() + 1000;
    r.board->advance_to(next <= r.board->micros() ? r.board->micros() + 1 : next);
  }
  ASSERT_EQ(r.tracker->passes_done(), 1u);
  el_min = std::min(el_min, r.board->motor_position(1));
  az_max = std::max(az_max, r.board->motor_position(0));
  EXPECT_GT(el0, 0);        // the motor started above the switch
  EXPECT_EQ(el_min, 0);     // the switch (el 0) is the floor: 300 steps down were asked
  EXPECT_EQ(az_max, 4800);  // 270 deg, not 4700 + 300
  EXPECT_EQ(r.tracker->position()[0], 4800);
  EXPECT_EQ(r.tracker->position()[1], 0);
  EXPECT_EQ(r.board->steps_while_off(), 0u);
}

// ---- jog (Hamlib M) and RESET -------------------------------------------------------------

TEST(EasycommMount, MovesJogAtTheParkRateUntilStopLimitOrSetPoint) {
  const std::string log = ::testing::TempDir() + "lazo_jog_" + std::to_string(::getpid()) +
                          ".steps";
  std::remove(log.c_str());
  {
    VirtualBoardOptions o;
    o.step_log = log;
    Rig r(o);
    const std::int32_t el0 = r.board->motor_position(1);
    EXPECT_EQ(say(r, "MR\n"), "");  // Hamlib M 16 50
    EXPECT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
    run_for(r, 2.0);
    EXPECT_EQ(say(r, "MU\n"), "");  // M 2 50: both axes now
    run_for(r, 1.0);
    EXPECT_EQ(say(r, "SE\n"), "");  // elevation stops, azimuth goes on
    const std::int32_t el = r.tracker->position()[1];
    EXPECT_GT(el, 0);
    run_for(r, 1.0);
    EXPECT_EQ(r.tracker->position()[1], el);
    EXPECT_EQ(r.tracker->state(), fw::TrackerState::kSlewing);
    EXPECT_EQ(say(r, "SA SE \n"), "");  // Hamlib S
    EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
    EXPECT_FALSE(r.board->drivers());
    // ~4 s at 5 deg/s = 20 deg
    const double az = static_cast<double>(r.tracker->position()[0]) * kDeg;
    EXPECT_NEAR(az, 20.0, 0.5);
    EXPECT_NEAR(static_cast<double>(el) * kDeg, 5.0, 0.5);
    EXPECT_EQ(r.board->motor_position(0), r.tracker->position()[0]);

    // To the limit: MD runs down to el 0 and ends there (drivers off); another MD does nothing.
    EXPECT_EQ(say(r, "MD\n"), "");
    settle(r, 10);
    EXPECT_EQ(r.tracker->position()[1], 0);
    EXPECT_FALSE(r.board->drivers());
    EXPECT_EQ(say(r, "MD\n"), "");
    EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
    EXPECT_EQ(r.tracker->position()[1], 0);

    // A set point ends a jog and goes there.
    EXPECT_EQ(say(r, "ML\n"), "");
    run_for(r, 0.5);
    EXPECT_EQ(say(r, "AZ100 EL30\n"), "");
    settle(r);
    EXPECT_EQ(r.tracker->position()[0], 1778);  // 100 / 0.05625 = 1777.8
    EXPECT_EQ(r.tracker->position()[1], 533);

    // RESET stops a jog (and does nothing else).
    EXPECT_EQ(say(r, "MR\n"), "");
    run_for(r, 0.5);
    EXPECT_EQ(say(r, "RESET\n"), "");
    EXPECT_NE(r.tracker->state(), fw::TrackerState::kSlewing);
    EXPECT_FALSE(r.board->drivers());
    const std::int32_t stopped = r.tracker->position()[0];
    run_for(r, 0.5);
    EXPECT_EQ(r.tracker->position()[0], stopped);
    EXPECT_EQ(r.board->motor_position(0), stopped);

    // MU to the top: el 90 exactly, never beyond.
    EXPECT_EQ(say(r, "MU\n"), "");
    settle(r, 30);
    EXPECT_EQ(r.tracker->position()[1], 1600);
    EXPECT_EQ(r.board->motor_position(1) - el0, 1600);
    EXPECT_EQ(r.board->steps_while_off(), 0u);
  }
  // Jog steps never faster than the park rate (5 deg/s: 11,250 us per microstep).
  std::int64_t last[2] = {-1, -1}, min_gap[2] = {INT64_MAX, INT64_MAX};
  std::int64_t first_t = -1;
  for (const test::LoggedStep& s : test::read_step_log(log)) {
    ASSERT_TRUE(s.axis == 0 || s.axis == 1) << "step at " << s.utc_us;
    if (first_t < 0) first_t = s.utc_us;
    if (s.utc_us - first_t > 4'000'000) break;  // the jog part (the set-point slew is faster)
    if (last[s.axis] >= 0) min_gap[s.axis] = std::min(min_gap[s.axis], s.utc_us - last[s.axis]);
    last[s.axis] = s.utc_us;
  }
  std::remove(log.c_str());
  EXPECT_GE(min_gap[0], 11'250);
  EXPECT_GE(min_gap[1], 11'250);
}

// ---- set points during a move ----------------------------------------------------------------

// Feeds a line and lets the main loop take it at once (no board time passes).
void feed(Rig& r, const std::string& line) {
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(line.data()), line.size());
  r.tracker->poll();
}

// The main loop in 100 us ticks until pred() holds (at most max_s board seconds).
template <class Pred>
bool poll_until(Rig& r, Pred pred, double max_s = 5) {
  const std::int64_t end = r.board->micros() + static_cast<std::int64_t>(max_s * 1e6);
  while (!pred()) {
    if (r.board->micros() >= end) return false;
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 100);
  }
  return true;
}

// An operator's jogs in quick succession (lazo align: one set point per arrow key). The second
// comes while steps are queued and waits for them; the third finds the queue empty between two
// slow steps of the ramp and starts at once. The mount must end at the third, the newest: the
// one waiting is older and must not be started once the third is there (the mount then stood
// 0.1 deg from the host's set point for good).
TEST(EasycommMount, ASetPointWaitingForQueuedStepsIsDroppedByANewerOneThatStarts) {
  Rig r;
  say(r, "AZ10.0 EL20.0\n");
  settle(r);
  ASSERT_EQ(r.tracker->position()[0], 178);  // 10 / 0.05625 = 177.8
  ASSERT_EQ(r.tracker->position()[1], 356);  // 20 / 0.05625 = 355.6
  const auto slewing = [&r] { return r.tracker->state() == fw::TrackerState::kSlewing; };
  feed(r, "AZ11.0 EL20.0\n");
  ASSERT_TRUE(slewing());
  ASSERT_TRUE(poll_until(r, [&] { return !r.board->step_queue_empty(); }));
  feed(r, "AZ11.1 EL20.0\n");  // waits for the queued step
  ASSERT_TRUE(slewing());
  // The first steps of the ramp are further apart than the look-ahead: the queue runs empty.
  ASSERT_TRUE(poll_until(r, [&] { return r.board->step_queue_empty(); }));
  ASSERT_TRUE(slewing());
  ASSERT_LT(r.tracker->position()[0], 190);  // early in the ramp, far from 11.0 (196)
  feed(r, "AZ11.2 EL20.0\n");                // starts from here, now
  settle(r);
  EXPECT_EQ(r.tracker->position()[0], 199);  // 11.2 / 0.05625 = 199.1; 11.1 would be 197
  EXPECT_EQ(r.tracker->position()[1], 356);
  EXPECT_EQ(r.board->motor_position(0), 199);
  EXPECT_FALSE(r.board->drivers());
}

// A set point at the microstep the axes are on, between two queued steps of a move: the move
// ends there (it went on to its older target).
TEST(EasycommMount, ASetPointAtThePresentPositionDuringAMoveEndsItThere) {
  Rig r;
  say(r, "AZ10.0 EL20.0\n");
  settle(r);
  feed(r, "AZ20.0 EL20.0\n");
  const auto slewing = [&r] { return r.tracker->state() == fw::TrackerState::kSlewing; };
  ASSERT_TRUE(poll_until(r, [&] { return r.tracker->position()[0] > 178; }));
  ASSERT_TRUE(poll_until(r, [&] { return r.board->step_queue_empty(); }));
  ASSERT_TRUE(slewing());
  feed(r, "EL95.0\n");  // outside the soft limits: ignored, the move goes on
  ASSERT_TRUE(slewing());
  const std::int32_t here = r.tracker->position()[0];
  ASSERT_LT(here, 190);
  char line[48];
  std::snprintf(line, sizeof line, "AZ%.5f EL20.0\n", static_cast<double>(here) * kDeg);
  feed(r, line);
  EXPECT_FALSE(slewing());
  EXPECT_FALSE(r.board->drivers());
  settle(r);
  EXPECT_EQ(r.tracker->position()[0], here);
  EXPECT_EQ(r.board->motor_position(0), here);
}

// PARK during a move replaces a set point that waited for the queued steps: the park's end
// does not start it.
TEST(EasycommMount, ParkDropsASetPointWaitingForQueuedSteps) {
  Rig r;
  say(r, "AZ10.0 EL20.0\n");
  settle(r);
  feed(r, "AZ30.0 EL20.0\n");
  ASSERT_TRUE(poll_until(r, [&] { return !r.board->step_queue_empty(); }));
  feed(r, "AZ40.0 EL30.0\n");  // waits for the queued step
  feed(r, "PARK\n");
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kParking);
  settle(r);
  EXPECT_EQ(r.tracker->position()[0], 0);
  EXPECT_EQ(r.tracker->position()[1], 0);
}

// ---- the port's idle time after a native session -----------------------------------------------

TEST(EasycommMount, EasycommAnswersTwoSecondsAfterANativeSessionOnAnArmedBoard) {
  Rig r;
  LinkClient c;
  ASSERT_TRUE(r.upload(c, make_plan(test::kBoot + 3600 * kMicrosPerSecond, 10, 0)));
  ASSERT_EQ(r.tracker->state(), fw::TrackerState::kArmed);
  ASSERT_EQ(r.request(c, LinkType::kStatus, {}), LinkStatus::kOk);
  const std::int64_t last = r.board->micros();
  // The board's main loop: sleep until its next deadline (an armed board: a second) or a byte.
  // Its wake-ups fall 0.5 s, 1.5 s, 2.5 s after the session; rotctld's "AZ EL" comes after 2.3 s
  // of silence, between the last wake-up that saw the session open and the next one.
  r.board->advance_to(last + 500'000);
  const std::int64_t at = last + 2'300'000;
  while (r.board->micros() < at) {
    r.tracker->poll();
    (void)r.board->take_output();
    std::int64_t next = r.tracker->next_deadline_us();
    if (next > at) next = at;
    r.board->advance_to(next <= r.board->micros() ? r.board->micros() + 1 : next);
  }
  const std::string q = "AZ EL \n";
  r.board->feed_input(reinterpret_cast<const std::uint8_t*>(q.data()), q.size());
  std::string out;
  for (int i = 0; i < 10 && out.empty(); ++i) {
    r.tracker->poll();
    r.board->advance_to(r.board->micros() + 1000);
    for (std::uint8_t b : r.board->take_output()) out.push_back(static_cast<char>(b));
  }
  EXPECT_EQ(out, "AZ0.0 EL0.0\n");  // within 10 ms of the line (it waited for a third second)
}

}  // namespace
}  // namespace lazo

namespace lazo {
namespace {

// EEPROM layout 1 (no mount area) allowed a plan of 65,472 bytes per slot; layout 2 stores at
// most 65,088. A layout-1 board whose active plan, in the second slot, is longer than that
// (its tail is where the mount area now is) still boots into it, and the board does not write
// the mount area over it: it boots into it again. A new upload then goes to the first slot.
TEST(EasycommMount, LayoutOneLongPlanInTheSecondSlotStaysReadable) {
  const Instant start = test::kBoot + 7200 * kMicrosPerSecond;
  const std::size_t s1 = make_plan(start, 1000, 0).size(), s2 = make_plan(start, 2000, 0).size();
  const std::size_t per = (s2 - s1) / 1000;  // bytes per keyframe (a steady ramp)
  std::vector<std::uint8_t> plan = make_plan(start, 1000 + (65280 - s1) / per, 0);  // ~65,280 B
  ASSERT_GT(plan.size(), 65088u);
  ASSERT_LE(plan.size(), 65472u);
  std::vector<std::uint8_t> mem(4 * 32768, 0xFF);
  fw::SlotHeader h{1, static_cast<std::uint32_t>(plan.size()), crc32(plan.data(), plan.size()),
                   PlanKind::kNative};
  fw::encode_slot_header(h, mem.data() + 65536);
  std::copy(plan.begin(), plan.end(), mem.begin() + 65536 + 64);
  VirtualBoardOptions o;
  o.eeprom_initial = mem;
  Rig r(o);
  ASSERT_EQ(r.tracker->store().active(), 1);
  EXPECT_EQ(r.tracker->plan_kind(), PlanKind::kNative);
  EXPECT_EQ(r.tracker->state(), fw::TrackerState::kArmed);
  EXPECT_EQ(r.board->eeprom(), mem);  // nothing written: the area holds the plan's tail
  VirtualBoardOptions o2;
  o2.eeprom_initial = r.board->eeprom();
  Rig again(o2);
  EXPECT_EQ(again.tracker->store().active(), 1);
  EXPECT_EQ(again.tracker->plan_kind(), PlanKind::kNative);
  // A new upload: slot 0, within the new capacity; then the mount area is the mount's.
  LinkClient c;
  ASSERT_TRUE(again.upload(c, plan_with_mount(test::kBoot + 3600 * kMicrosPerSecond, odd_mount())));
  EXPECT_EQ(again.tracker->store().active(), 0);
  std::vector<std::uint8_t> now = again.board->eeprom();
  put_labosat_slot(now, 1, 9);  // a labosat plan after it: the board's mount is the area's
  VirtualBoardOptions o3;
  o3.eeprom_initial = now;
  Rig third(o3);
  ASSERT_EQ(third.tracker->plan_kind(), PlanKind::kLabosat);
  EXPECT_TRUE(same_mount(third.tracker->mount(), odd_mount()));
}

}  // namespace
}  // namespace lazo
