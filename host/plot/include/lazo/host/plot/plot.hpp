// A small plotting module on cairo: figures made of panels placed on a page, each panel either
// an x-y chart (linear or log axes, lines, limit lines, shaded x intervals, legend) or a polar
// sky plot (azimuth clockwise from north at the top, elevation 90 at the centre, 0 on the
// rim). One mechanism draws every lazo figure; the commands only fill in data (docs/cli-plan.md
// lists the figures and how to render them).
//
// Layout: every text is measured with cairo before it is placed. A title wider than its room is
// set smaller and, if still too wide, wrapped over several lines (the page's header and each
// panel's top margin grow to hold it); a legend goes where no data is (Legend::kAuto: the free
// spot of the plot area nearest a corner, else a strip above the plot area), and limit labels
// avoid each other, the legend and the data. render_bytes can report where it put the titles,
// legends and labels (RenderInfo), so a test checks the geometry against the pixels.
//
// Output by file extension: .png (image, 1 px per unit), .svg, .pdf (vector). Rendering to
// memory (render_bytes) lets a command write the file atomically with its other outputs.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace lazo::host::plot {

struct Color {
  double r = 0, g = 0, b = 0, a = 1;
};
// A qualitative palette (colour-blind friendly, Okabe-Ito order) and a few fixed colours.
Color palette(std::size_t i);
inline constexpr Color kBlack{0, 0, 0, 1};
inline constexpr Color kGrey{0.55, 0.55, 0.55, 1};
inline constexpr Color kLimit{0.80, 0.10, 0.10, 1};  // limit lines

enum class Scale : std::uint8_t { kLinear, kLog };
enum class LineStyle : std::uint8_t { kSolid, kDashed, kDotted };
// kAuto: inside the plot area where it covers no data (the free spot nearest a corner), else a
// strip above the plot area. kFigure: the entries go in the figure's legend, a strip under the
// figure's title shared by every panel that asks for it (entries with the same label once).
enum class Legend : std::uint8_t {
  kTopRight,
  kTopLeft,
  kBottomRight,
  kBottomLeft,
  kNone,
  kAuto,
  kFigure
};

// Time zone of a time axis's labels: the name shown in the axis label and the offset from UTC
// (s) applied to the clock times. The default is UTC; a --tz option fills in another zone (the
// offset at the figure's times) and every time axis follows.
struct TimeZone {
  std::string name = "UTC";
  std::int32_t utc_offset_s = 0;
};

// An x axis of time: the values are seconds after epoch_unix_us (UTC microseconds since the
// Unix epoch); the ticks fall on round clock times of the zone and are labelled HH:MM or
// HH:MM:SS, the axis label names the zone and the date (time_axis_label).
struct TimeAxis {
  std::int64_t epoch_unix_us = 0;
  TimeZone zone;
};

struct AxisSpec {
  std::string label;
  Scale scale = Scale::kLinear;
  std::optional<double> min;  // unset: from the data (and the limit lines)
  std::optional<double> max;
  std::optional<TimeAxis> time;  // x only: a clock-time axis (the label is made from it)
};

// A polyline in data coordinates; a non-finite x or y breaks it (and, on a log axis, y <= 0).
// With marker_radius > 0 it is a scatter instead: a filled dot of that radius (page units) at
// every point and no line (width and style unused).
struct Series {
  std::string label;  // empty: not in the legend
  std::vector<double> x, y;
  Color color{};
  double width = 1.5;
  LineStyle style = LineStyle::kSolid;
  double marker_radius = 0;
  // Dense data (many points per pixel column, e.g. a 1 ms error series): drawn as its min..max
  // envelope per pixel column, translucent, its edges as thin lines, so two series stay
  // visible over each other and the extremes show.
  bool envelope = false;
};

// A horizontal line across the panel (a limit), labelled at its right end (or where the label
// covers nothing). stretch false: the axis range is the data's, and the line is drawn only when
// it falls within the data's range widened by half its span; otherwise the label is written at
// the edge it lies beyond, marked "off scale".
struct HLine {
  double y = 0;
  std::string label;
  Color color = kLimit;
  LineStyle style = LineStyle::kDashed;
  bool stretch = true;
};

// A shaded interval of x (e.g. emission on), in the legend if labelled.
struct XBand {
  double x0 = 0, x1 = 0;
  Color color{};
  std::string label;
};

struct XyPanel {
  std::string title;
  AxisSpec x, y;
  std::vector<Series> series;
  std::vector<HLine> hlines;
  std::vector<XBand> xbands;
  Legend legend = Legend::kAuto;
};

// A path on the sky in azimuth/elevation (deg); points below the rim are clipped. fill: the
// closed polygon is filled (with the colour's alpha), e.g. a horizon mask or the Sun cone.
struct SkyPath {
  std::string label;
  std::vector<double> az_deg, el_deg;
  Color color{};
  double width = 1.5;
  LineStyle style = LineStyle::kSolid;
  bool fill = false;
};

struct SkyMarker {
  double az_deg = 0, el_deg = 0;
  std::string label;  // written next to the marker
  Color color{};
  double radius = 4;
  bool filled = true;
};

// Arrows on the sky, e.g. pointing residuals: each from (az, el), a displacement on the sky
// (deg) along increasing azimuth (d_across_deg = dA cos E) and in elevation, drawn in the plot's
// local directions there at `scale` page units per degree, so an arrow's page length is
// scale * |displacement| wherever it is (the plot's own distortion does not enter); an arrow
// from below the horizon or with a non-finite value is not drawn, one of zero length is a dot.
// The legend entry's sample is an arrow kLegendArrowLength long: a label stating what that
// length is at this scale states the scale.
struct SkyArrow {
  double az_deg = 0, el_deg = 0;
  double d_across_deg = 0, d_el_deg = 0;
};
struct SkyArrows {
  std::string label;
  std::vector<SkyArrow> arrows;
  double scale = 1;  // page units per degree of displacement
  Color color{};
  double width = 1.5;
};
inline constexpr double kLegendArrowLength = 26;  // page units (the legend's line sample)

struct SkyPanel {
  std::string title;
  std::vector<SkyPath> paths;
  std::vector<SkyMarker> markers;
  std::vector<SkyArrows> arrows;  // drawn over the paths, under the markers
  Legend legend = Legend::kBottomRight;
};

using Panel = std::variant<XyPanel, SkyPanel>;

// A panel in a rectangle given as fractions (0..1) of the page's body, from top left: the body is
// the page below the figure's header (its title and figure legend, as tall as they need).
struct PlacedPanel {
  double x = 0, y = 0, w = 1, h = 1;
  Panel panel;
};

struct Figure {
  double width = 1200;  // page units: PNG pixels, SVG/PDF points
  double height = 800;
  std::string title;  // above every panel
  std::vector<PlacedPanel> panels;
  // Places `panel` in cell (row, col) of a rows x cols grid of the body (cells may span).
  void add_cell(Panel panel, int rows, int cols, int row, int col, int row_span = 1,
                int col_span = 1, double left = 0.0, double right = 1.0);
};

enum class Format : std::uint8_t { kPng, kSvg, kPdf };
// By the file's extension (case-insensitive); InputError naming the file otherwise.
Format format_for_path(const std::string& path);

// A rectangle on the page (page units, from the top left).
struct Rect {
  double x = 0, y = 0, w = 0, h = 0;
  [[nodiscard]] bool empty() const { return !(w > 0 && h > 0); }
  [[nodiscard]] bool intersects(const Rect& o) const {
    return !empty() && !o.empty() && x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h;
  }
  [[nodiscard]] bool inside(const Rect& o) const {
    return x >= o.x && y >= o.y && x + w <= o.x + o.w && y + h <= o.y + o.h;
  }
};

// Where the renderer put things (for tests): the ink extents of the texts as measured by cairo.
struct RenderInfo {
  struct PanelInfo {
    Rect area;                 // the panel's rectangle
    Rect plot;                 // the plot area (x-y) or the square around the sky circle
    Rect title;                // the panel title's ink (empty: no title)
    Rect legend;               // the legend box (empty: no legend in this panel)
    std::vector<Rect> labels;  // limit labels, marker labels
    // The colours the data is drawn in, as they appear over white (translucent ones blended).
    std::vector<Color> data_colors;
    // Sky panels: every arrow drawn (SkyPanel::arrows in order, set by set), tail to head.
    struct Segment {
      double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    };
    std::vector<Segment> arrows;
  };
  Rect title;          // the figure title's ink
  Rect figure_legend;  // the figure's legend strip (Legend::kFigure)
  std::vector<Color> figure_legend_colors;
  std::vector<PanelInfo> panels;
};

struct RenderOptions {
  bool legends = true;  // false: lay out as usual but paint no legend (tests: what is under it)
};

// The figure as the bytes of a file of that format; RuntimeError if cairo fails.
std::vector<std::uint8_t> render_bytes(const Figure& fig, Format format, RenderInfo* info = nullptr,
                                       RenderOptions options = {});
// ... written to `path` (format by extension).
void render_file(const Figure& fig, const std::string& path);

// A small circle of angular radius radius_deg around (az, el) on the sphere, as a closed path
// (e.g. the Sun exclusion cone).
SkyPath sky_circle(double az_deg, double el_deg, double radius_deg, Color color, std::string label);

// Tick positions of an axis range (exposed for tests): linear 1/2/5 x 10^k steps, about
// `target` of them; log: every decade (and 2, 5 between when fewer than 3 decades).
std::vector<double> linear_ticks(double lo, double hi, int target = 6);
std::vector<double> log_ticks(double lo, double hi);
// Tick label: shortest of fixed or scientific that shows the value.
std::string tick_label(double v, double step);
// Clock-time ticks of a time axis over [lo, hi] seconds after the epoch: round times of the zone
// (1, 2, 5, 10, 15, 30 s, 1, 2, 5, 10, 15, 30 min, 1, 2, 3, 6, 12 h, days), about `target` of them.
std::vector<double> time_ticks(const TimeAxis& t, double lo, double hi, int target = 7);
// The label of the tick at `s` seconds after the epoch: HH:MM, or HH:MM:SS when step_s < 60.
std::string clock_label(const TimeAxis& t, double s, double step_s);
// The axis label of a time axis: "time (UTC, 2022-08-22)", the zone's name and the date of the
// epoch in that zone; the only place a zone turns into text on a figure.
std::string time_axis_label(const TimeAxis& t);

}  // namespace lazo::host::plot
