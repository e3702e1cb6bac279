// lazo native plan v2: round trips, an independent reader written from docs/formats.md (it
// does not call lazo's decoder), corruption (every byte flipped, every truncation), precise
// errors, sizes of a realistic 10-minute ISS pass, and the cubic Hermite interpolation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/sgp4_status.hpp"
#include "lazo/base/crc32.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/wire/plan_format.hpp"

namespace {

using namespace lazo;
using Bytes = std::vector<std::uint8_t>;

// ---- Plans ------------------------------------------------------------------------------------

PlanHeader sample_header() {
  PlanHeader h{};
  h.start = Instant::from_unix_ms(1'661'197'197'600);
  h.norad_id = 25544;
  h.elements_epoch = Instant::from_unix_us(1'661'196'766'085'000);
  h.station = Geodetic{-34.587353, -58.520116, 25.0};
  h.mount.type = MountType::kAzEl;
  h.mount.axis[1].min_deg = -5;
  h.mount.axis[1].max_deg = 95;
  h.mount.axis[1].direction = -1;
  h.mount.axis[1].gear_ratio = 3.5;
  h.mount.alignment.az_offset_deg = 0.25;
  h.mount.alignment.tilt_east_deg = -0.01;
  h.refraction = refraction_standard();
  h.dut1_s = -0.0123;
  h.time_bias_s = 0.004;
  return h;
}

struct Plan {
  PlanHeader header = sample_header();
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
  [[nodiscard]] PlanView view() const {
    return PlanView{header, kf.data(), kf.size(), win.empty() ? nullptr : win.data(), win.size()};
  }
};

Bytes encode(const Plan& p) {
  auto size = encoded_plan_size(p.view());
  EXPECT_TRUE(size.has_value());
  Bytes out(size.has_value() ? *size : 0);
  auto r = encode_plan(p.view(), out.data(), out.size());
  EXPECT_TRUE(r.has_value()) << (r.has_value() ? "" : to_string(r.error().code));
  if (r.has_value()) {
    EXPECT_EQ(*r, out.size());
  }
  return out;
}

struct Decoded {
  PlanView view{};
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
};
Result<PlanView, PlanFormatError> decode(const Bytes& b, Decoded* d, std::size_t kcap = 100000,
                                         std::size_t wcap = 1000) {
  d->kf.assign(kcap, Keyframe{});
  d->win.assign(wcap, EmissionWindow{});
  return decode_plan(b.data(), b.size(), d->kf.data(), kcap, d->win.data(), wcap);
}

// Random plan: random-walk positions, smooth-ish rates, mixed ms-aligned and odd time steps.
Plan random_plan(std::uint32_t seed, std::size_t n, std::size_t windows) {
  std::mt19937_64 rng(seed);
  Plan p;
  std::int64_t t = static_cast<std::int64_t>(rng() % 2'000'000) - 1'000'000;
  double pos[2] = {static_cast<double>(rng() % 20000) - 10000.0, static_cast<double>(rng() % 1600)};
  double rate[2] = {0, 0};
  for (std::size_t k = 0; k < n; ++k) {
    Keyframe f{};
    f.t_us = t;
    for (int a = 0; a < 2; ++a) {
      rate[a] += std::normal_distribution<double>(0, 5.0)(rng);
      // half the keyframes off the 1/256 grid (the encoder rounds them), half on it
      f.pos_usteps[a] = (k % 2 == 0) ? pos[a] : plan_quantise_position(pos[a]);
      f.rate_usteps_s[a] = static_cast<float>(rate[a]);
    }
    p.kf.push_back(f);
    const std::int64_t dt = (rng() % 3 == 0) ? 1 + static_cast<std::int64_t>(rng() % 9'000'000)
                                             : 1000 * (1 + static_cast<std::int64_t>(rng() % 9000));
    for (int a = 0; a < 2; ++a) pos[a] += rate[a] * static_cast<double>(dt) * 1e-6;
    t += dt;
  }
  std::int64_t w = p.kf.front().t_us;
  for (std::size_t j = 0; j < windows; ++j) {
    const std::int64_t start = w + static_cast<std::int64_t>(rng() % 5'000'000);
    const std::int64_t end = start + 1 + static_cast<std::int64_t>(rng() % 30'000'000);
    p.win.push_back(EmissionWindow{start, end});
    w = end;
  }
  return p;
}

bool same_header(const PlanHeader& a, const PlanHeader& b) {
  auto eq = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  bool ok = a.start == b.start && a.norad_id == b.norad_id &&
            a.elements_epoch == b.elements_epoch && eq(a.station.lat_deg, b.station.lat_deg) &&
            eq(a.station.lon_deg, b.station.lon_deg) &&
            eq(a.station.height_m, b.station.height_m) && a.mount.type == b.mount.type &&
            eq(a.mount.alignment.az_offset_deg, b.mount.alignment.az_offset_deg) &&
            eq(a.mount.alignment.el_index_deg, b.mount.alignment.el_index_deg) &&
            eq(a.mount.alignment.tilt_north_deg, b.mount.alignment.tilt_north_deg) &&
            eq(a.mount.alignment.tilt_east_deg, b.mount.alignment.tilt_east_deg) &&
            a.refraction.model == b.refraction.model &&
            eq(a.refraction.pressure_hpa, b.refraction.pressure_hpa) &&
            eq(a.refraction.temperature_c, b.refraction.temperature_c) && eq(a.dut1_s, b.dut1_s) &&
            eq(a.time_bias_s, b.time_bias_s);
  for (int i = 0; i < 2; ++i) {
    const AxisConfig& x = a.mount.axis[i];
    const AxisConfig& y = b.mount.axis[i];
    ok = ok && x.full_steps_per_rev == y.full_steps_per_rev && x.microsteps == y.microsteps &&
         eq(x.gear_ratio, y.gear_ratio) && x.direction == y.direction && eq(x.min_deg, y.min_deg) &&
         eq(x.max_deg, y.max_deg) && eq(x.max_rate_deg_s, y.max_rate_deg_s) &&
         eq(x.max_accel_deg_s2, y.max_accel_deg_s2) && eq(x.backlash_deg, y.backlash_deg) &&
         eq(x.home_deg, y.home_deg);
  }
  return ok;
}

// ---- An independent reader, from docs/formats.md only ----------------------------------------
namespace indep {
struct In {
  const Bytes& b;
  std::size_t p;
  std::uint64_t le(int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t{b.at(p++)} << (8 * i);
    return v;
  }
  double f64() {
    const std::uint64_t u = le(8);
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
  std::uint64_t var() {
    std::uint64_t v = 0;
    for (int s = 0;; s += 7) {
      const std::uint8_t c = b.at(p++);
      v |= std::uint64_t{c & 0x7Fu} << s;
      if (!(c & 0x80u)) return v;
    }
  }
  std::int64_t svar() {
    const std::uint64_t u = var();
    return static_cast<std::int64_t>(u >> 1) ^ -static_cast<std::int64_t>(u & 1);
  }
};
__extension__ typedef __int128 i128;  // exact arithmetic, independent of lazo's
i128 rdiv(i128 n, i128 d) {           // nearest, halves away from zero
  const i128 q = (2 * (n < 0 ? -n : n) + d) / (2 * d);
  return n < 0 ? -q : q;
}
struct Result {
  PlanHeader h{};
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
};
Result read(const Bytes& b) {
  Result r;
  In in{b, 0};
  EXPECT_EQ(in.le(8), 0x0A1A0A0D505A4C89ull);  // 89 'L' 'Z' 'P' 0D 0A 1A 0A
  EXPECT_EQ(in.le(2), 2u);                     // format version 2
  EXPECT_EQ(in.le(2), 0u);
  const std::size_t total = in.le(4);
  EXPECT_EQ(total, b.size());
  Crc32 plan_crc;  // the preamble and every block without its CRC field
  plan_crc.update(b.data(), 16);
  while (in.p < total - 4) {
    const std::size_t at = in.p;
    const auto type = static_cast<std::uint16_t>(in.le(2));
    const std::size_t len = in.le(4);
    EXPECT_EQ(crc32(b.data() + at, 6 + len), (In{b, at + 6 + len}.le(4)));
    plan_crc.update(b.data() + at, 6 + len);
    const std::size_t end = in.p + len;
    if (type == 1) {
      PlanHeader& h = r.h;
      h.start.utc_us = static_cast<std::int64_t>(in.le(8));
      h.elements_epoch.utc_us = static_cast<std::int64_t>(in.le(8));
      h.norad_id = static_cast<std::uint32_t>(in.le(4));
      h.mount.type = static_cast<MountType>(in.le(1));
      h.refraction.model = static_cast<RefractionModel>(in.le(1));
      in.le(2);
      h.station.lat_deg = in.f64();
      h.station.lon_deg = in.f64();
      h.station.height_m = in.f64();
      h.refraction.pressure_hpa = in.f64();
      h.refraction.temperature_c = in.f64();
      h.dut1_s = in.f64();
      h.time_bias_s = in.f64();
      h.mount.alignment.az_offset_deg = in.f64();
      h.mount.alignment.el_index_deg = in.f64();
      h.mount.alignment.tilt_north_deg = in.f64();
      h.mount.alignment.tilt_east_deg = in.f64();
      for (auto& a : h.mount.axis) {
        a.full_steps_per_rev = static_cast<std::uint32_t>(in.le(4));
        a.microsteps = static_cast<std::uint32_t>(in.le(4));
        a.gear_ratio = in.f64();
        a.min_deg = in.f64();
        a.max_deg = in.f64();
        a.max_rate_deg_s = in.f64();
        a.max_accel_deg_s2 = in.f64();
        a.backlash_deg = in.f64();
        a.home_deg = in.f64();
        a.direction = static_cast<std::int8_t>(in.le(1));
        in.le(3);
      }
    } else if (type == 2) {
      const std::uint64_t n = in.var();
      i128 t = 0, h_prev = 0;
      i128 P[2] = {0, 0}, R[2] = {0, 0}, R2[2] = {0, 0};
      for (std::uint64_t k = 0; k < n; ++k) {
        Keyframe f{};
        i128 h = 0;
        if (k == 0) {
          t = in.svar();
        } else {
          const std::uint64_t c = in.var();
          h = (c & 1) ? (c >> 1) : (c >> 1) * 1000;
          t += h;
        }
        f.t_us = static_cast<std::int64_t>(t);
        for (int a = 0; a < 2; ++a) {
          if (k == 0) {
            R[a] = in.svar();
            P[a] = in.svar();
          } else {
            i128 rp = R[a];
            if (k >= 2) {
              rp = R[a] + rdiv((R[a] - R2[a]) * h, h_prev);
              rp = std::clamp<i128>(rp, -(i128{1} << 30), i128{1} << 30);
            }
            const i128 rk = rp + in.svar();
            // positions in 1/256 ustep, rates in 1/256 ustep/s, h in us
            const i128 pk = P[a] + rdiv((R[a] + rk) * h, 2'000'000) + in.svar();
            R2[a] = R[a];
            R[a] = rk;
            P[a] = pk;
          }
          f.pos_usteps[a] = static_cast<double>(static_cast<std::int64_t>(P[a])) / 256.0;
          f.rate_usteps_s[a] = static_cast<float>(static_cast<double>(R[a]) / 256.0);
        }
        h_prev = h;
        r.kf.push_back(f);
      }
    } else if (type == 3) {
      const std::uint64_t n = in.var();
      std::int64_t prev_end = 0;
      for (std::uint64_t j = 0; j < n; ++j) {
        const std::int64_t s = prev_end + in.svar();
        const std::int64_t e = s + static_cast<std::int64_t>(in.var());
        r.win.push_back(EmissionWindow{s, e});
        prev_end = e;
      }
    }
    EXPECT_EQ(in.p, end) << "block type " << type;
    in.p = end + 4;
  }
  EXPECT_EQ(plan_crc.value(), (In{b, total - 4}.le(4)));
  return r;
}
}  // namespace indep

// Recomputes every block CRC and the trailer of a (hand-edited) plan: lets the tests reach the
// decoder's semantic checks behind the CRCs.
void refresh_crcs(Bytes& b) {
  auto le32 = [&b](std::size_t at) {
    return std::uint32_t{b[at]} | std::uint32_t{b[at + 1]} << 8 | std::uint32_t{b[at + 2]} << 16 |
           std::uint32_t{b[at + 3]} << 24;
  };
  auto put32 = [&b](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  const std::size_t total = le32(12);
  std::size_t p = 16;
  Crc32 plan_crc;
  plan_crc.update(b.data(), 16);
  while (p + 10 <= total - 4) {
    const std::size_t len = le32(p + 2);
    if (p + 10 + len > total - 4) break;
    put32(p + 6 + len, crc32(b.data() + p, 6 + len));
    plan_crc.update(b.data() + p, 6 + len);
    p += 10 + len;
  }
  put32(total - 4, plan_crc.value());
}

// Offset of the KEYS payload: preamble, HEAD block, KEYS type + length.
constexpr std::size_t kKeysPayload = 16 + 10 + kPlanHeadPayloadBytes + 6;
std::size_t keys_payload_offset(const Bytes&) { return kKeysPayload; }

// ---- A realistic plan: the reference ISS pass as keyframes ------------------------------------
const char* kIss1 = "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
const char* kIss2 = "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";

struct AxisTrack {
  double peak_deg = 0;
  std::int64_t first_unix_ms = 0;
  std::vector<std::int64_t> t_us;  // after the plan start
  std::vector<double> pos[2];      // microsteps (azimuth unwrapped)
  std::vector<double> rate[2];
};

struct Sky {
  sgp4::Propagator prop;
  StationFrame station;
  void look(std::int64_t ms, double* az, double* el) const {
    sgp4::StateTeme s{};
    const Instant t = Instant::from_unix_ms(ms);
    EXPECT_EQ(sgp4::testing::propagate_into(prop, t, &s), sgp4::Status::kOk);
    const AzEl ae = az_el(station, earth_rotation_at(t, 0.0), vec3_from(s.r_km));
    *az = ae.az_deg;
    *el = ae.el_geometric_deg;
  }
};
const Sky& sky() {
  static const Sky s = [] {
    auto e = parse_tle(kIss1, std::strlen(kIss1), kIss2, std::strlen(kIss2));
    return Sky{*sgp4::Propagator::create(*e),
               *make_station_frame(Geodetic{-34.587353, -58.520116, 0.0})};
  }();
  return s;
}

// A pass above 0 deg over San Martin, every 100 ms, in microsteps of the reference mount
// (0.05625 deg; azimuth unwrapped), rates by central differences. which = 0: the first pass
// after the epoch (the reference pass); which = -1: the highest pass in the 4 days after it.
AxisTrack pass_track(int which) {
  const Sky& s = sky();
  double az = 0, el = 0;
  std::int64_t t = s.prop.epoch().unix_ms_floor();
  s.look(t, &az, &el);
  while (el > 0) s.look(t += 10'000, &az, &el);
  std::int64_t best_rise = 0;
  double best_peak = -90;
  const std::int64_t stop = t + 4 * 86'400'000LL;
  while (t < stop) {
    while (el <= 0) s.look(t += 10'000, &az, &el);
    const std::int64_t rise = t;
    double peak = el;
    while (el > 0) {
      peak = std::max(peak, el);
      s.look(t += 10'000, &az, &el);
    }
    if (peak > best_peak) {
      best_peak = peak;
      best_rise = rise;
    }
    if (which == 0) break;
  }
  std::int64_t g = (best_rise - 10'000) / 100 * 100;
  for (s.look(g, &az, &el); el <= 0; s.look(g, &az, &el)) g += 100;
  const std::int64_t g0 = g;
  std::vector<double> azs, els;
  double a0 = 0, e0 = 0;
  s.look(g - 100, &a0, &e0);  // one sample before and after, for the central differences
  azs.push_back(a0);
  els.push_back(e0);
  while (el > 0) {
    azs.push_back(az);
    els.push_back(el);
    g += 100;
    s.look(g, &az, &el);
  }
  azs.push_back(az);
  els.push_back(el);
  const double per = 0.05625;
  std::vector<double> ua(azs.size());
  ua[0] = azs[0];
  for (std::size_t k = 1; k < azs.size(); ++k) {
    ua[k] = ua[k - 1] + (std::fmod(azs[k] - azs[k - 1] + 540.0, 360.0) - 180.0);
  }
  AxisTrack out;
  out.peak_deg = best_peak;
  out.first_unix_ms = g0;
  for (std::size_t k = 1; k + 1 < azs.size(); ++k) {
    out.t_us.push_back(100'000 * static_cast<std::int64_t>(k - 1));
    out.pos[0].push_back(ua[k] / per);
    out.pos[1].push_back(els[k] / per);
    out.rate[0].push_back((ua[k + 1] - ua[k - 1]) / 0.2 / per);
    out.rate[1].push_back((els[k + 1] - els[k - 1]) / 0.2 / per);
  }
  return out;
}
const AxisTrack& iss_track() {
  static const AxisTrack tr = pass_track(0);
  return tr;
}
const AxisTrack& iss_high_track() {
  static const AxisTrack tr = pass_track(-1);
  return tr;
}

Keyframe keyframe_at(const AxisTrack& tr, std::size_t k) {
  Keyframe f{};
  f.t_us = tr.t_us[k];
  for (int a = 0; a < 2; ++a) {
    f.pos_usteps[a] = plan_quantise_position(tr.pos[a][k]);  // what the planner stores
    f.rate_usteps_s[a] = static_cast<float>(tr.rate[a][k]);
  }
  return f;
}

// n keyframes spread uniformly over the pass (on the 100 ms sample grid).
Plan iss_plan_uniform(std::size_t n) {
  const AxisTrack& tr = iss_track();
  Plan p;
  const std::size_t last = tr.t_us.size() - 1;
  for (std::size_t i = 0; i < n; ++i) p.kf.push_back(keyframe_at(tr, i * last / (n - 1)));
  p.win.push_back(EmissionWindow{tr.t_us[last / 10], tr.t_us[last * 9 / 10]});
  return p;
}

// Greedy keyframes: each segment as long as its Hermite curve (through the stored positions
// and the float rates) stays within `bound` microsteps of the track at every 100 ms sample.
Plan iss_plan_greedy(double bound, double* worst, const AxisTrack& tr = iss_track()) {
  Plan p;
  std::size_t i = 0;
  const std::size_t n = tr.t_us.size();
  p.kf.push_back(keyframe_at(tr, 0));
  *worst = 0;
  while (i + 1 < n) {
    std::size_t j = i + 1;
    double seg_worst = 0;
    while (j + 1 < n) {
      const Keyframe a = keyframe_at(tr, i);
      const Keyframe b = keyframe_at(tr, j + 1);
      double w = 0;
      for (int ax = 0; ax < 2; ++ax) {
        const HermiteSegment s = hermite_segment(a, b, ax);
        for (std::size_t k = i; k <= j + 1; ++k) {
          w = std::max(w, std::fabs(hermite_eval(s, tr.t_us[k]).pos_usteps - tr.pos[ax][k]));
        }
      }
      if (w > bound) break;
      seg_worst = w;
      ++j;
    }
    p.kf.push_back(keyframe_at(tr, j));
    *worst = std::max(*worst, seg_worst);
    i = j;
  }
  return p;
}

// ---- Round trips ------------------------------------------------------------------------------

TEST(plan_format, RoundTripRandomPlans) {
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    Plan p = random_plan(seed, 1 + seed * 7, seed % 4);
    const Bytes b = encode(p);
    Decoded d;
    auto r = decode(b, &d);
    ASSERT_TRUE(r.has_value()) << seed << " " << to_string(r.error().code);
    ASSERT_EQ(r->keyframe_count, p.kf.size());
    ASSERT_EQ(r->window_count, p.win.size());
    EXPECT_TRUE(same_header(r->header, p.header));
    for (std::size_t k = 0; k < p.kf.size(); ++k) {
      const Keyframe& x = p.kf[k];
      const Keyframe& y = r->keyframes[k];
      ASSERT_EQ(y.t_us, x.t_us) << seed << " " << k;
      for (int a = 0; a < 2; ++a) {
        // the 1/256 ustep grid
        ASSERT_EQ(y.pos_usteps[a], plan_quantise_position(x.pos_usteps[a])) << seed << " " << k;
        ASSERT_LE(std::fabs(y.pos_usteps[a] - x.pos_usteps[a]), 1.0 / 512 + 1e-12)
            << seed << " " << k;
        ASSERT_EQ(y.pos_usteps[a] * 256.0, std::nearbyint(y.pos_usteps[a] * 256.0));
        // the 1/256 ustep/s grid
        ASSERT_LE(std::fabs(static_cast<double>(y.rate_usteps_s[a]) -
                            static_cast<double>(x.rate_usteps_s[a])),
                  1.0 / 512 + 1e-6 * std::fabs(static_cast<double>(x.rate_usteps_s[a])));
        ASSERT_EQ(y.rate_usteps_s[a], plan_quantise_rate(x.rate_usteps_s[a]));
      }
    }
    for (std::size_t j = 0; j < p.win.size(); ++j) {
      EXPECT_EQ(r->windows[j].start_us, p.win[j].start_us);
      EXPECT_EQ(r->windows[j].end_us, p.win[j].end_us);
    }
    // Decoded plans are fixed points: re-encoding gives the same bytes.
    Plan q;
    q.header = r->header;
    q.kf.assign(r->keyframes, r->keyframes + r->keyframe_count);
    q.win.assign(r->windows, r->windows + r->window_count);
    EXPECT_EQ(encode(q), b) << seed;
    // And the independent reader agrees with the decoder.
    const indep::Result ir = indep::read(b);
    ASSERT_EQ(ir.kf.size(), q.kf.size());
    for (std::size_t k = 0; k < q.kf.size(); ++k) {
      ASSERT_EQ(std::memcmp(&ir.kf[k].t_us, &q.kf[k].t_us, sizeof(std::int64_t)), 0);
      ASSERT_EQ(ir.kf[k].pos_usteps[0], q.kf[k].pos_usteps[0]);
      ASSERT_EQ(ir.kf[k].pos_usteps[1], q.kf[k].pos_usteps[1]);
      ASSERT_EQ(ir.kf[k].rate_usteps_s[0], q.kf[k].rate_usteps_s[0]);
      ASSERT_EQ(ir.kf[k].rate_usteps_s[1], q.kf[k].rate_usteps_s[1]);
    }
    ASSERT_EQ(ir.win.size(), q.win.size());
    for (std::size_t j = 0; j < q.win.size(); ++j) {
      EXPECT_EQ(ir.win[j].start_us, q.win[j].start_us);
      EXPECT_EQ(ir.win[j].end_us, q.win[j].end_us);
    }
    EXPECT_TRUE(same_header(ir.h, p.header));
  }
}

TEST(plan_format, RoundTripExtremeValues) {
  Plan p;
  const float big = static_cast<float>(kPlanMaxRateUnits / 256);  // 4,194,304 usteps/s
  p.kf.push_back(Keyframe{-kPlanMaxAbsTimeUs, {INT32_MIN, INT32_MAX}, {big, -big}});
  p.kf.push_back(Keyframe{-kPlanMaxAbsTimeUs + 1, {INT32_MAX, INT32_MIN}, {-big, big}});
  p.kf.push_back(Keyframe{
      -kPlanMaxAbsTimeUs + 1 + kPlanMaxKeyframeStepUs, {2147483648.0, -2147483648.0}, {big, big}});
  p.kf.push_back(Keyframe{
      -kPlanMaxAbsTimeUs + 2 + kPlanMaxKeyframeStepUs, {INT32_MIN, INT32_MIN}, {-big, -big}});
  p.kf.push_back(Keyframe{kPlanMaxAbsTimeUs - 5, {1.0 / 256, -1.0 / 256}, {1.0f / 256, -0.0f}});
  p.kf.push_back(Keyframe{kPlanMaxAbsTimeUs, {INT32_MAX, INT32_MAX}, {0.0f, 0.0f}});
  // (the last two are 2^54 us apart: not a valid step) -> take them out of the middle
  p.kf.erase(p.kf.begin() + 4, p.kf.end());
  p.win.push_back(EmissionWindow{-kPlanMaxAbsTimeUs, -kPlanMaxAbsTimeUs + 1});
  p.win.push_back(EmissionWindow{-kPlanMaxAbsTimeUs + 1, kPlanMaxAbsTimeUs});
  const Bytes b = encode(p);
  Decoded d;
  auto r = decode(b, &d);
  ASSERT_TRUE(r.has_value()) << to_string(r.error().code) << " item " << r.error().item;
  for (std::size_t k = 0; k < p.kf.size(); ++k) {
    EXPECT_EQ(r->keyframes[k].t_us, p.kf[k].t_us);
    for (int a = 0; a < 2; ++a) {
      EXPECT_EQ(r->keyframes[k].pos_usteps[a], p.kf[k].pos_usteps[a]);
      EXPECT_EQ(r->keyframes[k].rate_usteps_s[a], p.kf[k].rate_usteps_s[a]);
    }
  }
  EXPECT_EQ(r->windows[1].end_us, kPlanMaxAbsTimeUs);
  // One keyframe, no window: the smallest plan.
  Plan one;
  one.kf.push_back(Keyframe{0, {0, 0}, {0, 0}});
  const Bytes b1 = encode(one);
  EXPECT_EQ(b1.size(), kPlanFixedBytes + 1 + 5 + 1);  // counts + 5 one-byte fields
  auto info = inspect_plan(b1.data(), b1.size());
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->keyframe_count, 1u);
  EXPECT_EQ(info->window_count, 0u);
  EXPECT_EQ(info->total_bytes, b1.size());
}

TEST(plan_format, InspectThenDecodeIntoExactArrays) {
  const Plan p = random_plan(99, 250, 3);
  Bytes b = encode(p);
  b.resize(b.size() + 17, 0xAB);  // whatever follows the plan is not read
  auto info = inspect_plan(b.data(), b.size());
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->keyframe_count, 250u);
  EXPECT_EQ(info->window_count, 3u);
  EXPECT_EQ(info->total_bytes, b.size() - 17);
  std::vector<Keyframe> kf(info->keyframe_count);
  std::vector<EmissionWindow> w(info->window_count);
  auto r = decode_plan(b.data(), b.size(), kf.data(), kf.size(), w.data(), w.size());
  ASSERT_TRUE(r.has_value());
  // One entry short: kCapacity with the count needed.
  auto short_k = decode_plan(b.data(), b.size(), kf.data(), kf.size() - 1, w.data(), w.size());
  ASSERT_FALSE(short_k.has_value());
  EXPECT_EQ(short_k.error().code, PlanFormatErrorCode::kCapacity);
  EXPECT_EQ(short_k.error().value, 250u);
  auto short_w = decode_plan(b.data(), b.size(), kf.data(), kf.size(), w.data(), 2);
  EXPECT_EQ(short_w.error().code, PlanFormatErrorCode::kCapacity);
  EXPECT_EQ(short_w.error().value, 3u);
}

// ---- Sizes ------------------------------------------------------------------------------------

// The largest |plan - track| (microsteps) over every sample of the track, both axes, with the
// library's interpolation.
double max_sample_error(const Plan& p, const AxisTrack& tr) {
  double all = 0;
  for (std::size_t k = 0; k < tr.t_us.size(); ++k) {
    for (int axis = 0; axis < 2; ++axis) {
      all = std::max(
          all, std::fabs(interpolate_axis(p.kf.data(), p.kf.size(), axis, tr.t_us[k]).pos_usteps -
                         tr.pos[axis][k]));
    }
  }
  return all;
}

TEST(plan_format, SizeReportTenMinuteIssPass) {
  const AxisTrack& tr = iss_track();
  const double minutes = static_cast<double>(tr.t_us.back() - tr.t_us.front()) / 60e6;
  std::printf(
      "[ size ] ISS pass %.2f min, reference mount 0.05625 deg/ustep; fixed part %zu bytes\n",
      minutes, kPlanFixedBytes);
  for (std::size_t n : {100u, 200u, 300u, 400u, 600u, 1000u, 2000u}) {
    const Plan p = iss_plan_uniform(n);
    const Bytes b = encode(p);
    const double per = static_cast<double>(b.size() - kPlanFixedBytes) / static_cast<double>(n);
    std::printf(
        "[ size ]   uniform %4zu keyframes (every %.2f s): %5zu bytes, %.2f bytes/keyframe\n", n,
        minutes * 60 / static_cast<double>(n - 1), b.size(), per);
    if (n <= 600) {
      EXPECT_LE(b.size(), 8192u) << n;
      EXPECT_LE(per, 12.0) << n;
    }
  }
  for (double bound : {0.1, 0.25, 0.55, 1.0}) {
    double worst = 0;
    const Plan p = iss_plan_greedy(bound, &worst);
    const Bytes b = encode(p);
    std::printf(
        "[ size ]   greedy, Hermite within %.2f ustep of the track (positions on the "
        "1/256 grid): %4zu keyframes, %5zu bytes, %.2f bytes/keyframe\n",
        bound, p.kf.size(), b.size(),
        static_cast<double>(b.size() - kPlanFixedBytes) / static_cast<double>(p.kf.size()));
    EXPECT_LE(b.size(), 8192u);
    EXPECT_LE(worst, bound);
    // Check the greedy plan against every sample with the library's interpolation.
    EXPECT_LE(max_sample_error(p, tr), bound);
  }
}

TEST(plan_format, SizeReportHighestIssPass) {
  const AxisTrack& tr = iss_high_track();
  const double minutes = static_cast<double>(tr.t_us.back() - tr.t_us.front()) / 60e6;
  double max_rate = 0;
  for (double r : tr.rate[0]) max_rate = std::max(max_rate, std::fabs(r));
  std::printf(
      "[ size ] highest ISS pass in 4 days: peak %.2f deg, %.2f min, max azimuth rate "
      "%.2f deg/s\n",
      tr.peak_deg, minutes, max_rate * 0.05625);
  for (double bound : {0.1, 0.25, 0.55, 1.0}) {
    double worst = 0;
    const Plan p = iss_plan_greedy(bound, &worst, tr);
    const Bytes b = encode(p);
    std::printf(
        "[ size ]   greedy within %.2f ustep: %4zu keyframes, %5zu bytes, %.2f bytes/keyframe\n",
        bound, p.kf.size(), b.size(),
        static_cast<double>(b.size() - kPlanFixedBytes) / static_cast<double>(p.kf.size()));
    EXPECT_LE(b.size(), 8192u);
    EXPECT_LE(max_sample_error(p, tr), bound);
  }
}

TEST(plan_format, RoundTripIssPlanExactAfterQuantisedRates) {
  Plan p = iss_plan_uniform(400);
  for (auto& k : p.kf) {
    for (float& r : k.rate_usteps_s) r = plan_quantise_rate(r);
  }
  const Bytes b = encode(p);
  Decoded d;
  auto r = decode(b, &d);
  ASSERT_TRUE(r.has_value());
  for (std::size_t k = 0; k < p.kf.size(); ++k) {
    EXPECT_EQ(std::memcmp(&r->keyframes[k], &p.kf[k], sizeof(Keyframe)), 0) << k;
  }
}

// ---- Corruption --------------------------------------------------------------------------------

TEST(plan_format, EverySingleByteFlipIsRejected) {
  const Plan p = iss_plan_uniform(300);
  const Bytes good = encode(p);
  std::map<PlanFormatErrorCode, int> seen;
  Decoded d;
  d.kf.assign(400, Keyframe{});
  d.win.assign(4, EmissionWindow{});
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (std::uint8_t mask :
         {std::uint8_t{0x01}, std::uint8_t{0x80}, std::uint8_t{0xFF}, std::uint8_t{0x5A}}) {
      Bytes b = good;
      b[i] ^= mask;
      auto r = decode_plan(b.data(), b.size(), d.kf.data(), d.kf.size(), d.win.data(),
                           d.win.size());
      ASSERT_FALSE(r.has_value()) << "byte " << i << " mask " << int{mask};
      ++seen[r.error().code];
      if (mask == 0x01 && i >= kPlanPreambleBytes && i < good.size() - kPlanTrailerBytes) {
        // inside a block: the CRCs name it (or a length change breaks the frame)
        const auto c = r.error().code;
        EXPECT_TRUE(c == PlanFormatErrorCode::kBlockCrc ||
                    c == PlanFormatErrorCode::kLengthMismatch)
            << i << " " << to_string(c);
      }
      EXPECT_FALSE(inspect_plan(b.data(), b.size()).has_value()) << i;
    }
  }
  std::printf("[ corrupt ] %zu bytes x 4 masks, all rejected:", good.size());
  for (const auto& [code, n] : seen) std::printf(" %s=%d", to_string(code), n);
  std::printf("\n");
}

TEST(plan_format, EveryTruncationIsRejected) {
  const Bytes good = encode(random_plan(5, 60, 2));
  Decoded d;
  d.kf.assign(100, Keyframe{});
  d.win.assign(4, EmissionWindow{});
  for (std::size_t n = 0; n < good.size(); ++n) {
    const Bytes b(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    auto r = decode_plan(n == 0 ? nullptr : b.data(), n, d.kf.data(), 100, d.win.data(), 4);
    ASSERT_FALSE(r.has_value()) << n;
    EXPECT_EQ(r.error().code, PlanFormatErrorCode::kTruncated) << n;
    EXPECT_EQ(r.error().offset, n);
    EXPECT_EQ(r.error().offset + r.error().value, n < 16 ? 16 : good.size());
  }
}

TEST(plan_format, RandomGarbageWithValidCrcsNeverCrashes) {
  // Random payload bytes behind a valid frame: only the semantic checks stand between them and
  // the arrays (run under ASan/UBSan in the debug preset).
  std::mt19937 rng(3);
  const Bytes good = encode(random_plan(8, 40, 2));
  const std::size_t keys = keys_payload_offset(good);
  int accepted = 0;
  Decoded d;
  d.kf.assign(64, Keyframe{});
  d.win.assign(4, EmissionWindow{});
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes b = good;
    const int flips = 1 + static_cast<int>(rng() % 6);
    for (int f = 0; f < flips; ++f) {
      const std::size_t at = keys + rng() % (b.size() - keys - 4);
      b[at] = static_cast<std::uint8_t>(rng());
    }
    refresh_crcs(b);
    auto r = decode_plan(b.data(), b.size(), d.kf.data(), d.kf.size(), d.win.data(), d.win.size());
    if (r.has_value()) {
      ++accepted;
      for (std::size_t k = 1; k < r->keyframe_count; ++k)
        ASSERT_GT(r->keyframes[k].t_us, r->keyframes[k - 1].t_us);
    }
  }
  std::printf(
      "[ corrupt ] 3000 re-CRC'd garbage payloads: %d decoded as (different, valid) plans\n",
      accepted);
}

// ---- Precise errors ----------------------------------------------------------------------------

PlanFormatError decode_err(const Bytes& b) {
  Decoded d;
  auto r = decode(b, &d);
  EXPECT_FALSE(r.has_value());
  return r.has_value() ? PlanFormatError{PlanFormatErrorCode::kBufferTooSmall} : r.error();
}

TEST(plan_format, DecoderErrorsNameWhatAndWhere) {
  const Plan p = random_plan(21, 30, 2);
  const Bytes good = encode(p);
  char msg[200];
  {
    Bytes b = good;
    b[3] = 'Q';
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kBadMagic);
    EXPECT_EQ(e.offset, 3u);
  }
  {
    // A version-1 plan (whole-microstep positions) and an unknown future version: rejected,
    // with the version found and the one this reader knows.
    for (std::uint8_t v : {std::uint8_t{1}, std::uint8_t{4}}) {
      Bytes b = good;
      b[8] = v;
      const auto e = decode_err(b);
      EXPECT_EQ(e.code, PlanFormatErrorCode::kUnsupportedVersion);
      EXPECT_EQ(e.value, v);
      describe(e, msg, sizeof msg);
      EXPECT_NE(std::string(msg).find("version " + std::to_string(v) +
                                      " (this reader knows 2 and 3)"),
                std::string::npos)
          << msg;
    }
  }
  {
    Bytes b = good;
    b[11] = 1;
    EXPECT_EQ(decode_err(b).code, PlanFormatErrorCode::kReservedNotZero);
  }
  {
    const Bytes b(good.begin(), good.end() - 9);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kTruncated);
    EXPECT_EQ(e.offset, good.size() - 9);
    describe(e, msg, sizeof msg);
    EXPECT_NE(std::string(msg).find("truncated at offset " + std::to_string(good.size() - 9)),
              std::string::npos)
        << msg;
  }
  {
    // A byte of the KEYS payload: CRC mismatch in block 1 (type 2).
    Bytes b = good;
    b[keys_payload_offset(good) + 3] ^= 0x10;
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kBlockCrc);
    EXPECT_EQ(e.block_index, 1u);
    EXPECT_EQ(e.block_type, kPlanBlockKeyframes);
    EXPECT_EQ(e.offset, keys_payload_offset(good) - 6);
    describe(e, msg, sizeof msg);
    std::printf("[ error ] %s\n", msg);
    EXPECT_NE(std::string(msg).find("CRC mismatch in block 1 (type 2, KEYS)"), std::string::npos);
  }
  {
    // HEAD changed and its CRC fixed, trailer not: the whole-plan CRC. (A plan CRC over the
    // block CRCs too would be blind to this: a block followed by its own CRC-32 leaves the same
    // CRC register whatever its content, so the trailer skips the block CRC fields.)
    Bytes b = good;
    b[16 + 6 + 16] ^= 0x01;  // norad id
    Bytes fixed = b;
    refresh_crcs(fixed);
    const std::size_t n = good.size();
    const std::uint32_t trailer = std::uint32_t{good[n - 4]} | std::uint32_t{good[n - 3]} << 8 |
                                  std::uint32_t{good[n - 2]} << 16 |
                                  std::uint32_t{good[n - 1]} << 24;
    for (int i = 0; i < 4; ++i)
      fixed[fixed.size() - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(trailer >>
                                                                                        (8 * i));
    EXPECT_EQ(decode_err(fixed).code, PlanFormatErrorCode::kFileCrc);
  }
  {
    // Keyframe 5's time step set to 0 (time code 0x00) with valid CRCs: non-monotonic.
    Plan q = p;
    for (std::size_t k = 0; k < q.kf.size(); ++k) {
      q.kf[k].t_us = 1'000'000 + 1000 * static_cast<std::int64_t>(k);  // codes of one byte
      q.kf[k].rate_usteps_s[0] = q.kf[k].rate_usteps_s[1] = 0;
      q.kf[k].pos_usteps[0] = q.kf[k].pos_usteps[1] = 0.125;  // 32 units of 1/256 ustep
    }
    Bytes b = encode(q);
    // payload: count (1 byte), keyframe 0 = t0 (zigzag 2,000,000: 3 bytes) 00 40 00 40, then
    // every keyframe is 02 00 00 00 00.
    const std::size_t keys = keys_payload_offset(b);
    const std::size_t k1 = keys + 1 + 3 + 4;
    ASSERT_EQ(b[k1], 0x02);
    ASSERT_EQ(b[k1 + 5], 0x02);
    const std::size_t k5 = k1 + 4 * 5;
    ASSERT_EQ(b[k5], 0x02);
    b[k5] = 0x00;
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kNonMonotonicTime);
    EXPECT_EQ(e.item, 5u);
    EXPECT_EQ(e.offset, k5);
    EXPECT_EQ(e.block_type, kPlanBlockKeyframes);
    describe(e, msg, sizeof msg);
    std::printf("[ error ] %s\n", msg);
    // A non-minimal varint (0x82 0x00 for 2) is refused too.
    Bytes nm = encode(q);
    nm.insert(nm.begin() + static_cast<std::ptrdiff_t>(k5 + 1), 0x00);
    nm[k5] = 0x82;
    nm[keys - 4] = static_cast<std::uint8_t>(nm[keys - 4] + 1);  // KEYS length + 1
    nm[12] = static_cast<std::uint8_t>(nm[12] + 1);              // total length + 1 (no carry here)
    ASSERT_NE(nm[12], 0);
    refresh_crcs(nm);
    const auto ev = decode_err(nm);
    EXPECT_EQ(ev.code, PlanFormatErrorCode::kBadVarint);
    EXPECT_EQ(ev.offset, k5);
  }
  {
    // Unknown mandatory block type (with valid CRCs), and an optional block that is skipped.
    Bytes b = good;
    b[keys_payload_offset(good) - 6] = 0x07;
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kUnknownBlock);
    EXPECT_EQ(e.block_type, 7u);
    Bytes o = good;
    o[keys_payload_offset(good) - 5] = 0x80;  // type 0x8002: optional -> KEYS missing
    refresh_crcs(o);
    EXPECT_EQ(decode_err(o).code, PlanFormatErrorCode::kBlockOrder);
    // Append an optional block before the trailer: still decodes.
    Bytes x(good.begin(), good.end() - 4);
    const std::uint8_t extra[] = {0x34, 0x92, 3, 0, 0, 0, 'a', 'b', 'c', 0, 0, 0, 0};
    x.insert(x.end(), std::begin(extra), std::end(extra));
    x.resize(x.size() + 4);
    const auto total = static_cast<std::uint32_t>(x.size());
    for (int i = 0; i < 4; ++i)
      x[12 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(total >> (8 * i));
    refresh_crcs(x);
    Decoded d;
    EXPECT_TRUE(decode(x, &d).has_value());
  }
  {
    // A header field out of range, with valid CRCs: lat = 95 deg.
    Bytes b = good;
    const double lat = 95.0;
    std::uint64_t u;
    std::memcpy(&u, &lat, 8);
    for (int i = 0; i < 8; ++i)
      b[16 + 6 + 24 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(u >> (8 * i));
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kInvalidField);
    EXPECT_EQ(e.field, PlanField::kStation);
    EXPECT_EQ(e.offset, 16u + 6 + 24);
    // Mount type 9.
    Bytes m = good;
    m[16 + 6 + 20] = 9;
    refresh_crcs(m);
    EXPECT_EQ(decode_err(m).field, PlanField::kMountType);
    // Axis 1 direction 0.
    Bytes dir = good;
    dir[16 + 6 + 112 + 68 + 64] = 0;
    refresh_crcs(dir);
    const auto ed = decode_err(dir);
    EXPECT_EQ(ed.field, PlanField::kDirection);
    EXPECT_EQ(ed.axis, 1);
    describe(ed, msg, sizeof msg);
    std::printf("[ error ] %s\n", msg);
  }
}

// A KEYS payload written value by value (docs/formats.md 2.4), for encodings that encode_plan
// would not write; mark() is the offset of the next value in the payload.
struct KeysWriter {
  Bytes b;
  std::size_t mark() const { return b.size(); }
  void var(std::uint64_t v) {
    for (; v >= 0x80u; v >>= 7) b.push_back(static_cast<std::uint8_t>(v | 0x80u));
    b.push_back(static_cast<std::uint8_t>(v));
  }
  void svar(std::int64_t v) {
    var((static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63));
  }
};

// `plan` with its KEYS payload replaced by `keys` (lengths and CRCs made consistent).
Bytes with_keys(const Bytes& plan, const Bytes& keys) {
  auto le32 = [](const Bytes& b, std::size_t at) {
    return std::uint32_t{b[at]} | std::uint32_t{b[at + 1]} << 8 | std::uint32_t{b[at + 2]} << 16 |
           std::uint32_t{b[at + 3]} << 24;
  };
  auto put32 = [](Bytes& b, std::size_t at, std::size_t v) {
    for (int i = 0; i < 4; ++i)
      b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  const std::size_t old_n = le32(plan, kKeysPayload - 4);
  Bytes b = plan;
  const auto at = b.begin() + static_cast<std::ptrdiff_t>(kKeysPayload);
  b.insert(b.erase(at, at + static_cast<std::ptrdiff_t>(old_n)), keys.begin(), keys.end());
  put32(b, kKeysPayload - 4, keys.size());
  put32(b, 12, b.size());
  refresh_crcs(b);
  return b;
}

// Found by fuzz_plan_native (tests/fuzz/seeds/plan_native/regress-not-canonical): the decoder
// accepted KEYS encodings that encode_plan never writes and that decode to the same keyframes,
// so re-encoding a valid plan did not give its bytes back. (1) A rate R (1/256 ustep/s) that a
// float cannot hold: |R| >= 2^24 with more than 24 significant bits; R and R + 1 gave the same
// Keyframe. (2) An odd time code for a whole number of milliseconds (the encoder writes the
// even, millisecond code). Both are now refused as kNonCanonical, naming field, keyframe, axis
// and offset; what the encoder writes still round-trips byte for byte.
TEST(plan_format, DecoderRefusesEncodingsTheEncoderNeverWrites) {
  Plan p = random_plan(31, 3, 1);
  const Bytes base = encode(p);
  const std::size_t keys = kKeysPayload;
  char msg[200];
  auto refused = [&](const Bytes& b, PlanField field, std::size_t item, std::uint8_t axis,
                     std::size_t at) {
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kNonCanonical) << to_string(e.code);
    EXPECT_EQ(e.field, field);
    EXPECT_EQ(e.item, item);
    EXPECT_EQ(e.axis, axis);
    EXPECT_EQ(e.offset, keys + at);
    EXPECT_EQ(e.block_type, kPlanBlockKeyframes);
    describe(e, msg, sizeof msg);
    std::printf("[ error ] %s\n", msg);
    // the streamed decoder (open_plan) is the same code: the same refusal
    EmissionWindow wb[4];
    const auto o = open_plan(plan_source_memory(b.data(), b.size()), wb, 4);
    ASSERT_FALSE(o.has_value());
    EXPECT_EQ(o.error().code, PlanFormatErrorCode::kNonCanonical);
    EXPECT_EQ(o.error().offset, keys + at);
  };
  auto round_trips = [&](const Bytes& b) {
    Decoded d;
    const auto v = decode(b, &d);
    ASSERT_TRUE(v.has_value()) << to_string(v.error().code);
    Bytes again(b.size() + 64);
    const auto n = encode_plan(*v, again.data(), again.size());
    ASSERT_TRUE(n.has_value());
    again.resize(*n);
    EXPECT_EQ(again, b);
  };
  constexpr std::int64_t kBig =
      25'600'000;  // 100,000 usteps/s: 25 significant bits, 10 trailing zeros
  {
    // keyframe 0, axis 0: R = kBig (a float holds it) decodes and re-encodes; kBig + 1 does not fit
    // a float (it decoded to kBig's rate) and is refused at its varint.
    for (std::int64_t r : {kBig, kBig + 1, -kBig - 3}) {
      KeysWriter w;
      w.var(1);
      w.svar(0);
      const std::size_t at = w.mark();
      w.svar(r);
      w.svar(2560);
      w.svar(0);
      w.svar(0);
      const Bytes b = with_keys(base, w.b);
      if (r == kBig) {
        round_trips(b);
      } else {
        refused(b, PlanField::kKeyframeRate, 0, 0, at);
      }
    }
  }
  {
    // keyframe 1, axis 1: the rate residual makes R_1 = kBig + 1 (the prediction at k = 1 is R_0).
    KeysWriter w;
    w.var(2);
    w.svar(0);
    for (int a = 0; a < 2; ++a) {
      w.svar(kBig);
      w.svar(0);
    }
    w.var(10);  // 5 ms
    w.svar(0);
    w.svar(0);
    // position prediction: rdiv((R0 + R1) * 5000, 2e6) = 128,000 units, residual 0
    const std::size_t at = w.mark();
    w.svar(1);
    w.svar(0);
    refused(with_keys(base, w.b), PlanField::kKeyframeRate, 1, 1, at);
  }
  {
    // keyframe 1's step: 5 ms as the even code 10 (what the encoder writes), as the odd code
    // 2 * 5000 + 1 (refused), and 5001 us as the odd code 10003 (the only encoding of 5001).
    for (std::uint64_t c : {std::uint64_t{10}, std::uint64_t{10001}, std::uint64_t{10003}}) {
      KeysWriter w;
      w.var(2);
      for (int i = 0; i < 5; ++i) w.svar(0);
      const std::size_t at = w.mark();
      w.var(c);
      for (int i = 0; i < 4; ++i) w.svar(0);
      const Bytes b = with_keys(base, w.b);
      if (c == 10001) {
        refused(b, PlanField::kKeyframeTime, 1, 0, at);
      } else {
        round_trips(b);
      }
    }
  }
  {
    // The encoder's own plans with rates beyond 2^16 usteps/s (R >= 2^24) still decode and
    // re-encode to the same bytes, and decode to exactly the rates given.
    Plan q = p;
    const float rates[3][2] = {
        {65536.5f, -100000.0f}, {4'000'000.0f, -3'999'999.75f}, {131071.9921875f, 0.0f}};
    for (std::size_t k = 0; k < 3; ++k) {
      for (int a = 0; a < 2; ++a) q.kf[k].rate_usteps_s[a] = rates[k][a];
    }
    const Bytes b = encode(q);
    round_trips(b);
    Decoded d;
    const auto v = decode(b, &d);
    ASSERT_TRUE(v.has_value());
    for (std::size_t k = 0; k < 3; ++k) {
      for (int a = 0; a < 2; ++a)
        EXPECT_EQ(v->keyframes[k].rate_usteps_s[a], rates[k][a]) << k << " " << a;
    }
  }
}

// Found by fuzz_plan_native (tests/fuzz/seeds/plan_native/regress-rate-residual-overflow):
// the decoder added a keyframe's decoded rate residual to the predicted rate before
// checking the residual's range, and a residual can be any int64: -2624485 +
// -9223372036854775805 overflowed (undefined behaviour, UBSan: plan_format.cpp "signed integer
// overflow"). The residual is now checked first; every such residual is refused as kValueRange
// naming the keyframe rate, keyframe, axis and the varint's offset, by decode_plan and
// open_plan alike; a residual that brings the rate back into range still decodes.
TEST(plan_format, DecoderChecksTheRateResidualBeforeAddingIt) {
  const Bytes base = encode(random_plan(31, 3, 1));
  const std::size_t keys = kKeysPayload;
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kBound = std::int64_t{1} << 42;  // the decoder's residual bound
  // Keyframe 0 with rates (0, r0); keyframe 1, 5 ms later, with rate residuals (0, res): the
  // prediction of keyframe 1's rate is R_0.
  auto plan = [&](std::int64_t r0, std::int64_t res, std::size_t* at) {
    KeysWriter w;
    w.var(2);
    w.svar(0);
    w.svar(0);
    w.svar(0);
    w.svar(r0);
    w.svar(0);
    w.var(10);
    w.svar(0);
    w.svar(0);
    *at = w.mark();
    w.svar(res);
    w.svar(0);
    return with_keys(base, w.b);
  };
  struct Case {
    std::int64_t r0;
    std::int64_t res;
  };
  const Case refused[] = {
      {-2'624'485, -9'223'372'036'854'775'805},  // the fuzz finding
      {-2'624'485, kMin},
      {std::int64_t{1} << 30, kMax},
      {-(std::int64_t{1} << 30), kMin},
      {std::int64_t{1} << 30, kMax - (std::int64_t{1} << 30) + 1},  // sum = 2^63 exactly
      {0, kBound + 1},
      {0, -kBound - 1},
      {-2'624'485, kBound},  // inside the residual bound, the sum beyond the rate bound
  };
  char msg[200];
  for (const Case& c : refused) {
    std::size_t at = 0;
    const Bytes b = plan(c.r0, c.res, &at);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kValueRange)
        << c.r0 << " + " << c.res << ": " << to_string(e.code);
    EXPECT_EQ(e.field, PlanField::kKeyframeRate);
    EXPECT_EQ(e.item, 1u);
    EXPECT_EQ(e.axis, 1u);
    EXPECT_EQ(e.offset, keys + at);
    EXPECT_EQ(e.block_type, kPlanBlockKeyframes);
    describe(e, msg, sizeof msg);
    EXPECT_EQ(std::string(msg),
              "value outside the format's range: keyframe rate of keyframe 1, axis 1 at offset " +
                  std::to_string(keys + at));
    EmissionWindow wb[4];
    const auto o = open_plan(plan_source_memory(b.data(), b.size()), wb, 4);
    ASSERT_FALSE(o.has_value());
    EXPECT_EQ(o.error().code, PlanFormatErrorCode::kValueRange);
    EXPECT_EQ(o.error().field, PlanField::kKeyframeRate);
    EXPECT_EQ(o.error().offset, keys + at);
  }
  // A residual that brings a far prediction back into range: decodes, to R_1 = 256 (1 ustep/s).
  std::size_t at = 0;
  const Bytes ok = plan(-2'624'485, 2'624'485 + 256, &at);
  Decoded d;
  const auto v = decode(ok, &d);
  ASSERT_TRUE(v.has_value()) << to_string(v.error().code);
  EXPECT_EQ(v->keyframes[1].rate_usteps_s[1], 1.0f);
}

TEST(plan_format, EncoderRefusesBadPlans) {
  const Plan good = random_plan(4, 20, 2);
  auto enc_err = [](const Plan& p) {
    Bytes out(100000);
    auto r = encode_plan(p.view(), out.data(), out.size());
    EXPECT_FALSE(r.has_value());
    return r.has_value() ? PlanFormatError{PlanFormatErrorCode::kBufferTooSmall} : r.error();
  };
  {
    Plan p = good;
    p.kf[7].t_us = p.kf[6].t_us;
    const auto e = enc_err(p);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kNonMonotonicTime);
    EXPECT_EQ(e.item, 7u);
  }
  {
    Plan p = good;
    p.kf[3].rate_usteps_s[1] = NAN;
    const auto e = enc_err(p);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kValueRange);
    EXPECT_EQ(e.field, PlanField::kKeyframeRate);
    EXPECT_EQ(e.item, 3u);
    EXPECT_EQ(e.axis, 1);
    p.kf[3].rate_usteps_s[1] = 5e6f;
    EXPECT_EQ(enc_err(p).field, PlanField::kKeyframeRate);
  }
  {
    Plan p = good;
    for (std::size_t k = 10; k < p.kf.size(); ++k) p.kf[k].t_us += kPlanMaxKeyframeStepUs;
    const auto e = enc_err(p);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kValueRange);
    EXPECT_EQ(e.item, 10u);
  }
  {
    Plan p = good;
    p.win[1].start_us = p.win[0].end_us - 1;
    EXPECT_EQ(enc_err(p).code, PlanFormatErrorCode::kWindowOrder);
    p = good;
    p.win[0].end_us = p.win[0].start_us;
    EXPECT_EQ(enc_err(p).code, PlanFormatErrorCode::kWindowOrder);
  }
  {
    Plan p = good;
    p.kf.clear();
    EXPECT_EQ(enc_err(p).code, PlanFormatErrorCode::kNoKeyframes);
  }
  {
    Plan p = good;
    p.header.station.lat_deg = NAN;
    EXPECT_EQ(enc_err(p).field, PlanField::kStation);
    p = good;
    p.header.mount.axis[0].max_accel_deg_s2 = 0;
    EXPECT_EQ(enc_err(p).field, PlanField::kMaxAccel);
    p = good;
    p.header.mount.axis[1].min_deg = 100;
    EXPECT_EQ(enc_err(p).field, PlanField::kSoftLimits);
    p = good;
    p.header.refraction = RefractionSettings{RefractionModel::kCustom, 2000.0, 10.0};
    EXPECT_EQ(enc_err(p).field, PlanField::kRefraction);
    p = good;
    p.header.dut1_s = 1.5;
    EXPECT_EQ(enc_err(p).field, PlanField::kDut1);
  }
  {
    // Buffer one byte short: kBufferTooSmall with the size needed, nothing beyond cap written.
    const std::size_t need = *encoded_plan_size(good.view());
    Bytes out(need + 8, 0xEE);
    auto r = encode_plan(good.view(), out.data(), need - 1);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, PlanFormatErrorCode::kBufferTooSmall);
    EXPECT_EQ(r.error().value, need);
    for (std::size_t i = need - 1; i < out.size(); ++i) EXPECT_EQ(out[i], 0xEE);
  }
}

// ---- Hermite interpolation ---------------------------------------------------------------------

TEST(plan_format, HermiteReproducesCubicsAndEndpoints) {
  // p(t) = 3 t^3 - 40 t^2 + 100 t + 7 (t in s) sampled at t = 0, 2, 5, 6 s: a cubic Hermite
  // through exact positions and rates is the cubic itself.
  auto p = [](double t) { return 3 * t * t * t - 40 * t * t + 100 * t + 7; };
  auto v = [](double t) { return 9 * t * t - 80 * t + 100; };
  auto a = [](double t) { return 18 * t - 80; };
  std::vector<Keyframe> kf;
  for (double t : {0.0, 2.0, 5.0, 6.0}) {
    kf.push_back(Keyframe{static_cast<std::int64_t>(t * 1e6),
                          {static_cast<double>(static_cast<std::int32_t>(p(t))),
                           -static_cast<double>(static_cast<std::int32_t>(p(t)))},
                          {static_cast<float>(v(t)), -static_cast<float>(v(t))}});
  }
  for (std::int64_t t = 0; t <= 6'000'000; t += 12'345) {
    const double s = static_cast<double>(t) * 1e-6;
    const AxisSample x = interpolate_axis(kf.data(), kf.size(), 0, t);
    EXPECT_NEAR(x.pos_usteps, p(s), 1e-9) << t;
    EXPECT_NEAR(x.rate_usteps_s, v(s), 1e-8) << t;
    EXPECT_NEAR(x.accel_usteps_s2, a(s), 1e-7) << t;
    const AxisSample y = interpolate_axis(kf.data(), kf.size(), 1, t);
    EXPECT_NEAR(y.pos_usteps, -p(s), 1e-9);
  }
  // Exact keyframe values at keyframe times; holds outside.
  for (const Keyframe& k : kf) {
    const AxisSample x = interpolate_axis(kf.data(), kf.size(), 0, k.t_us);
    EXPECT_EQ(x.pos_usteps, k.pos_usteps[0]);
    EXPECT_EQ(x.rate_usteps_s, k.rate_usteps_s[0]);
  }
  const AxisSample before = interpolate_axis(kf.data(), kf.size(), 0, -1);
  EXPECT_EQ(before.pos_usteps, 7.0);
  EXPECT_EQ(before.rate_usteps_s, 0.0);
  const AxisSample after = interpolate_axis(kf.data(), kf.size(), 0, 6'000'001);
  EXPECT_EQ(after.pos_usteps, p(6));
  EXPECT_EQ(after.rate_usteps_s, 0.0);
  // A single keyframe: its values at its time, held elsewhere.
  const AxisSample single = interpolate_axis(kf.data(), 1, 0, 0);
  EXPECT_EQ(single.rate_usteps_s, 100.0);
  EXPECT_EQ(interpolate_axis(kf.data(), 1, 0, 5).pos_usteps, 7.0);
  EXPECT_EQ(find_keyframe_segment(kf.data(), kf.size(), 1'999'999), 0u);
  EXPECT_EQ(find_keyframe_segment(kf.data(), kf.size(), 2'000'000), 1u);
  EXPECT_EQ(find_keyframe_segment(kf.data(), kf.size(), 9'000'000), 3u);
}

TEST(plan_format, CursorEqualsRandomAccess) {
  const Plan p = iss_plan_uniform(300);
  std::mt19937_64 rng(1);
  for (int axis = 0; axis < 2; ++axis) {
    HermiteCursor c(p.kf.data(), p.kf.size(), axis);
    std::int64_t t = p.kf.front().t_us - 5'000'000;
    while (t < p.kf.back().t_us + 5'000'000) {
      const AxisSample a = c.at(t);
      const AxisSample b = interpolate_axis(p.kf.data(), p.kf.size(), axis, t);
      ASSERT_EQ(a.pos_usteps, b.pos_usteps) << t;
      ASSERT_EQ(a.rate_usteps_s, b.rate_usteps_s) << t;
      t += static_cast<std::int64_t>(rng() % 3'000'000);
      if (rng() % 50 == 0) t -= 20'000'000;  // jumps back too
    }
  }
  // And the Hermite curve of the ISS plan stays within the integer rounding of the track.
  const AxisTrack& tr = iss_track();
  double worst = 0;
  for (std::size_t k = 0; k < tr.t_us.size(); ++k) {
    for (int axis = 0; axis < 2; ++axis) {
      worst = std::max(
          worst, std::fabs(interpolate_axis(p.kf.data(), p.kf.size(), axis, tr.t_us[k]).pos_usteps -
                           tr.pos[axis][k]));
    }
  }
  std::printf("[ hermite ] 300 uniform keyframes (2.1 s apart): max |Hermite - track| %.3f ustep\n",
              worst);
  EXPECT_LT(worst, 1.0);
}

}  // namespace

// ---- The mount's pointing model (format version 3) ----------------------------------------------

namespace {

PointingModel sample_model() {
  PointingModel m;
  m.set(PointingTerm::kIndex0, 1.3);
  m.set(PointingTerm::kIndex1, -0.4);
  m.set(PointingTerm::kTilt0, 0.2);
  m.set(PointingTerm::kFlexure, 0.02);
  m.set(PointingTerm::kScale1, 1e-3);
  return m;
}

constexpr std::size_t kHeadAt = 16 + 6;  // the HEAD payload: after the preamble and its frame

std::uint32_t le32_at(const Bytes& b, std::size_t at) {
  return std::uint32_t{b[at]} | std::uint32_t{b[at + 1]} << 8 | std::uint32_t{b[at + 2]} << 16 |
         std::uint32_t{b[at + 3]} << 24;
}

}  // namespace

// A mount with a model: version 3, the HEAD 248 + 4 + 4 per term, the terms as float32 in term
// order after the mask (read here from the bytes as docs/formats.md 2.3 says, not by the
// decoder); decode, inspect, open_plan and the incremental encoder agree, bit for bit.
TEST(plan_format, AModelIsVersionThreeWithItsTermsAfterTheHead) {
  Plan p = random_plan(5, 40, 2);
  p.header.mount.model = sample_model();
  const Bytes b = encode(p);
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(b[8] | b[9] << 8, 3);
  EXPECT_EQ(le32_at(b, 18), 248u + 4u + 5u * 4u);  // HEAD length
  const std::size_t at = kHeadAt + 248;
  EXPECT_EQ(b[at] | b[at + 1] << 8, (1 << 0) | (1 << 1) | (1 << 2) | (1 << 6) | (1 << 8));
  EXPECT_EQ(b[at + 2] | b[at + 3] << 8, 0);
  const float want[5] = {1.3F, -0.4F, 0.2F, 0.02F, 1e-3F};
  for (std::size_t i = 0; i < 5; ++i) {
    float v = 0;
    const std::uint32_t u = le32_at(b, at + 4 + 4 * i);
    std::memcpy(&v, &u, 4);
    EXPECT_EQ(v, want[i]) << i;
  }
  Decoded d;
  const auto r = decode(b, &d);
  ASSERT_TRUE(r.has_value()) << to_string(r.error().code);
  EXPECT_EQ(r->header.mount.model.present, p.header.mount.model.present);
  EXPECT_EQ(std::memcmp(r->header.mount.model.value, p.header.mount.model.value,
                        sizeof p.header.mount.model.value),
            0);
  EXPECT_EQ(encode(Plan{r->header, p.kf, p.win}), b);
  const auto info = inspect_plan(b.data(), b.size());
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->version, 3);
  std::vector<EmissionWindow> w(8);
  PlanStream ps{};
  ASSERT_TRUE(open_plan(plan_source_memory(b.data(), b.size()), w.data(), w.size(), &ps));
  EXPECT_EQ(ps.header.mount.model.present, p.header.mount.model.present);
  EXPECT_EQ(ps.keyframe_count, p.kf.size());
  // the incremental encoder writes the same bytes
  struct Cap {
    Bytes out;
  } cap;
  PlanSink sink;
  sink.ctx = &cap;
  sink.write = [](void* c, const std::uint8_t* data, std::size_t n) {
    auto* k = static_cast<Cap*>(c);
    k->out.insert(k->out.end(), data, data + n);
    return true;
  };
  PlanEncoder enc;
  ASSERT_TRUE(enc.begin(p.header, p.kf.size(), sink));
  for (const Keyframe& k : p.kf) ASSERT_TRUE(enc.add(k));
  PlanPatch patches[2];
  ASSERT_TRUE(enc.finish(p.win.data(), p.win.size(), patches));
  for (const PlanPatch& pt : patches)
    std::copy(pt.bytes, pt.bytes + 4, cap.out.begin() + static_cast<std::ptrdiff_t>(pt.offset));
  EXPECT_EQ(cap.out, b);
}

// An empty model (present == 0, whatever its values) is version 2, byte for byte the plan of a
// mount without a model.
TEST(plan_format, AnEmptyModelLeavesVersionTwoBytes) {
  const Plan p = random_plan(6, 20, 1);
  Plan q = p;
  q.header.mount.model.value[0] = 3.0F;  // a value without its bit takes no part
  const Bytes a = encode(p), b = encode(q);
  EXPECT_EQ(a[8], 2);
  EXPECT_EQ(le32_at(a, 18), 248u);
  EXPECT_EQ(a, b);
  Decoded d;
  const auto r = decode(a, &d);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->header.mount.model.empty());
}

// The primary home switch rides in the model's flags u16: a mount with the switch and no term is
// version 3 with the 4 fixed model bytes (present 0, flags 1), with terms the flags sit before
// them; both round trip. A mount without the flag keeps the bytes it had (the test above).
TEST(plan_format, PrimaryHomeSwitchFlagRoundTrips) {
  const Plan p = random_plan(6, 20, 1);
  Plan q = p;
  q.header.mount.model.flags = kModelFlagPrimaryHomeSwitch;
  const Bytes a = encode(p), b = encode(q);
  EXPECT_EQ(a[8], 2);
  EXPECT_EQ(b[8], 3);
  EXPECT_EQ(le32_at(b, 18), 252u);
  EXPECT_EQ(b.size(), a.size() + 4);
  const std::size_t at = kHeadAt + 248;
  EXPECT_EQ(b[at], 0);
  EXPECT_EQ(b[at + 1], 0);
  EXPECT_EQ(b[at + 2], 1);
  EXPECT_EQ(b[at + 3], 0);
  Decoded d;
  auto r = decode(b, &d);
  ASSERT_TRUE(r.has_value()) << to_string(r.error().code);
  EXPECT_TRUE(r->header.mount.model.empty());
  EXPECT_EQ(r->header.mount.model.flags, kModelFlagPrimaryHomeSwitch);
  // with terms: the flags after the mask, the terms as before
  Plan c = p;
  c.header.mount.model = sample_model();
  Plan cs = c;
  cs.header.mount.model.flags = kModelFlagPrimaryHomeSwitch;
  const Bytes e = encode(c), f = encode(cs);
  ASSERT_EQ(e.size(), f.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < e.size(); ++i) differ += e[i] != f[i] ? 1U : 0U;
  EXPECT_EQ(f[at + 2], 1);
  EXPECT_EQ(e[at + 2], 0);
  EXPECT_LE(differ, 1U + 8U + 4U);  // the flag byte, two CRCs (HEAD, file)
  r = decode(f, &d);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->header.mount.model.present, c.header.mount.model.present);
  EXPECT_TRUE(r->header.mount.model.primary_home_switch());
  // the streamed reader (the board's) sees it too
  std::vector<EmissionWindow> w(8);
  PlanStream ps{};
  ASSERT_TRUE(open_plan(plan_source_memory(f.data(), f.size()), w.data(), w.size(), &ps));
  EXPECT_TRUE(ps.header.mount.model.primary_home_switch());
  // a flag bit without a meaning is refused at the flags' byte
  Plan bad = p;
  bad.header.mount.model.flags = 2;
  EXPECT_FALSE(encoded_plan_size(bad.view()).has_value());
  Bytes g = b;
  g[at + 2] = 3;
  refresh_crcs(g);
  EXPECT_EQ(decode_err(g).code, PlanFormatErrorCode::kReservedNotZero);
}

// What the decoder refuses in a model: each case names the field and the byte.
TEST(plan_format, DecoderRefusesBadModels) {
  Plan p = random_plan(7, 10, 0);
  p.header.mount.model = sample_model();
  const Bytes good = encode(p);
  const std::size_t at = kHeadAt + 248;
  const auto put32 = [](Bytes& b, std::size_t i, std::uint32_t v) {
    for (int k = 0; k < 4; ++k)
      b[i + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
  };
  {  // a value NaN, or beyond the model's 10 deg
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), 10.5F, -1e30F}) {
      Bytes b = good;
      std::uint32_t u = 0;
      std::memcpy(&u, &bad, 4);
      put32(b, at + 4 + 8, u);  // the third term (kTilt0)
      refresh_crcs(b);
      const auto e = decode_err(b);
      EXPECT_EQ(e.code, PlanFormatErrorCode::kInvalidField);
      EXPECT_EQ(e.field, PlanField::kModel);
      EXPECT_EQ(e.offset, at + 4 + 8);
    }
  }
  {  // the reserved u16
    Bytes b = good;
    b[at + 3] = 1;
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kReservedNotZero);
  }
  {  // a mask bit beyond the terms, with its 4 bytes: no such term
    Bytes b = good;
    b[at + 1] = static_cast<std::uint8_t>(b[at + 1] | 0x40);  // bit 14
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_NE(e.code, PlanFormatErrorCode::kBadMagic);
    EXPECT_TRUE(e.code == PlanFormatErrorCode::kBlockLength ||
                e.code == PlanFormatErrorCode::kInvalidField);
  }
  {  // a mask that disagrees with the HEAD's length (one term fewer)
    Bytes b = good;
    b[at] = static_cast<std::uint8_t>(b[at] & ~1U);
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kBlockLength);
    EXPECT_EQ(e.field, PlanField::kModel);
  }
  {  // version 3 with a version-2 HEAD, and version 2 with a model's HEAD
    const Bytes v2 = encode(random_plan(7, 10, 0));
    Bytes b = v2;
    b[8] = 3;
    refresh_crcs(b);
    EXPECT_EQ(decode_err(b).code, PlanFormatErrorCode::kBlockLength);
    Bytes c = good;
    c[8] = 2;
    refresh_crcs(c);
    EXPECT_EQ(decode_err(c).code, PlanFormatErrorCode::kBlockLength);
  }
  {  // an all-zero mask and no flag in a version-3 HEAD of the fixed 4 bytes only: no model
    Bytes b(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(at + 4));
    b.insert(b.end(), good.begin() + static_cast<std::ptrdiff_t>(at + 4 + 20), good.end());
    put32(b, 18, 252);
    put32(b, 12, static_cast<std::uint32_t>(b.size()));
    b[at] = b[at + 1] = 0;
    b[at + 2] = b[at + 3] = 0;
    refresh_crcs(b);
    const auto e = decode_err(b);
    EXPECT_EQ(e.code, PlanFormatErrorCode::kInvalidField);
    EXPECT_EQ(e.field, PlanField::kModel);
    // the same 4 bytes with the home-switch flag: a mount with a switch and no term yet
    b[at + 2] = 1;
    refresh_crcs(b);
    Decoded d;
    const auto r = decode(b, &d);
    ASSERT_TRUE(r.has_value()) << to_string(r.error().code);
    EXPECT_TRUE(r->header.mount.model.empty());
    EXPECT_TRUE(r->header.mount.model.primary_home_switch());
  }
  {  // a scale beyond 0.05 (5 % of gear ratio), the same bytes as a valid angle
    Bytes b = good;
    const float s = 0.06F;  // the fifth term: kScale1
    std::uint32_t u = 0;
    std::memcpy(&u, &s, 4);
    put32(b, at + 4 + 16, u);
    refresh_crcs(b);
    EXPECT_EQ(decode_err(b).field, PlanField::kModel);
    Bytes c = good;
    put32(c, at + 4 + 8, u);  // as kTilt0 (deg) 0.06 is fine
    refresh_crcs(c);
    Decoded d;
    EXPECT_TRUE(decode(c, &d).has_value());
  }
  {  // the encoder checks the same rules
    Plan q = p;
    q.header.mount.model.set(PointingTerm::kCollimation, std::numeric_limits<double>::infinity());
    std::uint8_t out[4096];
    const auto r = encode_plan(q.view(), out, sizeof out);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, PlanFormatErrorCode::kInvalidField);
    EXPECT_EQ(r.error().field, PlanField::kModel);
  }
}

// decode_pointing_model alone: the model, or the code and the byte (from the model's start).
TEST(plan_format, DecodePointingModelNamesTheByte) {
  const PointingModel m = sample_model();
  const std::size_t n = pointing_model_bytes(m);
  ASSERT_EQ(n, kPointingModelFixedBytes + 4 * 5);
  Bytes good(n);
  encode_pointing_model(m, good.data());
  const auto ok = decode_pointing_model(good.data(), n);
  ASSERT_TRUE(ok) << to_string(ok.error().code);
  EXPECT_EQ(ok->present, m.present);
  EXPECT_EQ(ok->flags, m.flags);
  for (int i = 0; i < kPointingTermCount; ++i) EXPECT_EQ(ok->value[i], m.value[i]) << i;
  const auto expect_bad = [](const Bytes& b, std::size_t size, PlanFormatErrorCode code,
                             PlanField field, std::size_t offset) {
    const auto r = decode_pointing_model(b.data(), size);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, code);
    EXPECT_EQ(r.error().field, field);
    EXPECT_EQ(r.error().offset, offset);
  };
  // fewer than the fixed 4 bytes
  expect_bad(good, 3, PlanFormatErrorCode::kInvalidField, PlanField::kModel, 0);
  // a flag bit without a meaning: the flags' byte
  Bytes flags = good;
  flags[2] = 2;
  expect_bad(flags, n, PlanFormatErrorCode::kReservedNotZero, PlanField::kNone, 2);
  // no term and no flag
  const Bytes none(4, 0);
  expect_bad(none, 4, PlanFormatErrorCode::kInvalidField, PlanField::kModel, 0);
  // a mask bit beyond the terms
  Bytes beyond = good;
  beyond[1] = static_cast<std::uint8_t>(beyond[1] | 0x40);
  beyond.resize(n + 4);
  expect_bad(beyond, n + 4, PlanFormatErrorCode::kInvalidField, PlanField::kModel, 0);
  // n disagrees with the mask
  expect_bad(good, n - 4, PlanFormatErrorCode::kInvalidField, PlanField::kModel, 0);
  // the third term's value (kTilt0) out of range: its first byte
  Bytes range = good;
  const float big = 10.5F;
  std::memcpy(range.data() + 4 + 8, &big, 4);
  expect_bad(range, n, PlanFormatErrorCode::kInvalidField, PlanField::kModel, 4 + 8);
}
