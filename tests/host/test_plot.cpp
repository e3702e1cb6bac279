// Plots: the general module (format by extension, ticks, labels) and the figures (sky plot,
// axes vs limits, error budget from a real ISS pass; simulated error and element-set age from
// synthetic data) rendered to PNG and SVG: valid files, the expected size, and non-trivial
// content (pixels of the track, emission, reference and data colours read back with cairo). The
// PNGs are also left in the build tree (build/.../plots/) to be looked at. PlotLayout.*: every
// figure, with the long titles the commands write, passes test::expect_readable (titles fit, no
// legend over data or text, labels apart); the plan's rates are scaled to the data, the simulate
// envelopes are no wall, time axes are clock times in UTC or a given zone.
#include <cairo.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "core/reference_iss.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/budget.hpp"
#include "lazo/host/app/plot_figures.hpp"
#include "lazo/host/app/tle_age.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/plot/plot.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "tools/png_check.hpp"

namespace lazo::host {
namespace {

using test::iso;
using test::iss_track;
using test::IssTrack;

std::string out_dir() {
  const std::string d = std::string(LAZO_BINARY_DIR) + "/plots";
  std::filesystem::create_directories(d);
  return d;
}

using test::count_colour;
using test::expect_png;
using test::expect_readable;

std::size_t count_of(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

void save(const std::string& name, const std::vector<std::uint8_t>& d) {
  std::ofstream(out_dir() + "/" + name, std::ios::binary)
      .write(reinterpret_cast<const char*>(d.data()), static_cast<std::streamsize>(d.size()));
}

TEST(Plot, FormatByExtension) {
  EXPECT_EQ(plot::format_for_path("a.png"), plot::Format::kPng);
  EXPECT_EQ(plot::format_for_path("dir.x/a.SVG"), plot::Format::kSvg);
  EXPECT_EQ(plot::format_for_path("a.Pdf"), plot::Format::kPdf);
  EXPECT_THROW(plot::format_for_path("a.gif"), InputError);
  EXPECT_THROW(plot::format_for_path("png"), InputError);
}

TEST(Plot, TicksAndLabels) {
  EXPECT_EQ(plot::linear_ticks(0, 10), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(plot::linear_ticks(-31.5, 31.5), (std::vector<double>{-30, -20, -10, 0, 10, 20, 30}));
  const auto lt = plot::log_ticks(1e-3, 10);
  ASSERT_EQ(lt.size(), 5u);
  EXPECT_NEAR(lt[0], 1e-3, 1e-15);
  EXPECT_NEAR(lt[4], 10, 1e-12);
  EXPECT_EQ(plot::log_ticks(0.01, 1).size(), 7u);  // 0.01 0.02 0.05 0.1 0.2 0.5 1
  EXPECT_EQ(plot::tick_label(0.25, 0.25), "0.25");
  EXPECT_EQ(plot::tick_label(30, 10), "30");
  EXPECT_EQ(plot::tick_label(0.001, 0.001), "0.001");
  EXPECT_EQ(plot::tick_label(-0.5, 0.5), "-0.5");
}

TEST(Plot, EmptyAndDegenerateDataStillRender) {
  plot::Figure f;
  f.width = 300;
  f.height = 200;
  plot::XyPanel p;
  p.y.scale = plot::Scale::kLog;
  p.series.push_back({"nothing positive", {0, 1, 2}, {0, -1, std::nan("")}, plot::palette(0)});
  f.add_cell(p, 1, 2, 0, 0);
  f.add_cell(plot::SkyPanel{}, 1, 2, 0, 1);
  const auto png = plot::render_bytes(f, plot::Format::kPng);
  expect_png(png, 300, 200);
  EXPECT_EQ(count_colour(png, plot::palette(0), 4), 0u);
  EXPECT_THROW(plot::render_bytes(plot::Figure{50, 50, "", {}}, plot::Format::kPng), InputError);
}

// The ISS reference pass planned for the reference mount, with a horizon mask.
struct PlannedPass {
  IssTrack track = iss_track();
  std::vector<Keyframe> kf = std::vector<Keyframe>(4000);
  std::vector<EmissionWindow> win = std::vector<EmissionWindow>(64);
  std::vector<PlanScratch> scratch = std::vector<PlanScratch>(200000);
  double mask_az[4] = {0, 90, 180, 270};
  double mask_el[4] = {2, 8, 4, 12};
  PlanRequest rq{};
  PlanResult r{};
  PlannedPass() {
    rq.mount = reference_mount_config();
    rq.mount.axis[1].min_deg = -5;
    rq.track = track_function(track);
    rq.track_start = iso("2022-08-22T19:39:58Z");
    rq.track_end = iso("2022-08-22T19:50:23Z");
    rq.safety.station = &track.station;
    rq.safety.horizon = HorizonMask{mask_az, mask_el, 4};
    const auto res = plan_pass(rq, PlanBuffers{kf.data(), kf.size(), win.data(), win.size(),
                                               scratch.data(), scratch.size()});
    EXPECT_TRUE(res.has_value());
    if (res) r = *res;
  }
};

TEST(Plot, PassFigureSkyAndAxesPngSvg) {
  PlannedPass pp;
  ASSERT_GT(pp.r.keyframe_count, 2u);
  const MountModel mm = *MountModel::create(pp.rq.mount);
  PassPlotData d = pass_plot_data(pp.r, pp.kf.data(), pp.win.data(), mm, pp.rq.track, pp.rq.safety);
  d.title = "ISS (25544) over San Martin, 2022-08-22 19:40 UTC, reference mount";
  d.axis_name[0] = "axis 0 (az)";
  d.axis_name[1] = "axis 1 (el)";
  ASSERT_GT(d.t_s.size(), 6000u);  // 625 s at 0.1 s
  ASSERT_EQ(d.mask_az_deg.size(), 361u);
  EXPECT_DOUBLE_EQ(d.mask_el_deg[0], 2.0);
  EXPECT_DOUBLE_EQ(d.mask_el_deg[45], 5.0);
  EXPECT_DOUBLE_EQ(d.mask_el_deg[270], 12.0);
  std::size_t on = 0;
  for (bool b : d.emitting) on += b;
  EXPECT_GT(on, 1000u);
  EXPECT_LT(on, d.emitting.size());  // the mask blocks the low ends
  const plot::Figure fig = pass_figure(d);
  const auto png = plot::render_bytes(fig, plot::Format::kPng);
  expect_png(png, 1500, 860);
  save("pass.png", png);
  // Track colour (palette 0) on the sky and in the four axis panels; emission (palette 1).
  const std::size_t track_px = count_colour(png, plot::palette(0));
  const std::size_t emit_px = count_colour(png, plot::palette(1));
  const std::size_t limit_px = count_colour(png, plot::kLimit, 30);
  std::printf("pass figure: %zu bytes PNG, track %zu px, emission %zu px, limit lines %zu px\n",
              png.size(), track_px, emit_px, limit_px);
  // (the thick emission line covers the track on the sky; the track colour is the plan's
  // line in the four axis panels)
  EXPECT_GT(track_px, 300u);
  EXPECT_GT(emit_px, 1000u);
  EXPECT_GT(limit_px, 500u);
  const auto svg = plot::render_bytes(fig, plot::Format::kSvg);
  const std::string s(svg.begin(), svg.end());
  EXPECT_EQ(s.rfind("<?xml", 0), 0u);
  EXPECT_NE(s.find("<svg"), std::string::npos);
  EXPECT_NE(s.find("width=\"1500"), std::string::npos);
  EXPECT_NE(s.find("</svg>"), std::string::npos);
  EXPECT_GT(count_of(s, "<path"), 40u);
  save("pass.svg", svg);
  const auto pdf = plot::render_bytes(fig, plot::Format::kPdf);
  EXPECT_EQ(std::memcmp(pdf.data(), "%PDF-", 5), 0);
}

TEST(Plot, SunConeShownWhenTheSunIsUp) {
  // The same plot data with the Sun placed on the sky: the cone's colour appears.
  PassPlotData d;
  d.t_s = {0, 1, 2};
  d.az_deg = {10, 40, 80};
  d.el_deg = {5, 40, 10};
  d.beam_az_deg = d.az_deg;
  d.beam_el_deg = d.el_deg;
  d.emitting = {true, true, false};
  d.plan_t_s = {0, 1, 2};
  for (int ax = 0; ax < 2; ++ax) {
    d.axis_deg[ax] = d.rate_deg_s[ax] = d.direct_deg[ax] = d.direct_rate_deg_s[ax] = {0, 1, 2};
    d.max_deg[ax] = 90;
    d.rate_limit_deg_s[ax] = 30;
  }
  const auto without = plot::render_bytes(pass_figure(d), plot::Format::kPng);
  d.sun_up = true;
  d.sun_az_deg = 200;
  d.sun_el_deg = 45;
  d.sun_cone_deg = 30;
  const auto with = expect_readable(pass_figure(d), "pass with the Sun");
  const plot::Color sun_marker{0.85, 0.55, 0.0, 1};
  EXPECT_EQ(count_colour(without, sun_marker, 6), 0u);
  EXPECT_GT(count_colour(with, sun_marker, 6), 40u);
  // The cone fill (alpha over white) covers a large area.
  const plot::Color cone_on_white{1 - 0.3 * (1 - 0.95), 1 - 0.3 * (1 - 0.75), 1 - 0.3 * (1 - 0.10),
                                  1};
  EXPECT_GT(count_colour(with, cone_on_white, 6), 10000u);
  save("pass_sun.png", with);
}

TEST(Plot, BudgetFigureLogAzimuthPngSvg) {
  IssTrack t = iss_track();
  budget::BudgetSettings s;
  s.position.dp_km = 2.34;
  s.step_az_deg = s.step_el_deg = 0.05625;
  const Instant a = iso("2022-08-22T19:39:58Z"), b = iso("2022-08-22T19:50:23Z");
  std::vector<budget::Sample> samples(budget::sample_count(a, b, 1'000'000));
  const auto r = budget::evaluate_pass(t.prop, t.station, 0.0, a, b, 1'000'000,
                                       iso("2022-08-22T19:45:07Z"), s, samples.data(),
                                       samples.size());
  ASSERT_TRUE(r.has_value());
  const plot::Figure fig = budget_figure(samples.data(), r->count, r->theta_mec_deg,
                                         "ISS reference pass, dP 2.34 km", 2.34);
  ASSERT_EQ(fig.panels.size(), 2u);
  const auto& az = std::get<plot::XyPanel>(fig.panels[0].panel);
  EXPECT_EQ(az.y.scale, plot::Scale::kLog);
  EXPECT_EQ(std::get<plot::XyPanel>(fig.panels[1].panel).y.scale, plot::Scale::kLinear);
  const auto png = plot::render_bytes(fig, plot::Format::kPng);
  expect_png(png, 1300, 560);
  save("budget.png", png);
  const std::size_t ref_px = count_colour(png, plot::palette(5));
  const std::size_t proj_px = count_colour(png, plot::palette(0));
  std::printf("budget figure: reference %zu px, projected %zu px\n", ref_px, proj_px);
  EXPECT_GT(ref_px, 500u);
  EXPECT_GT(proj_px, 500u);
  const auto svg = plot::render_bytes(fig, plot::Format::kSvg);
  const std::string x(svg.begin(), svg.end());
  EXPECT_NE(x.find("<svg"), std::string::npos);
  EXPECT_NE(x.find("</svg>"), std::string::npos);
  EXPECT_GT(count_of(x, "<path"), 20u);
}

TEST(Plot, SimulateFigureErrorVsTimeWithKeyholes) {
  // A synthetic report: 60 s of 1 ms samples, a quantisation-like error, one keyhole interval.
  SimulationReport rep;
  rep.eval_start = iso("2022-08-22T19:40:00Z");
  rep.eval_end = rep.eval_start + 60'000'000;
  rep.beam_half_angle_deg = 0.1;
  for (std::int64_t i = 0; i <= 60'000; ++i) {
    SimulationSample x{};
    x.t = rep.eval_start + i * 1000;
    const double s = static_cast<double>(i) * 1e-3;
    x.along_deg = 0.03 * std::sin(2.0 * s);
    x.cross_deg = 0.02 * std::cos(0.7 * s);
    x.sep_deg = std::hypot(x.along_deg, x.cross_deg);
    rep.samples.push_back(x);
  }
  rep.worst = rep.samples[12'345];
  rep.total.max_deg = 0.036;
  rep.total.rms_deg = 0.025;
  rep.outside_keyhole = rep.total;
  const plot::Color band_on_white{1 - 0.25 * (1 - 0.95), 1 - 0.25 * (1 - 0.60),
                                  1 - 0.25 * (1 - 0.10), 1};
  const auto without = plot::render_bytes(simulate_figure(rep, 0.05625, "synthetic"),
                                          plot::Format::kPng);
  expect_png(without, 1200, 760);
  rep.keyholes.push_back(
      KeyholeInterval{rep.eval_start + 20'000'000, rep.eval_start + 30'000'000, 12.0, 3.0});
  const plot::Figure fig = simulate_figure(rep, 0.05625, "synthetic");
  // Decimated to at most ~6000 points per series, the worst sample kept.
  const auto& tot = std::get<plot::XyPanel>(fig.panels[0].panel);
  ASSERT_EQ(tot.series.size(), 1u);
  EXPECT_LE(tot.series[0].x.size(), 6002u);
  EXPECT_TRUE(std::any_of(tot.series[0].x.begin(), tot.series[0].x.end(),
                          [](double x) { return std::fabs(x - 12.345) < 1e-9; }));
  ASSERT_EQ(tot.hlines.size(), 2u);  // the beam half-angle and one microstep
  EXPECT_DOUBLE_EQ(tot.hlines[0].y, 0.1);
  EXPECT_DOUBLE_EQ(tot.hlines[1].y, 0.05625);
  ASSERT_EQ(tot.xbands.size(), 1u);
  EXPECT_DOUBLE_EQ(tot.xbands[0].x0, 20.0);
  EXPECT_DOUBLE_EQ(tot.xbands[0].x1, 30.0);
  const auto with = plot::render_bytes(fig, plot::Format::kPng);
  save("simulate.png", with);
  const std::size_t band_px = count_colour(with, band_on_white, 6),
                    band_px0 = count_colour(without, band_on_white, 6);
  const std::size_t tot_px = count_colour(with, plot::palette(0), 40),
                    along_px = count_colour(with, plot::palette(1), 40),
                    cross_px = count_colour(with, plot::palette(2), 40);
  std::printf(
      "simulate figure: %zu bytes PNG, keyhole band %zu px (%zu without), total %zu px, along %zu "
      "px, cross %zu px\n",
      with.size(), band_px, band_px0, tot_px, along_px, cross_px);
  EXPECT_GT(band_px, band_px0 + 10000u);  // a sixth of both panels' width
  EXPECT_GT(tot_px, 500u);
  EXPECT_GT(along_px, 500u);
  EXPECT_GT(cross_px, 500u);
  EXPECT_GT(count_colour(with, plot::kLimit, 30), 60u);  // the dashed half-angle line and its label
}

TEST(Plot, TleAgeFigureDotsBinCurvesAndFit) {
  // 3000 synthetic pairs, ages -150 .. 600 h, dP = 0.05 + 1e-3 |age|^2 km times a spread factor
  // 0.5 .. 2, split 0.9 / 0.3 / 0.1 along / radial / cross (signed: every other pair negative).
  std::vector<AgePair> pairs;
  std::uint32_t x = 7;
  for (int i = 0; i < 3000; ++i) {
    x = x * 1103515245u + 12345u;
    const double spread = 0.5 + 1.5 * static_cast<double>(x >> 8) / 16777216.0;
    const double age = -150.0 + 750.0 * (i + 0.5) / 3000.0;
    const double tot = (0.05 + 1e-3 * age * age) * spread;
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    pairs.push_back(AgePair{Instant{}, Instant{}, age, sign * 0.3 * tot, sign * 0.9 * tot,
                            -sign * 0.1 * tot, tot});
  }
  const std::vector<AgeBin> bins = age_bins(pairs, default_age_edges_h());
  for (const AgeBin& b : bins) {
    if (b.count < 5) continue;
    EXPECT_LE(b.p68_km, b.p90_km);
    EXPECT_LE(b.p90_km, b.p95_km);
    EXPECT_LE(b.median_along_km, b.p90_along_km);
    EXPECT_NEAR(b.p90_along_km, 0.9 * b.p90_km, 1e-9 * b.p90_km);  // the parts scale with the total
  }
  const DpAgeModel model = fit_dp_age(bins);
  ASSERT_GE(model.bins, 2u);
  const plot::Figure fig = tle_age_figure(pairs, bins, model, "synthetic", 500);
  ASSERT_EQ(fig.panels.size(), 4u);
  const double AgeBin::*medians[4] = {&AgeBin::median_km, &AgeBin::median_along_km,
                                      &AgeBin::median_radial_km, &AgeBin::median_cross_km};
  const double AgeBin::*p90s[4] = {&AgeBin::p90_km, &AgeBin::p90_along_km, &AgeBin::p90_radial_km,
                                   &AgeBin::p90_cross_km};
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& p = std::get<plot::XyPanel>(fig.panels[k].panel);
    EXPECT_EQ(p.x.scale, plot::Scale::kLog);
    EXPECT_EQ(p.y.scale, plot::Scale::kLog);
    EXPECT_EQ(p.legend, k == 0 ? plot::Legend::kFigure : plot::Legend::kNone);
    ASSERT_EQ(p.series.size(), k == 0 ? 7u : 6u);
    // Dots: every 6th pair (3000 / 500), forward and backward apart, |values|.
    const auto& fwd = p.series[0];
    const auto& back = p.series[1];
    EXPECT_GT(fwd.marker_radius, 0.0);
    EXPECT_GT(back.marker_radius, 0.0);
    EXPECT_EQ(fwd.x.size() + back.x.size(), 500u);
    EXPECT_EQ(back.x.size(), 100u);  // ages below 0: the first 600 pairs
    for (std::size_t i = 0; i < fwd.y.size(); ++i) EXPECT_GT(fwd.y[i], 0.0);
    // The bin curves: at each bin's |median age|, its median and 90 %, forward and backward.
    std::vector<double> fm, f90, bm, b90;
    for (const AgeBin& b : bins) {
      if (b.count < 5) continue;
      (b.median_age_h >= 0 ? fm : bm).push_back(b.*medians[k]);
      (b.median_age_h >= 0 ? f90 : b90).push_back(b.*p90s[k]);
    }
    std::reverse(bm.begin(), bm.end());  // drawn by increasing |age|
    std::reverse(b90.begin(), b90.end());
    EXPECT_EQ(p.series[2].y, fm);
    EXPECT_EQ(p.series[3].y, f90);
    EXPECT_EQ(p.series[4].y, bm);
    EXPECT_EQ(p.series[5].y, b90);
    EXPECT_TRUE(std::is_sorted(p.series[4].x.begin(), p.series[4].x.end()));
    EXPECT_GE(fm.size(), 10u);
    EXPECT_GE(bm.size(), 5u);
    // One range for the four panels, holding the data.
    const auto& p0 = std::get<plot::XyPanel>(fig.panels[0].panel);
    EXPECT_EQ(p.x.min, p0.x.min);
    EXPECT_EQ(p.y.max, p0.y.max);
    EXPECT_LE(*p.x.max, 1000.0);
    EXPECT_GE(*p.x.max, 600.0);
  }
  // The fit on the total: dP(|age|) across the whole x range.
  const auto& fit = std::get<plot::XyPanel>(fig.panels[0].panel).series[6];
  ASSERT_GT(fit.x.size(), 10u);
  for (std::size_t i = 0; i < fit.x.size(); ++i) EXPECT_DOUBLE_EQ(fit.y[i], model.at(fit.x[i]));
  EXPECT_NE(fit.label.find(fmt::format("{:.2f}", model.p)), std::string::npos) << fit.label;
  // Rendered: the dots, the curves and the fit are on the page.
  const auto png = plot::render_bytes(fig, plot::Format::kPng);
  save("tle_age.png", png);
  expect_png(png, 1200, 760);
  DpAgeModel none = model;
  none.bins = 0;
  const auto without_fit = plot::render_bytes(tle_age_figure(pairs, bins, none, "synthetic", 500),
                                              plot::Format::kPng);
  const std::size_t dots = count_colour(png, test::on_white(plot::palette(4), 0.30), 6);
  const std::size_t back_dots = count_colour(png, test::on_white(plot::palette(1), 0.30), 6);
  const std::size_t fwd_line = count_colour(png, plot::palette(0), 30),
                    back_line = count_colour(png, plot::palette(5), 30);
  const std::size_t black = count_colour(png, plot::kBlack, 40),
                    black0 = count_colour(without_fit, plot::kBlack, 40);
  std::printf(
      "tle-age figure: %zu bytes PNG, dots %zu / %zu px, median lines %zu / %zu px, black %zu (%zu "
      "without the fit)\n",
      png.size(), dots, back_dots, fwd_line, back_line, black, black0);
  EXPECT_GT(dots, 2000u);
  EXPECT_GT(back_dots, 300u);
  EXPECT_GT(fwd_line, 1000u);
  EXPECT_GT(back_line, 500u);
  EXPECT_GT(black, black0 + 300u);
  // No pairs at all still renders a frame (an empty history is refused by the command before).
  EXPECT_NO_THROW(
      plot::render_bytes(tle_age_figure({}, {}, DpAgeModel{}, "empty"), plot::Format::kSvg));
}

// ---- every figure readable (titles fit, no legend over data, labels apart) -----

// The rows of the plot area of panel k where colour c is drawn: their extent as a fraction of the
// plot area's height (a flat line: ~0; a curve scaled to the data: most of it).
double vertical_extent(const std::vector<std::uint8_t>& png, const plot::RenderInfo& info,
                       std::size_t k, plot::Color c) {
  const test::Image img = test::decode_png(png);
  const plot::Rect r = info.panels.at(k).plot;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (int y = static_cast<int>(r.y) + 2; y < static_cast<int>(r.y + r.h) - 2; ++y)
    if (test::count_in(img, plot::Rect{r.x + 2, static_cast<double>(y), r.w - 4, 1}, &c, 20) > 0) {
      lo = std::min(lo, static_cast<double>(y));
      hi = std::max(hi, static_cast<double>(y));
    }
  return hi >= lo ? (hi - lo) / r.h : 0.0;
}

TEST(PlotLayout, TimeAxesInUtcOrAZone) {
  plot::TimeAxis t;
  t.epoch_unix_us = iso("2022-08-22T19:39:57.533Z").utc_us;
  EXPECT_EQ(plot::time_axis_label(t), "time (UTC, 2022-08-22)");
  const auto ticks = plot::time_ticks(t, 0, 625.7);
  ASSERT_GE(ticks.size(), 4u);
  EXPECT_NEAR(ticks[0], 2.467, 1e-9);  // 19:40:00
  EXPECT_EQ(plot::clock_label(t, ticks[0], ticks[1] - ticks[0]), "19:40");
  EXPECT_EQ(plot::clock_label(t, 12.467, 5), "19:40:10");
  // Another zone (what --tz supplies): local round times, the zone and offset in the label,
  // the local date (past midnight in Madrid).
  plot::TimeAxis m = t;
  m.epoch_unix_us = iso("2022-08-22T22:30:00Z").utc_us;
  m.zone = plot::TimeZone{"Europe/Madrid", 7200};
  EXPECT_EQ(plot::time_axis_label(m), "time (Europe/Madrid, UTC+02:00, 2022-08-23)");
  EXPECT_EQ(plot::clock_label(m, 0, 60), "00:30");
  plot::TimeAxis k = t;
  k.zone = plot::TimeZone{"Asia/Kolkata",
                          19800};  // a half-hour offset: ticks on local 10-minute marks
  const auto kt = plot::time_ticks(k, 0, 3600);
  ASSERT_FALSE(kt.empty());
  EXPECT_EQ(plot::clock_label(k, kt[0], kt[1] - kt[0]), "01:10");  // 19:40 UTC
  EXPECT_NEAR(kt[0], 2.467, 1e-9);
}

TEST(PlotLayout, PassFigureReadableRatesScaledToTheData) {
  PlannedPass pp;
  ASSERT_GT(pp.r.keyframe_count, 2u);
  const MountModel mm = *MountModel::create(pp.rq.mount);
  PassPlotData d = pass_plot_data(pp.r, pp.kf.data(), pp.win.data(), mm, pp.rq.track, pp.rq.safety);
  // the title `lazo plan --plot` writes
  d.title =
      "ISS (ZARYA) (25544) over unsam: pass 2022-08-22T19:39:57Z .. 2022-08-22T19:50:23Z, mount "
      "labosat (az-el), "
      "elements 2022-08-22T19:19:26Z";
  d.axis_name[0] = "axis 0 (az)";
  d.axis_name[1] = "axis 1 (el)";
  const plot::Figure fig = pass_figure(d);
  const auto png = expect_readable(fig, "pass");
  save("pass_layout.png", png);
  plot::RenderInfo info;
  (void)plot::render_bytes(fig, plot::Format::kPng, &info);
  ASSERT_EQ(info.panels.size(), 5u);
  // The rate panels (cells 2 and 4): the plan's rate spans most of the plot's height (scaled
  // to the data, not to the +-30 deg/s limit), the limit named as off scale.
  for (std::size_t k : {2u, 4u}) {
    const double ext = vertical_extent(png, info, k, plot::palette(0));
    std::printf("rate panel %zu: the plan's rate spans %.2f of the height\n", k, ext);
    EXPECT_GT(ext, 0.5) << k;
    const auto& p = std::get<plot::XyPanel>(fig.panels[k].panel);
    ASSERT_EQ(p.hlines.size(), 2u);
    EXPECT_FALSE(p.hlines[0].stretch);
    EXPECT_EQ(info.panels[k].labels.size(), 2u);  // "max rate +30°/s (off scale)" and -30
    EXPECT_TRUE(p.x.time.has_value());
  }
  // A limit near the data is drawn as a line: the same panel with a 0.7 deg/s limit.
  PassPlotData near = d;
  near.rate_limit_deg_s[0] = 0.7;
  plot::RenderInfo info2;
  const auto png2 = plot::render_bytes(pass_figure(near), plot::Format::kPng, &info2);
  const auto longest_limit_row = [](const std::vector<std::uint8_t>& im, const plot::Rect& r) {
    const test::Image img = test::decode_png(im);
    std::size_t best = 0;
    for (int y = static_cast<int>(r.y); y < static_cast<int>(r.y + r.h); ++y)
      best = std::max(best, test::count_in(img, plot::Rect{r.x, static_cast<double>(y), r.w, 1},
                                           &plot::kLimit, 30));
    return static_cast<double>(best) / r.w;
  };
  const double far_row = longest_limit_row(png, info.panels[2].plot),
               near_row = longest_limit_row(png2, info2.panels[2].plot);
  std::printf(
      "az rate panel: longest row of limit colour %.2f of the width (limit 30 deg/s), %.2f (limit "
      "0.7 deg/s)\n",
      far_row, near_row);
  EXPECT_LT(far_row, 0.2);
  EXPECT_GT(near_row, 0.3);
}

budget::Sample* reference_budget(std::vector<budget::Sample>* samples, budget::Summary* sum) {
  IssTrack t = iss_track();
  budget::BudgetSettings s;
  s.position.dp_km = 2.34;
  s.step_az_deg = s.step_el_deg = 0.05625;
  const Instant a = iso("2022-08-22T19:39:58Z"), b = iso("2022-08-22T19:50:23Z");
  samples->resize(budget::sample_count(a, b, 1'000'000));
  const auto r = budget::evaluate_pass(t.prop, t.station, 0.0, a, b, 1'000'000,
                                       iso("2022-08-22T19:45:07Z"), s, samples->data(),
                                       samples->size());
  EXPECT_TRUE(r.has_value());
  if (r) *sum = *r;
  return samples->data();
}

TEST(PlotLayout, BudgetFigureReadableWithTheCommandsTitle) {
  std::vector<budget::Sample> samples;
  budget::Summary sum{};
  reference_budget(&samples, &sum);
  // the title `lazo budget --plot` writes (1,300 px would cut it at both ends at 15 pt)
  const std::string title =
      "ISS (ZARYA) (25544) over unsam: pass 2022-08-22T19:39:57Z .. 2022-08-22T19:50:23Z, max el "
      "28.6 deg; "
      "dP 2.34 km (SGP4 at epoch, table for apogee 420 km), isotropic + 0.512 km for element age "
      "20 h (ISS band, "
      "data/dp-age.csv)";
  const plot::Figure fig = budget_figure(samples.data(), sum.count, sum.theta_mec_deg, title, 2.34);
  save("budget_layout.png", expect_readable(fig, "budget"));
}

TEST(PlotLayout, SimulateFigureReadableEnvelopeNotAWall) {
  // 1 ms samples of a 50 Hz quantisation-like sawtooth (20 samples a period: a solid wall when
  // drawn as a line), the beam half-angle next to the microstep line (their labels collide
  // when both sit at the right end).
  SimulationReport rep;
  rep.eval_start = iso("2022-08-22T19:40:00Z");
  rep.eval_end = rep.eval_start + 60'000'000;
  rep.beam_half_angle_deg = 0.06;
  for (std::int64_t i = 0; i <= 60'000; ++i) {
    SimulationSample x{};
    x.t = rep.eval_start + i * 1000;
    const double s = static_cast<double>(i) * 1e-3;
    x.along_deg = 0.02 * std::sin(2 * 3.14159265358979 * 50 * s) + 0.01 * std::sin(0.3 * s);
    x.cross_deg = 0.015 * std::cos(2 * 3.14159265358979 * 37 * s) - 0.01;
    x.sep_deg = std::hypot(x.along_deg, x.cross_deg);
    rep.samples.push_back(x);
  }
  rep.worst = rep.samples[30'000];
  const plot::Figure fig =
      simulate_figure(rep, 0.05625,
                      "ISS (ZARYA) (25544): pointing error, the plan's element set (epoch "
                      "2022-08-22T19:19:26.084Z): what the chain adds, over -34.5874, -58.5201");
  const auto png = expect_readable(fig, "simulate");
  save("simulate_layout.png", png);
  plot::RenderInfo info;
  (void)plot::render_bytes(fig, plot::Format::kPng, &info, {false});
  ASSERT_EQ(info.panels.size(), 2u);
  EXPECT_EQ(info.panels[0].labels.size(), 2u);
  // The along/cross panel: the opaque series colours (the mean lines) cover a small part of
  // the plot area, the translucent envelopes show both series.
  const test::Image img = test::decode_png(
      plot::render_bytes(fig, plot::Format::kPng, nullptr, {false}));
  const plot::Rect r = info.panels[1].plot;
  const plot::Color along = plot::palette(1), cross = plot::palette(2);
  const plot::Color along_env = test::on_white(along, 0.30);
  const double area = r.w * r.h;
  const double opaque = static_cast<double>(test::count_in(img, r, &along, 30) +
                                            test::count_in(img, r, &cross, 30)) /
                        area;
  const double env = static_cast<double>(test::count_in(img, r, &along_env, 8)) / area;
  std::printf(
      "simulate along/cross panel: opaque series colour %.3f of the plot area, along envelope "
      "%.3f\n",
      opaque, env);
  EXPECT_LT(opaque, 0.12);
  EXPECT_GT(env, 0.03);
  // The time axis: UTC clock times.
  EXPECT_TRUE(std::get<plot::XyPanel>(fig.panels[1].panel).x.time.has_value());
}

TEST(PlotLayout, TleAgeFigureReadableLegendOffTheDots) {
  std::vector<AgePair> pairs;
  std::uint32_t x = 11;
  for (int i = 0; i < 4000; ++i) {
    x = x * 1103515245u + 12345u;
    const double spread = 0.3 + 3.0 * static_cast<double>(x >> 8) / 16777216.0;
    const double age = (i % 2 == 0 ? 1.0 : -0.3) *
                       std::pow(10.0,
                                -1.0 + 3.8 * (i + 0.5) / 4000.0);  // 0.1 .. 630 h, log-uniform
    // every 10th pair an outlier (a manoeuvre, a bad fit: hundreds of km at any age): dots in the
    // top left, as in the ISS history's figure, where the old fixed legend covered them
    const double tot = i % 10 == 0 ? 300.0 * spread * spread
                                   : (0.5 + 1.2e-5 * std::pow(std::fabs(age), 3.0)) * spread;
    pairs.push_back(AgePair{Instant{}, Instant{}, age, 0.2 * tot, 0.95 * tot, 0.1 * tot, tot});
  }
  const std::vector<AgeBin> bins = age_bins(pairs, default_age_edges_h());
  const DpAgeModel model = fit_dp_age(bins);
  const plot::Figure fig =
      tle_age_figure(pairs, bins, model,
                     "Element-set age: ISS (ZARYA) (25544), 588 sets, 87075 pairs, SGP4 from each "
                     "set vs the others at their epochs");
  save("tle_age_layout.png", expect_readable(fig, "tle-age"));
}

// ---- the residual figure (lazo align --plot)
// -----------------------------------------------------

// Twelve sightings spread over the sky with residuals of different sizes and directions (one of
// them zero), and offsets before the fit of an azimuth index and an elevation index.
std::vector<ResidualPoint> residual_points() {
  std::vector<ResidualPoint> pts;
  for (int i = 0; i < 12; ++i) {
    ResidualPoint p;
    p.az_deg = 10.0 + 30.0 * i;
    p.el_deg = 20.0 + 5.0 * i;
    p.across_deg = i == 5 ? 0.0 : 0.004 * std::sin(1.7 * i + 0.3);
    p.el_residual_deg = i == 5 ? 0.0 : 0.003 * std::cos(2.3 * i);
    p.before_across_deg = 1.3 * std::cos(p.el_deg * kDegToRad);
    p.before_el_deg = -0.4;
    pts.push_back(p);
  }
  return pts;
}

TEST(Plot, ResidualArrowSampleIsARoundValueThatFits) {
  EXPECT_DOUBLE_EQ(residual_arrow_sample_deg(0.0123), 0.005);  // needs 0.00457
  EXPECT_DOUBLE_EQ(residual_arrow_sample_deg(1.3), 0.5);       // needs 0.483
  EXPECT_DOUBLE_EQ(residual_arrow_sample_deg(0.7), 0.5);       // needs 0.26
  EXPECT_DOUBLE_EQ(residual_arrow_sample_deg(0.2), 0.1);       // needs 0.0743
  EXPECT_DOUBLE_EQ(residual_arrow_sample_deg(0.0), 1.0 / 3600);
  for (double r : {1e-4, 3e-3, 0.051, 0.9, 4.0}) {
    const double v = residual_arrow_sample_deg(r);
    const double longest = r * plot::kLegendArrowLength / v;
    EXPECT_LE(longest, 70.0 + 1e-9) << r;
    EXPECT_GT(longest, 70.0 / 2.5 - 1e-9) << r;  // 1, 2, 5: never more than 2.5x too short
  }
}

TEST(Plot, ResidualFigureOneArrowPerSightingToScale) {
  const std::vector<ResidualPoint> pts = residual_points();
  const plot::Figure fig = residual_figure(pts, "Pointing-model residuals: mount test (az-el)");
  ASSERT_EQ(fig.panels.size(), 3u);  // the sky, residual vs azimuth, residual vs elevation
  ASSERT_TRUE(std::holds_alternative<plot::SkyPanel>(fig.panels[0].panel));
  ASSERT_TRUE(std::holds_alternative<plot::XyPanel>(fig.panels[1].panel));
  ASSERT_TRUE(std::holds_alternative<plot::XyPanel>(fig.panels[2].panel));
  EXPECT_EQ(std::get<plot::XyPanel>(fig.panels[1].panel).x.label, "azimuth (deg)");
  EXPECT_EQ(std::get<plot::XyPanel>(fig.panels[2].panel).x.label, "elevation (deg)");

  plot::RenderInfo info;
  const auto png = plot::render_bytes(fig, plot::Format::kPng, &info);
  expect_png(png, 1400, 720);
  save("residuals.png", png);
  ASSERT_EQ(info.panels.size(), 3u);
  const auto& arrows = info.panels[0].arrows;
  ASSERT_EQ(arrows.size(), 2 * pts.size());  // the offsets before the fit, then the residuals
  // Each arrow: page length = scale * |residual|, one scale per set (the legend's sample over
  // its round value), pointing along +azimuth (clockwise) and +elevation (inwards) there.
  for (int set = 0; set < 2; ++set) {
    double largest = 0;
    for (const ResidualPoint& p : pts)
      largest = std::max(largest, set == 0 ? std::hypot(p.before_across_deg, p.before_el_deg)
                                           : std::hypot(p.across_deg, p.el_residual_deg));
    const double scale = plot::kLegendArrowLength / residual_arrow_sample_deg(largest);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const ResidualPoint& p = pts[i];
      const double da = set == 0 ? p.before_across_deg : p.across_deg;
      const double de = set == 0 ? p.before_el_deg : p.el_residual_deg;
      const auto& a = arrows[static_cast<std::size_t>(set) * pts.size() + i];
      const double sa = std::sin(p.az_deg * kDegToRad), ca = std::cos(p.az_deg * kDegToRad);
      EXPECT_NEAR(a.x1 - a.x0, scale * (da * ca - de * sa), 1e-9) << set << " " << i;
      EXPECT_NEAR(a.y1 - a.y0, scale * (da * sa + de * ca), 1e-9) << set << " " << i;
      EXPECT_NEAR(std::hypot(a.x1 - a.x0, a.y1 - a.y0), scale * std::hypot(da, de), 1e-9);
      EXPECT_LE(std::hypot(a.x1 - a.x0, a.y1 - a.y0), 70.0 + 1e-9);
    }
  }
  // The residual arrows share their tails with the offsets (the sightings' places), and the one
  // with no residual is a dot.
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_DOUBLE_EQ(arrows[i].x0, arrows[pts.size() + i].x0);
    EXPECT_DOUBLE_EQ(arrows[i].y0, arrows[pts.size() + i].y0);
  }
  EXPECT_DOUBLE_EQ(arrows[pts.size() + 5].x1, arrows[pts.size() + 5].x0);
  // Directions on the page (north up, east right): near north (az 10) a +elevation residual
  // points down the page, towards the zenith; near east (az 100) a -azimuth residual points up
  // the page (anticlockwise).
  ASSERT_GT(pts[0].el_residual_deg, 2 * std::fabs(pts[0].across_deg));
  EXPECT_GT(arrows[pts.size()].y1 - arrows[pts.size()].y0, 0.0);
  ASSERT_LT(pts[3].across_deg, 0.0);
  EXPECT_LT(arrows[pts.size() + 3].y1 - arrows[pts.size() + 3].y0, 0.0);

  // The vector output: one path per arrow in the residual colour (and the legend's sample).
  // cairo writes a stroke's colour as an attribute or in the style, with or without spaces.
  const auto svg = plot::render_bytes(fig, plot::Format::kSvg);
  const std::string x(svg.begin(), svg.end());
  const plot::Color c = plot::palette(5);
  const std::string rgb = fmt::format("rgb({:g}%,{:g}%,{:g}%)", c.r * 100, c.g * 100, c.b * 100);
  std::size_t paths = 0;
  for (std::size_t p = x.find("<path"); p != std::string::npos; p = x.find("<path", p + 1)) {
    std::string el = x.substr(p, x.find('>', p) - p);
    el.erase(std::remove(el.begin(), el.end(), ' '), el.end());
    if (el.find("stroke:" + rgb) != std::string::npos ||
        el.find("stroke=\"" + rgb + "\"") != std::string::npos)
      ++paths;
  }
  EXPECT_EQ(paths, pts.size() + 1) << "residual-coloured paths in the SVG";
  save("residuals.svg", svg);

  // The residual panels: dots of both components in each.
  const test::Image img = test::decode_png(png);
  for (int k = 1; k <= 2; ++k) {
    const plot::Color across = plot::palette(0), el = plot::palette(2);
    EXPECT_GT(test::count_in(img, info.panels[static_cast<std::size_t>(k)].plot, &across, 30),
              12u * 10u)
        << k;
    EXPECT_GT(test::count_in(img, info.panels[static_cast<std::size_t>(k)].plot, &el, 30),
              11u * 10u)
        << k;
  }
}

TEST(PlotLayout, ResidualFigureReadable) {
  save("residuals_layout.png",
       expect_readable(residual_figure(residual_points(),
                                       "Pointing-model residuals: mount labosat (az-el), 12 "
                                       "sightings, 7 terms fitted, RMS 0.0093° (33.5″) on the sky"),
                       "residuals"));
}

}  // namespace
}  // namespace lazo::host
