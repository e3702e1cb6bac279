// The fit of lazo align over core calib (lazo/calib/fit.hpp): the AlignFitter of the session
// and of `lazo align --sightings`, and the sightings of a CSV file made into fit input.
#pragma once

#include <string>
#include <vector>

#include "lazo/host/app/align.hpp"
#include "lazo/host/io/sightings.hpp"
#include "lazo/host/plot/plot.hpp"

namespace lazo::app {

// calib's term selection (FitMode::kSelect) from an empty model with the mount's alignment, or
// with sync its index terms only, every other term of mount.model held (FitMode::kSync).
// InputError naming why the sightings cannot determine a model.
AlignFit fit_pointing(const MountConfig& mount, double station_lat_deg,
                      const std::vector<FitSighting>& sightings, bool sync);

// Each row of a sightings file with where its target was observed at its instant: a target the
// sky does not know, or one below the horizon then (a wrong time, station or name), is an
// InputError "FILE:LINE: ...".
std::vector<SessionSighting> observe_sightings(const AlignSky& sky,
                                               const std::vector<host::Sighting>& rows,
                                               const std::string& file);

// Each sighting's offset from a mount, target minus where its readings point, on the sky (deg):
// along increasing azimuth (dA cos E) and in elevation, as calib states its residuals. With the
// mount the fit starts from (its alignment and no model; with sync its own model) these are the
// errors the fit removes.
std::vector<FitResidual> sighting_offsets(const MountConfig& mount, double station_lat_deg,
                                          const std::vector<FitSighting>& sightings);

// The residual figure of a fit (host::residual_figure): every sighting's place and residual, and
// its offset from the mount the fit started from (`mount` as fit_pointing got it, with sync).
host::plot::Figure fit_residual_figure(const AlignFit& fit, const MountConfig& mount,
                                       double station_lat_deg,
                                       const std::vector<SessionSighting>& sightings, bool sync,
                                       const std::string& title);

}  // namespace lazo::app
