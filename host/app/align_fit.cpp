#include "lazo/host/app/align_fit.hpp"

#include <fmt/format.h>

#include <cmath>

#include "lazo/calib/fit.hpp"
#include "lazo/host/app/align_sky.hpp"
#include "lazo/host/app/plot_figures.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::app {
namespace {

// A target this far below the horizon at its instant means a wrong time, station or name.
constexpr double kBelowHorizonDeg = -1.0;

std::string fit_problem(const FitError& e) {
  switch (e.code) {
    case FitErrorCode::kTooFewSightings:
      return fmt::format("too few sightings for a model ({} needed)", e.value);
    case FitErrorCode::kBadSighting: return fmt::format("sighting {} is not usable", e.index + 1);
    case FitErrorCode::kDegenerate:
      return fmt::format(
          "the sightings cannot tell the terms apart (correlation {:.4f}): spread them over the "
          "sky",
          e.value);
    default: return to_string(e.code);
  }
}

}  // namespace

AlignFit fit_pointing(const MountConfig& mount, double station_lat_deg,
                      const std::vector<FitSighting>& sightings, bool sync) {
  FitRequest rq;
  rq.mount = mount;
  rq.station_lat_deg = station_lat_deg;
  if (sync) {
    rq.mode = FitMode::kSync;
    rq.held = static_cast<std::uint16_t>(mount.model.present & ~kIndexTerms);
  } else {
    rq.mount.model = PointingModel{};
    rq.mode = FitMode::kSelect;
  }
  std::vector<Sighting> in;
  in.reserve(sightings.size());
  for (const FitSighting& s : sightings)
    in.push_back(Sighting{s.enu, {s.axis0_deg, s.axis1_deg}, 0});
  std::vector<SightingResidual> res(sightings.size());
  const auto r = fit_pointing_model(rq, in.data(), in.size(), res.data());
  if (!r) throw host::InputError(fmt::format("fit: {}", fit_problem(r.error())));
  AlignFit out;
  out.model = r->model;
  std::vector<int> index;
  for (int i = 0; i < kPointingTermCount; ++i) {
    if ((r->fitted >> i & 1U) == 0) continue;
    out.terms.push_back(FitTerm{static_cast<PointingTerm>(i), r->value[i], r->std_error[i]});
    index.push_back(i);
  }
  for (const int i : index) {
    std::vector<double> row;
    for (const int j : index) row.push_back(r->correlation[i][j]);
    out.correlation.push_back(row);
  }
  double sum = 0;
  for (const SightingResidual& s : res) {
    const double sky = std::hypot(s.across_arcsec, s.el_arcsec) / 3600.0;
    out.residuals.push_back(FitResidual{s.across_arcsec / 3600.0, s.el_arcsec / 3600.0, sky});
    sum += sky * sky;
  }
  out.rms_deg = res.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(res.size()));
  out.criterion =
      sync ? std::string("sync: the index terms refitted, every other term held")
           : fmt::format(
                 "basic terms while at least 1.5 sightings per term and |correlation| < "
                 "{}; scale/harmonic terms only when the F-test gives p < {:g} / candidates",
                 kMaxCorrelation, rq.alpha);
  return out;
}

std::vector<SessionSighting> observe_sightings(const AlignSky& sky,
                                               const std::vector<host::Sighting>& rows,
                                               const std::string& file) {
  std::vector<SessionSighting> out;
  for (const host::Sighting& s : rows) {
    const SkyTarget t = sighting_target(sky, s, file);
    const std::optional<SkyPlace> p = sky.observe(t, s.utc);
    char when[kIsoBufferSize];
    format_iso8601(s.utc, 0, when, sizeof when);
    const std::string what = t.name.empty() ? fmt::format("ra {:.4f} dec {:.4f}", t.ra_j2000_deg,
                                                          t.dec_j2000_deg)
                                            : t.name;
    if (!p)
      throw host::InputError(fmt::format("{}:{}: no place for {} at {}", file, s.line, what, when));
    if (p->el_deg < kBelowHorizonDeg)
      throw host::InputError(fmt::format(
          "{}:{}: {} is below the horizon at {} (el {:.2f} deg): check the time, the station and "
          "the target",
          file, s.line, what, when, p->el_deg));
    out.push_back(SessionSighting{s, *p});
  }
  return out;
}

std::vector<FitResidual> sighting_offsets(const MountConfig& mount, double station_lat_deg,
                                          const std::vector<FitSighting>& sightings) {
  const auto m = MountModel::create(mount, station_lat_deg);
  if (!m) throw host::InputError("fit: the mount's configuration is not usable");
  std::vector<FitResidual> out;
  for (const FitSighting& s : sightings) {
    const Vec3 t = (1.0 / norm(s.enu)) * s.enu;
    const Vec3 pointed = m->forward(s.axis0_deg, s.axis1_deg);
    const Vec3 d = t - pointed;
    // The tangent plane at the target: increasing azimuth (any horizontal at the zenith), and
    // elevation.
    Vec3 az{t.y, -t.x, 0.0};
    const double h = norm(az);
    az = h > 1e-12 ? (1.0 / h) * az : Vec3{1.0, 0.0, 0.0};
    const double d0 = dot(d, az) * kRadToDeg, d1 = dot(d, cross(az, t)) * kRadToDeg;
    out.push_back(FitResidual{d0, d1, angle_between_rad(t, pointed) * kRadToDeg});
  }
  return out;
}

host::plot::Figure fit_residual_figure(const AlignFit& fit, const MountConfig& mount,
                                       double station_lat_deg,
                                       const std::vector<SessionSighting>& sightings, bool sync,
                                       const std::string& title) {
  MountConfig start = mount;
  if (!sync) start.model = PointingModel{};
  std::vector<FitSighting> in;
  for (const SessionSighting& s : sightings)
    in.push_back(fit_sighting(s.place, s.sighting.axis0_deg, s.sighting.axis1_deg));
  const std::vector<FitResidual> before = sighting_offsets(start, station_lat_deg, in);
  std::vector<host::ResidualPoint> points;
  for (std::size_t i = 0; i < sightings.size() && i < fit.residuals.size(); ++i) {
    host::ResidualPoint p;
    p.az_deg = sightings[i].place.az_deg;
    p.el_deg = sightings[i].place.el_deg;
    p.across_deg = fit.residuals[i].d0_deg;
    p.el_residual_deg = fit.residuals[i].d1_deg;
    p.before_across_deg = before[i].d0_deg;
    p.before_el_deg = before[i].d1_deg;
    points.push_back(p);
  }
  return host::residual_figure(points, title);
}

}  // namespace lazo::app
