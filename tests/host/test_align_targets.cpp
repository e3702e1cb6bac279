// Which targets lazo align proposes, and what the model fitted from them is worth: the session
// (lazo/host/app/align.hpp) on the real sky (the bundled catalog, the Moon and the planets) with
// the real fit, and a simulated operator who sights each target on a truth mount (the
// acceptance's IA 1.3, IE -0.4, AN 0.2, AW -0.15, CA 0.05, NPAE 0.03, TF 0.02 deg): centred to
// the Easycomm set-point grid (0.1 deg: +-0.05 deg per axis), or by wire crossings as the
// scripted operator of tests/firmware/test_align_operator.cpp sights them (which this mirrors on
// a simulated clock, without a terminal or a board).
//
// Over many skies (sky times across a year's nights, several stations) the 12 proposed targets
// reach the low band and determine every basic term (the largest correlation of their design and
// the worst prediction over the sky stay below bounds); the fitted model's own error over the
// reference ISS pass (the `alignment` contribution of lazo simulate: where the fitted model
// points the truth mount) stays below bounds (median and max); from the 4th sighting on the
// slews land near the target. LAZO_ALIGN_MAX_MAG measures other catalog depths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "core/mount/hand_aligned_model.hpp"
#include "host/grid_rotator.hpp"
#include "lazo/calib/design.hpp"
#include "lazo/host/app/align.hpp"
#include "lazo/host/app/align_fit.hpp"
#include "lazo/host/app/align_sky.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/app/sky_track.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::app {
namespace {

const std::string kSrc = LAZO_SOURCE_DIR;
const std::string kReference = "-34.587353,-58.520116,25";

PointingModel truth_model() { return test::hand_aligned_model(); }

MountConfig mount() {
  MountConfig m = reference_mount_config();
  m.axis[0].min_deg = -270;
  m.axis[0].max_deg = 270;
  return m;
}

Instant at(const char* iso) { return *parse_iso8601(iso, std::char_traits<char>::length(iso)); }

SkyPlace place_of(Vec3 v) {
  return SkyPlace{std::fmod(std::atan2(v.x, v.y) * kRadToDeg + 360.0, 360.0),
                  std::asin(std::clamp(v.z, -1.0, 1.0)) * kRadToDeg};
}

struct Night {
  std::vector<SkyPlace> places;      // the sighted targets
  std::vector<double> slew_off_deg;  // how far each slew landed from its target, on the sky
  std::vector<double> own_off_deg;   // where the mount's own (empty) model would have landed
  PointingModel model;               // the session's model after the last sighting
};

// The station of a night (the bundled config, no dUT1, standard refraction).
ObserverArgs night_observer(const std::string& station) {
  ObserverArgs oa;
  oa.station = station;
  oa.config = kSrc + "/data/lazo.toml";
  oa.dut1_s = 0.0;
  oa.refraction = "standard";
  return oa;
}

MountModel truth_mount(double lat_deg) {
  MountConfig truth_cfg = mount();
  truth_cfg.model = truth_model();
  return *MountModel::create(truth_cfg, lat_deg);
}

// 12 sightings by an operator who jogs by the grid step until the truth mount's beam is within
// half a step of the target on both axes (the scripted operator's rule before the wire
// crossings), 30 s apart.
Night calibrate(const std::string& station, Instant start, const AlignSettings& settings) {
  const Observer obs(night_observer(station));
  const char* mag = std::getenv("LAZO_ALIGN_MAX_MAG");  // to measure other catalog depths
  const CatalogSky sky(obs, mag != nullptr ? std::stod(mag) : kAlignDefaultMaxMag, true);
  test::GridRotator rot;
  const MountModel truth = truth_mount(obs.station().geodetic.lat_deg);
  const MountModel own = *MountModel::create(mount(), obs.station().geodetic.lat_deg);
  Instant now = start;
  AlignSession s(mount(), obs.station().geodetic.lat_deg, rot, sky, fit_pointing, settings,
                 [&now] { return now; });
  Night n;
  for (int i = 0; i < 12; ++i) {
    if (!s.propose()) break;
    s.slew();
    for (int round = 0; round < 20; ++round) {
      const SkyPlace p = *s.target_place();
      const SkyPlace beam = place_of(truth.forward(s.setpoint()->deg[0], s.setpoint()->deg[1]));
      if (round == 0) {
        n.slew_off_deg.push_back(separation_deg(p, beam));
        const AxisAngles a = own.inverse(enu_unit_from_az_el(p.az_deg, p.el_deg), 0);
        n.own_off_deg.push_back(separation_deg(p, place_of(truth.forward(a.deg[0], a.deg[1]))));
      }
      const long j0 = std::lround(wrap180_deg(p.az_deg - beam.az_deg) / 0.1);
      const long j1 = std::lround((p.el_deg - beam.el_deg) / 0.1);
      if (j0 == 0 && j1 == 0) break;
      if (j0 != 0) s.jog(0, 0.1 * static_cast<double>(j0));
      if (j1 != 0) s.jog(1, 0.1 * static_cast<double>(j1));
    }
    n.places.push_back(s.record().place);
    now = Instant{now.utc_us + 30'000'000};
  }
  n.model = s.model();
  return n;
}

// 12 sightings by wire crossings (the scripted operator's way): each axis parked one grid step
// or less ahead of the target on its path, through the truth mount, then the crossings marked
// kMarkLatencyS after the target reaches each wire (a key pressed late by that much); a target
// that would take over 60 s to cross a wire is skipped.
constexpr double kMarkLatencyS = 0.15;

// The axis angles the truth mount needs for the target at t.
AxisAngles truth_axes(const MountModel& truth, const AlignSky& sky, const SkyTarget& target,
                      Instant t) {
  const SkyPlace p = *sky.observe(target, t);
  return truth.inverse(enu_unit_from_az_el(p.az_deg, p.el_deg), 0);
}

// The first moment in (t0, t0 + max_s] at which the target's truth angle on axis k reaches
// angle_deg (to 1 ms), or nullopt.
std::optional<Instant> crossing_time(const MountModel& truth, const AlignSky& sky,
                                     const SkyTarget& target, int k, double angle_deg, Instant t0,
                                     double max_s) {
  const auto off = [&](Instant t) {
    const double d = truth_axes(truth, sky, target, t).deg[k] - angle_deg;
    return k == 0 ? wrap180_deg(d) : d;
  };
  const auto later = [](Instant t, double s) {
    return Instant{t.utc_us + static_cast<std::int64_t>(std::llround(s * 1e6))};
  };
  Instant lo = t0;
  double f_lo = off(lo);
  for (double dt = 1; dt <= max_s; dt += 1) {
    const Instant hi = later(t0, dt);
    const double f_hi = off(hi);
    if ((f_lo <= 0) != (f_hi <= 0)) {
      Instant a = lo, b = hi;
      while (b.utc_us - a.utc_us > 1000) {
        const Instant m{a.utc_us + (b.utc_us - a.utc_us) / 2};
        if ((off(m) <= 0) == (f_lo <= 0)) a = m;
        else b = m;
      }
      return b;
    }
    lo = hi;
    f_lo = f_hi;
  }
  return std::nullopt;
}

Night calibrate_by_crossings(const std::string& station, Instant start,
                             const AlignSettings& settings, int* skipped) {
  const Observer obs(night_observer(station));
  const CatalogSky sky(obs, kAlignDefaultMaxMag, true);
  test::GridRotator rot;
  const MountModel truth = truth_mount(obs.station().geodetic.lat_deg);
  Instant now = start;
  AlignSession s(mount(), obs.station().geodetic.lat_deg, rot, sky, fit_pointing, settings,
                 [&now] { return now; });
  const MountConfig m = mount();
  const double g = settings.setpoint_step_deg;
  Night n;
  for (int tries = 0; n.places.size() < 12 && tries < 40; ++tries) {
    if (!s.propose()) break;
    s.slew();
    const SkyTarget target = *s.target();
    // Where the axes physically are: the set point on the microstep (the board rounds to it).
    const auto phys = [&](int k) {
      return deg_from_usteps(m.axis[k],
                             std::round(usteps_from_deg(m.axis[k], s.setpoint()->deg[k])));
    };
    for (int round = 0; round < 20; ++round) {
      const AxisAngles a = truth_axes(truth, sky, target, now);
      const AxisAngles b = truth_axes(truth, sky, target, Instant{now.utc_us + 1'000'000});
      bool moved = false;
      for (int k = 0; k < 2; ++k) {
        const double off = k == 0 ? wrap180_deg(a.deg[0] - phys(0)) : a.deg[1] - phys(1);
        const double rate = k == 0 ? wrap180_deg(b.deg[0] - a.deg[0]) : b.deg[1] - a.deg[1];
        const double ahead = rate > 0 ? std::ceil(off / g - 1e-9) : std::floor(off / g + 1e-9);
        if (ahead != 0) {
          s.jog(k, ahead * g);
          moved = true;
        }
      }
      if (!moved) break;
    }
    std::optional<Instant> tc[2];
    for (int k = 0; k < 2; ++k) tc[k] = crossing_time(truth, sky, target, k, phys(k), now, 60);
    if (!tc[0] || !tc[1]) {
      ++*skipped;
      now = Instant{now.utc_us + 5'000'000};
      (void)s.skip();  // the next propose() proposes past it
      continue;
    }
    const int first = tc[0]->utc_us <= tc[1]->utc_us ? 0 : 1;
    now = Instant{tc[first]->utc_us + static_cast<std::int64_t>(kMarkLatencyS * 1e6)};
    EXPECT_EQ(s.mark(first), nullptr);
    now = Instant{tc[1 - first]->utc_us + static_cast<std::int64_t>(kMarkLatencyS * 1e6)};
    const SessionSighting* r = s.mark(1 - first);
    if (r == nullptr) {
      ADD_FAILURE() << "the second crossing recorded no sighting";
      break;
    }
    n.places.push_back(r->place);
    now = Instant{now.utc_us + 10'000'000};  // the slew to the next
  }
  n.model = s.model();
  return n;
}

// What the 12 places determine (lazo/calib/design.hpp, linearised at the empty model, the
// set-point grid's sigma): the largest term correlation, and the worst 1-sigma prediction of
// the fitted model over the sky a tracker uses (every 15 deg of azimuth, 0..max_el deg).
struct Determined {
  double max_correlation = 1;
  double worst_sd_deg = 0;
};
Determined determined(const std::vector<SkyPlace>& places, double lat_deg, double max_el_deg) {
  DesignRequest rq;
  rq.mount = mount();
  rq.station_lat_deg = lat_deg;
  rq.sigma_deg = 0.1 / std::sqrt(12.0);
  PointingDesign d = *PointingDesign::create(rq);
  for (const SkyPlace& p : places) EXPECT_TRUE(d.add(enu_unit_from_az_el(p.az_deg, p.el_deg)));
  std::vector<PointingDesign::Row> sky;
  for (double el = 0; el <= max_el_deg; el += 5) {
    for (double az = 0; az < 360; az += 15) {
      if (const auto r = d.partials(enu_unit_from_az_el(az, el))) sky.push_back(*r);
    }
  }
  return Determined{d.max_correlation(), d.max_prediction_sd_deg(sky.data(), sky.size())};
}

// The sky times: four nights a year, four hours each (UTC; the reference station is UTC-3);
// `every` takes every n-th of them.
// Under AddressSanitizer (the proposal runs ~13 times slower there) each test takes every 4th
// sky: what the sanitizer checks (memory) is the same code path on every sky, and the release
// suite holds the bounds over all of them.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kSkyStride = 4;
#else
constexpr int kSkyStride = 1;
#endif

std::vector<std::string> sky_times(int every = 1) {
  every *= kSkyStride;
  std::vector<std::string> out;
  int i = 0;
  for (const char* day : {"2027-01-10", "2027-04-10", "2027-07-10", "2027-10-10"})
    for (const char* hour : {"00:30", "03:00", "05:30", "23:00"})
      if (i++ % every == 0) out.push_back(std::string(day) + "T" + hour + ":00Z");
  return out;
}

// Bounds over every sky of the test (40), measured with margin: the design's largest term
// correlation 0.9953 and worst prediction over the sky 0.0675 deg. The proposal by spread alone
// (farthest from every target so far, elevation counting twice, stars to V 2.5) gave 0.9969 and
// 0.0946 deg. The sky limits them: on some evenings no star to V 2.5 stands above 58 deg.
constexpr double kMaxCorrelationBound = 0.996;
constexpr double kWorstSdBoundDeg = 0.075;
// Over the reference pass (16 skies) the design's worst 1-sigma prediction is 0.034..0.048 deg
// whichever way the targets are chosen (spread alone: 0.033..0.050): the pass stays below 28.5
// deg, where any 12 targets over the sky determine the model alike; the model's realised error
// there was 0.008..0.067 deg (spread alone 0.012..0.078). Bounds with margin: a fit or a
// proposal that breaks crosses them.
constexpr double kPassSdBoundDeg = 0.055;
constexpr double kPassMaxBoundDeg = 0.09;

AlignSettings e2e_settings() {
  AlignSettings st;
  st.min_el_deg = 10;  // as the scripted operator's test runs lazo align
  st.max_el_deg = 85;
  return st;
}

TEST(AlignTargets, TwelveSightingsCoverTheElevationsAndDetermineEveryTerm) {
  // Stations north and south, equatorial and high; the default limits and the test's.
  const char* stations[] = {"-34.587353,-58.520116,25", "47.37,8.54,410", "-1.29,36.82,1700",
                            "64.13,-21.9,20"};
  std::vector<double> corr, sd;
  for (const bool test_limits : {false, true}) {
    const AlignSettings st = test_limits ? e2e_settings() : AlignSettings{};
    for (const char* station : stations) {
      // The reference station with both limits, the others with the default ones.
      if (test_limits && station != stations[0]) continue;
      for (const std::string& t : sky_times(2)) {
        const Night n = calibrate(station, at(t.c_str()), st);
        ASSERT_EQ(n.places.size(), 12U) << station << " " << t;
        double lo = 90, hi = 0;
        for (const SkyPlace& p : n.places) {
          lo = std::min(lo, p.el_deg);
          hi = std::max(hi, p.el_deg);
        }
        const Determined d = determined(n.places, std::stod(station), st.max_el_deg);
        corr.push_back(d.max_correlation);
        sd.push_back(d.worst_sd_deg);
        const std::string what = std::string(station) + " " + t + " el " + std::to_string(lo) +
                                 ".." + std::to_string(hi);
        EXPECT_LT(lo, 30.0) << what;  // the low band sighted
        EXPECT_LT(d.max_correlation, kMaxCorrelationBound) << what;
        EXPECT_LT(d.worst_sd_deg, kWorstSdBoundDeg) << what;
      }
    }
  }
  std::sort(corr.begin(), corr.end());
  std::sort(sd.begin(), sd.end());
  std::printf(
      "%zu skies: largest correlation median %.4f max %.4f; worst prediction median %.4f "
      "p90 %.4f max %.4f deg\n",
      corr.size(), corr[corr.size() / 2], corr.back(), sd[sd.size() / 2], sd[sd.size() * 9 / 10],
      sd.back());
}

// The reference ISS pass (2022-08-22, UNSAM) as the station sees it: every 2 s above the
// horizon.
std::vector<Vec3> pass_track() {
  ObserverArgs oa;
  oa.station = kReference;
  oa.config = kSrc + "/data/lazo.toml";
  oa.dut1_s = -0.0214;
  const Observer obs(oa);
  const Satellite sat = load_satellite(kSrc + "/data/reference.tle", "iss", false);
  const Instant t0 = at("2022-08-22T19:40:00Z");
  const SkyTrack track{&sat.prop, obs.frame_at(t0), obs.dut1_at(t0), obs.refraction()};
  std::vector<Vec3> out;
  for (int k = 0; k < 900; ++k) {
    const auto d = track.enu(Instant{t0.utc_us + k * 2'000'000LL});
    if (d && d->z > 0) out.push_back(*d);
  }
  return out;
}

// The design's 1-sigma prediction of the fitted model over the pass, at its worst (deg).
double pass_sd_deg(const std::vector<SkyPlace>& places, const std::vector<Vec3>& track) {
  DesignRequest rq;
  rq.mount = mount();
  rq.station_lat_deg = -34.587353;
  rq.sigma_deg = 0.1 / std::sqrt(12.0);
  PointingDesign d = *PointingDesign::create(rq);
  for (const SkyPlace& p : places) EXPECT_TRUE(d.add(enu_unit_from_az_el(p.az_deg, p.el_deg)));
  std::vector<PointingDesign::Row> rows;
  for (const Vec3& v : track) {
    if (const auto r = d.partials(v)) rows.push_back(*r);
  }
  return d.max_prediction_sd_deg(rows.data(), rows.size());
}

// The fitted model's pointing error over the reference ISS pass (2022-08-22, UNSAM): where the
// fitted model sends the axes for the pass's directions, the truth mount's beam, every 2 s
// while the ISS is above the horizon.
double pass_model_error_deg(const PointingModel& fitted, const std::vector<Vec3>& track) {
  MountConfig fc = mount(), tc = mount();
  fc.model = fitted;
  tc.model = truth_model();
  const MountModel f = *MountModel::create(fc, -34.587353);
  const MountModel truth = *MountModel::create(tc, -34.587353);
  double worst = 0;
  for (const Vec3& d : track) {
    const AxisAngles a = f.inverse(d, 0);
    worst = std::max(worst, angle_between_rad(truth.forward(a.deg[0], a.deg[1]), d) * kRadToDeg);
  }
  return worst;
}

TEST(AlignTargets, TheModelsErrorOverTheReferencePassAcrossSkies) {
  const std::vector<Vec3> track = pass_track();
  ASSERT_GT(track.size(), 100U);  // the pass is there
  std::vector<double> errs, sds;
  std::vector<std::string> times = sky_times();
  // LAZO_ALIGN_SKY_TIMES=T1,T2,...: other sky times (to compare with the end-to-end test's).
  if (const char* e = std::getenv("LAZO_ALIGN_SKY_TIMES")) {
    times.clear();
    std::string list = e;
    for (std::size_t at0 = 0; at0 < list.size();) {
      const std::size_t comma = std::min(list.find(',', at0), list.size());
      times.push_back(list.substr(at0, comma - at0));
      at0 = comma + 1;
    }
  }
  for (const std::string& t : times) {
    const Night n = calibrate(kReference, at(t.c_str()), e2e_settings());
    ASSERT_EQ(n.places.size(), 12U) << t;
    const double e = pass_model_error_deg(n.model, track);
    const double psd = pass_sd_deg(n.places, track);
    sds.push_back(psd);
    double lo = 90, hi = 0;
    for (const SkyPlace& p : n.places) {
      lo = std::min(lo, p.el_deg);
      hi = std::max(hi, p.el_deg);
    }
    const Determined d = determined(n.places, -34.587353, 85);
    std::printf(
        "%s  el %4.1f..%4.1f  corr %.4f  worst sd %.4f  pass sd %.4f  pass model error "
        "%.4f deg\n",
        t.c_str(), lo, hi, d.max_correlation, d.worst_sd_deg, psd, e);
    errs.push_back(e);
    // "After 3 sightings the model already improves the next slew": the first three slews are
    // the mount's own (empty) model's, from the 4th on the model fitted so far lands far nearer
    // than that model would (off by the 1.3 deg index and more), from the 7th within a few grid
    // steps.
    ASSERT_EQ(n.slew_off_deg.size(), 12U);
    double fitted_sum = 0, own_sum = 0;
    for (std::size_t i = 0; i < 12; ++i) {
      if (i < 3) {
        EXPECT_NEAR(n.slew_off_deg[i], n.own_off_deg[i], 0.1) << t << " slew " << i + 1;
      } else {
        EXPECT_LT(n.slew_off_deg[i], i < 6 ? 0.45 : 0.15) << t << " slew " << i + 1;
      }
      if (i >= 3 && i < 6) {
        fitted_sum += n.slew_off_deg[i];
        own_sum += n.own_off_deg[i];
      }
    }
    EXPECT_LT(fitted_sum, 0.5 * own_sum) << t << ": slews 4..6";
  }
  std::sort(errs.begin(), errs.end());
  std::printf("pass model error over %zu skies: median %.4f, max %.4f deg\n", errs.size(),
              errs[errs.size() / 2], errs.back());
  std::sort(sds.begin(), sds.end());
  std::printf("pass prediction sd over %zu skies: median %.4f, max %.4f deg\n", sds.size(),
              sds[sds.size() / 2], sds.back());
  EXPECT_LT(sds.back(), kPassSdBoundDeg);
  EXPECT_LT(errs.back(), kPassMaxBoundDeg);
}

// The wire crossings (align.hpp mark) over the same 16 skies: the sightings are good to the
// drift during the key's latency instead of the 0.1 deg grid, and the fitted model's error over
// the reference pass falls accordingly (measured: 0.0005..0.0025 deg, median 0.0007, with
// 2..12 targets skipped a night for a slow drift; the grid sightings above: up to 0.067 deg).
// The bound, with margin: a carry of the earlier axis left out costs ~0.1 deg.
constexpr double kCrossingsPassMaxBoundDeg = 0.01;

TEST(AlignTargets, WireCrossingsBringTheModelsErrorOverThePassToTheLatency) {
  const std::vector<Vec3> track = pass_track();
  ASSERT_GT(track.size(), 100U);
  std::vector<double> errs;
  int skipped_max = 0;
  for (const std::string& t : sky_times()) {
    int skipped = 0;
    const Night n = calibrate_by_crossings(kReference, at(t.c_str()), e2e_settings(), &skipped);
    ASSERT_EQ(n.places.size(), 12U) << t;
    const double e = pass_model_error_deg(n.model, track);
    std::printf("%s  crossings: %d targets skipped, pass model error %.4f deg\n", t.c_str(),
                skipped, e);
    errs.push_back(e);
    skipped_max = std::max(skipped_max, skipped);
    EXPECT_LT(e, kCrossingsPassMaxBoundDeg) << t;
  }
  std::sort(errs.begin(), errs.end());
  std::printf(
      "crossings: pass model error over %zu skies: median %.4f, max %.4f deg; at most %d "
      "targets skipped a night\n",
      errs.size(), errs[errs.size() / 2], errs.back(), skipped_max);
}

}  // namespace
}  // namespace lazo::app
