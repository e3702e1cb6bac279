// Unit tests of lazo::sgp4 (the acceptance runs are test_sgp4_vallado.cpp and
// tests/extended/test_sgp4_catalog.cpp). Element sets are cases of Vallado's verification set
// SGP4-VER.TLE (AIAA 2006-6753); expected values are from tcppver.out (printed to 1e-8 km,
// 1e-9 km/s) or from python-sgp4 2.15 (satrec attributes, as noted).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/sgp4_status.hpp"
#include "lazo/elements/elements.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/sgp4/sgp4.hpp"

namespace {

using namespace lazo::sgp4;  // NOLINT
using lazo::sgp4::testing::propagate_into;

struct Tle {
  const char* line1;
  const char* line2;
};

constexpr Tle k00005{"1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753",
                     "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667"};
constexpr Tle k06251{"1 06251U 62025E   06176.82412014  .00008885  00000-0  12808-3 0  3985",
                     "2 06251  58.0579  54.0425 0030035 139.1568 221.1854 15.56387291  6774"};
constexpr Tle k08195{"1 08195U 75081A   06176.33215444  .00000099  00000-0  11873-3 0   813",
                     "2 08195  64.1586 279.0717 6877146 264.7651  20.2257  2.00491383225656"};
constexpr Tle k09998{"1 09998U 74033F   05148.79417928 -.00000112  00000-0  00000+0 0  4480",
                     "2 09998   9.4958 313.1750 0270971 327.5225  30.8097  1.16186785 45878"};
constexpr Tle k11801{"1 11801U          80230.29629788  .01431103  00000-0  14311-1      13",
                     "2 11801  46.7916 230.4354 7318036  47.4722  10.4117  2.28537848    13"};
constexpr Tle k14128{"1 14128U 83058A   06176.02844893 -.00000158  00000-0  10000-3 0  9627",
                     "2 14128  11.4384  35.2134 0011562  26.4582 333.5652  0.98870114 46093"};
constexpr Tle k22312{"1 22312U 93002D   06094.46235912  .99999999  81888-5  49949-3 0  3953",
                     "2 22312  62.1486  77.4698 0308723 267.9229  88.7392 15.95744531 98783"};
constexpr Tle k28057{"1 28057U 03049A   06177.78615833  .00000060  00000-0  35940-4 0  1836",
                     "2 28057  98.4283 247.6961 0000884  88.1964 271.9322 14.35478080140550"};
constexpr Tle k28626{"1 28626U 05008A   06176.46683397 -.00000205  00000-0  10000-3 0  2190",
                     "2 28626   0.0019 286.9433 0000335  13.7918  55.6504  1.00270176  4891"};
constexpr Tle k28872{"1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534",
                     "2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708"};
constexpr Tle k33333{"1 33333U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534",
                     "2 33333  96.4736 157.9986 9950000 244.0492 110.6523  4.00004038 10708"};

lazo::ElementSet parse(const Tle& t) {
  lazo::TleOptions opt;
  opt.verify_checksum = false;
  auto r = lazo::parse_tle(t.line1, std::strlen(t.line1), t.line2, std::strlen(t.line2), opt);
  EXPECT_TRUE(r.has_value()) << t.line1;
  return r.has_value() ? *r : lazo::ElementSet{};
}

Propagator make(const Tle& t, OpsMode ops = OpsMode::kImproved) {
  auto p = Propagator::create(parse(t), ops);
  EXPECT_TRUE(p.has_value());
  return p.has_value() ? *p : Propagator{};
}

void expect_state(const StateTeme& s, const double (&r)[3], const double (&v)[3]) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.r_km[i], r[i], 2e-7) << "r[" << i << "]";
    EXPECT_NEAR(s.v_km_s[i], v[i], 2e-9) << "v[" << i << "]";
  }
}

bool all_nan(const StateTeme& s) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isnan(s.r_km[i]) || !std::isnan(s.v_km_s[i])) return false;
  }
  return true;
}

TEST(sgp4_gravity, Wgs72Constants) {
  const GravityModel g = gravity_model(Gravity::kWgs72);
  EXPECT_EQ(g.radius_km, 6378.135);
  EXPECT_EQ(g.mu_km3_s2, 398600.8);
  EXPECT_NEAR(g.xke_per_min, 0.07436691613317342, 1e-17);
  EXPECT_EQ(g.tumin_min, 1.0 / g.xke_per_min);
  EXPECT_EQ(g.j3_over_j2, g.j3 / g.j2);
  const GravityModel old = gravity_model(Gravity::kWgs72Old);
  EXPECT_EQ(old.xke_per_min, 0.0743669161);
  const GravityModel g84 = gravity_model(Gravity::kWgs84);
  EXPECT_EQ(g84.radius_km, 6378.137);
  EXPECT_EQ(g84.j2, 0.00108262998905);
}

TEST(sgp4_units, Conversions) {
  EXPECT_EQ(mean_motion_rad_min(15.5), 15.5 / (1440.0 / (2.0 * 3.14159265358979323846)));
  EXPECT_NEAR(mean_motion_rad_min(1.0), 2.0 * M_PI / 1440.0, 1e-18);
  EXPECT_EQ(deg_to_rad(180.0), 3.14159265358979323846);
}

TEST(sgp4_init, RegimesAndResonances) {
  struct Want {
    Tle tle;
    Regime regime;
    Drag drag;
    Resonance resonance;
  };
  const Want wants[] = {
      {k00005, Regime::kNearEarth, Drag::kFull, Resonance::kNone},
      {k28057, Regime::kNearEarth, Drag::kFull, Resonance::kNone},
      {k22312, Regime::kNearEarth, Drag::kSimplified, Resonance::kNone},  // perigee < 220 km
      {k11801, Regime::kDeepSpace, Drag::kSimplified, Resonance::kNone},
      {k08195, Regime::kDeepSpace, Drag::kSimplified, Resonance::kHalfDay},
      {k09998, Regime::kDeepSpace, Drag::kSimplified, Resonance::kOneDay},
      {k14128, Regime::kDeepSpace, Drag::kSimplified, Resonance::kOneDay},
      {k28626, Regime::kDeepSpace, Drag::kSimplified, Resonance::kOneDay},
  };
  for (const Want& w : wants) {
    const Propagator p = make(w.tle);
    EXPECT_EQ(p.regime(), w.regime) << w.tle.line1;
    EXPECT_EQ(p.drag(), w.drag) << w.tle.line1;
    EXPECT_EQ(p.resonance(), w.resonance) << w.tle.line1;
  }
}

// Epoch days since 1949-12-31 and the sidereal time at epoch, as python-sgp4 2.15 computes
// them (jdsatepoch - 2433281.5; satrec.gsto for opsmode 'i' and 'a'): equal to the bit.
TEST(sgp4_init, EpochAndSiderealTimeMatchReference) {
  struct Want {
    Tle tle;
    double epoch_days;
    double gsto_i;
    double gsto_a;
  };
  const Want wants[] = {
      {k00005, 18441.78495062003, 3.4691723423794016, 3.4691723423920777},
      {k08195, 20630.332154440228, 0.574180126904011, 0.5741801269247517},
      {k11801, 11187.29629787989, 1.265125075734467, 1.2651250757338985},
      {k28626, 20630.466833970044, 1.4227134337369165, 1.422713433757032},
  };
  for (const Want& w : wants) {
    const Propagator pi = make(w.tle, OpsMode::kImproved);
    const Propagator pa = make(w.tle, OpsMode::kAfspc);
    EXPECT_EQ(pi.epoch_days_since_1950(), w.epoch_days) << w.tle.line1;
    EXPECT_NEAR(pi.gmst_at_epoch_rad(), w.gsto_i, 4e-15) << w.tle.line1;
    EXPECT_NEAR(pa.gmst_at_epoch_rad(), w.gsto_a, 4e-15) << w.tle.line1;
  }
}

TEST(sgp4_init, RejectsUndefinedElements) {
  const lazo::ElementSet good = parse(k00005);
  auto expect_error = [](const lazo::ElementSet& e, InitErrorCode code, ElementField field) {
    auto p = Propagator::create(e);
    ASSERT_FALSE(p.has_value());
    EXPECT_EQ(p.error().code, code) << to_string(p.error().code);
    EXPECT_EQ(p.error().field, field) << to_string(p.error().field);
  };
  lazo::ElementSet e = good;
  e.eccentricity = 1.0;
  expect_error(e, InitErrorCode::kEccentricity, ElementField::kEccentricity);
  e.eccentricity = -1e-9;
  expect_error(e, InitErrorCode::kEccentricity, ElementField::kEccentricity);
  e = good;
  e.mean_motion_rev_day = 0.0;
  expect_error(e, InitErrorCode::kMeanMotion, ElementField::kMeanMotion);
  e.mean_motion_rev_day = -1.0;
  expect_error(e, InitErrorCode::kMeanMotion, ElementField::kMeanMotion);
  e = good;
  e.inclination_deg = std::numeric_limits<double>::quiet_NaN();
  expect_error(e, InitErrorCode::kNonFinite, ElementField::kInclination);
  e = good;
  e.bstar_per_earth_radii = std::numeric_limits<double>::infinity();
  expect_error(e, InitErrorCode::kNonFinite, ElementField::kBstar);
  e = good;
  e.ephemeris_type = 4;
  expect_error(e, InitErrorCode::kEphemerisType, ElementField::kEphemerisType);
  e.ephemeris_type = 2;  // historical SGP4 types are accepted
  EXPECT_TRUE(Propagator::create(e).has_value());
}

TEST(sgp4_propagate, MatchesTcppverSamples) {
  StateTeme s{};
  // 00005 at 360 min (near earth, full drag)
  ASSERT_EQ(propagate_into(make(k00005), 360.0, &s), Status::kOk);
  expect_state(s, {-7154.03120202, -3783.17682504, -3536.19412294},
               {4.741887409, -4.151817765, -2.093935425});
  // 28626 at 1440 min (geosynchronous, one-day resonance)
  ASSERT_EQ(propagate_into(make(k28626), 1440.0, &s), Status::kOk);
  expect_state(s, {42119.96263499, -1925.77567263, -0.19827433},
               {0.140521206, 3.071541613, 0.000179561});
  // 08195 at 2880 min (Molniya, half-day resonance)
  ASSERT_EQ(propagate_into(make(k08195), 2880.0, &s), Status::kOk);
  expect_state(s, {3417.20931586, -16038.79510665, 1894.74934058},
               {2.585515864, -2.596818146, 4.456882556});
}

TEST(sgp4_propagate, ErrorStatusesAndState) {
  StateTeme s{};
  // 28872: decays between 50 and 55 min; the decayed state is still written.
  const Propagator p28872 = make(k28872);
  EXPECT_EQ(propagate_into(p28872, 50.0, &s), Status::kOk);
  EXPECT_EQ(propagate_into(p28872, 55.0, &s), Status::kDecayed);
  EXPECT_TRUE(std::isfinite(s.r_km[0]));
  const double r = std::sqrt(s.r_km[0] * s.r_km[0] + s.r_km[1] * s.r_km[1] + s.r_km[2] * s.r_km[2]);
  EXPECT_LT(r, 6378.135);
  // 33333: semi-latus rectum negative at 25 min: NaN state.
  EXPECT_EQ(propagate_into(make(k33333), 25.0, &s), Status::kSemiLatusRectum);
  EXPECT_TRUE(all_nan(s));
  // 22312: mean eccentricity out of range.
  EXPECT_EQ(propagate_into(make(k22312), 494.2028672, &s), Status::kMeanEccentricity);
  EXPECT_TRUE(all_nan(s));
  // Non-finite time.
  const Propagator p5 = make(k00005);
  EXPECT_EQ(propagate_into(p5, std::numeric_limits<double>::quiet_NaN(), &s), Status::kNonFinite);
  EXPECT_TRUE(all_nan(s));
  EXPECT_EQ(propagate_into(p5, std::numeric_limits<double>::infinity(), &s), Status::kNonFinite);
  // Default-constructed propagator.
  const Propagator none;
  EXPECT_EQ(none.regime(), Regime::kUninitialized);
  EXPECT_EQ(propagate_into(none, 0.0, &s), Status::kUninitialized);
  EXPECT_TRUE(all_nan(s));
}

TEST(sgp4_propagate, RadiusBound) {
  // A huge negative B* on a low orbit makes the drag polynomial of a run away.
  lazo::ElementSet e{};
  e.epoch = lazo::Instant{1700000000000000};
  e.mean_motion_rev_day = 16.0;
  e.eccentricity = 0.001;
  e.inclination_deg = 30.0;
  e.bstar_per_earth_radii = -10.0;
  auto p = Propagator::create(e);
  ASSERT_TRUE(p.has_value());
  StateTeme s{};
  EXPECT_EQ(propagate_into(*p, 0.0, &s), Status::kOk);
  EXPECT_EQ(propagate_into(*p, 100.0, &s), Status::kRadiusTooLarge);
  EXPECT_TRUE(all_nan(s));
}

TEST(sgp4_propagate, AtInstantUsesMinutesSinceEpoch) {
  const Propagator p = make(k06251);
  const lazo::Instant t = p.epoch() + 123 * lazo::kMicrosPerMinute + 456789;
  const auto a = p.propagate_at(t);
  const auto b = p.propagate(lazo::minutes_since(p.epoch(), t));
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a->r_km[i], b->r_km[i]);
    EXPECT_EQ(a->v_km_s[i], b->v_km_s[i]);
  }
}

// The Result form: a value, or the code with the state SGP4 produced (decayed: the state the
// reference writes; otherwise NaNs), and describe() of it.
TEST(sgp4_propagate, ResultCarriesTheStateOrTheError) {
  const Propagator p28872 = make(k28872);
  const auto ok = p28872.propagate(50.0);
  ASSERT_TRUE(ok);
  EXPECT_TRUE(std::isfinite(ok->r_km[0]));
  const auto decayed = p28872.propagate(55.0);
  ASSERT_FALSE(decayed);
  EXPECT_EQ(decayed.error().code, Status::kDecayed);
  const double* r = decayed.error().state.r_km;
  const double radius = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  EXPECT_LT(radius, 6378.135);
  EXPECT_GT(radius, 6000.0);
  char text[96];
  const std::size_t n = describe(decayed.error(), text, sizeof text);
  EXPECT_EQ(std::string(text, n).rfind("decayed (radius below 1 earth radius): |r| = ", 0), 0u)
      << text;
  EXPECT_EQ(std::string(text, n).substr(n - 3), " km");

  const auto bad = make(k33333).propagate(25.0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, Status::kSemiLatusRectum);
  EXPECT_TRUE(all_nan(bad.error().state));
  EXPECT_EQ(std::string(text, describe(bad.error(), text, sizeof text)),
            "semi-latus rectum negative");
  const auto none = Propagator{}.propagate_at(lazo::Instant{0});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, Status::kUninitialized);
}

// The integrator steps backwards for negative times, and a caller-owned continuation
// gives exactly the fresh result in either direction; a foreign continuation is ignored.
TEST(sgp4_propagate, ResonanceStateBackwardsAndForeign) {
  const Propagator p = make(k09998);  // one-day resonance, tcppver runs it at -1440..-720
  StateTeme s{};
  ASSERT_EQ(propagate_into(p, -1440.0, &s), Status::kOk);
  expect_state(s, {-11362.18265118, -35117.55867813, -5413.62537994},
               {3.137861261, -1.011678260, 0.267510059});
  ResonanceState cache{};
  for (double t = 0.0; t >= -20000.0; t -= 333.0) {
    StateTeme fresh{}, cached{};
    ASSERT_EQ(propagate_into(p, t, &fresh), Status::kOk);
    ASSERT_EQ(propagate_into(p, t, &cached, &cache), Status::kOk);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(fresh.r_km[i], cached.r_km[i]) << t;
  }
  EXPECT_LT(cache.t_min, -19000.0);
  // The same continuation handed to another resonant propagator must not leak into it.
  const Propagator other = make(k28626);
  StateTeme fresh{}, with_foreign{};
  ASSERT_EQ(propagate_into(other, -20000.0, &fresh), Status::kOk);
  ASSERT_EQ(propagate_into(other, -20000.0, &with_foreign, &cache), Status::kOk);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(fresh.r_km[i], with_foreign.r_km[i]);
}

TEST(sgp4_batch, ManyTimesAndFleet) {
  const Propagator sats[] = {make(k00005), make(k28057), make(k28626), make(k08195), make(k28872)};
  constexpr std::size_t kN = 7;
  const double times[kN] = {-1440.0, -60.0, 0.0, 60.0, 720.0, 1440.0, 4320.0};
  double buf[6][kN];
  Status st[kN];
  const StateSoA soa{buf[0], buf[1], buf[2], buf[3], buf[4], buf[5]};
  for (const Propagator& p : sats) {
    p.propagate_many(times, kN, soa, st);
    for (std::size_t k = 0; k < kN; ++k) {
      StateTeme s{};
      EXPECT_EQ(st[k], propagate_into(p, times[k], &s));
      for (int i = 0; i < 3; ++i) {
        if (std::isnan(s.r_km[i])) {
          EXPECT_TRUE(std::isnan(buf[i][k]));
        } else {
          EXPECT_EQ(buf[i][k], s.r_km[i]);
          EXPECT_EQ(buf[3 + i][k], s.v_km_s[i]);
        }
      }
    }
  }
  constexpr std::size_t kSats = sizeof(sats) / sizeof(sats[0]);
  double fb[6][kSats];
  Status fst[kSats];
  const lazo::Instant when = sats[0].epoch() + 90 * lazo::kMicrosPerMinute;
  propagate_fleet(sats, kSats, when, StateSoA{fb[0], fb[1], fb[2], fb[3], fb[4], fb[5]}, fst);
  for (std::size_t k = 0; k < kSats; ++k) {
    StateTeme s{};
    EXPECT_EQ(fst[k], propagate_into(sats[k], when, &s));
    if (fst[k] == Status::kOk) {
      EXPECT_EQ(fb[0][k], s.r_km[0]);
      EXPECT_EQ(fb[5][k], s.v_km_s[2]);
    }
  }
}

TEST(sgp4_propagate, ConcurrentCallsAgree) {
  const Propagator p = make(k08195);
  std::vector<StateTeme> serial(200);
  for (int k = 0; k < 200; ++k)
    (void)propagate_into(p, k * 37.0, &serial[static_cast<std::size_t>(k)]);
  auto worker = [&](std::vector<StateTeme>* out) {
    ResonanceState cache{};
    for (int k = 0; k < 200; ++k) {
      (void)propagate_into(p, k * 37.0, &(*out)[static_cast<std::size_t>(k)], &cache);
    }
  };
  std::vector<StateTeme> a(200), b(200);
  std::thread ta(worker, &a), tb(worker, &b);
  ta.join();
  tb.join();
  for (std::size_t k = 0; k < 200; ++k) {
    EXPECT_EQ(a[k].r_km[0], serial[k].r_km[0]);
    EXPECT_EQ(b[k].v_km_s[2], serial[k].v_km_s[2]);
  }
}

TEST(sgp4_propagate, OpsModesDifferOnlyWhereTheyShould) {
  // Near earth: the AFSPC sidereal time is unused, so the modes agree to the bit.
  const Propagator i5 = make(k00005, OpsMode::kImproved);
  const Propagator a5 = make(k00005, OpsMode::kAfspc);
  StateTeme si{}, sa{};
  ASSERT_EQ(propagate_into(i5, 1440.0, &si), Status::kOk);
  ASSERT_EQ(propagate_into(a5, 1440.0, &sa), Status::kOk);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(si.r_km[i], sa.r_km[i]);
  EXPECT_EQ(a5.ops_mode(), OpsMode::kAfspc);
}

// derive_orbit: python-sgp4 2.15 satrec.a, altp, alta (earth radii) and 2 pi / no_unkozai.
TEST(sgp4_derive_orbit, MatchesSgp4Initialisation) {
  const GravityModel g = gravity_model(Gravity::kWgs72);
  struct Want {
    Tle tle;
    double a_er, altp_er, alta_er, period_min;
  };
  const Want wants[] = {
      {k00005, 1.3538998206027828, 0.10211953883469116, 0.6056801023708744, 133.10056284124107},
      {k28057, 1.1208193944291043, 0.12072031399463667, 0.12091847486357188, 100.25442532022075},
      {k28626, 6.611061098037567, 5.610839627490782, 5.611282568584351, 1436.1733123187976},
  };
  for (const Want& w : wants) {
    const lazo::DerivedOrbit d = lazo::derive_orbit(parse(w.tle));
    EXPECT_NEAR(d.semi_major_axis_km, w.a_er * g.radius_km, 1e-9);
    EXPECT_NEAR(d.perigee_alt_km, w.altp_er * g.radius_km, 1e-9);
    EXPECT_NEAR(d.apogee_alt_km, w.alta_er * g.radius_km, 1e-9);
    EXPECT_NEAR(d.period_min, w.period_min, 1e-10);
  }
  lazo::ElementSet bad = parse(k00005);
  bad.mean_motion_rev_day = 0.0;
  EXPECT_TRUE(std::isnan(lazo::derive_orbit(bad).period_min));
}

// The propagation-time trig kernel against libm: at most 2.3e-16 absolute anywhere in its
// range, exact fall-back to libm outside it, and the 2 pi reduction equal to fmod's angle.
TEST(sgp4_kernel, SinCosAgainstLibm) {
  std::mt19937_64 rng(20260822);
  double max_err = 0;
  const double limits[] = {1e-3, 0.8, 4.0, 30.0, 1e3, 1e5};
  for (double lim : limits) {
    std::uniform_real_distribution<double> d(-lim, lim);
    for (int k = 0; k < 400000; ++k) {
      const double x = d(rng);
      double s = 0, c = 0;
      detail::kernel_sin_cos(x, &s, &c);
      max_err = std::max(max_err, std::max(std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))));
    }
  }
  EXPECT_LE(max_err, 2.3e-16);
  for (double x : {0.0, -0.0, M_PI / 4, M_PI / 2, M_PI, 1.5 * M_PI, 2 * M_PI, 1e5, -1e5}) {
    double s = 0, c = 0;
    detail::kernel_sin_cos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 2.3e-16) << x;
    EXPECT_NEAR(c, std::cos(x), 2.3e-16) << x;
  }
  for (double x : {1e5 + 1.0, -3e7, 1e300}) {
    double s = 0, c = 0;
    detail::kernel_sin_cos(x, &s, &c);
    EXPECT_EQ(s, std::sin(x));
    EXPECT_EQ(c, std::cos(x));
  }
  double s = 0, c = 0;
  detail::kernel_sin_cos(std::numeric_limits<double>::quiet_NaN(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  std::uniform_real_distribution<double> d(-1e5, 1e5);
  for (int k = 0; k < 200000; ++k) {
    const double x = d(rng);
    const double r = detail::kernel_reduce_two_pi(x);
    EXPECT_LE(std::fabs(r), M_PI + 1e-12);
    const double diff = std::remainder(r - std::fmod(x, 2 * M_PI), 2 * M_PI);
    ASSERT_LE(std::fabs(diff), 2e-11) << x;  // fmod is exact; both round x - 2 pi k
  }
}

TEST(sgp4_strings, AllNamed) {
  for (int c = 0; c <= 12; ++c) EXPECT_NE(to_string(static_cast<Status>(c)), nullptr);
  EXPECT_STREQ(to_string(Status::kDecayed), "decayed (radius below 1 earth radius)");
  EXPECT_STREQ(to_string(InitErrorCode::kEccentricity), "eccentricity outside [0, 1)");
}

}  // namespace
