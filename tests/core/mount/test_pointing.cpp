#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>

#include "core/mount/hand_aligned_model.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/mount/pointing.hpp"

namespace lazo {
namespace {

constexpr MountType kTypes[] = {MountType::kAzEl, MountType::kAzElFlip, MountType::kEquatorial,
                                MountType::kXyNorthSouth, MountType::kXyEastWest};

TEST(PointingTerms, NamesAreUniqueWithinATypeAndRoundTrip) {
  for (MountType type : kTypes) {
    std::set<std::string> seen;
    for (int i = 0; i < kPointingTermCount; ++i) {
      const auto t = static_cast<PointingTerm>(i);
      const std::string name = pointing_term_name(t, type);
      EXPECT_TRUE(seen.insert(name).second) << name << " twice for " << to_string(type);
      const auto back = pointing_term_from_name(name.c_str(), type);
      ASSERT_TRUE(back) << name;
      EXPECT_EQ(*back, t);
      std::string lower = name;
      for (char& c : lower) c = c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
      const auto back_lower = pointing_term_from_name(lower.c_str(), type);
      ASSERT_TRUE(back_lower) << lower;
      EXPECT_EQ(*back_lower, t);
    }
  }
}

TEST(PointingTerms, TpointNamesPerMountType) {
  EXPECT_STREQ(pointing_term_name(PointingTerm::kIndex0, MountType::kAzEl), "IA");
  EXPECT_STREQ(pointing_term_name(PointingTerm::kNonPerp, MountType::kAzEl), "NPAE");
  EXPECT_STREQ(pointing_term_name(PointingTerm::kIndex0, MountType::kEquatorial), "IH");
  EXPECT_STREQ(pointing_term_name(PointingTerm::kTilt1, MountType::kEquatorial), "MA");
  EXPECT_STREQ(pointing_term_name(PointingTerm::kCollimation, MountType::kEquatorial), "CH");
  EXPECT_STREQ(pointing_term_name(PointingTerm::kIndex1, MountType::kXyEastWest), "IY");
  // "IH" is not an az-el name.
  EXPECT_EQ(pointing_term_from_name("IH", MountType::kAzEl).error(), TermNameError::kUnknown);
  EXPECT_EQ(pointing_term_from_name("", MountType::kAzEl).error(), TermNameError::kNoName);
  EXPECT_EQ(pointing_term_from_name(nullptr, MountType::kAzEl).error(), TermNameError::kNoName);
}

TEST(PointingTerms, OnlyThePrimaryIndexIsLostWithoutAHomeSwitch) {
  for (int i = 0; i < kPointingTermCount; ++i) {
    const auto t = static_cast<PointingTerm>(i);
    EXPECT_EQ(pointing_term_persistence(t, true), TermPersistence::kHolds);
    EXPECT_EQ(pointing_term_persistence(t, false), t == PointingTerm::kIndex0
                                                       ? TermPersistence::kLostAtPowerCycle
                                                       : TermPersistence::kHolds);
  }
}

TEST(PointingModel, SetClearAndPresence) {
  PointingModel m;
  EXPECT_TRUE(m.empty());
  m.set(PointingTerm::kFlexure, 0.02);
  EXPECT_TRUE(m.has(PointingTerm::kFlexure));
  EXPECT_FALSE(m.has(PointingTerm::kIndex0));
  EXPECT_DOUBLE_EQ(m.get(PointingTerm::kFlexure), static_cast<double>(0.02F));
  m.value[static_cast<int>(PointingTerm::kIndex0)] = 5.0F;  // not present: does not count
  EXPECT_DOUBLE_EQ(m.get(PointingTerm::kIndex0), 0.0);
  m.clear(PointingTerm::kFlexure);
  EXPECT_TRUE(m.empty());
  EXPECT_STREQ(pointing_term_unit(PointingTerm::kScale1), "");
  EXPECT_STREQ(pointing_term_unit(PointingTerm::kTilt0), "deg");
}

// ---- The model in the kinematics (MountModel with config.model) -----------------------------

MountModel make(MountType type, const PointingModel& pm, double lat = 47.0,
                Alignment al = Alignment{}) {
  MountConfig c = reference_mount_config();
  c.type = type;
  c.alignment = al;
  c.model = pm;
  auto r = MountModel::create(c, lat);
  EXPECT_TRUE(r.has_value());
  return *r;
}

// Every term present, sizes of a badly aligned hand-built mount.
PointingModel full_model() {
  PointingModel pm = test::hand_aligned_model();
  using T = PointingTerm;
  pm.set(T::kScale0, 2e-3);
  pm.set(T::kScale1, -1e-3);
  pm.set(T::kHarm0Sin2, 0.01);
  pm.set(T::kHarm0Cos2, -0.02);
  pm.set(T::kHarm1Sin2, 0.015);
  pm.set(T::kHarm1Cos2, 0.005);
  return pm;
}

Vec3 dir_of(double az_deg, double el_deg) {
  const double a = az_deg * kDegToRad;
  const double e = el_deg * kDegToRad;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}
double sep_deg(Vec3 a, Vec3 b) { return angle_between_rad(a, b) * kRadToDeg; }

TEST(PointingKinematics, AModelWithNoTermPresentIsIgnoredBitForBit) {
  // Values without their presence bit (as a cleared term leaves them) take no part: forward,
  // inverse and best_secondary_deg are those of the mount without a model, bit for bit (the
  // plan-byte and board tests hold the closed form itself against stored results).
  PointingModel junk = full_model();
  junk.present = 0;
  for (MountType type : kTypes) {
    const Alignment al{0.7, -0.3, 0.4, -0.2};
    const MountModel a = make(type, PointingModel{}, 47.0, al);
    const MountModel b = make(type, junk, 47.0, al);
    for (double a0 = -170; a0 < 180; a0 += 37) {
      for (double a1 = -80; a1 < 90; a1 += 23) {
        const Vec3 f = a.forward(a0, a1);
        const Vec3 g = b.forward(a0, a1);
        EXPECT_EQ(std::memcmp(&f, &g, sizeof f), 0);
        for (int br = 0; br < 2; ++br) {
          const AxisAngles x = a.inverse(f, br);
          const AxisAngles y = b.inverse(f, br);
          EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0);
        }
        double ra = 0, rb = 0;
        EXPECT_EQ(a.best_secondary_deg(a0 + 7, f, &ra), b.best_secondary_deg(a0 + 7, f, &rb));
        EXPECT_EQ(ra, rb);
      }
    }
  }
  // A term present with the value 0 is the same mount (to rounding), through the model path.
  PointingModel zero;
  zero.set(PointingTerm::kCollimation, 0.0);
  for (MountType type : kTypes) {
    const MountModel a = make(type, PointingModel{});
    const MountModel b = make(type, zero);
    for (double az = 0; az < 360; az += 41) {
      const Vec3 d = dir_of(az, 33);
      for (int br = 0; br < 2; ++br) {
        const AxisAngles x = a.inverse(d, br);
        const AxisAngles y = b.inverse(d, br);
        EXPECT_NEAR(x.deg[0], y.deg[0], 1e-9);
        EXPECT_NEAR(x.deg[1], y.deg[1], 1e-9);
      }
    }
  }
}

TEST(PointingKinematics, RoundTripWithEveryTermEveryTypeBothBranches) {
  const PointingModel pm = full_model();
  double worst_dir = 0, worst_read = 0;
  for (MountType type : kTypes) {
    for (double lat : {47.0, -33.0}) {
      const MountModel m = make(type, pm, lat, Alignment{0.5, 0.1, -0.3, 0.2});
      for (double az = -175; az < 180; az += 13) {
        for (double el = 2; el < 88; el += 7) {
          const Vec3 d = dir_of(az, el);
          // Stay clear of the singular directions, where the collimation leaves a direction
          // out of reach and a0 is undetermined.
          if (m.singularity_distance_deg(d) < 3.0) continue;
          for (int br = 0; br < 2; ++br) {
            const AxisAngles a = m.inverse(d, br);
            worst_dir = std::fmax(worst_dir, sep_deg(m.forward(a.deg[0], a.deg[1]), d));
            // The readings are the exact ones of that branch: forward again and back.
            const Vec3 f = m.forward(a.deg[0], a.deg[1]);
            const AxisAngles b = m.inverse(f, br);
            worst_read = std::fmax(worst_read, std::fabs(wrap180_deg(b.deg[0] - a.deg[0])));
            worst_read = std::fmax(worst_read, std::fabs(b.deg[1] - a.deg[1]));
            // Near the ideal solution of that branch (the terms are small).
            const AxisAngles ideal =
                make(type, PointingModel{}, lat, Alignment{0.5, 0.1, -0.3, 0.2}).inverse(d, br);
            EXPECT_LT(std::fabs(wrap180_deg(a.deg[0] - ideal.deg[0])), 10.0);
            EXPECT_LT(std::fabs(a.deg[1] - ideal.deg[1]), 10.0);
          }
        }
      }
    }
  }
  std::printf("model round trip: direction %.3g deg, readings %.3g deg\n", worst_dir, worst_read);
  EXPECT_LT(worst_dir, 1e-10);
  EXPECT_LT(worst_read, 1e-9);
}

TEST(PointingKinematics, ReadingsToDirectionToReadings) {
  // From readings (every type, both halves of the secondary's range), forward then inverse on
  // the branch those readings are on gives the readings back.
  const PointingModel pm = full_model();
  for (MountType type : kTypes) {
    const MountModel m = make(type, pm);
    for (double r0 = -160; r0 < 170; r0 += 29) {
      for (double r1 = 5; r1 < 175; r1 += 17) {
        if (std::fabs(r1 - 90) < 4) continue;  // the singular direction
        const Vec3 f = m.forward(r0, r1);
        if (m.singularity_distance_deg(f) < 3.0) continue;
        const int br = r1 < 90 ? 0 : 1;
        const AxisAngles a = m.inverse(f, br);
        EXPECT_NEAR(wrap180_deg(a.deg[0] - r0), 0.0, 1e-9) << to_string(type) << r0 << " " << r1;
        EXPECT_NEAR(a.deg[1], r1, 1e-9) << to_string(type) << " " << r0 << " " << r1;
      }
    }
  }
}

// The sky position of a beam in TPOINT's coordinates: az-el with azimuth from south through
// east (TPOINT's external convention), HA/Dec for the equatorial.
struct Sky {
  double x, y;  // az (S=0, E=90) and el, or HA (west positive) and dec, deg
};
Sky tpoint_altaz(Vec3 d) {
  return {wrap180_deg(180.0 - std::atan2(d.x, d.y) * kRadToDeg), std::asin(d.z) * kRadToDeg};
}
Sky hadec(Vec3 d, double lat) {
  const AxisAngles a = make(MountType::kEquatorial, PointingModel{}, lat).inverse(d, 0);
  return {a.deg[0], a.deg[1]};
}

// One small term alone: the change of the sky position against TPOINT's formula (tptPterms:
// "true = telescope + correction"), times the sign lazo's term has against TPOINT's.
void expect_signature(MountType type, PointingTerm t, double sign,
                      void (*formula)(double x, double y, double v, double* dx, double* dy)) {
  constexpr double kV = 1e-3;  // deg: small enough for the first order
  constexpr double kLat = 47.0;
  PointingModel pm;
  pm.set(t, kV);
  const MountModel ideal = make(type, PointingModel{}, kLat);
  const MountModel m = make(type, pm, kLat);
  const bool eq = type == MountType::kEquatorial;
  for (double r0 = -150; r0 < 180; r0 += 30) {
    for (double r1 = 10; r1 <= 70; r1 += 15) {
      const Sky raw = eq ? hadec(ideal.forward(r0, r1), kLat) : tpoint_altaz(ideal.forward(r0, r1));
      const Sky tru = eq ? hadec(m.forward(r0, r1), kLat) : tpoint_altaz(m.forward(r0, r1));
      double fx = 0, fy = 0;
      formula(raw.x * kDegToRad, raw.y * kDegToRad, kV, &fx, &fy);
      const double dx = wrap180_deg(tru.x - raw.x);
      const double dy = tru.y - raw.y;
      const double tol = 2e-3 * kV * (1.0 + std::fabs(fx / kV) + std::fabs(fy / kV));
      EXPECT_NEAR(dx, sign * fx, tol) << pointing_term_name(t, type) << " at " << r0 << "," << r1;
      EXPECT_NEAR(dy, sign * fy, tol) << pointing_term_name(t, type) << " at " << r0 << "," << r1;
    }
  }
}

TEST(PointingKinematics, AzElSignaturesAreTpointsUpToTheStatedSign) {
  using T = PointingTerm;
  const MountType az = MountType::kAzEl;
  // TPOINT (tptPterms, azimuth S=0 E=90): IA dA = +IA; IE dE = +IE; CA dA = +CA sec E;
  // NPAE dA = +NPAE tan E; AN dA = +AN sin A tan E, dE = +AN cos A; AW dA = -AW cos A tan E,
  // dE = +AW sin A; TF dE = -TF cos E. lazo's azimuth grows the other way round (N=0, E=90),
  // so IA, CA, NPAE and AW (lazo: the axis tilted towards east) are TPOINT's with the sign
  // flipped; IE, AN (tilted towards north) and TF (droop) are TPOINT's as they are.
  expect_signature(az, T::kIndex0, -1, [](double, double, double v, double* dx, double* dy) {
    *dx = v;
    *dy = 0;
  });
  expect_signature(az, T::kIndex1, +1, [](double, double, double v, double* dx, double* dy) {
    *dx = 0;
    *dy = v;
  });
  expect_signature(az, T::kCollimation, -1, [](double, double e, double v, double* dx, double* dy) {
    *dx = v / std::cos(e);
    *dy = 0;
  });
  expect_signature(az, T::kNonPerp, -1, [](double, double e, double v, double* dx, double* dy) {
    *dx = v * std::tan(e);
    *dy = 0;
  });
  expect_signature(az, T::kTilt0, +1, [](double a, double e, double v, double* dx, double* dy) {
    *dx = v * std::sin(a) * std::tan(e);
    *dy = v * std::cos(a);
  });
  expect_signature(az, T::kTilt1, -1, [](double a, double e, double v, double* dx, double* dy) {
    *dx = -v * std::cos(a) * std::tan(e);
    *dy = v * std::sin(a);
  });
  expect_signature(az, T::kFlexure, +1, [](double, double e, double v, double* dx, double* dy) {
    *dx = 0;
    *dy = -v * std::cos(e);
  });
}

TEST(PointingKinematics, EquatorialSignaturesAreTpointsUpToTheStatedSign) {
  using T = PointingTerm;
  const MountType eq = MountType::kEquatorial;
  // TPOINT (tptPterms): IH dH = +IH; ID dD = +ID; CH dH = +CH sec D; NP dH = +NP tan D;
  // ME dH = +ME sin H tan D, dD = +ME cos H (the mount's pole below the true pole);
  // MA dH = -MA cos H tan D, dD = +MA sin H (the pole right of north); TF as for az-el.
  // lazo's HA grows westwards as TPOINT's: IH, ID, CH, NP, TF agree; lazo's ME tilts the polar
  // axis towards the equator on the meridian (up, in the north) and MA towards the west, the
  // opposite of TPOINT's positive senses.
  expect_signature(eq, T::kIndex0, +1, [](double, double, double v, double* dx, double* dy) {
    *dx = v;
    *dy = 0;
  });
  expect_signature(eq, T::kIndex1, +1, [](double, double, double v, double* dx, double* dy) {
    *dx = 0;
    *dy = v;
  });
  expect_signature(eq, T::kCollimation, +1, [](double, double d, double v, double* dx, double* dy) {
    *dx = v / std::cos(d);
    *dy = 0;
  });
  expect_signature(eq, T::kNonPerp, +1, [](double, double d, double v, double* dx, double* dy) {
    *dx = v * std::tan(d);
    *dy = 0;
  });
  expect_signature(eq, T::kTilt0, -1, [](double h, double d, double v, double* dx, double* dy) {
    *dx = v * std::sin(h) * std::tan(d);
    *dy = v * std::cos(h);
  });
  expect_signature(eq, T::kTilt1, -1, [](double h, double d, double v, double* dx, double* dy) {
    *dx = -v * std::cos(h) * std::tan(d);
    *dy = v * std::sin(h);
  });
  expect_signature(eq, T::kFlexure, +1, [](double h, double d, double v, double* dx, double* dy) {
    const double phi = 47.0 * kDegToRad;
    *dx = v * std::cos(phi) * std::sin(h) / std::cos(d);
    *dy = v * (std::cos(phi) * std::cos(h) * std::sin(d) - std::sin(phi) * std::cos(d));
  });
}

TEST(PointingKinematics, ReadingTermsActOnTheReadings) {
  using T = PointingTerm;
  const MountModel ideal = make(MountType::kXyEastWest, PointingModel{});
  PointingModel pm;
  pm.set(T::kScale0, 0.01);
  pm.set(T::kScale1, -0.02);
  pm.set(T::kHarm0Sin2, 0.3);
  pm.set(T::kHarm1Cos2, -0.2);
  pm.set(T::kIndex1, 0.7);
  const MountModel m = make(MountType::kXyEastWest, pm);
  for (double r0 : {-40.0, 10.0, 35.0}) {
    for (double r1 : {-20.0, 15.0, 60.0}) {
      // The terms are stored as float: the expected angles use the stored values.
      const auto f = [](float v) { return static_cast<double>(v); };
      const double t0 = r0 * (1 + f(0.01F)) + f(0.3F) * std::sin(2 * r0 * kDegToRad);
      const double t1 = r1 * (1 + f(-0.02F)) + f(0.7F) - f(0.2F) * std::cos(2 * r0 * kDegToRad);
      EXPECT_LT(sep_deg(m.forward(r0, r1), ideal.forward(t0, t1)), 1e-12);
    }
  }
}

TEST(PointingKinematics, BestSecondaryIsTheClosestBeamOfThePrimaryReading) {
  const PointingModel pm = full_model();
  for (MountType type : kTypes) {
    const MountModel m = make(type, pm);
    for (double a0 = -150; a0 < 180; a0 += 40) {
      for (double az = 0; az < 360; az += 50) {
        const Vec3 d = dir_of(az, 40);
        double res = -1;
        const double a1 = m.best_secondary_deg(a0, d, &res);
        EXPECT_NEAR(res, sep_deg(m.forward(a0, a1), d), 1e-9);
        // No other secondary reading comes closer (a scan at 0.01 deg around it and wide).
        for (double x = -179; x < 180; x += 0.5) {
          EXPECT_GE(sep_deg(m.forward(a0, x), d), res - 1e-12);
        }
        for (double x = a1 - 0.05; x < a1 + 0.05; x += 0.01) {
          EXPECT_GE(sep_deg(m.forward(a0, x), d), res - 1e-12);
        }
      }
      // A direction on the swept curve: that reading, residual 0.
      const Vec3 on = m.forward(a0, 30.0);
      double res = -1;
      EXPECT_NEAR(m.best_secondary_deg(a0, on, &res), 30.0, 1e-9);
      EXPECT_LT(res, 1e-9);
    }
  }
}

TEST(PointingKinematics, CreateChecksTheModel) {
  using T = PointingTerm;
  MountConfig c = reference_mount_config();
  c.model.set(T::kTilt0, kMaxModelAngleDeg);
  c.model.set(T::kScale1, -kMaxModelScale);
  EXPECT_TRUE(MountModel::create(c).has_value());
  c.model.set(T::kCollimation, 10.5);
  auto r = MountModel::create(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, MountErrorCode::kModel);
  EXPECT_NEAR(r.error().value, 10.5, 1e-6);
  c.model.set(T::kCollimation, 0.1);
  c.model.set(T::kScale0, 0.06);
  r = MountModel::create(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, MountErrorCode::kModel);
  c.model.set(T::kScale0, 0.0);
  c.model.value[static_cast<int>(T::kFlexure)] = std::nanf("");
  EXPECT_TRUE(MountModel::create(c).has_value());  // not present: not looked at
  c.model.set(T::kFlexure, std::nan(""));
  r = MountModel::create(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, MountErrorCode::kModel);
  EXPECT_STRNE(to_string(MountErrorCode::kModel), "unknown mount error");
}

}  // namespace
}  // namespace lazo
