// The pass and budget figures (lazo/host/app/plot_figures.hpp).
#include "lazo/host/app/plot_figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "lazo/executor/budget.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/sun.hpp"

namespace lazo::host {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void az_el(Vec3 v, double* az, double* el) {
  *az = std::atan2(v.x, v.y) * kRadToDeg;
  if (*az < 0) *az += 360.0;
  *el = std::atan2(v.z, std::hypot(v.x, v.y)) * kRadToDeg;
}

// The same series with NaN wherever keep[i] is false (breaks the polyline there).
std::vector<double> masked(const std::vector<double>& v, const std::vector<bool>& keep) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = keep[i] ? v[i] : kNaN;
  return out;
}
// An axis's load at the plan start, engaged in the axis's first direction of motion.
BacklashLoad engaged_load(const PlanResult& r, const Keyframe* kf, const AxisConfig& a, int ax) {
  int dir0 = 1;
  for (std::size_t k = 0; k < r.keyframe_count; ++k) {
    if (kf[k].rate_usteps_s[ax] != 0.0f) {
      dir0 = kf[k].rate_usteps_s[ax] > 0.0f ? 1 : -1;
      break;
    }
  }
  return BacklashLoad::engaged(a.backlash_deg * usteps_per_deg(a),
                               keyframe_state(kf, r.keyframe_count, ax, 0).pos_usteps, dir0);
}

// The track's direction at t; none where it has none (or gives a zero vector).
std::optional<Vec3> direction_at(const TrackFunction& track, Instant t) {
  const auto v = track(t);
  if (!v || !(norm(*v) > 0)) return std::nullopt;
  return *v;
}
}  // namespace

PassPlotData pass_plot_data(const PlanResult& r, const Keyframe* kf, const EmissionWindow* windows,
                            const MountModel& mount, const TrackFunction& track,
                            const SafetySettings& safety, std::int64_t step_us) {
  PassPlotData d;
  for (int ax = 0; ax < 2; ++ax) {
    const AxisConfig& a = mount.axis(ax);
    d.min_deg[ax] = a.min_deg;
    d.max_deg[ax] = a.max_deg;
    d.rate_limit_deg_s[ax] = a.max_rate_deg_s;
  }
  d.time.epoch_unix_us = r.start.utc_us;
  for (std::size_t i = 0; i < r.window_count; ++i)
    d.emission_s.emplace_back(static_cast<double>(windows[i].start_us) * 1e-6,
                              static_cast<double>(windows[i].end_us) * 1e-6);
  auto emitting_at = [&](std::int64_t t_us) {
    for (std::size_t i = 0; i < r.window_count; ++i)
      if (t_us >= windows[i].start_us && t_us <= windows[i].end_us) return true;
    return false;
  };
  // The beam is where the LOAD points: the stored motor positions through the backlash model
  // (BacklashLoad, engaged in each axis's first direction of motion, as the executor's
  // approach leaves it), followed every 10 ms.
  BacklashLoad load[2];
  for (int ax = 0; ax < 2; ++ax) load[ax] = engaged_load(r, kf, mount.axis(ax), ax);
  std::int64_t load_t = 0;
  auto load_deg = [&](std::int64_t t_us) {
    AxisAngles out{};
    for (int ax = 0; ax < 2; ++ax) {
      for (std::int64_t t = load_t + 10'000; t < t_us; t += 10'000)
        load[ax].follow(keyframe_state(kf, r.keyframe_count, ax, t).pos_usteps);
      out.deg[ax] = deg_from_usteps(mount.axis(ax),
                                    load[ax].follow(
                                        keyframe_state(kf, r.keyframe_count, ax, t_us).pos_usteps));
    }
    load_t = t_us;
    return out;
  };
  // The track span: target and beam.
  double best_el = -90;
  Instant culmination = r.track_start;
  for (std::int64_t t = r.track_start_us;; t += step_us) {
    const std::int64_t tt = std::min(t, r.track_end_us);
    const AxisAngles a = load_deg(tt);
    if (const auto v = direction_at(track, r.start + tt)) {
      double az = 0, el = 0;
      az_el(*v, &az, &el);
      double baz = 0, bel = 0;
      az_el(mount.forward(a.deg[0], a.deg[1]), &baz, &bel);
      d.t_s.push_back(static_cast<double>(tt) * 1e-6);
      d.az_deg.push_back(az);
      d.el_deg.push_back(el);
      d.beam_az_deg.push_back(baz);
      d.beam_el_deg.push_back(bel);
      d.emitting.push_back(emitting_at(tt));
      if (el > best_el) {
        best_el = el;
        culmination = r.start + tt;
      }
    }
    if (tt == r.track_end_us) break;
  }
  // The axes over the whole plan; the direct track's axis angles (unwrapped next to the plan).
  for (std::int64_t t = 0;; t += step_us) {
    const std::int64_t tt = std::min(t, r.end_us);
    d.plan_t_s.push_back(static_cast<double>(tt) * 1e-6);
    for (int ax = 0; ax < 2; ++ax) {
      const AxisConfig& a = mount.axis(ax);
      const KeyframeState s = keyframe_state(kf, r.keyframe_count, ax, tt);
      const double deg = deg_from_usteps(a, s.pos_usteps);
      d.axis_deg[ax].push_back(deg);
      d.rate_deg_s[ax].push_back(deg_from_usteps(a, s.rate_usteps_s));
    }
    std::optional<Vec3> v;
    if (tt >= r.track_start_us && tt <= r.track_end_us) v = direction_at(track, r.start + tt);
    for (int ax = 0; ax < 2; ++ax) {
      double deg = kNaN;
      if (v) {
        const AxisAngles a = mount.inverse(*v, r.start_solution);
        deg = a.deg[ax];
        const double ref = d.axis_deg[ax].back();
        deg += 360.0 * std::nearbyint((ref - deg) / 360.0);
      }
      d.direct_deg[ax].push_back(deg);
    }
    if (tt == r.end_us) break;
  }
  // Direct-track rates by central differences (NaN at the span's edges).
  for (int ax = 0; ax < 2; ++ax) {
    const auto& x = d.direct_deg[ax];
    auto& rate = d.direct_rate_deg_s[ax];
    rate.assign(x.size(), kNaN);
    for (std::size_t i = 1; i + 1 < x.size(); ++i) {
      const double h = d.plan_t_s[i + 1] - d.plan_t_s[i - 1];
      if (std::isfinite(x[i - 1]) && std::isfinite(x[i + 1]) && h > 0)
        rate[i] = (x[i + 1] - x[i - 1]) / h;
    }
  }
  if (safety.station != nullptr && safety.sun_exclusion_deg > 0) {
    const SunPosition sun = sun_position_at(culmination);
    const EarthRotation rot = earth_rotation_at(culmination, safety.dut1_s);
    az_el(pef_to_enu(*safety.station, teme_to_pef(rot, sun.teme_unit)), &d.sun_az_deg,
          &d.sun_el_deg);
    d.sun_cone_deg = safety.sun_exclusion_deg;
    d.sun_up = d.sun_el_deg > -d.sun_cone_deg;
  }
  if (safety.horizon.count > 0) {
    for (int az = 0; az <= 360; ++az) {
      d.mask_az_deg.push_back(az);
      d.mask_el_deg.push_back(horizon_mask_elevation_deg(safety.horizon, az % 360));
    }
  }
  return d;
}

plot::Figure pass_figure(const PassPlotData& d) {
  using namespace plot;
  Figure fig;
  fig.width = 1500;
  fig.height = 860;
  fig.title = d.title;
  const Color track_c = palette(0), emit_c = palette(1), beam_c = palette(5);
  const Color band_c{palette(1).r, palette(1).g, palette(1).b, 0.16};

  SkyPanel sky;
  sky.title = "Sky (azimuth clockwise from north, elevation 90° at the centre)";
  if (!d.mask_az_deg.empty()) {
    SkyPath m;
    m.label = "horizon mask";
    m.color = Color{0.45, 0.35, 0.25, 0.35};
    m.fill = true;
    m.az_deg = d.mask_az_deg;
    m.el_deg = d.mask_el_deg;
    for (std::size_t i = d.mask_az_deg.size(); i-- > 0;) {
      m.az_deg.push_back(d.mask_az_deg[i]);
      m.el_deg.push_back(-5.0);
    }
    sky.paths.push_back(std::move(m));
  }
  if (d.sun_up) {
    sky.paths.push_back(sky_circle(d.sun_az_deg, d.sun_el_deg, d.sun_cone_deg,
                                   Color{0.95, 0.75, 0.10, 0.30},
                                   fmt::format("Sun exclusion cone ({:g}°)", d.sun_cone_deg)));
  }
  SkyPath tr;
  tr.label = "target track";
  tr.color = track_c;
  tr.width = 1.5;
  tr.az_deg = d.az_deg;
  tr.el_deg = d.el_deg;
  sky.paths.push_back(tr);
  SkyPath em;
  em.label = "emission on";
  em.color = emit_c;
  em.width = 5.0;
  em.az_deg = masked(d.az_deg, d.emitting);
  em.el_deg = masked(d.el_deg, d.emitting);
  sky.paths.push_back(em);
  SkyPath bm;
  bm.label = "beam (replayed plan)";
  bm.color = beam_c;
  bm.width = 1.2;
  bm.style = LineStyle::kDashed;
  bm.az_deg = d.beam_az_deg;
  bm.el_deg = d.beam_el_deg;
  sky.paths.push_back(bm);
  // (no break at north: the polar mapping is continuous across 0/360 deg azimuth)
  if (!d.az_deg.empty()) {
    const auto imax = static_cast<std::size_t>(std::max_element(d.el_deg.begin(), d.el_deg.end()) -
                                               d.el_deg.begin());
    sky.markers.push_back(
        {d.az_deg.front(), std::max(d.el_deg.front(), 0.0), "start", track_c, 4, true});
    sky.markers.push_back({d.az_deg[imax], d.el_deg[imax],
                           fmt::format("max {:.1f}°", d.el_deg[imax]), track_c, 4, true});
    sky.markers.push_back(
        {d.az_deg.back(), std::max(d.el_deg.back(), 0.0), "end", track_c, 4, false});
  }
  if (d.sun_up && d.sun_el_deg >= 0)
    sky.markers.push_back({d.sun_az_deg, d.sun_el_deg, "Sun", Color{0.85, 0.55, 0.0, 1}, 6, true});
  fig.add_cell(sky, 1, 1, 0, 0, 1, 1, 0.0, 0.38);

  for (int ax = 0; ax < 2; ++ax) {
    for (int kind = 0; kind < 2; ++kind) {
      XyPanel p;
      p.title = fmt::format("{} {}", d.axis_name[ax], kind == 0 ? "angle" : "rate");
      p.x.time = d.time;  // clock times (UTC unless the caller set another zone)
      p.y.label = kind == 0 ? "angle (deg)" : "rate (deg/s)";
      for (const auto& [a, b] : d.emission_s) p.xbands.push_back({a, b, band_c, "emission on"});
      Series direct;
      direct.label = "direct track";
      direct.x = d.plan_t_s;
      direct.y = kind == 0 ? d.direct_deg[ax] : d.direct_rate_deg_s[ax];
      direct.color = kGrey;
      direct.width = 1.2;
      direct.style = LineStyle::kDashed;
      Series plan;
      plan.label = "plan (stored keyframes)";
      plan.x = d.plan_t_s;
      plan.y = kind == 0 ? d.axis_deg[ax] : d.rate_deg_s[ax];
      plan.color = track_c;
      plan.width = 1.8;
      p.series.push_back(plan);
      p.series.push_back(direct);
      if (kind == 0) {
        p.hlines.push_back({d.min_deg[ax], fmt::format("min {:g}°", d.min_deg[ax])});
        p.hlines.push_back({d.max_deg[ax], fmt::format("max {:g}°", d.max_deg[ax])});
      } else {
        // The rates are scaled to the data (a LEO pass turns at a fraction of the limit); the
        // limit is drawn when it is near that range, else named at the edge as off scale.
        p.hlines.push_back({d.rate_limit_deg_s[ax],
                            fmt::format("max rate +{:g}°/s", d.rate_limit_deg_s[ax]), kLimit,
                            LineStyle::kDashed, false});
        p.hlines.push_back({-d.rate_limit_deg_s[ax],
                            fmt::format("max rate -{:g}°/s", d.rate_limit_deg_s[ax]), kLimit,
                            LineStyle::kDashed, false});
      }
      // One legend for the four axis panels (the same styles), under the figure's title.
      p.legend = Legend::kFigure;
      fig.add_cell(std::move(p), 2, 2, kind, ax, 1, 1, 0.38, 1.0);
    }
  }
  return fig;
}

plot::Figure budget_figure(const budget::Sample* s, std::size_t n, double theta_mec_deg,
                           const std::string& title, double dp_km) {
  using namespace plot;
  Figure fig;
  fig.width = 1300;
  fig.height = 560;
  fig.title = title;
  std::vector<double> el(n), ref_az(n), proj_az_axis(n), proj_az_sky(n), ref_el(n), proj_el(n),
      clock(n), refr(n), rss(n);
  for (std::size_t i = 0; i < n; ++i) {
    el[i] = s[i].el_deg;
    ref_az[i] = s[i].reference.az_deg;
    const double c = std::cos(s[i].el_deg * kDegToRad);
    proj_az_axis[i] = c > 1e-6 ? s[i].position.az_sky_deg / c : kNaN;
    proj_az_sky[i] = s[i].position.az_sky_deg;
    ref_el[i] = s[i].reference.el_deg;
    proj_el[i] = s[i].position.el_deg;
    clock[i] = s[i].clock_deg;
    refr[i] = s[i].refraction_deg;
    rss[i] = s[i].rss_deg;
  }
  auto series = [](std::string label, const std::vector<double>& x, const std::vector<double>& y,
                   Color c, LineStyle st, double w) {
    Series out;
    out.label = std::move(label);
    out.x = x;
    out.y = y;
    out.color = c;
    out.style = st;
    out.width = w;
    return out;
  };
  // Model over every elevation: a satellite at the pass's mean height h above a spherical
  // Earth (R = 6378.137 km), range d(el) = sqrt((R + h)^2 - (R cos el)^2) - R sin el.
  std::vector<double> m_el, m_ref_az, m_ref_el, m_proj_az, m_proj_el;
  double h_km = 0;
  if (dp_km > 0 && n > 0) {
    constexpr double kR = 6378.137;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = s[i].el_deg * kDegToRad, d = s[i].range_km;
      h_km += std::sqrt(d * d + kR * kR + 2 * d * kR * std::sin(e)) - kR;
    }
    h_km /= static_cast<double>(n);
    for (double e_deg = 0; e_deg <= 89.95; e_deg += e_deg < 80 ? 0.5 : 0.05) {
      const double e = e_deg * kDegToRad;
      const double d = std::sqrt((kR + h_km) * (kR + h_km) - kR * kR * std::cos(e) * std::cos(e)) -
                       kR * std::sin(e);
      const budget::ReferenceFormula rf = budget::reference_formula(dp_km, d, d * std::sin(e));
      const budget::SkyError pe = budget::isotropic_rms(dp_km, d);
      m_el.push_back(e_deg);
      m_ref_az.push_back(rf.az_deg);
      m_ref_el.push_back(rf.el_deg);
      m_proj_az.push_back(pe.az_sky_deg / std::cos(e));
      m_proj_el.push_back(pe.el_deg);
    }
  }
  const std::string model = fmt::format("model, h {:.0f} km", h_km);
  XyPanel az;
  az.title = "Azimuth error vs elevation (log)";
  az.x = AxisSpec{"elevation (deg)", Scale::kLinear, 0.0, 90.0, std::nullopt};
  az.y.label = "azimuth error (deg)";
  az.y.scale = Scale::kLog;
  az.series.push_back(series("reference formula atan(dP/x), on the axis", el, ref_az, palette(5),
                             LineStyle::kSolid, 2.0));
  az.series.push_back(series("projected dP, on the axis (sky / cos el)", el, proj_az_axis,
                             palette(0), LineStyle::kSolid, 2.0));
  az.series.push_back(
      series("projected dP, on the sky", el, proj_az_sky, palette(2), LineStyle::kDashed, 1.6));
  if (!m_el.empty()) {
    az.series.push_back(series(fmt::format("reference formula, {}", model), m_el, m_ref_az,
                               palette(5), LineStyle::kDotted, 1.4));
    az.series.push_back(series(fmt::format("projected, on the axis, {}", model), m_el, m_proj_az,
                               palette(0), LineStyle::kDotted, 1.4));
  }
  az.hlines.push_back(
      {theta_mec_deg, fmt::format("theta_mec {:g}°", theta_mec_deg), kBlack, LineStyle::kDotted});
  az.legend = Legend::kAuto;
  fig.add_cell(std::move(az), 1, 2, 0, 0);

  XyPanel ev;
  ev.title = "Elevation error vs elevation";
  ev.x = AxisSpec{"elevation (deg)", Scale::kLinear, 0.0, 90.0, std::nullopt};
  ev.y.label = "elevation error (deg)";
  ev.y.min = 0.0;
  ev.series.push_back(
      series("reference formula atan(dP/d)", el, ref_el, palette(5), LineStyle::kSolid, 2.0));
  ev.series.push_back(
      series("projected dP (RMS)", el, proj_el, palette(0), LineStyle::kSolid, 2.0));
  bool any_clock = false;
  for (double v : clock) any_clock = any_clock || v > 0;
  if (any_clock)
    ev.series.push_back(
        series("clock (along track)", el, clock, palette(3), LineStyle::kSolid, 1.5));
  ev.series.push_back(series("refraction residual", el, refr, palette(6), LineStyle::kSolid, 1.5));
  ev.series.push_back(
      series("total RSS (both axes, all terms)", el, rss, kBlack, LineStyle::kDashed, 1.6));
  if (!m_el.empty()) {
    ev.series.push_back(series(fmt::format("reference formula, {}", model), m_el, m_ref_el,
                               palette(5), LineStyle::kDotted, 1.4));
    ev.series.push_back(series(fmt::format("projected, {}", model), m_el, m_proj_el, palette(0),
                               LineStyle::kDotted, 1.4));
  }
  ev.hlines.push_back(
      {theta_mec_deg, fmt::format("theta_mec {:g}°", theta_mec_deg), kBlack, LineStyle::kDotted});
  ev.legend = Legend::kAuto;
  fig.add_cell(std::move(ev), 1, 2, 0, 1);
  return fig;
}

plot::Figure simulate_figure(const SimulationReport& rep, double microstep_deg,
                             const std::string& title, std::size_t max_points,
                             const plot::TimeZone& zone) {
  using namespace plot;
  Figure fig;
  fig.width = 1200;
  fig.height = 760;
  fig.title = title;
  const std::vector<SimulationSample>& s = rep.samples;
  // Min/max decimation: the samples in buckets of `stride`, each series keeps the smallest and
  // the largest of every bucket (in time order), so the extremes survive; the worst sample is
  // kept in any case. The renderer draws these dense series as min..max envelopes.
  const std::size_t half = std::max<std::size_t>(max_points / 2, 1);
  const std::size_t stride = max_points > 0 && s.size() > max_points ? (s.size() + half - 1) / half
                                                                     : 1;
  const auto secs = [&](Instant t) {
    return static_cast<double>(t.utc_us - rep.eval_start.utc_us) * 1e-6;
  };
  struct Out {
    std::vector<double> t, v;
  };
  Out sep, along, cross;
  const auto keep = [&](Out& o, std::size_t b, std::size_t e, double SimulationSample::*f) {
    std::size_t lo = b, hi = b, worst = e;
    for (std::size_t i = b; i < e; ++i) {
      if (s[i].*f < s[lo].*f) lo = i;
      if (s[i].*f > s[hi].*f) hi = i;
      if (s[i].t.utc_us == rep.worst.t.utc_us) worst = i;
    }
    std::size_t idx[3] = {lo, hi, worst};
    std::sort(idx, idx + 3);
    for (int k = 0; k < 3; ++k) {
      if (idx[k] >= e || (k > 0 && idx[k] == idx[k - 1])) continue;
      o.t.push_back(secs(s[idx[k]].t));
      o.v.push_back(s[idx[k]].*f);
    }
  };
  for (std::size_t b = 0; b < s.size(); b += stride) {
    const std::size_t e = std::min(s.size(), b + stride);
    if (stride == 1) {
      for (Out* o : {&sep, &along, &cross}) o->t.push_back(secs(s[b].t));
      sep.v.push_back(s[b].sep_deg);
      along.v.push_back(s[b].along_deg);
      cross.v.push_back(s[b].cross_deg);
      continue;
    }
    keep(sep, b, e, &SimulationSample::sep_deg);
    keep(along, b, e, &SimulationSample::along_deg);
    keep(cross, b, e, &SimulationSample::cross_deg);
  }
  std::vector<XBand> bands;
  for (const KeyholeInterval& k : rep.keyholes) {
    bands.push_back(XBand{secs(k.start), secs(k.end), Color{0.95, 0.60, 0.10, 0.25},
                          bands.empty() ? "keyhole (plan)" : ""});
  }
  auto line = [](std::string label, const std::vector<double>& x, const std::vector<double>& y,
                 Color c, double w) {
    Series out;
    out.label = std::move(label);
    out.x = x;
    out.y = y;
    out.color = c;
    out.width = w;
    out.envelope = true;
    return out;
  };
  const double t_end = secs(rep.eval_end);
  XyPanel tot;
  tot.title = fmt::format(
      "Beam vs satellite: max {:.4f} deg, RMS {:.4f} deg (outside keyholes {:.4f} / {:.4f})",
      rep.total.max_deg, rep.total.rms_deg, rep.outside_keyhole.max_deg,
      rep.outside_keyhole.rms_deg);
  tot.x = AxisSpec{"", Scale::kLinear, 0.0, t_end, TimeAxis{rep.eval_start.utc_us, zone}};
  tot.y = AxisSpec{"pointing error (deg)", Scale::kLinear, 0.0, std::nullopt, std::nullopt};
  tot.series.push_back(line("total separation", sep.t, sep.v, palette(0), 1.0));
  if (rep.beam_half_angle_deg > 0) {
    tot.hlines.push_back(HLine{rep.beam_half_angle_deg,
                               fmt::format("beam half-angle {:.3f}", rep.beam_half_angle_deg)});
  }
  if (microstep_deg > 0) {
    tot.hlines.push_back(HLine{microstep_deg, fmt::format("1 microstep {:.5f}", microstep_deg),
                               kGrey, LineStyle::kDotted});
  }
  tot.xbands = bands;
  tot.legend = Legend::kAuto;
  XyPanel ac;
  ac.title = "Along-track (+ ahead) and cross-track (+ left of the motion)";
  ac.x = tot.x;
  ac.y.label = "signed error (deg)";
  ac.series.push_back(line("along-track", along.t, along.v, palette(1), 1.0));
  ac.series.push_back(line("cross-track", cross.t, cross.v, palette(2), 1.0));
  ac.xbands = bands;
  fig.add_cell(tot, 2, 1, 0, 0);
  fig.add_cell(ac, 2, 1, 1, 0);
  return fig;
}

namespace {

// One panel of the element-age figure: a part of the position difference.
struct AgePart {
  const char* title;
  double AgePair::*value;
  double AgeBin::*median;
  double AgeBin::*p90;
};
constexpr AgePart kAgeParts[4] = {
    {"Total |r - r_ref|", &AgePair::total_km, &AgeBin::median_km, &AgeBin::p90_km},
    {"|Along-track|", &AgePair::along_km, &AgeBin::median_along_km, &AgeBin::p90_along_km},
    {"|Radial|", &AgePair::radial_km, &AgeBin::median_radial_km, &AgeBin::p90_radial_km},
    {"|Cross-track|", &AgePair::cross_km, &AgeBin::median_cross_km, &AgeBin::p90_cross_km},
};

// The element-age figure's axes, shared by its four panels.
struct AgeAxes {
  double x_lo = HUGE_VAL, x_hi = 0, y_lo = HUGE_VAL, y_hi = 0;
};

// One x and one y range for the four panels (so they compare at a glance): whole decades
// around the shown data, y from 1 m at the least (SGP4 agrees with itself to ~mm near zero age).
AgeAxes age_axes(const std::vector<AgePair>& pairs, const std::vector<AgeBin>& bins,
                 std::size_t stride, std::size_t min_count) {
  constexpr double kMinKm = 1e-3, kMinH = 1e-2;
  AgeAxes r;
  const auto widen = [](double& lo, double& hi, double v, double floor_v) {
    if (!(v > 0) || !std::isfinite(v)) return;
    lo = std::min(lo, std::max(v, floor_v));
    hi = std::max(hi, std::max(v, floor_v));
  };
  for (std::size_t i = 0; i < pairs.size(); i += stride) {
    widen(r.x_lo, r.x_hi, std::fabs(pairs[i].age_h), kMinH);
    for (const AgePart& part : kAgeParts)
      widen(r.y_lo, r.y_hi, std::fabs(pairs[i].*part.value), kMinKm);
  }
  for (const AgeBin& b : bins) {
    if (b.count < min_count) continue;
    widen(r.x_lo, r.x_hi, std::fabs(b.median_age_h), kMinH);
    for (const AgePart& part : kAgeParts) widen(r.y_lo, r.y_hi, b.*part.p90, kMinKm);
  }
  if (!(r.x_lo <= r.x_hi)) {
    r.x_lo = 0.1;
    r.x_hi = 100;
  }
  if (!(r.y_lo <= r.y_hi)) {
    r.y_lo = 0.01;
    r.y_hi = 10;
  }
  r.x_lo = std::pow(10.0, std::floor(std::log10(r.x_lo) + 1e-9));
  r.x_hi = std::pow(10.0, std::ceil(std::log10(r.x_hi) - 1e-9));
  r.y_lo = std::pow(10.0, std::floor(std::log10(r.y_lo) + 1e-9));
  r.y_hi = std::pow(10.0, std::ceil(std::log10(r.y_hi) - 1e-9));
  if (!(r.x_hi > r.x_lo)) r.x_hi = r.x_lo * 10;
  if (!(r.y_hi > r.y_lo)) r.y_hi = r.y_lo * 10;
  return r;
}

plot::Series age_series(std::string label, std::vector<double> x, std::vector<double> y,
                        plot::Color c, plot::LineStyle st, double w) {
  plot::Series out;
  out.label = std::move(label);
  out.x = std::move(x);
  out.y = std::move(y);
  out.color = c;
  out.style = st;
  out.width = w;
  return out;
}

// Sorts x and the two series beside it by x.
void sort_by_age(std::vector<double>& x, std::vector<double>& a, std::vector<double>& b) {
  std::vector<std::size_t> idx(x.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t i, std::size_t j) { return x[i] < x[j]; });
  std::vector<double> x2, a2, b2;
  for (std::size_t i : idx) {
    x2.push_back(x[i]);
    a2.push_back(a[i]);
    b2.push_back(b[i]);
  }
  x = std::move(x2);
  a = std::move(a2);
  b = std::move(b2);
}

// The bin curves of a part, forward and backward, in order of |age|.
void add_bin_curves(plot::XyPanel& p, const std::vector<AgeBin>& bins, const AgePart& part,
                    std::size_t min_count) {
  using namespace plot;
  const Color fwd_line = palette(0), back_line = palette(5);
  std::vector<double> fx, fm, f90, bx, bm, b90;
  for (const AgeBin& b : bins) {
    if (b.count < min_count) continue;
    const bool forward = b.median_age_h >= 0;
    (forward ? fx : bx).push_back(std::fabs(b.median_age_h));
    (forward ? fm : bm).push_back(b.*part.median);
    (forward ? f90 : b90).push_back(b.*part.p90);
  }
  sort_by_age(bx, bm, b90);
  p.series.push_back(age_series("bin median, forward", fx, fm, fwd_line, LineStyle::kSolid, 2.2));
  p.series.push_back(age_series("bin 90 %, forward", fx, f90, fwd_line, LineStyle::kDashed, 1.6));
  p.series.push_back(age_series("bin median, backward", bx, bm, back_line, LineStyle::kSolid, 2.2));
  p.series.push_back(age_series("bin 90 %, backward", bx, b90, back_line, LineStyle::kDashed, 1.6));
}

// The pairs of a part as dots: every stride-th pair, forward and backward propagation told
// apart by colour.
void add_pair_dots(plot::XyPanel& p, const std::vector<AgePair>& pairs, const AgePart& part,
                   std::size_t stride) {
  using namespace plot;
  const Color fwd_dot{palette(4).r, palette(4).g, palette(4).b, 0.30},
      back_dot{palette(1).r, palette(1).g, palette(1).b, 0.30};
  Series fwd = age_series(fmt::format("pair, propagated forward ({} shown of {})",
                                      (pairs.size() + stride - 1) / stride, pairs.size()),
                          {}, {}, fwd_dot, LineStyle::kSolid, 0);
  Series back = age_series("pair, propagated backward", {}, {}, back_dot, LineStyle::kSolid, 0);
  fwd.marker_radius = back.marker_radius = 1.3;
  for (std::size_t i = 0; i < pairs.size(); i += stride) {
    Series& s = pairs[i].age_h >= 0 ? fwd : back;
    s.x.push_back(std::fabs(pairs[i].age_h));
    s.y.push_back(std::fabs(pairs[i].*part.value));
  }
  p.series.push_back(std::move(fwd));
  p.series.push_back(std::move(back));
}

}  // namespace

plot::Figure tle_age_figure(const std::vector<AgePair>& pairs, const std::vector<AgeBin>& bins,
                            const DpAgeModel& model, const std::string& title,
                            std::size_t max_points, std::size_t min_count) {
  using namespace plot;
  Figure fig;
  fig.width = 1200;
  fig.height = 760;
  fig.title = title;
  const std::size_t stride = max_points > 0 && pairs.size() > max_points
                                 ? (pairs.size() + max_points - 1) / max_points
                                 : 1;
  const AgeAxes ax = age_axes(pairs, bins, stride, min_count);
  const bool fitted = model.bins >= 2;
  for (int k = 0; k < 4; ++k) {
    const AgePart& part = kAgeParts[k];
    XyPanel p;
    p.title = part.title;
    p.x = AxisSpec{"|element age| (h)", Scale::kLog, ax.x_lo, ax.x_hi, std::nullopt};
    p.y = AxisSpec{"position difference (km)", Scale::kLog, ax.y_lo, ax.y_hi, std::nullopt};
    add_pair_dots(p, pairs, part, stride);
    add_bin_curves(p, bins, part, min_count);
    if (k == 0 && fitted) {
      std::vector<double> mx, my;
      for (int i = 0; i <= 200; ++i) {
        const double a = ax.x_lo * std::pow(ax.x_hi / ax.x_lo, i / 200.0);
        mx.push_back(a);
        my.push_back(model.at(a));
      }
      p.series.push_back(age_series(fmt::format("fit dP = {:.3f} + {:.3g} |age|^{:.2f} km",
                                                model.dp0_km, model.k_km, model.p),
                                    mx, my, kBlack, LineStyle::kSolid, 2.0));
    }
    // One legend for the four panels (the same colours and styles), under the figure's title:
    // the dots fill the plot areas, no place inside is free.
    p.legend = k == 0 ? Legend::kFigure : Legend::kNone;
    fig.add_cell(std::move(p), 2, 2, k / 2, k % 2);
  }
  return fig;
}

double residual_arrow_sample_deg(double largest_deg, double max_arrow) {
  if (!(largest_deg > 0) || !std::isfinite(largest_deg) || !(max_arrow > 0)) return 1.0 / 3600;
  const double need = largest_deg * plot::kLegendArrowLength / max_arrow;
  double decade = std::pow(10.0, std::floor(std::log10(need)));
  for (;; decade *= 10) {
    for (const double m : {1.0, 2.0, 5.0})
      if (m * decade >= need * (1 - 1e-12)) return m * decade;
  }
}

namespace {

// "0.02° = 72″": an arrow sample's value in both units.
std::string sample_text(double deg) {
  return fmt::format("{:g}° = {:g}″", deg, std::round(deg * 3600 * 1000) / 1000);
}

plot::Series residual_dots(std::string label, plot::Color c) {
  plot::Series s;
  s.label = std::move(label);
  s.color = c;
  s.marker_radius = 3.5;
  return s;
}

}  // namespace

plot::Figure residual_figure(const std::vector<ResidualPoint>& points, const std::string& title) {
  using namespace plot;
  Figure fig;
  fig.width = 1400;
  fig.height = 720;
  fig.title = title;
  const Color after_c = palette(5), before_c{0.55, 0.55, 0.55, 0.75};
  double largest = 0, largest_before = 0;
  bool any_before = false;
  for (const ResidualPoint& p : points) {
    largest = std::max(largest, std::hypot(p.across_deg, p.el_residual_deg));
    if (std::isfinite(p.before_across_deg) && std::isfinite(p.before_el_deg)) {
      any_before = true;
      largest_before = std::max(largest_before, std::hypot(p.before_across_deg, p.before_el_deg));
    }
  }
  SkyPanel sky;
  sky.title = "Residuals on the sky (target − model; azimuth clockwise from north)";
  // The offsets before the fit first (under the residuals): a degree where the residuals are
  // hundredths, so at their own scale.
  if (any_before) {
    const double sample = residual_arrow_sample_deg(largest_before);
    SkyArrows b;
    b.label = fmt::format("offset before the fit (arrow shown: {})", sample_text(sample));
    b.scale = kLegendArrowLength / sample;
    b.color = before_c;
    b.width = 1.2;
    for (const ResidualPoint& p : points)
      b.arrows.push_back({p.az_deg, p.el_deg, p.before_across_deg, p.before_el_deg});
    sky.arrows.push_back(std::move(b));
  }
  const double sample = residual_arrow_sample_deg(largest);
  SkyArrows a;
  a.label = fmt::format("residual after the fit (arrow shown: {})", sample_text(sample));
  a.scale = kLegendArrowLength / sample;
  a.color = after_c;
  a.width = 1.8;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ResidualPoint& p = points[i];
    a.arrows.push_back({p.az_deg, p.el_deg, p.across_deg, p.el_residual_deg});
    sky.markers.push_back({p.az_deg, p.el_deg, fmt::format("{}", i + 1), kBlack, 2.5, true});
  }
  sky.arrows.push_back(std::move(a));
  sky.legend = Legend::kFigure;
  fig.add_cell(sky, 1, 1, 0, 0, 1, 1, 0.0, 0.44);

  for (int k = 0; k < 2; ++k) {
    XyPanel xy;
    xy.title = k == 0 ? "Residual against azimuth" : "Residual against elevation";
    xy.x = k == 0 ? AxisSpec{"azimuth (deg)", Scale::kLinear, 0.0, 360.0, std::nullopt}
                  : AxisSpec{"elevation (deg)", Scale::kLinear, 0.0, 90.0, std::nullopt};
    xy.y.label = "residual (arcsec)";
    Series across = residual_dots("along the azimuth (dA cos el)", palette(0));
    Series el = residual_dots("in elevation (dE)", palette(2));
    for (const ResidualPoint& p : points) {
      const double x = k == 0 ? p.az_deg : p.el_deg;
      across.x.push_back(x);
      across.y.push_back(p.across_deg * 3600);
      el.x.push_back(x);
      el.y.push_back(p.el_residual_deg * 3600);
    }
    xy.series.push_back(std::move(across));
    xy.series.push_back(std::move(el));
    xy.legend = Legend::kFigure;
    fig.add_cell(std::move(xy), 2, 1, k, 0, 1, 1, 0.44, 1.0);
  }
  return fig;
}

}  // namespace lazo::host
