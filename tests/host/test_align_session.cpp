// The align session (lazo/host/app/align.hpp) without a terminal: a fake rotator that answers
// like the lazo board over Easycomm (one decimal, azimuth 0..360) and a fake sky of fixed
// targets; what is proposed, where it slews, what a sighting records, undo, the saved CSV, and
// when the fitted model takes over the slews.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "host/grid_rotator.hpp"
#include "lazo/host/app/align.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/sightings.hpp"
#include "lazo/mount/mount.hpp"

namespace lazo::app {
namespace {

class FakeSky : public AlignSky {
 public:
  std::map<std::string, SkyPlace> places;
  std::vector<SkyTarget> list;
  SkyPlace sun_place{0, -40};
  void add(const std::string& name, double az, double el, double mag) {
    list.push_back(SkyTarget{name, NAN, NAN, mag});
    places[name] = SkyPlace{az, el};
  }
  [[nodiscard]] std::vector<SkyTarget> targets() const override { return list; }
  [[nodiscard]] std::optional<SkyTarget> find(const std::string& name) const override {
    for (const SkyTarget& t : list)
      if (t.name == name) return t;
    return std::nullopt;
  }
  // Where a target is from later_from on (a setting or rising one); else places.
  std::map<std::string, SkyPlace> later;
  Instant later_from{INT64_MAX};
  // A target that drifts from its place at drift_from by these deg/s (the diurnal motion).
  std::map<std::string, SkyPlace> drift_deg_s;
  Instant drift_from{0};
  [[nodiscard]] std::optional<SkyPlace> observe(const SkyTarget& t, Instant at) const override {
    if (at.utc_us >= later_from.utc_us) {
      const auto l = later.find(t.name);
      if (l != later.end()) return l->second;
    }
    const auto it = places.find(t.name);
    if (it == places.end()) return std::nullopt;
    SkyPlace p = it->second;
    if (const auto d = drift_deg_s.find(t.name); d != drift_deg_s.end()) {
      const double dt_s = static_cast<double>(at.utc_us - drift_from.utc_us) * 1e-6;
      p.az_deg += d->second.az_deg * dt_s;
      p.el_deg += d->second.el_deg * dt_s;
    }
    return p;
  }
  [[nodiscard]] SkyPlace sun(Instant) const override { return sun_place; }
};

MountConfig mount() {
  MountConfig m = reference_mount_config();
  m.axis[0].min_deg = -270;
  m.axis[0].max_deg = 270;
  return m;
}

// A fitter that records what it was given and returns an index-only model: IA/IE as the mean
// axis offsets (the real fit is core calib's, tested there and end to end).
struct RecordingFitter {
  std::vector<std::size_t> calls;
  AlignFitter fn() {
    return [this](const MountConfig&, double, const std::vector<FitSighting>& s, bool) {
      calls.push_back(s.size());
      double d0 = 0, d1 = 0;
      for (const FitSighting& f : s) {
        const double az = std::atan2(f.enu.x, f.enu.y) * kRadToDeg;
        const double el = std::asin(f.enu.z) * kRadToDeg;
        d0 += wrap180_deg(az - f.axis0_deg);
        d1 += el - f.axis1_deg;
      }
      AlignFit r;
      r.model.set(PointingTerm::kIndex0, d0 / static_cast<double>(s.size()));
      r.model.set(PointingTerm::kIndex1, d1 / static_cast<double>(s.size()));
      r.residuals.resize(s.size());
      return r;
    };
  }
};

Instant t0() { return Instant{1'800'000'000'000'000}; }

struct Fixture {
  test::GridRotator rot{{10, 20}};
  FakeSky sky;
  RecordingFitter fitter;
  AlignSettings settings;
  Instant now = t0();
  AlignSession session() {
    return AlignSession(mount(), -34.6, rot, sky, fitter.fn(), settings, [this] { return now; });
  }
};

TEST(AlignSession, ProposesTheBrightestThenSpreadsOverTheSky) {
  Fixture f;
  f.sky.add("Bright", 100, 40, 0.0);
  f.sky.add("NearBright", 105, 42, 1.0);
  f.sky.add("Opposite", 280, 45, 2.0);
  f.sky.add("Low", 200, 5, -1.0);     // under the 15 deg floor
  f.sky.add("Zenith", 0, 85, -1.0);   // above the keyhole limit
  f.sky.add("BySun", 300, 20, -1.0);  // 20 deg from the Sun
  f.sky.sun_place = SkyPlace{300, 0};
  AlignSession s = f.session();
  ASSERT_TRUE(s.propose());
  EXPECT_EQ(s.target()->name, "Bright");
  s.slew();
  ASSERT_EQ(f.rot.sets.size(), 1U);
  EXPECT_DOUBLE_EQ(f.rot.sets[0].az_deg, 100.0);
  EXPECT_DOUBLE_EQ(f.rot.sets[0].el_deg, 40.0);
  s.record();
  ASSERT_TRUE(s.propose());
  EXPECT_EQ(s.target()->name, "Opposite");  // 180 deg away beats 1 magnitude brighter nearby
  EXPECT_EQ(s.skip()->name, "NearBright");
  EXPECT_FALSE(s.skip());  // nothing else qualifies
}

TEST(AlignSession, HorizonMaskAndSunCone) {
  Fixture f;
  f.sky.add("A", 90, 30, 0.0);
  f.sky.add("B", 270, 30, 1.0);
  f.settings.mask_az_deg = {0, 90, 180, 270};
  f.settings.mask_el_deg = {10, 35, 10, 10};
  AlignSession s = f.session();
  EXPECT_EQ(s.propose()->name, "B");  // A is behind the 35 deg mask at az 90
  f.sky.sun_place = SkyPlace{270, 10};
  EXPECT_FALSE(s.propose());  // B is 20 deg from the Sun
}

// A microstep grid (the board's native link, Rotator::setpoint_step_deg): the slew lands on a
// microstep, and a jog moves whole microsteps, at least one (a jog finer than the grid used to
// round back to the same set point and not move at all).
TEST(AlignSession, OnAMicrostepGridJogsMoveWholeMicrosteps) {
  Fixture f;
  f.settings.setpoint_step_deg = 0.05625;
  f.sky.add("Vega", 301.23, 40.27, 0.0);
  AlignSession s = f.session();
  ASSERT_TRUE(s.propose());
  s.slew();
  EXPECT_NEAR(f.rot.sets.back().az_deg, 5355 * 0.05625, 1e-9);  // 301.23 / 0.05625 = 5355.2
  EXPECT_NEAR(f.rot.sets.back().el_deg, 716 * 0.05625, 1e-9);   // 40.27 / 0.05625 = 715.9
  s.jog(0, 0.01);
  EXPECT_NEAR(s.setpoint()->deg[0], 5356 * 0.05625, 1e-9);
  s.jog(0, -0.1);  // two microsteps
  EXPECT_NEAR(s.setpoint()->deg[0], 5354 * 0.05625, 1e-9);
  s.jog(1, 0.5625);  // ten
  EXPECT_NEAR(s.setpoint()->deg[1], 726 * 0.05625, 1e-9);
}

TEST(AlignSession, NotATargetThatLeavesTheLimitsBeforeItIsCentred) {
  Fixture f;
  f.sky.add("Setting", 200, 16, -1.0);  // under the 15 deg floor within the lookahead
  f.sky.add("Rising", 20, 79, -0.5);    // into the 80 deg keyhole limit
  f.sky.add("Staying", 100, 40, 1.0);
  f.sky.later["Setting"] = SkyPlace{201, 14.5};
  f.sky.later["Rising"] = SkyPlace{25, 80.5};
  f.sky.later_from = Instant{t0().utc_us + 299'000'000};
  f.settings.lookahead_s = 300;
  AlignSession s = f.session();
  EXPECT_EQ(s.propose()->name, "Staying");
  f.settings.lookahead_s = 200;  // both still inside 200 s from now
  AlignSession t = f.session();
  EXPECT_EQ(t.propose()->name, "Setting");
}

// After sightings at one elevation the next target is the one that tells the elevation terms
// apart (the worst prediction over the sky is far from the sighted band), not a brighter one
// at the same elevation farther away in azimuth.
TEST(AlignSession, TheNextTargetIsWhereTheModelIsLeastKnown) {
  Fixture f;
  f.sky.add("R0", 0, 20, 0.0);
  f.sky.add("R1", 90, 20, 0.1);
  f.sky.add("R2", 180, 20, 0.2);
  f.sky.add("R3", 270, 20, 0.3);
  AlignSession s = f.session();
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(s.propose());
    s.slew();
    s.record();
  }
  f.sky.add("High", 300, 72, 2.4);
  f.sky.add("Low", 45, 22, -1.0);
  EXPECT_EQ(s.propose()->name, "High");
}

TEST(AlignSession, JogRecordUndoAndTheSavedFile) {
  Fixture f;
  const std::filesystem::path csv = std::filesystem::temp_directory_path() /
                                    ("lazo_align_session_" + std::to_string(::getpid()) + ".csv");
  f.settings.save_path = csv;
  f.sky.add("Vega", 301.23, 40.27, 0.0);
  AlignSession s = f.session();
  ASSERT_TRUE(s.propose());
  s.slew();
  // On the set-point grid (0.1 deg: Easycomm's one decimal).
  EXPECT_DOUBLE_EQ(f.rot.sets.back().az_deg, 301.2);
  EXPECT_DOUBLE_EQ(f.rot.sets.back().el_deg, 40.3);
  s.jog(0, 0.1);
  s.jog(1, -1.0);
  s.jog(1, 0.1);
  EXPECT_NEAR(s.setpoint()->deg[0], 301.3, 1e-9);
  EXPECT_NEAR(s.setpoint()->deg[1], 39.4, 1e-9);
  f.now = Instant{t0().utc_us + 1'250'000};
  const SessionSighting& r = s.record();
  EXPECT_EQ(r.sighting.utc.utc_us, f.now.utc_us);
  EXPECT_EQ(r.sighting.target, "Vega");
  // The set point as the step counts hold it: 6400 microsteps per turn.
  EXPECT_NEAR(r.sighting.axis0_deg, std::round(301.3 * 6400 / 360) * 360 / 6400, 1e-9);
  EXPECT_NEAR(r.sighting.axis1_deg, std::round(39.4 * 6400 / 360) * 360 / 6400, 1e-9);
  EXPECT_NE(r.sighting.axis0_deg, 301.3);
  std::vector<host::Sighting> saved = host::read_sightings(csv);
  ASSERT_EQ(saved.size(), 1U);
  EXPECT_EQ(saved[0].target, "Vega");
  EXPECT_NEAR(saved[0].axis0_deg, r.sighting.axis0_deg, 1e-6);
  EXPECT_TRUE(s.undo());
  EXPECT_FALSE(s.undo());
  EXPECT_TRUE(s.sightings().empty());
  EXPECT_THROW(host::read_sightings(csv), host::InputError);  // header only: no sightings
  std::filesystem::remove(csv);
}

// The wire crossings: the mount parked one microstep grid line ahead of a drifting star on
// each axis, v when the star's azimuth reaches axis 0, h when its elevation reaches axis 1; the
// sighting, at the later crossing, holds the star's own angles there (the ideal mount: the axis
// angles are the azimuth and elevation), not the grid's.
TEST(AlignSession, WireCrossingsGiveTheTargetsAnglesBetweenTheGridsLines) {
  Fixture f;
  constexpr double kUstep = 360.0 / 6400;  // the reference mount's microstep
  f.settings.setpoint_step_deg = kUstep;
  const double az0 = 1778.3 * kUstep, el0 = 712.1 * kUstep;  // 100.03 and 40.06 deg
  f.sky.add("Vega", az0, el0, 0.0);
  f.sky.drift_deg_s["Vega"] = SkyPlace{0.004, 0.003};
  f.sky.drift_from = t0();
  AlignSession s = f.session();
  ASSERT_TRUE(s.propose());
  s.slew();
  EXPECT_NEAR(s.setpoint()->deg[0], 1778 * kUstep, 1e-9);  // on the grid
  EXPECT_NEAR(s.setpoint()->deg[1], 712 * kUstep, 1e-9);
  // The drift the screen shows (where to park the wires): the star's own rates on the axes.
  ASSERT_TRUE(s.drift_deg_s());
  EXPECT_NEAR(s.drift_deg_s()->deg[0], 0.004, 1e-7);
  EXPECT_NEAR(s.drift_deg_s()->deg[1], 0.003, 1e-7);
  s.jog(0, kUstep);  // both wires ahead of the star
  s.jog(1, kUstep);
  const double a0 = 1779 * kUstep, a1 = 713 * kUstep;
  ASSERT_NEAR(s.setpoint()->deg[0], a0, 1e-9);
  ASSERT_NEAR(s.setpoint()->deg[1], a1, 1e-9);
  f.rot.at = {a0, a1};
  const auto at = [](double dt_s) {
    return Instant{t0().utc_us + static_cast<std::int64_t>(std::llround(dt_s * 1e6))};
  };
  const double ta_s = (a0 - az0) / 0.004;
  const double tb_s = (a1 - el0) / 0.003;
  ASSERT_GT(ta_s, 0);
  ASSERT_GT(tb_s, ta_s);
  f.now = at(ta_s);
  EXPECT_EQ(s.mark(0), nullptr);
  ASSERT_TRUE(s.crossing(0));
  EXPECT_EQ(s.crossing(0)->utc.utc_us, f.now.utc_us);
  EXPECT_NEAR(s.crossing(0)->axis_deg, a0, 1e-9);
  EXPECT_FALSE(s.crossing(1));
  EXPECT_TRUE(s.sightings().empty());
  f.now = at(tb_s);
  const SessionSighting* r = s.mark(1);
  ASSERT_NE(r, nullptr);
  ASSERT_EQ(s.sightings().size(), 1U);
  EXPECT_EQ(r->sighting.utc.utc_us, f.now.utc_us);
  // Axis 0 carried from its crossing by the star's azimuth drift since: the star's azimuth at
  // the sighting, 0.004 * (tb - ta) past the grid line.
  EXPECT_NEAR(r->sighting.axis0_deg, a0 + 0.004 * (tb_s - ta_s), 1e-6);
  EXPECT_NEAR(r->sighting.axis0_deg, r->place.az_deg, 1e-6);
  EXPECT_NEAR(r->sighting.axis1_deg, a1, 1e-9);
  EXPECT_NEAR(r->sighting.axis1_deg, r->place.el_deg, 1e-6);
  EXPECT_FALSE(s.crossing(0));  // the marks are used up
  EXPECT_FALSE(s.crossing(1));
}

// Enter after one mark: the marked axis from its crossing, the other at the set point; marks are
// refused until the mount is at its set point, and a new target, an undo, drop them.
TEST(AlignSession, OneMarkThenEnterAndWhatDropsMarks) {
  Fixture f;
  f.sky.add("Vega", 301.23, 40.27, 0.0);
  f.sky.add("Deneb", 20.0, 50.0, 1.2);
  f.sky.drift_deg_s["Vega"] = SkyPlace{-0.002, 0.001};
  f.sky.drift_from = t0();
  AlignSession s = f.session();
  ASSERT_TRUE(s.propose());
  EXPECT_THROW((void)s.mark(0), host::InputError);  // never moved
  s.slew();
  f.rot.at = {300.9, 40.3};  // 0.3 deg short
  EXPECT_THROW((void)s.mark(0), host::InputError);
  f.rot.at = {301.2, 40.3};
  EXPECT_EQ(s.mark(0), nullptr);
  const double a0 = s.crossing(0)->axis_deg;
  f.now = Instant{t0().utc_us + 10'000'000};
  const SessionSighting& r = s.record();
  EXPECT_NEAR(r.sighting.axis0_deg, a0 - 0.002 * 10, 1e-6);
  EXPECT_NEAR(r.sighting.axis1_deg, std::round(40.3 * 6400 / 360) * 360 / 6400, 1e-9);
  // A mark, then an undo: gone; a mark, then the next target: gone.
  ASSERT_TRUE(s.propose());
  ASSERT_EQ(s.target()->name, "Deneb");
  s.slew();
  f.rot.at = {20.0, 50.0};
  EXPECT_EQ(s.mark(1), nullptr);
  EXPECT_TRUE(s.undo());
  EXPECT_FALSE(s.crossing(1));
  EXPECT_EQ(s.mark(1), nullptr);
  ASSERT_TRUE(s.skip());
  EXPECT_FALSE(s.crossing(1));
}

TEST(AlignSession, RecordRefusedUntilTheMountArrives) {
  Fixture f;
  f.sky.add("Vega", 301.23, 40.27, 0.0);
  AlignSession s = f.session();
  s.propose();
  EXPECT_THROW(s.record(), host::InputError);  // never moved
  s.slew();
  f.rot.at = {301.0, 40.3};  // still 0.2 deg short
  EXPECT_FALSE(s.arrived(s.read()));
  EXPECT_THROW(s.record(), host::InputError);
  f.rot.at = {301.2, 40.3};
  EXPECT_TRUE(s.arrived(s.read()));
  EXPECT_NO_THROW(s.record());
}

TEST(AlignSession, AzimuthTurnNearestThePresentSetPointAndLimits) {
  Fixture f;
  f.sky.add("West", -60.0 + 360.0, 30, 0.0);
  AlignSession s = f.session();
  s.propose();
  s.slew();
  EXPECT_DOUBLE_EQ(f.rot.sets.back().az_deg, 300.0);  // the rotator's 0..360
  // The read-back at 0..360 of a set point agrees modulo a turn.
  EXPECT_TRUE(s.arrived(host::RotatorPosition{300.0, 30.0}));
  s.jog(1, 100);  // clamped to the elevation limit
  EXPECT_DOUBLE_EQ(f.rot.sets.back().el_deg, 90.0);
  EXPECT_THROW(
      {
        Fixture g;
        AlignSession e = g.session();
        e.slew();
      },
      host::InputError);
}

TEST(AlignSession, TheFittedModelDrivesTheSlewsFromTheThirdSighting) {
  Fixture f;
  f.sky.add("A", 20, 30, 0.0);
  f.sky.add("B", 140, 50, 0.5);
  f.sky.add("C", 260, 35, 1.0);
  f.sky.add("D", 200, 60, 1.5);
  AlignSession s = f.session();
  // The operator finds every target 1.0 deg further in azimuth and 0.5 lower than predicted.
  const auto sight = [&] {
    ASSERT_TRUE(s.propose());
    s.slew();
    for (int i = 0; i < 10; ++i) s.jog(0, 0.1);
    for (int i = 0; i < 5; ++i) s.jog(1, -0.1);
    s.record();
  };
  sight();
  sight();
  EXPECT_TRUE(f.fitter.calls.empty());
  EXPECT_TRUE(s.model().empty());
  sight();
  ASSERT_EQ(f.fitter.calls.size(), 1U);
  EXPECT_EQ(f.fitter.calls[0], 3U);
  EXPECT_NEAR(s.model().get(PointingTerm::kIndex0), -1.0, 0.03);
  ASSERT_TRUE(s.propose());
  const SkyPlace fourth = f.sky.places.at(s.target()->name);
  s.slew();  // now straight onto it
  EXPECT_NEAR(f.rot.sets.back().az_deg, fourth.az_deg + 1.0, 1e-9);
  EXPECT_NEAR(f.rot.sets.back().el_deg, fourth.el_deg - 0.5, 1e-9);
  // Undo below three sightings: back to the mount's own model.
  s.undo();
  EXPECT_TRUE(s.model().empty());
}

}  // namespace
}  // namespace lazo::app
