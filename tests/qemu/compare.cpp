// lazo_qemu_compare HOST_OUT QEMU_OUT: compares two outputs of lazo_numerics line by line.
// Both must have the same lines with the same tags and integer fields; doubles (16 hex digits,
// the IEEE bits) may differ by the tolerance of their tag:
//   sv  t status r(km) x3 v(km/s) x3     |dr| <= 1e-6 km, |dv| <= 1e-9 km/s, t and status exact
//   ae  unix_s az el range               |daz|, |del| <= 1e-6 deg, |drange| <= 1e-6 km
//   ev / axis / events / sat / init      exact
//   pass / kf / win / pb                 exact (on-board plan: instants, keyframes, bytes)
// Prints the largest difference per tag; exit 0 when within tolerance, 1 otherwise, 2 on
// unreadable input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

bool hex_double(const std::string& s, double* out) {
  if (s.size() != 16) return false;
  std::uint64_t bits = 0;
  for (char c : s) {
    int d = 0;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else return false;
    bits = (bits << 4) | static_cast<std::uint64_t>(d);
  }
  std::memcpy(out, &bits, sizeof *out);
  return true;
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  std::string s;
  while (in >> s) w.push_back(s);
  return w;
}

// Field kinds per tag: 'x' exact text, 'p' position-like (km or deg, 1e-6), 'v' velocity.
const std::map<std::string, std::string> kLayout = {
    {"sv", "xxxpppvvv"}, {"ae", "xxppp"}, {"ev", "xxxx"}, {"axis", "xxxxxxp"},
    {"events", "xx"},    {"sat", "xx"},   {"init", "xx"}, {"pass", "xxxxx"},
    {"kf", "xxxxxx"},    {"win", "xxx"},  {"pb", "xxx"},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: lazo_qemu_compare HOST_OUT QEMU_OUT\n");
    return 2;
  }
  std::ifstream a(argv[1]);
  std::ifstream b(argv[2]);
  if (!a || !b) {
    std::fprintf(stderr, "lazo_qemu_compare: cannot read %s\n", !a ? argv[1] : argv[2]);
    return 2;
  }
  std::map<std::string, double> max_diff;
  std::map<std::string, std::size_t> count;
  std::string la;
  std::string lb;
  std::size_t line = 0;
  int bad = 0;
  for (;;) {
    const bool ga = static_cast<bool>(std::getline(a, la));
    const bool gb = static_cast<bool>(std::getline(b, lb));
    ++line;
    if (!ga && !gb) break;
    if (ga != gb) {
      std::fprintf(stderr, "line %zu: %s ends first\n", line, ga ? "QEMU output" : "host output");
      return 1;
    }
    const auto wa = words(la);
    const auto wb = words(lb);
    const auto layout = wa.empty() ? kLayout.end() : kLayout.find(wa[0]);
    if (layout == kLayout.end() || wa.size() != layout->second.size() || wb.size() != wa.size()) {
      std::fprintf(stderr, "line %zu: unexpected or mismatched lines:\n  host: %s\n  qemu: %s\n",
                   line, la.c_str(), lb.c_str());
      return 1;
    }
    const std::string& tag = wa[0];
    ++count[tag];
    for (std::size_t k = 0; k < wa.size(); ++k) {
      const char kind = layout->second[k];
      if (kind == 'x') {
        if (wa[k] != wb[k]) {
          if (bad++ < 10) {
            std::fprintf(stderr, "line %zu field %zu differs:\n  host: %s\n  qemu: %s\n", line, k,
                         la.c_str(), lb.c_str());
          }
        }
        continue;
      }
      double x = 0;
      double y = 0;
      if (!hex_double(wa[k], &x) || !hex_double(wb[k], &y)) {
        std::fprintf(stderr, "line %zu field %zu: not a hex double\n", line, k);
        return 2;
      }
      const double d = (std::isnan(x) && std::isnan(y)) ? 0.0 : std::fabs(x - y);
      const double tol = kind == 'v' ? 1e-9 : 1e-6;
      const std::string key = tag + (kind == 'v' ? ".v" : ".p");
      if (!(d <= max_diff[key]))
        max_diff[key] = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
      if (!(d <= tol)) {
        if (bad++ < 10) {
          std::fprintf(stderr, "line %zu field %zu: |%.17g - %.17g| = %.3g > %g\n", line, k, x, y,
                       d, tol);
        }
      }
    }
  }
  for (const auto& [tag, n] : count) std::printf("%s: %zu lines\n", tag.c_str(), n);
  for (const auto& [key, d] : max_diff) std::printf("max |host - qemu| %s: %.3g\n", key.c_str(), d);
  if (bad > 0) {
    std::printf("%d differences beyond tolerance\n", bad);
    return 1;
  }
  std::printf("host and QEMU agree within tolerance\n");
  return 0;
}
