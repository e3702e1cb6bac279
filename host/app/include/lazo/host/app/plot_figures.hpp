// The figures of `lazo plan --plot` and `lazo budget --plot`, built on lazo/host/plot/plot.hpp
// (docs/cli-plan.md shows how to render each one).
//
//  * pass_figure: a sky plot of the pass (polar az/el: the target track, the replayed beam,
//    emission segments highlighted, start/culmination/end, the Sun and its exclusion cone when
//    it is above the horizon, the horizon mask) beside the axis angles and axis rates of the
//    stored plan against time, each against its limits (soft limits, max rate), with the direct
//    track dashed and the emission windows shaded.
//  * budget_figure: the error budget in the style of the reference design's figure 2.6: error
//    against elevation, the azimuth part on a log axis (the reference formula diverges at the
//    zenith), the elevation part linear; the reference formula, lazo's projected terms, the
//    RSS total and theta_mec.
//  * simulate_figure: `lazo simulate --plot`: the measured pointing error against time -- the
//    total separation with the beam half-angle and one microstep, and the signed along-track /
//    cross-track parts -- with the plan's keyhole intervals shaded.
//  * tle_age_figure: `lazo tle-age --plot`: the position difference against element age, log-log
//    over |age| (forward and backward propagation told apart by colour), in four panels (total,
//    |along|, |radial|, |cross|): a dot per pair, the per-bin median and 90 % curves, and on the
//    total the fitted dP(age) model (the form data/dp-age.csv ships and lazo budget uses).
//  * residual_figure: `lazo align --plot`: the pointing model's residual per sighting -- a sky
//    plot with each sighting's place and its residual (target minus model) as an arrow, the
//    offsets from the mount before the fit as fainter arrows at their own scale, each scale
//    stated in the legend -- beside the residual's two components (along the azimuth times
//    cos el, and in elevation, arcsec) against azimuth and against elevation.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "lazo/executor/budget.hpp"
#include "lazo/host/app/simulate.hpp"
#include "lazo/host/app/tle_age.hpp"
#include "lazo/host/plot/plot.hpp"
#include "lazo/plan/planner.hpp"

namespace lazo::host {

// Everything the pass figure shows, sampled (seconds are plan time, i.e. after PlanResult::start).
struct PassPlotData {
  std::string title;
  std::string axis_name[2] = {"axis 0", "axis 1"};
  // The target track and the replayed beam, on the track span.
  std::vector<double> t_s, az_deg, el_deg, beam_az_deg, beam_el_deg;
  std::vector<bool> emitting;
  // Axis angles and rates of the stored plan over the whole plan, and of the direct track.
  std::vector<double> plan_t_s;
  std::vector<double> axis_deg[2], rate_deg_s[2];
  std::vector<double> direct_deg[2], direct_rate_deg_s[2];  // NaN outside the track span
  double min_deg[2] = {0, 0}, max_deg[2] = {0, 0}, rate_limit_deg_s[2] = {0, 0};
  std::vector<std::pair<double, double>> emission_s;
  bool sun_up = false;
  double sun_az_deg = 0, sun_el_deg = 0, sun_cone_deg = 0;
  std::vector<double> mask_az_deg, mask_el_deg;
  plot::TimeAxis time;  // the time axes: epoch = the plan's start (pass_plot_data), zone UTC
};

// Samples a plan: the track (every step_us; the target from `track`, the beam from the stored
// keyframes through the backlash model, i.e. where the load points), the axes (the stored motor
// positions) over the whole plan, the Sun at culmination (when station != nullptr
// and the cone is > 0). Angles of axis 0 are shown as planned (unwrapped, k*360 included).
PassPlotData pass_plot_data(const PlanResult& r, const Keyframe* keyframes,
                            const EmissionWindow* windows, const MountModel& mount,
                            const TrackFunction& track, const SafetySettings& safety,
                            std::int64_t step_us = 100'000);

plot::Figure pass_figure(const PassPlotData& d);

// dp_km > 0 (an isotropic dP): also the model curves over every elevation 0..90 for a
// satellite at the pass's mean height (what the reference's figure shows): the reference
// formula and the projection, thin, so the azimuth divergence at the zenith is visible.
plot::Figure budget_figure(const budget::Sample* samples, std::size_t count, double theta_mec_deg,
                           const std::string& title, double dp_km = 0.0);

// From the report's samples (simulate_plan with keep_samples); at most ~max_points per series
// (the min and max of each run of samples, the worst sample always included), drawn as min..max
// envelopes. microstep_deg: the step line (0: none). The time axis is in
// `zone` (UTC by default).
plot::Figure simulate_figure(const SimulationReport& rep, double microstep_deg,
                             const std::string& title, std::size_t max_points = 6000,
                             const plot::TimeZone& zone = {});

// x = |age_h| (log), y = km (log); dots: at most ~max_points per panel (every k-th pair, in
// the pairs' order). The bins' curves are drawn at each bin's median |age|; bins with fewer than
// min_count pairs are left out of the curves. The model is drawn only when it was fitted
// (model.bins >= 2).
plot::Figure tle_age_figure(const std::vector<AgePair>& pairs, const std::vector<AgeBin>& bins,
                            const DpAgeModel& model, const std::string& title,
                            std::size_t max_points = 5000, std::size_t min_count = 5);

// One sighting of the residual figure: the target's observed place, its residual after the fit
// and its offset from the mount before the fit (NaN: not shown), both target minus model on the
// sky (deg): along increasing azimuth times cos el, and in elevation.
struct ResidualPoint {
  double az_deg = 0, el_deg = 0;
  double across_deg = 0, el_residual_deg = 0;
  double before_across_deg = std::numeric_limits<double>::quiet_NaN();
  double before_el_deg = std::numeric_limits<double>::quiet_NaN();
};

// The arrow scale of a set of displacements: the round value (1, 2 or 5 x 10^k deg) that the
// legend's arrow sample (plot::kLegendArrowLength) stands for, chosen so the largest arrow is at
// most max_arrow page units long (largest_deg <= 0: 1 arcsec).
double residual_arrow_sample_deg(double largest_deg, double max_arrow = 70.0);

// The sky plot (sightings numbered 1.. in the given order, as `lazo align` lists them) and the
// two residual panels; title above.
plot::Figure residual_figure(const std::vector<ResidualPoint>& points, const std::string& title);

}  // namespace lazo::host
