// Mount kinematics: forward/inverse round trips for every mount type, with and without
// alignment, known directions, axis unit conversions and limit checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "lazo/mount/mount.hpp"

namespace lazo {
namespace {

constexpr MountType kAllTypes[] = {MountType::kAzEl, MountType::kAzElFlip, MountType::kEquatorial,
                                   MountType::kXyNorthSouth, MountType::kXyEastWest};

MountConfig config_of(MountType t, bool aligned) {
  MountConfig c = reference_mount_config();
  c.type = t;
  for (AxisConfig& a : c.axis) {
    a.min_deg = -400;
    a.max_deg = 400;
  }
  if (aligned) {
    c.alignment.az_offset_deg = 12.5;
    c.alignment.el_index_deg = -0.7;
    c.alignment.tilt_north_deg = 1.3;
    c.alignment.tilt_east_deg = -2.1;
  }
  return c;
}

MountModel model(MountType t, bool aligned, double lat_deg = -34.587353) {
  const auto m = MountModel::create(config_of(t, aligned), lat_deg);
  EXPECT_TRUE(m.has_value());
  return *m;
}

double sep_deg(Vec3 a, Vec3 b) { return angle_between_rad(a, b) * kRadToDeg; }

// Deterministic pseudo-random unit vectors (xorshift), no <random> state in globals.
struct Rng {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  double next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  }
  Vec3 unit() {
    const double z = 2 * next() - 1;
    const double ph = kTwoPi * next();
    const double r = std::sqrt(1 - z * z);
    return {r * std::cos(ph), r * std::sin(ph), z};
  }
};

TEST(Mount, RoundTripEveryTypeBothBranchesWithAndWithoutAlignment) {
  for (MountType t : kAllTypes) {
    for (bool aligned : {false, true}) {
      for (double lat : {-34.587353, 51.5, 0.0}) {
        const MountModel m = model(t, aligned, lat);
        Rng rng;
        double worst = 0;
        int tested = 0;
        for (int i = 0; i < 4000; ++i) {
          const Vec3 d = rng.unit();
          if (m.singularity_distance_deg(d) < 0.5) continue;
          for (int branch = 0; branch < 2; ++branch) {
            const AxisAngles a = m.inverse(d, branch);
            const Vec3 f = m.forward(a.deg[0], a.deg[1]);
            worst = std::fmax(worst, norm(f - d));
            ++tested;
          }
        }
        EXPECT_GT(tested, 7000);
        EXPECT_LT(worst, 1e-12) << to_string(t) << " aligned " << aligned << " lat " << lat;
      }
    }
  }
}

TEST(Mount, InverseOfForwardRecoversAxisAngles) {
  for (MountType t : kAllTypes) {
    for (bool aligned : {false, true}) {
      const MountModel m = model(t, aligned);
      const double idx = aligned ? -0.7 : 0.0;
      for (double a0 = -179.0; a0 <= 179.0; a0 += 7.3) {
        for (double a1 = -89.0 - idx + 0.5; a1 <= 89.0 - idx; a1 += 4.1) {
          const AxisAngles b0 = m.inverse(m.forward(a0, a1), 0);
          EXPECT_NEAR(b0.deg[0], a0, 1e-9);
          EXPECT_NEAR(b0.deg[1], a1, 1e-9);
          // The second solution points the same way.
          const AxisAngles b1 = m.inverse(m.forward(a0, a1), 1);
          EXPECT_LT(sep_deg(m.forward(b1.deg[0], b1.deg[1]), m.forward(a0, a1)), 1e-9);
          EXPECT_NEAR(wrap180_deg(b1.deg[0] - a0 - 180.0), 0.0, 1e-9);
        }
      }
    }
  }
}

TEST(Mount, KnownDirections) {
  const MountModel azel = model(MountType::kAzEl, false);
  EXPECT_LT(norm(azel.forward(0, 0) - Vec3{0, 1, 0}), 1e-15);     // north
  EXPECT_LT(norm(azel.forward(90, 0) - Vec3{1, 0, 0}), 1e-15);    // east
  EXPECT_LT(norm(azel.forward(123, 90) - Vec3{0, 0, 1}), 1e-15);  // zenith, any azimuth
  const MountModel flip = model(MountType::kAzElFlip, false);
  // Over the top: azimuth 0, elevation 150 looks south at 30 deg.
  EXPECT_LT(sep_deg(flip.forward(0, 150), enu_unit_from_az_el(180, 30)), 1e-12);

  // Equatorial, southern station: the elevated pole is the south celestial pole (dec -90),
  // due south at elevation |lat|; the equator culminates in the north at 90 - |lat|.
  const double lat = -34.587353;
  const MountModel eq = model(MountType::kEquatorial, false, lat);
  EXPECT_LT(sep_deg(eq.forward(0, -90), enu_unit_from_az_el(180, -lat)), 1e-12);
  EXPECT_LT(sep_deg(eq.forward(0, 0), enu_unit_from_az_el(0, 90 + lat)), 1e-12);
  EXPECT_LT(sep_deg(eq.forward(90, 0), enu_unit_from_az_el(270, 0)), 1e-12);  // HA +6 h: west
  const MountModel eqn = model(MountType::kEquatorial, false, 51.5);
  EXPECT_LT(sep_deg(eqn.forward(0, 90), enu_unit_from_az_el(0, 51.5)), 1e-12);
  EXPECT_LT(sep_deg(eqn.forward(0, 0), enu_unit_from_az_el(180, 90 - 51.5)), 1e-12);

  // X-Y: zero is the zenith; N-S primary tilts the beam east, E-W primary tilts it north.
  const MountModel ns = model(MountType::kXyNorthSouth, false);
  EXPECT_LT(norm(ns.forward(0, 0) - Vec3{0, 0, 1}), 1e-15);
  EXPECT_LT(sep_deg(ns.forward(30, 0), enu_unit_from_az_el(90, 60)), 1e-12);
  EXPECT_LT(sep_deg(ns.forward(0, 30), enu_unit_from_az_el(0, 60)), 1e-12);
  const MountModel ew = model(MountType::kXyEastWest, false);
  EXPECT_LT(sep_deg(ew.forward(30, 0), enu_unit_from_az_el(0, 60)), 1e-12);
  EXPECT_LT(sep_deg(ew.forward(0, 30), enu_unit_from_az_el(90, 60)), 1e-12);
}

TEST(Mount, AlignmentTermsActAsDocumented) {
  MountConfig c = config_of(MountType::kAzEl, false);
  c.alignment.az_offset_deg = 10;
  auto m = MountModel::create(c);
  ASSERT_TRUE(m.has_value());
  double az = 0, el = 0;
  az_el_of_enu(m->forward(0, 0), &az, &el);
  EXPECT_NEAR(az, 10.0, 1e-12);
  EXPECT_NEAR(el, 0.0, 1e-12);

  c.alignment = Alignment{};
  c.alignment.el_index_deg = 0.5;
  m = MountModel::create(c);
  ASSERT_TRUE(m.has_value());
  az_el_of_enu(m->forward(45, 20), &az, &el);
  EXPECT_NEAR(az, 45.0, 1e-12);
  EXPECT_NEAR(el, 20.5, 1e-12);

  c.alignment = Alignment{};
  c.alignment.tilt_north_deg = 2;
  m = MountModel::create(c);
  ASSERT_TRUE(m.has_value());
  az_el_of_enu(m->forward(0, 90), &az, &el);  // base vertical leans north
  EXPECT_NEAR(az, 0.0, 1e-9);
  EXPECT_NEAR(el, 88.0, 1e-12);

  c.alignment = Alignment{};
  c.alignment.tilt_east_deg = 3;
  m = MountModel::create(c);
  ASSERT_TRUE(m.has_value());
  az_el_of_enu(m->forward(0, 90), &az, &el);  // ... and east
  EXPECT_NEAR(az, 90.0, 1e-9);
  EXPECT_NEAR(el, 87.0, 1e-12);

  // Alignment moves the singularity with the base: the keyhole is the tilted vertical.
  EXPECT_NEAR(m->singularity_distance_deg(enu_unit_from_az_el(90, 87)), 0.0, 1e-9);
}

TEST(Mount, BestSecondaryIsClosestPointOfTheGreatCircle) {
  const MountModel m = model(MountType::kAzEl, true);
  const Vec3 target = enu_unit_from_az_el(100, 89.5);
  double residual = 0;
  const double a0 = 10.0;  // primary held perpendicular to the target azimuth
  const double a1 = m.best_secondary_deg(a0, target, &residual);
  double best = 1e9;
  for (double s = a1 - 1; s <= a1 + 1; s += 1e-3) {
    best = std::fmin(best, sep_deg(m.forward(a0, s), target));
  }
  EXPECT_NEAR(sep_deg(m.forward(a0, a1), target), residual, 1e-9);
  EXPECT_LE(residual, best + 1e-9);
  // On the circle the residual is 0.
  (void)m.best_secondary_deg(a0, m.forward(a0, 33), &residual);
  EXPECT_NEAR(residual, 0.0, 1e-9);
}

TEST(Mount, SecondBranchRules) {
  EXPECT_FALSE(model(MountType::kAzEl, false).second_branch_allowed());
  EXPECT_TRUE(model(MountType::kAzElFlip, false).second_branch_allowed());
  EXPECT_TRUE(model(MountType::kEquatorial, false).second_branch_allowed());
}

TEST(Mount, MicrostepConversionsWithDirection) {
  AxisConfig a = reference_mount_config().axis[0];
  EXPECT_NEAR(a.deg_per_microstep(), 0.05625, 1e-15);
  EXPECT_NEAR(usteps_from_deg(a, 90.0), 1600.0, 1e-9);
  EXPECT_NEAR(deg_from_usteps(a, 1600.0), 90.0, 1e-12);
  a.direction = -1;
  EXPECT_NEAR(usteps_from_deg(a, 90.0), -1600.0, 1e-9);
  EXPECT_NEAR(deg_from_usteps(a, -1600.0), 90.0, 1e-12);
  a.gear_ratio = 3.0;
  EXPECT_NEAR(usteps_from_deg(a, 1.0), -6400.0 * 3.0 / 360.0, 1e-9);
  EXPECT_EQ(round_usteps(2.5), 2);  // round half to even (nearbyint)
  EXPECT_EQ(round_usteps(-3.6), -4);
  EXPECT_EQ(round_usteps(1e300), INT32_MAX);
  EXPECT_EQ(round_usteps(std::nan("")), INT32_MIN);
  for (double deg = -270; deg <= 270; deg += 0.37) {
    EXPECT_NEAR(deg_from_usteps(a, usteps_from_deg(a, deg)), deg, 1e-12);
  }
}

TEST(Mount, ValidationAndLimits) {
  MountConfig c = reference_mount_config();
  EXPECT_TRUE(MountModel::create(c).has_value());
  c.axis[1].direction = 0;
  auto r = MountModel::create(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, MountErrorCode::kAxis);
  EXPECT_EQ(r.error().axis_error.code, AxisErrorCode::kDirection);
  EXPECT_EQ(r.error().axis_error.axis, 1);
  c = reference_mount_config();
  c.alignment.tilt_east_deg = 11;
  r = MountModel::create(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, MountErrorCode::kAlignment);
  c = reference_mount_config();
  c.type = MountType::kEquatorial;
  r = MountModel::create(c, 95.0);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, MountErrorCode::kLatitude);
  c = reference_mount_config();
  c.axis[0].microsteps = 0;
  r = MountModel::create(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().axis_error.code, AxisErrorCode::kSteps);

  const AxisConfig a = reference_mount_config().axis[1];
  EXPECT_TRUE(check_axis_position(a, 45).ok());
  LimitCheck lc = check_axis_position(a, 91);
  EXPECT_EQ(lc.kind, LimitKind::kAboveMax);
  EXPECT_NEAR(lc.excess, 1.0, 1e-12);
  lc = check_axis_motion(a, -31, 0);
  EXPECT_EQ(lc.kind, LimitKind::kRate);
  lc = check_axis_motion(a, 10, 25);
  EXPECT_EQ(lc.kind, LimitKind::kAccel);
}

}  // namespace
}  // namespace lazo
