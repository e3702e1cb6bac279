// Plotting on cairo (lazo/host/plot/plot.hpp): page layout, x-y panels, sky panels, legends, text.
#include "lazo/host/plot/plot.hpp"

#include "lazo/time/instant.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "lazo/host/io/errors.hpp"

namespace lazo::host::plot {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr const char* kFont = "DejaVu Sans";
constexpr double kTickFont = 11.0;
constexpr double kLabelFont = 12.5;
constexpr double kTitleFont = 14.0;
constexpr double kEnvelopeAlpha = 0.30;

void set_color(cairo_t* cr, Color c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

Color over_white(Color c) {
  return {1 - c.a * (1 - c.r), 1 - c.a * (1 - c.g), 1 - c.a * (1 - c.b), 1};
}

void set_style(cairo_t* cr, LineStyle s, double width) {
  cairo_set_line_width(cr, width);
  if (s == LineStyle::kDashed) {
    const double d[2] = {6.0, 4.0};
    cairo_set_dash(cr, d, 2, 0);
  } else if (s == LineStyle::kDotted) {
    const double d[2] = {1.5, 3.0};
    cairo_set_dash(cr, d, 2, 0);
  } else {
    cairo_set_dash(cr, nullptr, 0, 0);
  }
}

void font(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return std::max(e.x_advance, e.x_bearing + e.width);
}

double cap_height(cairo_t* cr) {
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  return fe.ascent * 0.8;  // roughly
}

// The box a text anchored at (x, y) occupies: ax 0 left, 0.5 centre, 1 right; ay 0 top, 0.5
// middle, 1 baseline (descenders included).
Rect text_rect(cairo_t* cr, double x, double y, const std::string& s, double ax, double ay) {
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double w = text_width(cr, s);
  const double asc = fe.ascent * 0.8;
  const double by = ay >= 1.0 ? y : (ay <= 0.0 ? y + asc : y + asc / 2);
  return Rect{x - ax * w, by - fe.ascent, w, fe.ascent + fe.descent};
}

// Text anchored at (x, y) as text_rect; returns its box.
Rect text(cairo_t* cr, double x, double y, const std::string& s, double ax, double ay) {
  const double w = text_width(cr, s);
  const double asc = cap_height(cr);
  const double by = ay >= 1.0 ? y : (ay <= 0.0 ? y + asc : y + asc / 2);
  cairo_move_to(cr, x - ax * w, by);
  cairo_show_text(cr, s.c_str());
  return text_rect(cr, x, y, s, ax, ay);
}

void text_vertical(cairo_t* cr, double x, double y, const std::string& s) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -kPi / 2);
  text(cr, 0, 0, s, 0.5, 0.5);
  cairo_restore(cr);
}

// A title fitted to a width: at its size if it fits, else smaller (down to 90 %), else wrapped
// at spaces over as many lines as it needs at 90 % (and smaller while one word is too wide).
struct Fitted {
  std::vector<std::string> lines;
  double size = 0;
  bool bold = false;
  [[nodiscard]] double line_h() const { return size * 1.3; }
  [[nodiscard]] double height() const {
    return lines.empty() ? 0.0 : line_h() * static_cast<double>(lines.size());
  }
};

Fitted fit_text(cairo_t* cr, const std::string& s, double max_w, double size, bool bold) {
  Fitted f;
  f.bold = bold;
  if (s.empty()) return f;
  font(cr, size, bold);
  const double w = text_width(cr, s);
  if (w <= max_w || w * 0.9 <= max_w) {
    f.size = w <= max_w ? size : size * max_w / w * 0.999;
    f.lines = {s};
    return f;
  }
  std::vector<std::string> words;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t j = s.find(' ', i);
    words.push_back(s.substr(i, j == std::string::npos ? std::string::npos : j - i));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  for (double sz = size * 0.9;; sz *= 0.92) {
    font(cr, sz, bold);
    std::vector<std::string> lines;
    std::string cur;
    bool too_wide = false;
    for (const std::string& wd : words) {
      std::string cand = cur;
      if (!cand.empty()) cand += ' ';
      cand += wd;
      if (text_width(cr, cand) <= max_w || cur.empty()) {
        cur = cand;
        too_wide = too_wide || text_width(cr, cand) > max_w;
      } else {
        lines.push_back(cur);
        cur = wd;
        too_wide = too_wide || text_width(cr, cur) > max_w;
      }
    }
    if (!cur.empty()) lines.push_back(cur);
    if (!too_wide || sz < 6) {
      f.size = sz;
      f.lines = std::move(lines);
      return f;
    }
  }
}

// Draws a fitted text centred on cx from y (top); returns the ink box of all its lines.
Rect draw_fitted(cairo_t* cr, const Fitted& f, double cx, double y) {
  if (f.lines.empty()) return {};
  font(cr, f.size, f.bold);
  cairo_set_source_rgb(cr, 0, 0, 0);
  Rect box{cx, y, 0, 0};
  double x0 = cx, x1 = cx;
  for (std::size_t i = 0; i < f.lines.size(); ++i) {
    const Rect r = text(cr, cx, y + f.line_h() * static_cast<double>(i) + (f.line_h() - f.size) / 2,
                        f.lines[i], 0.5, 0.0);
    x0 = std::min(x0, r.x);
    x1 = std::max(x1, r.x + r.w);
  }
  box.x = x0;
  box.w = x1 - x0;
  box.h = f.height();
  return box;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v, Scale s) {
    if (!std::isfinite(v) || (s == Scale::kLog && v <= 0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
};

// The drawn range of an axis: explicit limits, else the data with a little padding (linear)
// or whole decades (log).
Range resolve(const AxisSpec& a, Range data) {
  Range r = data;
  if (r.empty()) r = a.scale == Scale::kLog ? Range{1, 10} : Range{0, 1};
  if (a.scale == Scale::kLog) {
    if (!a.min) r.lo = std::pow(10.0, std::floor(std::log10(r.lo) + 1e-9));
    if (!a.max) r.hi = std::pow(10.0, std::ceil(std::log10(r.hi) - 1e-9));
    if (a.min && *a.min > 0) r.lo = *a.min;
    if (a.max && *a.max > 0) r.hi = *a.max;
    if (!(r.hi > r.lo)) r.hi = r.lo * 10;
    return r;
  }
  if (!(r.hi > r.lo)) {
    const double d = r.lo == 0 ? 1.0 : std::fabs(r.lo) * 0.1;
    r.lo -= d;
    r.hi += d;
  }
  const double pad = 0.04 * (r.hi - r.lo);
  if (!a.min) r.lo -= pad;
  if (!a.max) r.hi += pad;
  if (a.min) r.lo = *a.min;
  if (a.max) r.hi = *a.max;
  if (!(r.hi > r.lo)) r.hi = r.lo + 1;
  return r;
}

struct Mapper {
  double x0, y0, w, h;  // plot area on the page
  Range xr, yr;
  Scale xs, ys;
  [[nodiscard]] double fx(double v) const { return x0 + w * frac(v, xr, xs); }
  [[nodiscard]] double fy(double v) const { return y0 + h * (1.0 - frac(v, yr, ys)); }
  static double frac(double v, Range r, Scale s) {
    if (s == Scale::kLog)
      return (std::log10(v) - std::log10(r.lo)) / (std::log10(r.hi) - std::log10(r.lo));
    return (v - r.lo) / (r.hi - r.lo);
  }
  [[nodiscard]] bool ok(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && (xs != Scale::kLog || x > 0) &&
           (ys != Scale::kLog || y > 0);
  }
};

// Which parts of a rectangle hold ink (data, labels): a grid of kCell-unit cells.
class Occupancy {
 public:
  static constexpr double kCell = 3.0;
  Occupancy(Rect area) : a_(area) {
    nx_ = std::max(1, static_cast<int>(std::ceil(area.w / kCell)));
    ny_ = std::max(1, static_cast<int>(std::ceil(area.h / kCell)));
    cells_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 0);
  }
  void mark_disc(double x, double y, double r) { mark_rect(Rect{x - r, y - r, 2 * r, 2 * r}); }
  void mark_rect(const Rect& r) {
    int i0, i1, j0, j1;
    if (!span(r, &i0, &i1, &j0, &j1)) return;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) cells_[idx(i, j)] = 1;
  }
  void mark_segment(double xa, double ya, double xb, double yb, double r) {
    const double len = std::hypot(xb - xa, yb - ya);
    const int n = std::max(1, static_cast<int>(std::ceil(len / (kCell * 0.7))));
    if (n > 100000) return;  // far outside: clipped anyway
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      mark_disc(xa + (xb - xa) * t, ya + (yb - ya) * t, r);
    }
  }
  [[nodiscard]] std::size_t count(const Rect& r) const {
    int i0, i1, j0, j1;
    if (!span(r, &i0, &i1, &j0, &j1)) return 0;
    std::size_t n = 0;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) n += cells_[idx(i, j)];
    return n;
  }

 private:
  bool span(const Rect& r, int* i0, int* i1, int* j0, int* j1) const {
    const double x0 = std::max(r.x, a_.x), x1 = std::min(r.x + r.w, a_.x + a_.w);
    const double y0 = std::max(r.y, a_.y), y1 = std::min(r.y + r.h, a_.y + a_.h);
    if (!(x1 > x0 && y1 > y0)) return false;
    *i0 = std::clamp(static_cast<int>((x0 - a_.x) / kCell), 0, nx_ - 1);
    *i1 = std::clamp(static_cast<int>((x1 - a_.x) / kCell), 0, nx_ - 1);
    *j0 = std::clamp(static_cast<int>((y0 - a_.y) / kCell), 0, ny_ - 1);
    *j1 = std::clamp(static_cast<int>((y1 - a_.y) / kCell), 0, ny_ - 1);
    return true;
  }
  [[nodiscard]] std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  Rect a_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint8_t> cells_;
};

struct LegendEntry {
  std::string label;
  Color color;
  double width;
  LineStyle style;
  bool band;                 // a filled square instead of a line
  double marker_radius = 0;  // > 0: a dot instead of a line
  bool arrow = false;        // a line with an arrowhead at its right end
};

constexpr double kLegendLine = 16, kLegendSample = kLegendArrowLength, kLegendPad = 6,
                 kLegendGap = 18;

// An arrow from (x0, y0) to (x1, y1) as one stroked path: the shaft and an open head whose size
// follows the line width (a zero-length arrow is a dot of the round cap).
void arrow_path(cairo_t* cr, double x0, double y0, double x1, double y1, double width) {
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (len > 1e-9) {
    const double head = std::min(3.0 + 2.5 * width, 0.45 * len);
    const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
    constexpr double kSpread = 0.45;  // half-angle of the head, rad
    const double c = std::cos(kSpread), sn = std::sin(kSpread);
    cairo_move_to(cr, x1 - head * (ux * c - uy * sn), y1 - head * (uy * c + ux * sn));
    cairo_line_to(cr, x1, y1);
    cairo_line_to(cr, x1 - head * (ux * c + uy * sn), y1 - head * (uy * c - ux * sn));
  }
}

// The size of a legend box of the entries in `cols` columns.
struct LegendLayout {
  int cols = 1;
  double col_w = 0, w = 0, h = 0;
};
LegendLayout legend_layout(cairo_t* cr, const std::vector<LegendEntry>& entries, int cols) {
  font(cr, kTickFont);
  double tw = 0;
  for (const auto& e : entries) tw = std::max(tw, text_width(cr, e.label));
  LegendLayout l;
  l.cols = std::max(1, cols);
  l.col_w = kLegendSample + 6 + tw;
  const auto rows = static_cast<double>((entries.size() + static_cast<std::size_t>(l.cols) - 1) /
                                        static_cast<std::size_t>(l.cols));
  l.w = 2 * kLegendPad + l.col_w * l.cols + kLegendGap * (l.cols - 1);
  l.h = 2 * kLegendPad + kLegendLine * rows - 4;
  return l;
}
// The most columns whose box fits in max_w (at least one).
LegendLayout legend_fit(cairo_t* cr, const std::vector<LegendEntry>& entries, double max_w) {
  LegendLayout best = legend_layout(cr, entries, 1);
  for (int c = 2; c <= static_cast<int>(entries.size()); ++c) {
    const LegendLayout l = legend_layout(cr, entries, c);
    if (l.w > max_w) break;
    best = l;
  }
  return best;
}

void draw_legend_at(cairo_t* cr, const std::vector<LegendEntry>& entries, const LegendLayout& l,
                    double bx, double by, bool frame) {
  cairo_set_dash(cr, nullptr, 0, 0);
  if (frame) {
    cairo_rectangle(cr, bx, by, l.w, l.h);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 0.6, 0.6, 0.6, 1);
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
  }
  font(cr, kTickFont);
  const std::size_t rows = (entries.size() + static_cast<std::size_t>(l.cols) - 1) /
                           static_cast<std::size_t>(l.cols);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const LegendEntry& e = entries[k];
    const double x = bx + kLegendPad + static_cast<double>(k / rows) * (l.col_w + kLegendGap);
    const double y = by + kLegendPad + kLegendLine / 2 - 2 +
                     kLegendLine * static_cast<double>(k % rows);
    if (e.band) {
      set_color(cr, e.color);
      cairo_rectangle(cr, x, y - 5, kLegendSample, 10);
      cairo_fill(cr);
    } else if (e.marker_radius > 0) {
      // a few dots, opaque enough to see the colour of a faint scatter
      set_color(cr, Color{e.color.r, e.color.g, e.color.b, std::max(e.color.a, 0.8)});
      for (int i = 0; i < 3; ++i) {
        cairo_new_sub_path(cr);
        cairo_arc(cr, x + 4 + 9 * i, y, std::max(e.marker_radius, 2.0), 0, 2 * kPi);
      }
      cairo_fill(cr);
    } else if (e.arrow) {
      set_color(cr, e.color);
      set_style(cr, LineStyle::kSolid, e.width);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      arrow_path(cr, x, y, x + kLegendSample, y, e.width);
      cairo_stroke(cr);
    } else {
      set_color(cr, e.color);
      set_style(cr, e.style, e.width);
      cairo_move_to(cr, x, y);
      cairo_line_to(cr, x + kLegendSample, y);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, x + kLegendSample + 6, y, e.label, 0, 0.5);
  }
}

// The corner placements of the old fixed legends.
Rect corner_box(Legend where, const LegendLayout& l, Rect area) {
  const bool right = where == Legend::kTopRight || where == Legend::kBottomRight;
  const bool top = where == Legend::kTopRight || where == Legend::kTopLeft;
  return Rect{right ? area.x + area.w - l.w - 8 : area.x + 8,
              top ? area.y + 8 : area.y + area.h - l.h - 8, l.w, l.h};
}

// The free place for a box of w x h in `area` that covers no ink, nearest a corner (top corners
// first); nullopt when every place covers some.
std::optional<Rect> free_spot(const Occupancy& occ, Rect area, double w, double h,
                              const std::vector<Rect>& avoid) {
  const double m = 6;
  if (w + 2 * m > area.w || h + 2 * m > area.h) return std::nullopt;
  std::optional<Rect> best;
  double best_d = HUGE_VAL;
  const double step = 4;
  for (double y = area.y + m; y + h <= area.y + area.h - m + 1e-9; y += step) {
    for (double x = area.x + m; x + w <= area.x + area.w - m + 1e-9; x += step) {
      const Rect r{x, y, w, h};
      const Rect grown{x - 2, y - 2, w + 4, h + 4};
      if (occ.count(grown) != 0) continue;
      bool hit = false;
      for (const Rect& a : avoid) hit = hit || a.intersects(grown);
      if (hit) continue;
      // distance to the nearest corner, the top ones preferred
      const double dl = x - area.x, dr = area.x + area.w - (x + w), dt = y - area.y,
                   db = area.y + area.h - (y + h);
      const double d = std::min(dl, dr) + std::min(dt, db + 40);
      if (d < best_d) {
        best_d = d;
        best = r;
      }
    }
  }
  return best;
}

std::vector<LegendEntry> entries_of(const XyPanel& p) {
  std::vector<LegendEntry> le;
  for (const XBand& b : p.xbands) {
    if (b.label.empty()) continue;
    bool dup = false;
    for (const auto& e : le) dup = dup || e.label == b.label;
    if (!dup) le.push_back({b.label, b.color, 0, LineStyle::kSolid, true});
  }
  for (const Series& s : p.series)
    if (!s.label.empty())
      le.push_back({s.label, s.color, s.width, s.style, false, s.marker_radius});
  // (limit lines are labelled on the line itself, not in the legend)
  return le;
}

std::vector<LegendEntry> entries_of(const SkyPanel& p) {
  std::vector<LegendEntry> le;
  for (const SkyPath& path : p.paths) {
    if (path.label.empty()) continue;
    le.push_back({path.label, path.color, path.fill ? 0 : path.width, path.style, path.fill});
  }
  for (const SkyArrows& a : p.arrows)
    if (!a.label.empty())
      le.push_back({a.label, a.color, a.width, LineStyle::kSolid, false, 0, true});
  return le;
}

std::vector<Color> colors_of(const XyPanel& p) {
  std::vector<Color> c;
  for (const Series& s : p.series) {
    c.push_back(s.envelope ? s.color : over_white(s.color));
    if (s.envelope) c.push_back(over_white(Color{s.color.r, s.color.g, s.color.b, kEnvelopeAlpha}));
  }
  for (const HLine& l : p.hlines) c.push_back(over_white(l.color));
  return c;
}

std::vector<Color> colors_of(const SkyPanel& p) {
  std::vector<Color> c;
  for (const SkyPath& path : p.paths) c.push_back(over_white(path.color));
  for (const SkyMarker& m : p.markers) c.push_back(over_white(m.color));
  for (const SkyArrows& a : p.arrows) c.push_back(over_white(a.color));
  return c;
}

// ---- time axes --------------------------------------------------------------------------------

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// Local seconds (zone offset applied) of `s` seconds after the epoch, as a whole microsecond count.
std::int64_t local_us(const TimeAxis& t, double s) {
  return t.epoch_unix_us + static_cast<std::int64_t>(std::llround(s * 1e6)) +
         static_cast<std::int64_t>(t.zone.utc_offset_s) * 1'000'000;
}

// ---- x-y panel --------------------------------------------------------------------------------

struct PanelOut {
  RenderInfo::PanelInfo info;
  std::vector<LegendEntry> figure_entries;  // Legend::kFigure: for the figure's strip
};

// The margins of an x-y panel around its plot area (the top one follows the title).
constexpr double kXyLeft = 72, kXyRight = 16, kXyBottom = 46;

// The data's ranges on both axes, and which limit lines are drawn: a limit that does not
// stretch the axis is drawn when it is near the data's range.
struct XyData {
  Range x, y;
  std::vector<bool> shown;  // per HLine
};

XyData xy_data(const XyPanel& p) {
  XyData d;
  for (const Series& s : p.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      if (p.y.scale == Scale::kLog && s.y[i] <= 0) continue;
      if (p.x.scale == Scale::kLog && s.x[i] <= 0) continue;
      d.x.add(s.x[i], p.x.scale);
      d.y.add(s.y[i], p.y.scale);
    }
  }
  for (const HLine& l : p.hlines)
    if (l.stretch) d.y.add(l.y, p.y.scale);
  d.shown.assign(p.hlines.size(), true);
  if (!d.y.empty()) {
    const double span = std::max(d.y.hi - d.y.lo, 1e-12 * std::max(1.0, std::fabs(d.y.hi)));
    for (std::size_t k = 0; k < p.hlines.size(); ++k) {
      const HLine& l = p.hlines[k];
      if (l.stretch) continue;
      d.shown[k] = p.y.scale == Scale::kLinear && l.y >= d.y.lo - 0.5 * span &&
                   l.y <= d.y.hi + 0.5 * span;
      if (d.shown[k]) d.y.add(l.y, p.y.scale);
    }
  }
  for (const XBand& b : p.xbands) {
    d.x.add(b.x0, p.x.scale);
    d.x.add(b.x1, p.x.scale);
  }
  return d;
}

// A limit line's label and where the layout put it.
struct PlacedLabel {
  std::string text;
  Rect box;
  Color color;
};

// The panel laid out with its plot area starting `top` below the panel's top: the mapper, the
// ink of the data and the limit labels, placed where they cover neither data nor each other.
struct XyLayout {
  Mapper m;
  Occupancy occ;
  std::vector<PlacedLabel> labels;
};

void mark_xy_ink(const XyPanel& p, const std::vector<bool>& shown, const Mapper& m,
                 Occupancy* occ) {
  for (const Series& s : p.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    bool pen = false;
    double px = 0, py = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!m.ok(s.x[i], s.y[i])) {
        pen = false;
        continue;
      }
      const double X = m.fx(s.x[i]), Y = std::clamp(m.fy(s.y[i]), m.y0 - 1e4, m.y0 + m.h + 1e4);
      if (s.marker_radius > 0) occ->mark_disc(X, Y, s.marker_radius);
      else if (pen) occ->mark_segment(px, py, X, Y, s.width / 2 + 1);
      px = X;
      py = Y;
      pen = true;
    }
  }
  for (std::size_t k = 0; k < p.hlines.size(); ++k) {
    if (!shown[k] || !m.ok(m.xr.lo, p.hlines[k].y)) continue;
    const double Y = m.fy(p.hlines[k].y);
    occ->mark_rect(Rect{m.x0, Y - 1, m.w, 2});
  }
}

// The places a limit label may take: above or below its line at the right, left or middle; a
// limit off the scale is labelled at the edge it lies beyond. Empty when the line is clipped.
std::vector<Rect> label_candidates(cairo_t* cr, const HLine& l, bool shown, const Mapper& m,
                                   std::string* s) {
  std::vector<Rect> cands;
  if (shown && m.ok(m.xr.lo, l.y)) {
    const double Y = m.fy(l.y);
    if (Y < m.y0 - 1 || Y > m.y0 + m.h + 1) return cands;
    for (double ax : {1.0, 0.0, 0.5}) {
      const double X = ax == 1.0 ? m.x0 + m.w - 4 : ax == 0.0 ? m.x0 + 4 : m.x0 + m.w / 2;
      cands.push_back(text_rect(cr, X, Y - 4, *s, ax, 1.0));
      cands.push_back(text_rect(cr, X, Y + 4, *s, ax, 0.0));
    }
    return cands;
  }
  const bool above = l.y > m.yr.hi;
  *s = fmt::format("{} {} (off scale)", above ? "\u2191" : "\u2193", l.label);
  for (double ax : {1.0, 0.0, 0.5}) {
    const double X = ax == 1.0 ? m.x0 + m.w - 4 : ax == 0.0 ? m.x0 + 4 : m.x0 + m.w / 2;
    cands.push_back(above ? text_rect(cr, X, m.y0 + 4, *s, ax, 0.0)
                          : text_rect(cr, X, m.y0 + m.h - 6, *s, ax, 1.0));
  }
  return cands;
}

std::vector<PlacedLabel> place_limit_labels(cairo_t* cr, const XyPanel& p,
                                            const std::vector<bool>& shown, const Mapper& m,
                                            const Occupancy& occ) {
  std::vector<PlacedLabel> labels;
  font(cr, kTickFont);
  for (std::size_t k = 0; k < p.hlines.size(); ++k) {
    const HLine& l = p.hlines[k];
    if (l.label.empty()) continue;
    std::string s = l.label;
    const std::vector<Rect> cands = label_candidates(cr, l, shown[k], m, &s);
    if (cands.empty()) continue;
    std::size_t best = 0, best_n = SIZE_MAX;
    for (std::size_t c = 0; c < cands.size(); ++c) {
      Rect r = cands[c];
      if (!r.inside(Rect{m.x0, m.y0, m.w, m.h})) continue;
      bool hit = false;
      for (const PlacedLabel& q : labels) hit = hit || q.box.intersects(r);
      const std::size_t n = (hit ? 100000 : 0) + occ.count(r);
      if (n < best_n) {
        best_n = n;
        best = c;
      }
    }
    labels.push_back({s, cands[best], l.color});
  }
  return labels;
}

XyLayout lay_out_xy(cairo_t* cr, const XyPanel& p, Rect area, double top_margin, const XyData& d) {
  Mapper m{area.x + kXyLeft,
           area.y + top_margin,
           area.w - kXyLeft - kXyRight,
           area.h - top_margin - kXyBottom,
           {},
           {},
           p.x.scale,
           p.y.scale};
  m.xr = resolve(p.x, d.x);
  m.yr = resolve(p.y, d.y);
  XyLayout l{m, Occupancy(Rect{m.x0, m.y0, m.w, m.h}), {}};
  mark_xy_ink(p, d.shown, l.m, &l.occ);
  l.labels = place_limit_labels(cr, p, d.shown, l.m, l.occ);
  for (const PlacedLabel& q : l.labels) l.occ.mark_rect(q.box);
  return l;
}

// The plot area's background and grid: the log minor grid (2..9 within each decade), the
// major grid at the ticks.
void draw_xy_grid(cairo_t* cr, const XyPanel& p, const Mapper& m, const std::vector<double>& xt,
                  const std::vector<double>& yt) {
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_rectangle(cr, m.x0, m.y0, m.w, m.h);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill(cr);
  if (p.y.scale == Scale::kLog) {
    cairo_set_source_rgb(cr, 0.94, 0.94, 0.94);
    cairo_set_line_width(cr, 0.6);
    for (double d = std::pow(10.0, std::floor(std::log10(m.yr.lo))); d < m.yr.hi; d *= 10) {
      for (int k = 2; k <= 9; ++k) {
        const double v = d * k;
        if (v <= m.yr.lo || v >= m.yr.hi) continue;
        cairo_move_to(cr, m.x0, m.fy(v));
        cairo_line_to(cr, m.x0 + m.w, m.fy(v));
      }
    }
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
  cairo_set_line_width(cr, 0.8);
  for (double v : xt) {
    cairo_move_to(cr, m.fx(v), m.y0);
    cairo_line_to(cr, m.fx(v), m.y0 + m.h);
  }
  for (double v : yt) {
    cairo_move_to(cr, m.x0, m.fy(v));
    cairo_line_to(cr, m.x0 + m.w, m.fy(v));
  }
  cairo_stroke(cr);
}

// An envelope series with more samples than pixel columns: min..max per column, translucent,
// its edges as thin lines.
void draw_envelope(cairo_t* cr, const Series& s, const Mapper& m, std::size_t cols,
                   Occupancy* occ) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  std::vector<double> lo(cols, HUGE_VAL), hi(cols, -HUGE_VAL);
  std::vector<std::size_t> cnt(cols, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.ok(s.x[i], s.y[i])) continue;
    const double X = m.fx(s.x[i]);
    if (X < m.x0 || X > m.x0 + m.w) continue;
    const auto c = std::min(cols - 1, static_cast<std::size_t>(X - m.x0));
    const double Y = std::clamp(m.fy(s.y[i]), m.y0 - 10, m.y0 + m.h + 10);
    lo[c] = std::min(lo[c], Y);
    hi[c] = std::max(hi[c], Y);
    ++cnt[c];
  }
  // Widened by two columns each side (a running min / max): an oscillation slower than a
  // column but faster than a few would leave jagged edges; the band still holds every sample.
  {
    const std::vector<double> lo0 = lo, hi0 = hi;
    for (std::size_t k = 0; k < cols; ++k) {
      if (cnt[k] == 0) continue;
      for (std::size_t j = k >= 2 ? k - 2 : 0; j <= std::min(cols - 1, k + 2); ++j) {
        if (cnt[j] == 0) continue;
        lo[k] = std::min(lo[k], lo0[j]);
        hi[k] = std::max(hi[k], hi0[j]);
      }
    }
  }
  for (std::size_t c = 0; c < cols;) {
    if (cnt[c] == 0) {
      ++c;
      continue;
    }
    std::size_t e = c;
    while (e + 1 < cols && cnt[e + 1] > 0) ++e;
    cairo_new_path(cr);
    for (std::size_t k = c; k <= e; ++k)
      cairo_line_to(cr, m.x0 + static_cast<double>(k) + 0.5, lo[k] - 0.5);
    for (std::size_t k = e + 1; k-- > c;)
      cairo_line_to(cr, m.x0 + static_cast<double>(k) + 0.5, hi[k] + 0.5);
    cairo_close_path(cr);
    set_color(cr, Color{s.color.r, s.color.g, s.color.b, kEnvelopeAlpha});
    cairo_fill(cr);
    for (std::size_t k = c; k <= e; ++k)
      occ->mark_rect(Rect{m.x0 + static_cast<double>(k), lo[k], 1, hi[k] - lo[k] + 1});
    set_color(cr, s.color);
    cairo_set_line_width(cr, std::min(s.width, 0.9));
    for (const std::vector<double>* edge : {&lo, &hi}) {
      cairo_new_path(cr);
      for (std::size_t k = c; k <= e; ++k)
        cairo_line_to(cr, m.x0 + static_cast<double>(k) + 0.5, (*edge)[k]);
      cairo_stroke(cr);
    }
    c = e + 1;
  }
}

// One series: dots, an envelope, or a line broken where a sample is not drawable.
void draw_series(cairo_t* cr, const Series& s, const Mapper& m, Occupancy* occ) {
  set_color(cr, s.color);
  const std::size_t n = std::min(s.x.size(), s.y.size());
  if (s.marker_radius > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!m.ok(s.x[i], s.y[i])) continue;
      const double X = m.fx(s.x[i]), Y = m.fy(s.y[i]);
      if (X < m.x0 - 5 || X > m.x0 + m.w + 5 || Y < m.y0 - 5 || Y > m.y0 + m.h + 5) continue;
      cairo_new_sub_path(cr);
      cairo_arc(cr, X, Y, s.marker_radius, 0, 2 * kPi);
    }
    cairo_fill(cr);
    return;
  }
  set_style(cr, s.style, s.width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  const auto cols = static_cast<std::size_t>(std::max(1.0, std::ceil(m.w)));
  if (s.envelope && n > 2 * cols) {
    draw_envelope(cr, s, m, cols, occ);
    return;
  }
  bool pen = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.ok(s.x[i], s.y[i])) {
      pen = false;
      continue;
    }
    const double X = m.fx(s.x[i]), Y = std::clamp(m.fy(s.y[i]), m.y0 - 1e4, m.y0 + m.h + 1e4);
    if (pen) cairo_line_to(cr, X, Y);
    else cairo_move_to(cr, X, Y);
    pen = true;
  }
  cairo_stroke(cr);
}

// The data, clipped to the plot area: x bands, limit lines, series, then the limit labels.
void draw_xy_data(cairo_t* cr, const XyPanel& p, const std::vector<bool>& shown, XyLayout* l,
                  PanelOut* out) {
  const Mapper& m = l->m;
  cairo_save(cr);
  cairo_rectangle(cr, m.x0, m.y0, m.w, m.h);
  cairo_clip(cr);
  for (const XBand& b : p.xbands) {
    if (!m.ok(b.x0, 1) || !m.ok(b.x1, 1)) continue;
    set_color(cr, b.color);
    cairo_rectangle(cr, m.fx(b.x0), m.y0, m.fx(b.x1) - m.fx(b.x0), m.h);
    cairo_fill(cr);
  }
  for (std::size_t k = 0; k < p.hlines.size(); ++k) {
    const HLine& hl = p.hlines[k];
    if (!shown[k] || !m.ok(m.xr.lo, hl.y)) continue;
    set_color(cr, hl.color);
    set_style(cr, hl.style, 1.2);
    cairo_move_to(cr, m.x0, m.fy(hl.y));
    cairo_line_to(cr, m.x0 + m.w, m.fy(hl.y));
    cairo_stroke(cr);
  }
  for (const Series& s : p.series) draw_series(cr, s, m, &l->occ);
  font(cr, kTickFont);
  for (const PlacedLabel& q : l->labels) {
    set_color(cr, q.color);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    cairo_move_to(cr, q.box.x, q.box.y + fe.ascent);
    cairo_show_text(cr, q.text.c_str());
    out->info.labels.push_back(q.box);
  }
  cairo_restore(cr);
}

// Frame, ticks and their labels, axis labels.
void draw_xy_axes(cairo_t* cr, const XyPanel& p, Rect area, const Mapper& m,
                  const std::vector<double>& xt, const std::vector<double>& yt, bool time_x) {
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, m.x0, m.y0, m.w, m.h);
  cairo_stroke(cr);
  font(cr, kTickFont);
  for (double v : xt) {
    cairo_move_to(cr, m.fx(v), m.y0 + m.h);
    cairo_line_to(cr, m.fx(v), m.y0 + m.h + 4);
    cairo_stroke(cr);
    const std::string lab = time_x ? clock_label(*p.x.time, v, xstep)
                                   : tick_label(v, p.x.scale == Scale::kLog ? v : xstep);
    // centred under the tick, moved in where it would leave the panel
    const double half = text_width(cr, lab) / 2;
    text(cr,
         std::clamp(m.fx(v), area.x + half + 2,
                    std::max(area.x + half + 2, area.x + area.w - half - 2)),
         m.y0 + m.h + 7, lab, 0.5, 0.0);
  }
  for (double v : yt) {
    cairo_move_to(cr, m.x0 - 4, m.fy(v));
    cairo_line_to(cr, m.x0, m.fy(v));
    cairo_stroke(cr);
    text(cr, m.x0 - 7, m.fy(v), tick_label(v, p.y.scale == Scale::kLog ? v : ystep), 1.0, 0.5);
  }
  font(cr, kLabelFont);
  const std::string xlabel = time_x ? time_axis_label(*p.x.time) : p.x.label;
  if (!xlabel.empty()) text(cr, m.x0 + m.w / 2, m.y0 + m.h + 26, xlabel, 0.5, 0.0);
  if (!p.y.label.empty()) text_vertical(cr, area.x + 14, m.y0 + m.h / 2, p.y.label);
}

void draw_xy(cairo_t* cr, const XyPanel& p, Rect area, bool legends, PanelOut* out) {
  const Fitted title = fit_text(cr, p.title, area.w - 12, kTitleFont, true);
  double top = p.title.empty() ? 12 : 8 + title.height() + 8;
  const XyData d = xy_data(p);
  const std::vector<LegendEntry> le = entries_of(p);
  const bool want_legend = !le.empty() && p.legend != Legend::kNone && p.legend != Legend::kFigure;
  if (p.legend == Legend::kFigure) out->figure_entries = le;
  LegendLayout box = legend_layout(cr, le, 1);
  Rect legend_rect;
  bool strip = false;
  const bool time_x = p.x.time.has_value() && p.x.scale == Scale::kLinear;

  XyLayout l = lay_out_xy(cr, p, area, top, d);
  if (want_legend) {
    const Rect plot{l.m.x0, l.m.y0, l.m.w, l.m.h};
    std::optional<Rect> spot;
    if (p.legend == Legend::kAuto) spot = free_spot(l.occ, plot, box.w, box.h, {});
    else spot = corner_box(p.legend, box, plot);
    if (spot) {
      legend_rect = *spot;
    } else {
      // No free place inside: a strip above the plot area, in as many columns as fit.
      strip = true;
      box = legend_fit(cr, le, l.m.w);
      top += box.h + 6;
      l = lay_out_xy(cr, p, area, top, d);
      legend_rect = Rect{l.m.x0 + (l.m.w - box.w) / 2, l.m.y0 - box.h - 6, box.w, box.h};
    }
  }
  const Mapper& m = l.m;

  out->info.area = area;
  out->info.plot = Rect{m.x0, m.y0, m.w, m.h};
  out->info.title = draw_fitted(cr, title, m.x0 + m.w / 2, area.y + 6);
  out->info.legend = legend_rect;
  out->info.data_colors = colors_of(p);

  const std::vector<double> xt = time_x ? time_ticks(*p.x.time, m.xr.lo, m.xr.hi)
                                 : p.x.scale == Scale::kLog ? log_ticks(m.xr.lo, m.xr.hi)
                                                            : linear_ticks(m.xr.lo, m.xr.hi);
  const std::vector<double> yt = p.y.scale == Scale::kLog ? log_ticks(m.yr.lo, m.yr.hi)
                                                          : linear_ticks(m.yr.lo, m.yr.hi);
  draw_xy_grid(cr, p, m, xt, yt);
  draw_xy_data(cr, p, d.shown, &l, out);
  draw_xy_axes(cr, p, area, m, xt, yt, time_x);
  if (want_legend && legends) draw_legend_at(cr, le, box, legend_rect.x, legend_rect.y, !strip);
}

// ---- sky panel --------------------------------------------------------------------------------

struct Sky {
  double cx, cy, R;
  [[nodiscard]] double r(double el) const { return R * (90.0 - el) / 90.0; }
  [[nodiscard]] double X(double az, double el) const { return cx + r(el) * std::sin(az * kDeg); }
  [[nodiscard]] double Y(double az, double el) const { return cy - r(el) * std::cos(az * kDeg); }
};

// The disc and its grid: elevation circles every 15 deg (labelled every 30), azimuth spokes
// every 30 deg.
void draw_sky_grid(cairo_t* cr, const Sky& s) {
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_arc(cr, s.cx, s.cy, s.R, 0, 2 * kPi);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill(cr);
  cairo_set_line_width(cr, 0.8);
  for (int el = 15; el < 90; el += 15) {
    cairo_set_source_rgb(cr, el % 30 == 0 ? 0.80 : 0.90, el % 30 == 0 ? 0.80 : 0.90,
                         el % 30 == 0 ? 0.80 : 0.90);
    cairo_new_sub_path(cr);
    cairo_arc(cr, s.cx, s.cy, s.r(el), 0, 2 * kPi);
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
  for (int az = 0; az < 360; az += 30) {
    cairo_move_to(cr, s.cx, s.cy);
    cairo_line_to(cr, s.X(az, 0), s.Y(az, 0));
  }
  cairo_stroke(cr);
}

// The paths, clipped to the disc: filled areas first, then lines, whose ink above the horizon
// is marked (for the marker labels and the legend).
void draw_sky_paths(cairo_t* cr, const SkyPanel& p, const Sky& s, Occupancy* occ) {
  cairo_save(cr);
  cairo_arc(cr, s.cx, s.cy, s.R, 0, 2 * kPi);
  cairo_clip(cr);
  for (int pass = 0; pass < 2; ++pass) {
    for (const SkyPath& path : p.paths) {
      if (path.fill != (pass == 0)) continue;
      const std::size_t n = std::min(path.az_deg.size(), path.el_deg.size());
      bool pen = false;
      double px = 0, py = 0;
      cairo_new_path(cr);
      for (std::size_t i = 0; i < n; ++i) {
        const double az = path.az_deg[i];
        // Below -90 the mapping folds over; clamp (the rim clips everything below 0 anyway).
        const double el = std::max(path.el_deg[i], -60.0);
        if (!std::isfinite(az) || !std::isfinite(el)) {
          pen = false;
          continue;
        }
        const double X = s.X(az, el), Y = s.Y(az, el);
        if (pen) cairo_line_to(cr, X, Y);
        else cairo_move_to(cr, X, Y);
        if (pen && !path.fill && el >= 0) occ->mark_segment(px, py, X, Y, path.width / 2 + 1);
        px = X;
        py = Y;
        pen = true;
      }
      set_color(cr, path.color);
      if (path.fill) {
        cairo_close_path(cr);
        cairo_fill(cr);
      } else {
        set_style(cr, path.style, path.width);
        cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
        cairo_stroke(cr);
      }
    }
  }
  cairo_restore(cr);
}

// The rim, the azimuth labels around it (N, E, S, W at the cardinal points) and the elevation
// labels on the north spoke; returns their boxes.
std::vector<Rect> draw_sky_rim(cairo_t* cr, const Sky& s) {
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.2);
  cairo_new_sub_path(cr);
  cairo_arc(cr, s.cx, s.cy, s.R, 0, 2 * kPi);
  cairo_stroke(cr);
  std::vector<Rect> texts;
  for (int az = 0; az < 360; az += 30) {
    const double x = s.cx + (s.R + 14) * std::sin(az * kDeg);
    const double y = s.cy - (s.R + 14) * std::cos(az * kDeg);
    // (built, not assigned: GCC 12 -Wrestrict misfires on that)
    const std::string lab = az % 90 == 0 ? std::string(1, "NESW"[az / 90]) : fmt::format("{}", az);
    font(cr, az % 90 == 0 ? kLabelFont : kTickFont, az % 90 == 0);
    texts.push_back(text(cr, x, y, lab, 0.5, 0.5));
  }
  font(cr, kTickFont);
  cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
  for (int el = 30; el < 90; el += 30)
    texts.push_back(text(cr, s.cx + 3, s.cy - s.r(el) - 2, fmt::format("{}°", el), 0.0, 1.0));
  texts.push_back(text(cr, s.cx + 3, s.cy - s.R - 2 + s.R, "90°", 0.0, 1.0));
  return texts;
}

// The arrows, each at its place in the local directions of the plot there: increasing azimuth
// is clockwise (d/daz of the place, (cos az, sin az) on the page), increasing elevation is
// towards the centre ((-sin az, cos az)); both unit vectors, so the page length is the scale
// times the displacement's size. Their ink is marked; each is reported.
void draw_sky_arrows(cairo_t* cr, const SkyPanel& p, const Sky& s, Occupancy* occ, PanelOut* out) {
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const SkyArrows& set : p.arrows) {
    for (const SkyArrow& a : set.arrows) {
      if (!std::isfinite(a.az_deg) || !std::isfinite(a.el_deg) || !std::isfinite(a.d_across_deg) ||
          !std::isfinite(a.d_el_deg) || a.el_deg < -1e-9)
        continue;
      const double x0 = s.X(a.az_deg, a.el_deg), y0 = s.Y(a.az_deg, a.el_deg);
      const double sa = std::sin(a.az_deg * kDeg), ca = std::cos(a.az_deg * kDeg);
      const double x1 = x0 + set.scale * (a.d_across_deg * ca - a.d_el_deg * sa);
      const double y1 = y0 + set.scale * (a.d_across_deg * sa + a.d_el_deg * ca);
      cairo_new_path(cr);
      arrow_path(cr, x0, y0, x1, y1, set.width);
      set_color(cr, set.color);
      cairo_set_line_width(cr, set.width);
      cairo_stroke(cr);
      occ->mark_segment(x0, y0, x1, y1, set.width / 2 + 2);
      out->info.arrows.push_back({x0, y0, x1, y1});
    }
  }
}

bool on_sky(const SkyMarker& mk) {
  return std::isfinite(mk.az_deg) && std::isfinite(mk.el_deg) && mk.el_deg >= -1e-9;
}

void draw_sky_markers(cairo_t* cr, const SkyPanel& p, const Sky& s, Occupancy* occ) {
  for (const SkyMarker& mk : p.markers) {
    if (!on_sky(mk)) continue;
    const double x = s.X(mk.az_deg, mk.el_deg), y = s.Y(mk.az_deg, mk.el_deg);
    cairo_new_sub_path(cr);
    cairo_arc(cr, x, y, mk.radius, 0, 2 * kPi);
    set_color(cr, mk.color);
    if (mk.filled) cairo_fill_preserve(cr);
    cairo_set_line_width(cr, 1.2);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_stroke(cr);
    occ->mark_disc(x, y, mk.radius + 1);
  }
}

// Marker labels: beside the marker, on the side that covers no path, no other label (`texts`,
// which each label joins).
void label_sky_markers(cairo_t* cr, const SkyPanel& p, const Sky& s, const Occupancy& occ,
                       std::vector<Rect>* texts, PanelOut* out) {
  font(cr, kTickFont);
  for (const SkyMarker& mk : p.markers) {
    if (mk.label.empty() || !on_sky(mk)) continue;
    const double x = s.X(mk.az_deg, mk.el_deg), y = s.Y(mk.az_deg, mk.el_deg);
    const double dx = x - s.cx, dy = y - s.cy, d = mk.radius + 4;
    const bool right = dx >= 0;
    std::vector<Rect> cands = {
        text_rect(cr, x + (right ? d : -d), y + (dy >= 0 ? 6 : -6), mk.label, right ? 0.0 : 1.0,
                  0.5),
        text_rect(cr, x + (right ? -d : d), y, mk.label, right ? 1.0 : 0.0, 0.5),
        text_rect(cr, x, y - d, mk.label, 0.5, 1.0),
        text_rect(cr, x, y + d, mk.label, 0.5, 0.0),
        text_rect(cr, x + (right ? d : -d), y + (dy >= 0 ? -8 : 8), mk.label, right ? 0.0 : 1.0,
                  0.5),
        text_rect(cr, x + (right ? -d : d), y + (dy >= 0 ? -10 : 10), mk.label, right ? 1.0 : 0.0,
                  0.5),
    };
    std::size_t best = 0, best_n = SIZE_MAX;
    for (std::size_t c = 0; c < cands.size(); ++c) {
      bool hit = false;
      for (const Rect& t : *texts) hit = hit || t.intersects(cands[c]);
      const std::size_t n = (hit ? 100000 : 0) + occ.count(cands[c]);
      if (n < best_n) {
        best_n = n;
        best = c;
      }
    }
    const Rect r = cands[best];
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    cairo_move_to(cr, r.x, r.y + fe.ascent);
    cairo_show_text(cr, mk.label.c_str());
    texts->push_back(r);
    out->info.labels.push_back(r);
  }
}

void draw_sky(cairo_t* cr, const SkyPanel& p, Rect area, bool legends, PanelOut* out) {
  const double rx = area.x, ry = area.y, rw = area.w, rh = area.h;
  const Fitted title = fit_text(cr, p.title, rw - 12, kTitleFont, true);
  const double top = p.title.empty() ? 10 : 8 + title.height() + 8;
  const double avail = std::min(rw, rh - top) - 2 * 30;
  const Sky s{rx + rw / 2, ry + top + (rh - top) / 2, avail / 2};
  out->info.area = area;
  out->info.plot = Rect{s.cx - s.R, s.cy - s.R, 2 * s.R, 2 * s.R};
  out->info.title = draw_fitted(cr, title, rx + rw / 2, ry + 6);
  out->info.data_colors = colors_of(p);

  draw_sky_grid(cr, s);
  Occupancy occ(area);
  draw_sky_paths(cr, p, s, &occ);
  std::vector<Rect> texts = draw_sky_rim(cr,
                                         s);  // every label so far: the marker labels avoid them
  draw_sky_arrows(cr, p, s, &occ, out);
  draw_sky_markers(cr, p, s, &occ);
  label_sky_markers(cr, p, s, occ, &texts, out);

  const std::vector<LegendEntry> le = entries_of(p);
  if (p.legend == Legend::kFigure) {
    out->figure_entries = le;
    return;
  }
  if (le.empty() || p.legend == Legend::kNone) return;
  // The legend sits in a corner of the panel's rectangle (outside the circle where there is
  // room); kAuto: the free spot nearest a corner.
  const LegendLayout box = legend_layout(cr, le, 1);
  const Rect below{rx, ry + top, rw, rh - top};
  for (const Rect& t : texts) occ.mark_rect(t);
  occ.mark_disc(s.cx, s.cy, 0);  // (the circle's inside counts through its paths only)
  std::optional<Rect> spot;
  if (p.legend == Legend::kAuto) spot = free_spot(occ, below, box.w, box.h, {});
  const Rect r = spot ? *spot
                      : corner_box(p.legend == Legend::kAuto ? Legend::kBottomRight : p.legend, box,
                                   below);
  out->info.legend = r;
  if (legends) draw_legend_at(cr, le, box, r.x, r.y, true);
}

// ---- page -------------------------------------------------------------------------------------

void draw_figure(cairo_t* cr, const Figure& fig, bool legends, RenderInfo* info) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  // The header: the title fitted to the page's width, then the figure legend (if any panel
  // asks for one); the panels share the body below it.
  const Fitted title = fit_text(cr, fig.title, fig.width - 24, kTitleFont + 1, true);
  std::vector<LegendEntry> fig_entries;
  std::vector<Color> fig_colors;
  for (const PlacedPanel& pp : fig.panels) {
    std::vector<LegendEntry> le;
    if (const auto* xy = std::get_if<XyPanel>(&pp.panel);
        xy != nullptr && xy->legend == Legend::kFigure) {
      le = entries_of(*xy);
      const auto c = colors_of(*xy);
      fig_colors.insert(fig_colors.end(), c.begin(), c.end());
    } else if (const auto* sky = std::get_if<SkyPanel>(&pp.panel);
               sky != nullptr && sky->legend == Legend::kFigure) {
      le = entries_of(*sky);
    }
    for (const LegendEntry& e : le) {
      bool dup = false;
      for (const LegendEntry& f : fig_entries) dup = dup || f.label == e.label;
      if (!dup) fig_entries.push_back(e);
    }
  }
  double header = title.lines.empty() ? 0.0 : 8 + title.height() + 4;
  LegendLayout fig_box;
  Rect fig_legend;
  if (!fig_entries.empty()) {
    fig_box = legend_fit(cr, fig_entries, fig.width - 40);
    fig_legend = Rect{(fig.width - fig_box.w) / 2, header + 2, fig_box.w, fig_box.h};
    header += fig_box.h + 6;
  }
  RenderInfo local;
  RenderInfo& ri = info != nullptr ? *info : local;
  ri = RenderInfo{};
  ri.title = draw_fitted(cr, title, fig.width / 2, 8);
  ri.figure_legend = fig_legend;
  ri.figure_legend_colors = fig_colors;
  if (!fig_entries.empty() && legends)
    draw_legend_at(cr, fig_entries, fig_box, fig_legend.x, fig_legend.y, false);
  const double body = fig.height - header;
  for (const PlacedPanel& pp : fig.panels) {
    const Rect area{pp.x * fig.width, header + pp.y * body, pp.w * fig.width, pp.h * body};
    PanelOut po;
    cairo_save(cr);
    if (const auto* xy = std::get_if<XyPanel>(&pp.panel)) draw_xy(cr, *xy, area, legends, &po);
    else draw_sky(cr, std::get<SkyPanel>(pp.panel), area, legends, &po);
    cairo_restore(cr);
    ri.panels.push_back(std::move(po.info));
  }
}

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

void check(cairo_status_t st, const char* what) {
  if (st != CAIRO_STATUS_SUCCESS)
    throw RuntimeError(fmt::format("plot: {}: {}", what, cairo_status_to_string(st)));
}

}  // namespace

Color palette(std::size_t i) {
  static constexpr Color kColors[] = {
      {0.00, 0.45, 0.70, 1}, {0.90, 0.62, 0.00, 1}, {0.00, 0.62, 0.45, 1}, {0.80, 0.47, 0.65, 1},
      {0.34, 0.71, 0.91, 1}, {0.84, 0.37, 0.00, 1}, {0.60, 0.60, 0.20, 1}, {0.30, 0.30, 0.30, 1},
  };
  return kColors[i % (sizeof kColors / sizeof kColors[0])];
}

void Figure::add_cell(Panel panel, int rows, int cols, int row, int col, int row_span, int col_span,
                      double left, double right) {
  const double cw = (right - left) / cols, ch = 1.0 / rows;
  panels.push_back(
      PlacedPanel{left + cw * col, ch * row, cw * col_span, ch * row_span, std::move(panel)});
}

Format format_for_path(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "png") return Format::kPng;
  if (ext == "svg") return Format::kSvg;
  if (ext == "pdf") return Format::kPdf;
  throw InputError(fmt::format("{}: plot format by extension: .png, .svg or .pdf", path));
}

std::vector<std::uint8_t> render_bytes(const Figure& fig, Format format, RenderInfo* info,
                                       RenderOptions options) {
  if (!(fig.width >= 100 && fig.width <= 10000 && fig.height >= 100 && fig.height <= 10000))
    throw InputError(
        fmt::format("plot: page size {} x {} outside 100..10000", fig.width, fig.height));
  std::vector<std::uint8_t> out;
  cairo_surface_t* surf = nullptr;
  switch (format) {
    case Format::kPng:
      surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(fig.width),
                                        static_cast<int>(fig.height));
      break;
    case Format::kSvg:
      surf = cairo_svg_surface_create_for_stream(append, &out, fig.width, fig.height);
      break;
    case Format::kPdf:
      surf = cairo_pdf_surface_create_for_stream(append, &out, fig.width, fig.height);
      break;
  }
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> sp(surf,
                                                                        cairo_surface_destroy);
  check(cairo_surface_status(surf), "surface");
  cairo_t* cr = cairo_create(surf);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cp(cr, cairo_destroy);
  check(cairo_status(cr), "context");
  draw_figure(cr, fig, options.legends, info);
  check(cairo_status(cr), "drawing");
  cp.reset();
  if (format == Format::kPng) {
    check(cairo_surface_write_to_png_stream(surf, append, &out), "PNG");
  } else {
    cairo_surface_finish(surf);
    check(cairo_surface_status(surf), "finish");
  }
  return out;
}

void render_file(const Figure& fig, const std::string& path) {
  const std::vector<std::uint8_t> bytes = render_bytes(fig, format_for_path(path));
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw InputError(path + ": cannot create");
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) throw RuntimeError(path + ": write error");
}

SkyPath sky_circle(double az_deg, double el_deg, double radius_deg, Color color,
                   std::string label) {
  // Centre direction c and two unit vectors u, v perpendicular to it (ENU).
  const double ca = std::cos(az_deg * kDeg), sa = std::sin(az_deg * kDeg);
  const double ce = std::cos(el_deg * kDeg), se = std::sin(el_deg * kDeg);
  const double c[3] = {ce * sa, ce * ca, se};
  const double u[3] = {ca, -sa, 0};              // horizontal, perpendicular to the azimuth
  const double v[3] = {-se * sa, -se * ca, ce};  // up along the vertical circle
  const double cr = std::cos(radius_deg * kDeg), sr = std::sin(radius_deg * kDeg);
  SkyPath p;
  p.label = std::move(label);
  p.color = color;
  p.fill = true;
  for (int k = 0; k <= 180; ++k) {
    const double t = 2 * kPi * k / 180;
    double d[3];
    for (int i = 0; i < 3; ++i) d[i] = cr * c[i] + sr * (std::cos(t) * u[i] + std::sin(t) * v[i]);
    double az = std::atan2(d[0], d[1]) / kDeg;
    if (az < 0) az += 360;
    p.az_deg.push_back(az);
    p.el_deg.push_back(std::asin(std::clamp(d[2], -1.0, 1.0)) / kDeg);
  }
  return p;
}

std::vector<double> linear_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return t;
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  // The finest 1 / 2 / 2.5 / 5 step that gives at most 1.5 x target intervals.
  for (double f : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = f * mag;
    if ((hi - lo) / step <= 1.5 * target) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + step * 1e-9; v += step)
    t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> t;
  if (!(hi > lo) || !(lo > 0)) return t;
  const int d0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  const int d1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  const bool dense = d1 - d0 < 3;
  for (int d = d0; d <= d1; ++d) {
    const double base = std::pow(10.0, d);
    for (double f : dense ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
      const double v = f * base;
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
    }
  }
  return t;
}

std::string tick_label(double v, double step) {
  if (v == 0) return "0";
  const double a = std::fabs(step);
  if (std::fabs(v) >= 1e5 || std::fabs(v) < 1e-4) return fmt::format("{:g}", v);
  int decimals = 0;
  if (a < 1) decimals = static_cast<int>(std::ceil(-std::log10(a) - 1e-9));
  // 2.5 x 10^k steps need one more digit.
  const double scaled = a * std::pow(10.0, decimals);
  if (std::fabs(scaled - std::nearbyint(scaled)) > 1e-6) ++decimals;
  return fmt::format("{:.{}f}", v, std::clamp(decimals, 0, 8));
}

std::vector<double> time_ticks(const TimeAxis& t, double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  static constexpr double kSteps[] = {1,   2,   5,    10,   15,   30,    60,    120,   300,
                                      600, 900, 1800, 3600, 7200, 10800, 21600, 43200, 86400};
  double step = kSteps[std::size(kSteps) - 1];
  for (double st : kSteps) {
    if ((hi - lo) / st <= 1.4 * std::max(target, 1)) {
      step = st;
      break;
    }
  }
  if ((hi - lo) / step > 1.4 * std::max(target, 1))
    step = std::ceil((hi - lo) / (86400.0 * target)) * 86400.0;
  // round local clock times: multiples of the step in the zone's seconds of the day
  const auto step_us = static_cast<std::int64_t>(step * 1e6);
  const std::int64_t first = floor_div(local_us(t, lo) + step_us - 1, step_us) * step_us;
  const std::int64_t shift = t.epoch_unix_us +
                             static_cast<std::int64_t>(t.zone.utc_offset_s) * 1'000'000;
  for (std::int64_t u = first;
       static_cast<double>(u - shift) * 1e-6 <= hi + 1e-9 && out.size() < 1000; u += step_us)
    out.push_back(static_cast<double>(u - shift) * 1e-6);
  return out;
}

std::string clock_label(const TimeAxis& t, double s, double step_s) {
  const std::int64_t secs = floor_div(local_us(t, s) + 500'000, 1'000'000);
  const std::int64_t day = floor_div(secs, 86400), sod = secs - day * 86400;
  const int h = static_cast<int>(sod / 3600), mi = static_cast<int>(sod % 3600 / 60),
            se = static_cast<int>(sod % 60);
  if (step_s >= 60) return fmt::format("{:02}:{:02}", h, mi);
  return fmt::format("{:02}:{:02}:{:02}", h, mi, se);
}

std::string time_axis_label(const TimeAxis& t) {
  // the civil date of the epoch in the zone (core's calendar: local time as a POSIX-style count)
  const CivilTime c = to_civil(Instant{local_us(t, 0)});
  std::string zone = t.zone.name.empty() ? "UTC" : t.zone.name;
  if (t.zone.utc_offset_s != 0 || zone != "UTC") {
    const int off = t.zone.utc_offset_s, a = off < 0 ? -off : off;
    zone += fmt::format(", UTC{}{:02}:{:02}", off < 0 ? '-' : '+', a / 3600, a % 3600 / 60);
  }
  return fmt::format("time ({}, {:04}-{:02}-{:02})", zone, c.year, c.month, c.day);
}

}  // namespace lazo::host::plot
