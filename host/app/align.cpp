#include "lazo/host/app/align.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "lazo/calib/design.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sky/frames.hpp"

namespace lazo::app {
namespace {

bool same_name(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto ca = static_cast<unsigned char>(a[i]), cb = static_cast<unsigned char>(b[i]);
    if (std::tolower(ca) != std::tolower(cb)) return false;
  }
  return true;
}

double round_to(double v, double step) { return step > 0 ? std::round(v / step) * step : v; }

// The angle as the mount's step counts hold it: the nearest microstep of the axis.
double on_microstep(const AxisConfig& a, double deg) {
  return deg_from_usteps(a, std::round(usteps_from_deg(a, deg)));
}

}  // namespace

double separation_deg(const SkyPlace& a, const SkyPlace& b) {
  const Vec3 u = enu_unit_from_az_el(a.az_deg, a.el_deg),
             v = enu_unit_from_az_el(b.az_deg, b.el_deg);
  const Vec3 x{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
  return std::atan2(std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z),
                    u.x * v.x + u.y * v.y + u.z * v.z) *
         kRadToDeg;
}

double proposal_distance_deg(const SkyPlace& a, const SkyPlace& b) {
  const double daz = wrap180_deg(a.az_deg - b.az_deg) *
                     std::cos(0.5 * (a.el_deg + b.el_deg) * kDegToRad);
  return std::hypot(daz, kAlignElevationWeight * (a.el_deg - b.el_deg));
}

FitSighting fit_sighting(const SkyPlace& place, double axis0_deg, double axis1_deg) {
  return FitSighting{axis0_deg, axis1_deg, enu_unit_from_az_el(place.az_deg, place.el_deg)};
}

AlignSession::AlignSession(const MountConfig& mount, double station_lat_deg, host::Rotator& rotator,
                           const AlignSky& sky, AlignFitter fitter, AlignSettings settings,
                           std::function<Instant()> clock)
    : mount_(mount),
      lat_deg_(station_lat_deg),
      rotator_(rotator),
      sky_(sky),
      fitter_(std::move(fitter)),
      settings_(std::move(settings)),
      clock_(std::move(clock)),
      limits_(rotator.limits()),
      model_(mount.model) {
  if (!MountModel::create(mount_, lat_deg_))
    throw host::InputError("align: the mount's configuration (or its model) is not valid");
}

bool AlignSession::above_mask(const SkyPlace& p) const {
  double floor_deg = settings_.min_el_deg;
  if (!settings_.mask_az_deg.empty()) {
    const HorizonMask m{settings_.mask_az_deg.data(), settings_.mask_el_deg.data(),
                        settings_.mask_az_deg.size()};
    floor_deg = std::max(floor_deg, horizon_mask_elevation_deg(m, p.az_deg));
  }
  return p.el_deg >= floor_deg && p.el_deg <= settings_.max_el_deg;
}

// The set point of a place: the model's inverse, the primary angle taken to the turn inside the
// rotator's limits nearest the present set point, both on the set-point grid; nullopt when the
// limits (the rotator's, the mount's secondary) cannot hold it.
Result<MountModel, MountError> AlignSession::slew_model() const {
  MountConfig cfg = mount_;
  cfg.model = model_;
  return MountModel::create(cfg, lat_deg_);
}

SkyPlace AlignSession::place_at(Instant t) const {
  const std::optional<SkyPlace> p = sky_.observe(*target_, t);
  if (!p) throw host::InputError(fmt::format("align: {}: not in the sky's catalog", target_->name));
  return *p;
}

std::optional<AxisAngles> AlignSession::axes_for(const SkyPlace& p) const {
  const auto m = slew_model();
  if (!m) return std::nullopt;
  const Vec3 enu = enu_unit_from_az_el(p.az_deg, p.el_deg);
  const int branches = m->second_branch_allowed() ? 2 : 1;
  const double near0 = setpoint_ ? setpoint_->deg[0]
                                 : 0.5 * (limits_.min_az_deg + limits_.max_az_deg);
  for (int b = 0; b < branches; ++b) {
    AxisAngles a = m->inverse(enu, b);
    double best = NAN;
    for (int k = -2; k <= 2; ++k) {
      const double c = round_to(a.deg[0] + 360.0 * k, settings_.setpoint_step_deg);
      if (c < limits_.min_az_deg || c > limits_.max_az_deg) continue;
      if (std::isnan(best) || std::fabs(c - near0) < std::fabs(best - near0)) best = c;
    }
    const double a1 = round_to(a.deg[1], settings_.setpoint_step_deg);
    const AxisConfig& ax1 = mount_.axis[1];
    if (std::isnan(best) || a1 < std::max(limits_.min_el_deg, ax1.min_deg) ||
        a1 > std::min(limits_.max_el_deg, ax1.max_deg))
      continue;
    a.deg[0] = best;
    a.deg[1] = a1;
    return a;
  }
  return std::nullopt;
}

std::optional<PointingDesign> AlignSession::design() const {
  DesignRequest rq;
  rq.mount = mount_;
  rq.mount.model = model_;  // linearised where the slews are
  rq.station_lat_deg = lat_deg_;
  rq.terms = settings_.sync ? kIndexTerms : kBasicTerms;
  rq.sigma_deg = std::max(settings_.setpoint_step_deg / std::sqrt(12.0), kAlignMinSigmaDeg);
  auto d = PointingDesign::create(rq);
  if (!d) return std::nullopt;
  // A sighting the design cannot take is left out of it: the proposal still weighs the rest.
  for (const SessionSighting& s : sightings_)
    static_cast<void>(d->add(enu_unit_from_az_el(s.place.az_deg, s.place.el_deg)));
  return *d;
}

std::optional<SkyTarget> AlignSession::propose() {
  const Instant t = clock_();
  const Instant later{t.utc_us + static_cast<std::int64_t>(settings_.lookahead_s * 1e6)};
  const SkyPlace sun = sky_.sun(t);
  const std::optional<PointingDesign> d = design();
  // The sky where the mount is used: from the horizon (a pass is tracked from its rise) to the
  // keyhole limit, every 15 deg of azimuth.
  std::vector<PointingDesign::Row> sky;
  if (d && !sightings_.empty()) {
    for (double el = 0; el < settings_.max_el_deg + 5.0; el += 10.0) {
      const double e = std::min(el, settings_.max_el_deg);
      for (double az = 0; az < 360.0; az += 15.0) {
        if (const auto r = d->partials(enu_unit_from_az_el(az, e))) sky.push_back(*r);
      }
    }
  }
  struct Candidate {
    const SkyTarget* target;
    double worst_sd_deg;  // the worst prediction over the sky after sighting it
  };
  std::vector<Candidate> qualify;
  const std::vector<SkyTarget> all = sky_.targets();
  for (const SkyTarget& c : all) {
    const auto named = [&](const std::string& n) {
      return !c.name.empty() && same_name(n, c.name);
    };
    if (std::any_of(skipped_.begin(), skipped_.end(), named)) continue;
    if (std::any_of(sightings_.begin(), sightings_.end(),
                    [&](const SessionSighting& s) { return named(s.sighting.target); }))
      continue;
    const std::optional<SkyPlace> p = sky_.observe(c, t);
    if (!p || !above_mask(*p) || separation_deg(*p, sun) < settings_.sun_cone_deg) continue;
    // Still inside the mask and the keyhole limit when the operator will have centred it.
    const std::optional<SkyPlace> q = sky_.observe(c, later);
    if (!q || !above_mask(*q)) continue;
    if (!axes_for(*p)) continue;
    double sd = 0;
    if (!sky.empty()) {
      const auto r = d->partials(enu_unit_from_az_el(p->az_deg, p->el_deg));
      if (r) sd = d->max_prediction_sd_deg(sky.data(), sky.size(), &*r);
    }
    qualify.push_back(Candidate{&c, sd});
  }
  double best_sd = std::numeric_limits<double>::infinity();
  for (const Candidate& c : qualify) best_sd = std::min(best_sd, c.worst_sd_deg);
  std::optional<SkyTarget> best;
  for (const Candidate& c : qualify) {
    if (c.worst_sd_deg > kAlignShortlist * best_sd) continue;
    if (!best || c.target->mag < best->mag) best = *c.target;
  }
  clear_marks();  // marks belong to the target they were made on
  target_ = best;
  return target_;
}

std::optional<SkyTarget> AlignSession::skip() {
  if (target_ && !target_->name.empty()) skipped_.push_back(target_->name);
  return propose();
}

std::optional<SkyPlace> AlignSession::target_place() const {
  if (!target_) return std::nullopt;
  return sky_.observe(*target_, clock_());
}

std::optional<AxisAngles> AlignSession::predicted_axes() const {
  const std::optional<SkyPlace> p = target_place();
  if (!p) return std::nullopt;
  return axes_for(*p);
}

void AlignSession::command(const AxisAngles& a) {
  rotator_.set_position(a.deg[0], a.deg[1]);
  setpoint_ = a;
}

void AlignSession::slew() {
  if (!target_) throw host::InputError("align: no target to slew to");
  const SkyPlace p = place_at(clock_());
  const std::optional<AxisAngles> a = axes_for(p);
  if (!a)
    throw host::InputError(
        fmt::format("align: {} (az {:.2f} el {:.2f}) is outside the limits of "
                    "the rotator or the mount",
                    target_->name, p.az_deg, p.el_deg));
  command(*a);
}

void AlignSession::jog(int axis, double delta_deg) {
  AxisAngles a{};
  if (setpoint_) {
    a = *setpoint_;
  } else {
    const host::RotatorPosition p = rotator_.position();
    a = AxisAngles{{round_to(p.az_deg, settings_.setpoint_step_deg),
                    round_to(p.el_deg, settings_.setpoint_step_deg)}};
  }
  const int i = axis == 0 ? 0 : 1;
  const double lo = i == 0 ? limits_.min_az_deg
                           : std::max(limits_.min_el_deg, mount_.axis[1].min_deg);
  const double hi = i == 0 ? limits_.max_az_deg
                           : std::min(limits_.max_el_deg, mount_.axis[1].max_deg);
  // On the grid a jog moves whole steps of it, at least one (a microstep grid finer than the
  // jog, or coarser: 0.1 deg on a 0.05625 deg grid moves two microsteps).
  const double g = settings_.setpoint_step_deg;
  if (g > 0 && delta_deg != 0)
    delta_deg = std::copysign(std::max(1.0, std::round(std::fabs(delta_deg) / g)) * g, delta_deg);
  a.deg[i] = std::clamp(round_to(a.deg[i] + delta_deg, g), lo, hi);
  command(a);
}

host::RotatorPosition AlignSession::read() { return rotator_.position(); }

bool AlignSession::arrived(const host::RotatorPosition& p) const {
  if (!setpoint_) return false;
  const double d0 = wrap180_deg(p.az_deg - setpoint_->deg[0]);
  const double d1 = p.el_deg - setpoint_->deg[1];
  return std::fabs(d0) <= settings_.arrive_tolerance_deg &&
         std::fabs(d1) <= settings_.arrive_tolerance_deg;
}

void AlignSession::check_at_setpoint(const char* what) {
  if (!target_) throw host::InputError(fmt::format("align: no target to {}", what));
  if (!setpoint_) throw host::InputError("align: the mount has not been moved to the target yet");
  const host::RotatorPosition p = rotator_.position();
  if (!arrived(p))
    throw host::InputError(fmt::format(
        "align: the mount is not at its set point yet (set {:.2f} {:.2f}, read {:.2f} {:.2f})",
        setpoint_->deg[0], setpoint_->deg[1], p.az_deg, p.el_deg));
}

AxisAngles AlignSession::motion_deg(const SkyPlace& from, const SkyPlace& to) const {
  const auto m = slew_model();
  if (!m) return {};  // never: the session's models are valid (the constructor, the fitter)
  const Vec3 a = enu_unit_from_az_el(from.az_deg, from.el_deg),
             b = enu_unit_from_az_el(to.az_deg, to.el_deg);
  int branch = 0;
  if (m->second_branch_allowed() && setpoint_) {
    const auto off = [&](int br) {
      const AxisAngles x = m->inverse(a, br);
      return std::fabs(wrap180_deg(x.deg[0] - setpoint_->deg[0])) +
             std::fabs(x.deg[1] - setpoint_->deg[1]);
    };
    if (off(1) < off(0)) branch = 1;
  }
  const AxisAngles x = m->inverse(a, branch), y = m->inverse(b, branch);
  return AxisAngles{{wrap180_deg(y.deg[0] - x.deg[0]), y.deg[1] - x.deg[1]}};
}

std::optional<AxisAngles> AlignSession::drift_deg_s() const {
  if (!target_) return std::nullopt;
  const Instant t = clock_();
  const std::optional<SkyPlace> a = sky_.observe(*target_, t),
                                b = sky_.observe(*target_, Instant{t.utc_us + 1'000'000});
  if (!a || !b) return std::nullopt;
  return motion_deg(*a, *b);
}

void AlignSession::clear_marks() {
  crossing_[0].reset();
  crossing_[1].reset();
}

const SessionSighting& AlignSession::record_at(Instant t, const SkyPlace& place) {
  SessionSighting s;
  s.sighting.utc = t;
  s.sighting.target = target_->name;
  s.sighting.ra_j2000_deg = target_->ra_j2000_deg;
  s.sighting.dec_j2000_deg = target_->dec_j2000_deg;
  double* out[2] = {&s.sighting.axis0_deg, &s.sighting.axis1_deg};
  for (int k = 0; k < 2; ++k) {
    const std::optional<WireCrossing>& c = crossing_[k];
    *out[k] = c ? c->axis_deg + motion_deg(c->place, place).deg[k]
                : on_microstep(mount_.axis[k], setpoint_->deg[k]);
  }
  s.place = place;
  clear_marks();
  sightings_.push_back(s);
  save();
  refit();
  return sightings_.back();
}

const SessionSighting& AlignSession::record() {
  check_at_setpoint("record");
  const Instant t = clock_();
  return record_at(t, place_at(t));
}

const SessionSighting* AlignSession::mark(int axis) {
  check_at_setpoint("mark");
  const int k = axis == 0 ? 0 : 1;
  const Instant t = clock_();
  const SkyPlace place = place_at(t);
  crossing_[k] = WireCrossing{t, on_microstep(mount_.axis[k], setpoint_->deg[k]), place};
  if (!crossing_[1 - k]) return nullptr;
  // Both crossed: the sighting at the later crossing (this one), the other axis carried to it.
  return &record_at(t, place);
}

bool AlignSession::undo() {
  clear_marks();
  if (sightings_.empty()) return false;
  sightings_.pop_back();
  save();
  refit();
  return true;
}

void AlignSession::save() const {
  if (settings_.save_path.empty()) return;
  std::vector<host::Sighting> rows;
  rows.reserve(sightings_.size());
  for (const SessionSighting& s : sightings_) rows.push_back(s.sighting);
  host::write_sightings(settings_.save_path, rows);
}

AlignFit AlignSession::fit() {
  std::vector<FitSighting> in;
  in.reserve(sightings_.size());
  for (const SessionSighting& s : sightings_)
    in.push_back(fit_sighting(s.place, s.sighting.axis0_deg, s.sighting.axis1_deg));
  AlignFit f = fitter_(mount_, lat_deg_, in, settings_.sync);
  fit_ = f;
  if (sightings_.size() >= settings_.model_after) model_ = f.model;
  return f;
}

// After a change: the fitted model drives the slews once there are model_after sightings (a
// fit that fails keeps the model of the last one that did); before, the mount's own.
void AlignSession::refit() {
  if (sightings_.size() < settings_.model_after) {
    model_ = mount_.model;
    fit_.reset();
    return;
  }
  try {
    (void)fit();
  } catch (const host::InputError&) {
    fit_.reset();
  }
}

}  // namespace lazo::app
