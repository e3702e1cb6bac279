// Pass filters, lighting/visibility of a pass, and the pass of `lazo plan` / `budget` / `track`
// (pass_select.hpp).
#include "lazo/host/app/pass_select.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "lazo/host/app/clock.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/sky/sun.hpp"

namespace lazo::app {

namespace {
constexpr std::int64_t kSearchSpanUs = 7 * kMicrosPerDay;
constexpr std::int64_t kLookBackUs = 3 * 3600 * kMicrosPerSecond;  // longer than any LEO pass
constexpr std::int64_t kLightStepUs = 30 * kMicrosPerSecond;
constexpr std::int64_t kLightToleranceUs = 1000;  // 1 ms, as AOS/LOS

// The state of the satellite, the Sun and the station at one instant.
struct Sky {
  Vec3 r_teme;
  Vec3 sun_teme;
  EarthRotation rot;
};

// None where SGP4 fails.
std::optional<Sky> sky_at(const sgp4::Propagator& sat, const LightingContext& c, Instant t) {
  const auto st = sat.propagate_at(t);
  if (!st) return std::nullopt;
  return Sky{vec3_from(st->r_km), sun_teme_km(sun_position_at(t)), earth_rotation_at(t, c.dut1_s)};
}

// SGP4 failing inside a pass is a runtime failure.
Sky sky_in_pass(const sgp4::Propagator& sat, const LightingContext& c, Instant t) {
  const auto s = sky_at(sat, c, t);
  if (!s) throw host::RuntimeError(fmt::format("SGP4 fails at {} inside a pass", iso(t, 3)));
  return *s;
}

// margin(t) as a function of time for the core's search (no rate: the search estimates it).
template <class Margin>
auto margin_function(const sgp4::Propagator& sat, const LightingContext& c, Margin margin) {
  return [&sat, &c, margin](Instant t) -> Result<search::Sample, search::EvaluationError> {
    const auto s = sky_at(sat, c, t);
    if (!s) return fail(search::EvaluationError::kFailed);
    search::Sample smp;
    smp.value = margin(*s);
    return smp;
  };
}

// >= 0: sunlit (rad: separation of the Sun's and the Earth's centres minus the Earth's apparent
// radius, seen from the satellite).
double sunlit_margin(const Sky& s) {
  const ShadowDisks d = shadow_disks(s.r_teme, s.sun_teme);
  if (d.inside_earth) return -1.0;
  return d.separation_rad - d.earth_rad;
}

// >= 0: dark (deg: twilight limit minus the station's Sun elevation).
double dark_margin(const Sky& s, const LightingContext& c) {
  const Vec3 u = s.sun_teme;
  const double n = norm(u);
  SunPosition sp{};
  sp.teme_unit = (1.0 / n) * u;
  sp.distance_km = n;
  return c.twilight_deg - sun_az_el(*c.frame, s.rot, sp).el_geometric_deg;
}

PassEvent event_at(const sgp4::Propagator& sat, const LightingContext& c, Instant t,
                   Sky* sky_out = nullptr) {
  const Sky s = sky_in_pass(sat, c, t);
  const AzEl ae = az_el(*c.frame, s.rot, s.r_teme);
  PassEvent e{};
  e.t = t;
  e.az_deg = ae.az_deg;
  e.el_geometric_deg = ae.el_geometric_deg;
  e.el_apparent_deg = c.refraction.model == RefractionModel::kNone
                          ? ae.el_geometric_deg
                          : apparent_from_geometric_deg(ae.el_geometric_deg, c.refraction);
  e.range_km = ae.range_km;
  if (sky_out != nullptr) *sky_out = s;
  return e;
}

// The sub-intervals of [a, b] where margin(t) >= 0, boundaries to 1 ms.
template <class Margin>
std::vector<LitSpan> spans_where(const sgp4::Propagator& sat, const LightingContext& c, Instant a,
                                 Instant b, Margin margin) {
  std::vector<LitSpan> out;
  if (!(a < b)) {
    const auto s = sky_at(sat, c, a);
    if (s && margin(*s) >= 0.0) out.push_back({a, b, true, true});
    return out;
  }
  auto f = margin_function(sat, c, margin);
  search::ScanOptions opt;
  opt.tolerance_us = kLightToleranceUs;
  opt.report_maxima = false;
  opt.report_minima = false;
  bool open = false;
  LitSpan cur{};
  const auto r = search::scan(f, a, b, kLightStepUs, opt, [&](const search::Event& e) {
    switch (e.kind) {
      case search::EventKind::kWindowStart:
        if (e.at.s.value >= 0.0) {
          open = true;
          cur = LitSpan{a, a, true, false};
        }
        break;
      case search::EventKind::kRising:
        open = true;
        cur = LitSpan{e.at.t, e.at.t, false, false};
        break;
      case search::EventKind::kFalling:
        if (open) {
          cur.to = e.at.t;
          out.push_back(cur);
          open = false;
        }
        break;
      case search::EventKind::kWindowEnd:
        if (open) {
          cur.to = b;
          cur.at_los = true;
          out.push_back(cur);
          open = false;
        }
        break;
      default: break;
    }
    return true;
  });
  if (!r)
    throw host::RuntimeError(fmt::format("lighting search failed at {}: {}", iso(r.error().at, 3),
                                         search::to_string(r.error().code)));
  return out;
}

std::vector<LitSpan> intersect(const std::vector<LitSpan>& x, const std::vector<LitSpan>& y) {
  std::vector<LitSpan> out;
  for (const LitSpan& p : x) {
    for (const LitSpan& q : y) {
      const Instant lo = std::max(p.from, q.from);
      const Instant hi = std::min(p.to, q.to);
      if (lo < hi || (lo == hi && p.from == p.to)) {
        out.push_back(
            {lo, hi, p.from == lo ? p.at_aos : q.at_aos, p.to == hi ? p.at_los : q.at_los});
      }
    }
  }
  return out;
}

double phase_angle_rad(const Sky& s, const StationFrame& frame) {
  const Vec3 station_teme = pef_to_teme(s.rot, frame.pef_km);
  return angle_between_rad(s.sun_teme - s.r_teme, station_teme - s.r_teme);
}

// The margin at t (SGP4 failing inside a pass is a runtime failure).
template <class Margin>
search::Point margin_point(const sgp4::Propagator& sat, const LightingContext& c, Instant t,
                           Margin margin) {
  search::Point p;
  p.t = t;
  p.s.value = margin(sky_in_pass(sat, c, t));
  return p;
}

// The crossing of margin in [lo, hi] (margins of opposite signs), to 1 ms.
template <class Margin>
Instant crossing_in(const sgp4::Propagator& sat, const LightingContext& c, const search::Point& lo,
                    const search::Point& hi, Margin margin) {
  auto f = margin_function(sat, c, margin);
  const auto r = search::refine_crossing(f, lo, hi, kLightToleranceUs);
  if (!r)
    throw host::RuntimeError(fmt::format("lighting search failed at {}: {}", iso(r.error().at, 3),
                                         search::to_string(r.error().code)));
  return r->t;
}

// The sunlit spans of [a, b]. The core's conical shadow intervals (Pass::shadow) bracket every
// place the Sun's centre can be hidden: it goes behind the limb between the penumbra entry
// (margin +a_sun) and the umbra entry (margin -a_sun), and back between the umbra and the
// penumbra exits; a penumbra-only interval is scanned. No interval: sunlit throughout. Without
// the core's intervals (lighting off, or more than it keeps) the whole pass is scanned.
std::vector<LitSpan> sunlit_spans(const sgp4::Propagator& sat, const Pass& p,
                                  const LightingContext& c) {
  const Instant a = p.aos.t, b = p.los.t;
  const auto margin = [](const Sky& s) { return sunlit_margin(s); };
  const auto hidden_margin = [](const Sky& s) { return -sunlit_margin(s); };
  if (p.shadow_truncated || std::isnan(p.sun_elevation_at_tca_deg) || !(a < b))
    return spans_where(sat, c, a, b, margin);
  std::vector<LitSpan> hidden;
  for (std::uint8_t k = 0; k < p.shadow_count; ++k) {
    const ShadowInterval& iv = p.shadow[k];
    if (!(iv.enter < iv.exit)) continue;
    if (!iv.has_umbra) {
      for (const LitSpan& h : spans_where(sat, c, iv.enter, iv.exit, hidden_margin))
        hidden.push_back(h);
      continue;
    }
    const search::Point pe = margin_point(sat, c, iv.enter, margin);
    const search::Point ue = margin_point(sat, c, iv.umbra_enter, margin);
    const search::Point ux = margin_point(sat, c, iv.umbra_exit, margin);
    const search::Point px = margin_point(sat, c, iv.exit, margin);
    const Instant from = pe.s.value < 0.0    ? iv.enter
                         : ue.s.value >= 0.0 ? iv.umbra_enter
                                             : crossing_in(sat, c, pe, ue, margin);
    const Instant to = px.s.value < 0.0    ? iv.exit
                       : ux.s.value >= 0.0 ? iv.umbra_exit
                                           : crossing_in(sat, c, ux, px, margin);
    hidden.push_back({from, to, from == a, to == b});
  }
  std::vector<LitSpan> lit;
  Instant t = a;
  for (const LitSpan& h : hidden) {
    if (t < h.from) lit.push_back({t, h.from, t == a, false});
    if (t < h.to) t = h.to;
  }
  if (t < b) lit.push_back({t, b, t == a, true});
  return lit;
}

// The dark spans of [a, b]. The Sun's altitude changes at most at the Earth's rotation rate
// (0.00418 deg/s) plus its own motion: 0.0045 deg/s bounds it. When the margins at AOS, TCA and
// LOS have one sign and are too far from zero to come back to it in between, there is no
// crossing; otherwise the pass is scanned.
std::vector<LitSpan> dark_spans(const sgp4::Propagator& sat, const Pass& p,
                                const LightingContext& c) {
  constexpr double kSunAltRateBound = 0.0045;  // deg/s
  const Instant a = p.aos.t, b = p.los.t;
  const auto margin = [&](const Sky& s) { return dark_margin(s, c); };
  if (!(a < b)) return spans_where(sat, c, a, b, margin);
  const search::Point ma = margin_point(sat, c, a, margin);
  const search::Point mt = margin_point(sat, c, p.tca.t, margin);
  const search::Point mb = margin_point(sat, c, b, margin);
  const auto clear = [&](const search::Point& x, const search::Point& y) {
    return (x.s.value >= 0.0) == (y.s.value >= 0.0) &&
           std::fabs(x.s.value) + std::fabs(y.s.value) >
               kSunAltRateBound * static_cast<double>(y.t - x.t) * 1e-6;
  };
  if ((ma.s.value >= 0.0) == (mt.s.value >= 0.0) && (mt.s.value >= 0.0) == (mb.s.value >= 0.0) &&
      clear(ma, mt) && clear(mt, mb)) {
    if (ma.s.value >= 0.0) return {{a, b, true, true}};
    return {};
  }
  // Walk [a, b] with the same bound: from a margin m the next crossing is at least |m| / bound
  // away, so a step that long cannot pass one (a geostationary object's pass lasts days; a 30 s
  // scan of it cost ~20,000 SGP4 and Sun evaluations). Where the margin is small (step under
  // 30 s) the segment is scanned and refined to 1 ms as before.
  std::vector<LitSpan> out;
  const auto add = [&](Instant from, Instant to) {
    if (!out.empty() && out.back().to == from) out.back().to = to;
    else out.push_back({from, to, false, false});
  };
  search::Point x = ma;
  while (x.t < b) {
    const double safe_s = std::fabs(x.s.value) / kSunAltRateBound;
    const bool safe = safe_s >= static_cast<double>(kLightStepUs) * 1e-6;
    const std::int64_t step_us = safe ? static_cast<std::int64_t>(safe_s * 1e6) : kLightStepUs;
    const Instant u = b - x.t <= step_us ? b : x.t + step_us;
    if (safe) {
      if (x.s.value >= 0.0) add(x.t, u);
    } else {
      for (const LitSpan& sp : spans_where(sat, c, x.t, u, margin)) add(sp.from, sp.to);
    }
    x = u == b ? mb : margin_point(sat, c, u, margin);
  }
  for (LitSpan& sp : out) {
    sp.at_aos = sp.from == a;
    sp.at_los = sp.to == b;
  }
  return out;
}
}  // namespace

double satellite_magnitude(double std_mag, double range_km, double phase_rad) {
  const double f = std::sin(phase_rad) + (kPi - phase_rad) * std::cos(phase_rad);
  if (!(f > 1e-12) || !(range_km > 0.0))
    return std::nan("");  // phi = 180 deg: f = 0 (rounding: ~1e-16)
  return std_mag - 15.0 + 5.0 * std::log10(range_km) - 2.5 * std::log10(f);
}

PassLighting pass_lighting(const sgp4::Propagator& sat, const Pass& pass, const LightingContext& c,
                           std::optional<double> std_mag) {
  PassLighting l;
  const Instant a = pass.aos.t, b = pass.los.t;
  { l.sunlit_at_tca = sunlit_margin(sky_in_pass(sat, c, pass.tca.t)) >= 0.0; }
  const auto sunlit = sunlit_spans(sat, pass, c);
  l.sunlit_some_time = !sunlit.empty();
  // The shadow spans: the complement of the sunlit ones in [a, b].
  Instant t = a;
  for (const LitSpan& s : sunlit) {
    if (t < s.from) l.shadow.push_back({t, s.from, t == a, false});
    t = s.to;
  }
  if (t < b) l.shadow.push_back({t, b, t == a, true});
  const auto dark = dark_spans(sat, pass, c);
  const auto vis = intersect(sunlit, dark);
  l.visible_intervals = vis.size();
  if (!vis.empty()) {
    const LitSpan& v = vis.front();
    VisibleInterval vi{};
    vi.start = v.at_aos ? pass.aos : event_at(sat, c, v.from);
    vi.end = v.at_los ? pass.los : event_at(sat, c, v.to);
    vi.duration_s = static_cast<double>(v.to - v.from) * 1e-6;
    // Elevation rises to TCA and falls after it: the highest point of [from, to] is TCA when
    // inside, else the end nearer to it.
    Sky sky{};
    if (!(pass.tca.t < v.from) && !(v.to < pass.tca.t)) {
      vi.max = event_at(sat, c, pass.tca.t, &sky);
      vi.max.el_apparent_deg = pass.tca.el_apparent_deg;
    } else {
      const bool start_higher = vi.start.el_geometric_deg >= vi.end.el_geometric_deg;
      vi.max = event_at(sat, c, start_higher ? v.from : v.to, &sky);
    }
    if (std_mag) {
      const double m = satellite_magnitude(*std_mag, vi.max.range_km,
                                           phase_angle_rad(sky, *c.frame));
      if (std::isfinite(m)) l.magnitude = m;
    }
    l.visible = vi;
  }
  return l;
}

// ---- Filters
// -------------------------------------------------------------------------------------

double twilight_limit(const FilterArgs& a) {
  if (a.twilight_deg) return *a.twilight_deg;
  if (a.dark_sun_el_deg) return *a.dark_sun_el_deg;
  return kDefaultTwilightDeg;
}

PassSettings make_pass_settings(const FilterArgs& a, const RefractionSettings& refraction,
                                double dut1_s) {
  PassSettings s;
  s.min_elevation_deg = a.min_el_deg;
  s.refraction = refraction;
  s.dut1_s = dut1_s;
  return s;
}

PassFilter::PassFilter(const FilterArgs& a) : args_(a) {
  if (a.sunlit && a.eclipsed) throw host::InputError("--sunlit excludes --eclipsed");
}

bool PassFilter::active() const {
  return args_.dark_sun_el_deg || args_.sunlit || args_.eclipsed || args_.visible;
}

std::optional<PassFilter::Reason> PassFilter::reject(const Pass& p, const PassLighting& l) const {
  if (args_.dark_sun_el_deg && !(p.sun_elevation_at_tca_deg <= *args_.dark_sun_el_deg))
    return kDark;
  if (args_.sunlit && !l.sunlit_some_time) return kSunlit;
  if (args_.eclipsed && l.shadow.empty()) return kEclipsed;
  if (args_.visible && !l.visible) return kVisible;
  return std::nullopt;
}

std::size_t PassFilter::removed_total() const {
  std::size_t n = 0;
  for (std::size_t k : removed_) n += k;
  return n;
}

std::string PassFilter::removed_text() const {
  std::vector<std::string> parts;
  const auto add = [&](Reason r, const std::string& name) {
    if (removed_[r] > 0) parts.push_back(fmt::format("{} ({})", name, removed_[r]));
  };
  add(kDark, args_.dark_sun_el_deg ? fmt::format("--dark {}", *args_.dark_sun_el_deg)
                                   : std::string("--dark"));
  add(kSunlit, "--sunlit");
  add(kEclipsed, "--eclipsed");
  add(kVisible, args_.twilight_deg || args_.dark_sun_el_deg
                    ? fmt::format("--visible (twilight {} deg)", twilight_limit(args_))
                    : std::string("--visible"));
  std::string out;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (k > 0) out += k + 1 == parts.size() ? " and " : ", ";
    out += parts[k];
  }
  return out;
}

bool FilterHook::accept(void* self, const sgp4::Propagator& sat, const Pass& p) {
  auto* h = static_cast<FilterHook*>(self);
  const PassLighting l = pass_lighting(sat, p, h->ctx, std::nullopt);
  const auto why = h->filter.reject(p, l);
  if (why) h->filter.count(*why);
  return !why;
}

// ---- The one pass
// ----------------------------------------------------------------------------------

Pass select_pass(const sgp4::Propagator& sat, const ElementSet& e, const Observer& obs,
                 PassSettings s, const PassChoice& c, Instant* reference) {
  if (c.pass_at.empty() == !c.next)
    throw host::InputError("give exactly one of --pass-at T and --next");
  if (!c.pass_at.empty() && !c.from.empty())
    throw host::InputError("--from goes with --next, not --pass-at");
  const bool at = !c.pass_at.empty();
  const Instant t0 = at ? parse_time_arg("--pass-at", c.pass_at)
                        : parse_time_arg("--from", c.from.empty() ? "now" : c.from);
  if (reference != nullptr) *reference = t0;
  s.min_elevation_deg = c.min_el_deg;
  s.dut1_s = obs.dut1_at(t0);
  const FilterArgs none{};
  PassFilter filter(c.filter != nullptr ? *c.filter : none);
  const StationFrame frame = obs.frame_at(t0);
  const LightingContext ctx{&frame, s.dut1_s, s.refraction, twilight_limit(filter.args())};
  if (filter.active()) s.compute_lighting = true;  // the Sun at TCA for --dark
  const PassWindow w{at ? t0 - kLookBackUs : t0, t0 + kSearchSpanUs};
  std::optional<Pass> chosen;
  std::size_t above = 0;
  const auto r = for_each_pass(sat, frame, w, s, [&](const Pass& p) {
    if (at ? p.los.t < t0 : p.starts_before_window) return true;  // over before T / up at --from
    ++above;
    if (filter.active() && !p.starts_before_window && !p.ends_after_window) {
      const auto why = filter.reject(p, pass_lighting(sat, p, ctx, std::nullopt));
      if (why) {
        filter.count(*why);
        return true;
      }
    }
    chosen = p;
    return false;
  });
  const char* opt = at ? "--pass-at" : "--next";
  if (!r) {
    const PassError& err = r.error();
    // A runtime failure (exit 1), at the first failing instant to 1 ms (the search saw it at a
    // sampling point up to minutes later).
    // Elements too old for the times searched are the cause to name first (exit 2, as when the
    // pass is found): the age from the search start to the failure.
    if (err.code == PassErrorCode::kPropagation) {
      obs.check_elements(e, w.from, err.at);
      throw_sgp4_failure(sat, e, w.from, err.at, err.status,
                         fmt::format(" (in the pass search of {})", opt));
    }
    throw host::RuntimeError(fmt::format("{}: {} ({}): pass search failed: {}", opt, e.name,
                                         e.norad_id, to_string(err.code)));
  }
  if (!chosen) {
    if (filter.removed_total() > 0)
      throw host::InputError(fmt::format(
          "{}: {} ({}): {} passes above {} deg within 7 days of {}, all removed by {}", opt, e.name,
          e.norad_id, above, c.min_el_deg, iso(t0, 0), filter.removed_text()));
    throw host::InputError(fmt::format("{}: {} ({}) has no pass above {} deg within 7 days of {}",
                                       opt, e.name, e.norad_id, c.min_el_deg, iso(t0, 0)));
  }
  if (chosen->starts_before_window || chosen->ends_after_window)
    throw host::InputError(fmt::format(
        "{}: {} ({}) stays above {} deg for hours around {}: not a pass (not a LEO?)", opt, e.name,
        e.norad_id, c.min_el_deg, iso(chosen->starts_before_window ? t0 : chosen->aos.t, 0)));
  obs.check_elements(e, chosen->aos.t, chosen->los.t);
  return *chosen;
}

}  // namespace lazo::app
