// Checks of rendered PNG files for the plot tests (tests/host/test_plot.cpp, the CLI --plot
// tests): the signature and IHDR size, and how many pixels have a given colour (read back with
// cairo), which tells a figure with its data drawn from an empty frame; and expect_readable, the
// layout check every figure's test runs: the titles fit in the image and no legend
// covers data, from the renderer's rectangles (plot::RenderInfo) and the pixels.
#pragma once

#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "lazo/host/plot/plot.hpp"

namespace lazo::test {

inline unsigned png_be32(const std::vector<std::uint8_t>& d, std::size_t o) {
  return (static_cast<unsigned>(d[o]) << 24) | (static_cast<unsigned>(d[o + 1]) << 16) |
         (static_cast<unsigned>(d[o + 2]) << 8) | static_cast<unsigned>(d[o + 3]);
}

inline std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

inline void expect_png(const std::vector<std::uint8_t>& d, unsigned w, unsigned h) {
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  ASSERT_GT(d.size(), 33u);
  EXPECT_EQ(std::memcmp(d.data(), sig, 8), 0);
  EXPECT_EQ(std::memcmp(d.data() + 12, "IHDR", 4), 0);
  EXPECT_EQ(png_be32(d, 16), w);
  EXPECT_EQ(png_be32(d, 20), h);
}

struct PngReader {
  const std::vector<std::uint8_t>* d;
  std::size_t at = 0;
};
inline cairo_status_t png_read(void* closure, unsigned char* data, unsigned int length) {
  auto* r = static_cast<PngReader*>(closure);
  if (r->at + length > r->d->size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, r->d->data() + r->at, length);
  r->at += length;
  return CAIRO_STATUS_SUCCESS;
}

// Pixels of the PNG within `tol` (0..255 per channel) of colour c (its alpha ignored).
inline std::size_t count_colour(const std::vector<std::uint8_t>& png, host::plot::Color c,
                                int tol = 12) {
  PngReader rd{&png};
  cairo_surface_t* s = cairo_image_surface_create_from_png_stream(png_read, &rd);
  EXPECT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS);
  cairo_surface_flush(s);
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* px = cairo_image_surface_get_data(s);
  const int R = static_cast<int>(std::lround(c.r * 255)),
            G = static_cast<int>(std::lround(c.g * 255)),
            B = static_cast<int>(std::lround(c.b * 255));
  std::size_t n = 0;
  for (int y = 0; y < h && px != nullptr; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(px + static_cast<std::ptrdiff_t>(y) *
                                                                      stride);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t v = row[x];
      const int r = static_cast<int>((v >> 16) & 0xff), g = static_cast<int>((v >> 8) & 0xff),
                b = static_cast<int>(v & 0xff);
      if (std::abs(r - R) <= tol && std::abs(g - G) <= tol && std::abs(b - B) <= tol) ++n;
    }
  }
  cairo_surface_destroy(s);
  return n;
}

// A colour of alpha a drawn on white, as it appears in the PNG.
inline host::plot::Color on_white(host::plot::Color c, double a) {
  return {1 - a * (1 - c.r), 1 - a * (1 - c.g), 1 - a * (1 - c.b), 1};
}

// A PNG decoded to 0xAARRGGBB pixels.
struct Image {
  int w = 0, h = 0;
  std::vector<std::uint32_t> px;
  [[nodiscard]] std::uint32_t at(int x, int y) const {
    return px[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
              static_cast<std::size_t>(x)];
  }
};
inline Image decode_png(const std::vector<std::uint8_t>& png) {
  PngReader rd{&png};
  cairo_surface_t* s = cairo_image_surface_create_from_png_stream(png_read, &rd);
  Image img;
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(s);
    img.w = cairo_image_surface_get_width(s);
    img.h = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    img.px.resize(static_cast<std::size_t>(img.w) * static_cast<std::size_t>(img.h));
    for (int y = 0; y < img.h; ++y)
      std::memcpy(&img.px[static_cast<std::size_t>(y) * static_cast<std::size_t>(img.w)],
                  data + static_cast<std::ptrdiff_t>(y) * stride,
                  static_cast<std::size_t>(img.w) * 4);
  }
  cairo_surface_destroy(s);
  return img;
}

// Pixels inside r (clipped to the image) within tol of colour c, or (c == nullptr) dark ones
// (every channel below 100: text, frames).
inline std::size_t count_in(const Image& img, host::plot::Rect r, const host::plot::Color* c,
                            int tol = 10) {
  const int x0 = std::max(0, static_cast<int>(std::floor(r.x))),
            x1 = std::min(img.w, static_cast<int>(std::ceil(r.x + r.w)));
  const int y0 = std::max(0, static_cast<int>(std::floor(r.y))),
            y1 = std::min(img.h, static_cast<int>(std::ceil(r.y + r.h)));
  std::size_t n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const std::uint32_t v = img.at(x, y);
      const int R = static_cast<int>((v >> 16) & 0xff), G = static_cast<int>((v >> 8) & 0xff),
                B = static_cast<int>(v & 0xff);
      if (c == nullptr) {
        n += R < 100 && G < 100 && B < 100;
      } else {
        n += std::abs(R - static_cast<int>(std::lround(c->r * 255))) <= tol &&
             std::abs(G - static_cast<int>(std::lround(c->g * 255))) <= tol &&
             std::abs(B - static_cast<int>(std::lround(c->b * 255))) <= tol;
      }
    }
  }
  return n;
}

// Dark pixels (text, frames) in the two columns at the image's left and right sides: a title or
// label wider than its room is cut there. 0 for a figure whose texts fit.
inline std::size_t dark_on_the_sides(const std::vector<std::uint8_t>& png) {
  const Image img = decode_png(png);
  const double w = img.w, h = img.h;
  return count_in(img, host::plot::Rect{0, 0, 2, h}, nullptr) +
         count_in(img, host::plot::Rect{w - 2, 0, 2, h}, nullptr);
}

// Renders fig to PNG and checks it can be read:
//  * the figure title's measured extent is inside the image (2 units from the sides), and no
//    dark pixel of the header (the title's rows) touches the image's left or right edge: a
//    title wider than the page is cut there (nor any other dark pixel: a tick label cut);
//  * each panel title lies inside its panel and the image, and no two labels of a panel overlap;
//  * each legend box is inside the image, overlaps no title, label or other legend, and --
//    from the pixels of the same figure rendered with the legends left out -- covers no pixel
//    of any data colour of its panel (for the figure legend: of every panel that feeds it).
// Returns the PNG (with legends) for further checks.
inline std::vector<std::uint8_t> expect_readable(const host::plot::Figure& fig,
                                                 const std::string& what) {
  using host::plot::Rect;
  host::plot::RenderInfo info, bare_info;
  const std::vector<std::uint8_t> png = host::plot::render_bytes(fig, host::plot::Format::kPng,
                                                                 &info);
  const std::vector<std::uint8_t> bare = host::plot::render_bytes(fig, host::plot::Format::kPng,
                                                                  &bare_info, {false});
  const Image img = decode_png(png), no_legend = decode_png(bare);
  EXPECT_GT(img.w, 0) << what;
  if (img.w == 0) return png;
  const Rect page{0, 0, static_cast<double>(img.w), static_cast<double>(img.h)};
  const Rect inner{2, 0, page.w - 4, page.h};
  if (!fig.title.empty()) {
    EXPECT_FALSE(info.title.empty()) << what;
    EXPECT_TRUE(info.title.inside(inner)) << what << ": title ink x " << info.title.x << " .. "
                                          << info.title.x + info.title.w << " of " << img.w;
    const double rows = info.title.y + info.title.h + 2;
    EXPECT_EQ(count_in(img, Rect{0, 0, 2, rows}, nullptr), 0u)
        << what << ": the title touches the left edge";
    EXPECT_EQ(count_in(img, Rect{page.w - 2, 0, 2, rows}, nullptr), 0u)
        << what << ": the title touches the right edge";
  }
  // Nor any other text (tick labels, axis labels): nothing dark on the image's sides.
  EXPECT_EQ(count_in(img, Rect{0, 0, 2, page.h}, nullptr) +
                count_in(img, Rect{page.w - 2, 0, 2, page.h}, nullptr),
            0u)
      << what << ": something is cut at the image's left or right side";
  std::vector<Rect> texts;  // titles and labels: no legend may cover them
  if (!info.title.empty()) texts.push_back(info.title);
  for (const auto& p : info.panels) {
    if (!p.title.empty()) {
      texts.push_back(p.title);
      EXPECT_TRUE(p.title.inside(inner)) << what << ": a panel title leaves the image";
      EXPECT_TRUE(p.title.inside(Rect{p.area.x - 1, p.area.y - 1, p.area.w + 2, p.area.h + 2}))
          << what << ": a panel title leaves its panel (" << p.title.w << " wide in " << p.area.w
          << ")";
    }
    for (std::size_t i = 0; i < p.labels.size(); ++i) {
      EXPECT_TRUE(p.labels[i].inside(inner)) << what << ": a label leaves the image";
      for (std::size_t j = i + 1; j < p.labels.size(); ++j)
        EXPECT_FALSE(p.labels[i].intersects(p.labels[j])) << what << ": two labels overlap";
    }
    texts.insert(texts.end(), p.labels.begin(), p.labels.end());
  }
  std::vector<std::pair<Rect, std::vector<host::plot::Color>>> legends;
  if (!info.figure_legend.empty())
    legends.emplace_back(info.figure_legend, info.figure_legend_colors);
  for (const auto& p : info.panels)
    if (!p.legend.empty()) legends.emplace_back(p.legend, p.data_colors);
  for (std::size_t i = 0; i < legends.size(); ++i) {
    const Rect& r = legends[i].first;
    EXPECT_TRUE(r.inside(page)) << what << ": legend " << i << " leaves the image";
    for (const Rect& t : texts)
      EXPECT_FALSE(r.intersects(t)) << what << ": legend " << i << " covers a title or label";
    for (std::size_t j = i + 1; j < legends.size(); ++j)
      EXPECT_FALSE(r.intersects(legends[j].first)) << what << ": legends overlap";
    for (const host::plot::Color& c : legends[i].second) {
      const std::size_t n = count_in(no_legend, r, &c);
      EXPECT_EQ(n, 0u) << what << ": legend " << i << " at " << r.x << "," << r.y << " (" << r.w
                       << " x " << r.h << ") covers " << n << " px of data colour " << c.r << ","
                       << c.g << "," << c.b;
    }
  }
  return png;
}

}  // namespace lazo::test
