// The planner proper: sampling, unwrapping, keyhole corner cuts and flips, the k*360 shift,
// lead-in/out, keyframe placement, verification, replay and emission windows (planner.hpp).
//
// Deliberate simplifications of this version:
//  - RewindPolicy::kOutsideEmission plans at most one rewind;
//  - the secondary axis is smoothed alone (primary on the track), not jointly with the
//    primary for the smallest pointing error.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lazo/mount/mount.hpp"
#include "lazo/plan/planner.hpp"
#include "lazo/sky/sun.hpp"

namespace lazo {

namespace {

constexpr std::size_t kNoIndex = static_cast<std::size_t>(-1);

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}
double sep_deg(Vec3 a, Vec3 b) { return angle_between_rad(a, b) * kRadToDeg; }
double nearest_turn(double deg, double near_deg) {
  return deg + 360.0 * std::nearbyint((near_deg - deg) / 360.0);
}
double us_to_s(std::int64_t us) { return static_cast<double>(us) * 1e-6; }

PlanError error_of(PlanErrorCode c) {
  PlanError e{};
  e.code = c;
  return e;
}

struct Cut {
  bool found = false;
  std::size_t ia = 0, ib = 0;
  bool flip = false;
  detail::Profile profile{};
  double max_error_deg = 0;
};

class Planner {
 public:
  Planner(const PlanRequest& rq, const PlanBuffers& buf, const MountModel& m)
      : rq_(rq), buf_(buf), m_(m), set_(rq.settings) {}

  Result<PlanResult, PlanError> run();

 private:
  // Track grid.
  [[nodiscard]] std::int64_t track_t_us(std::size_t k) const {
    const std::int64_t t = static_cast<std::int64_t>(k) * grid_;
    return t < dur_ ? t : dur_;
  }
  [[nodiscard]] double track_t_s(std::size_t k) const { return us_to_s(track_t_us(k)); }
  void unwrap_from(std::size_t k0, int branch, double first_primary_deg);
  [[nodiscard]] double ref_rate(std::size_t k, int axis) const;
  [[nodiscard]] double ref_accel(std::size_t k, int axis) const;
  [[nodiscard]] bool violates(std::size_t k, int axis) const;
  Cut search_cut(std::size_t lo_allowed, std::size_t k1, std::size_t k2, int branch, bool flip);
  bool evaluate_cut(std::size_t ia, std::size_t ib, int branch, bool flip, Cut* out);
  void apply_cut(const Cut& c, int branch);
  // Virtual grid over lead-in, track and lead-out, in microsteps of the shifted plan.
  [[nodiscard]] std::size_t grid_count() const { return n_in_ + n_ + n_out_; }
  [[nodiscard]] std::int64_t g_time_us(std::size_t g) const;
  [[nodiscard]] double g_pos_raw(std::size_t g, int axis) const;
  [[nodiscard]] double g_rate_raw(std::size_t g, int axis) const;
  // The planned motor trajectory: the load's (raw) plus the backlash offset.
  [[nodiscard]] double g_pos(std::size_t g, int axis) const {
    return g_pos_raw(g, axis) + backlash_offset(axis, g_time_us(g), nullptr);
  }
  [[nodiscard]] double g_rate(std::size_t g, int axis) const {
    double r = 0;
    backlash_offset(axis, g_time_us(g), &r);
    return g_rate_raw(g, axis) + r;
  }
  void find_reversals();
  bool catch_up(bool at_end);
  bool plan_rewind(double pre0, double* post0, double* lo0, double* hi0);
  double backlash_offset(int axis, std::int64_t t_us, double* rate) const;
  // The load's axis angles at plan time t_us, replayed from the stored keyframes through the
  // backlash model; calls must come in increasing t_us (after reset_load()).
  void reset_load(const PlanResult& r);
  AxisAngles load_deg(const PlanResult& r, std::int64_t t_us);
  [[nodiscard]] bool segment_ok(std::size_t a, std::size_t b, double bound) const;
  Result<bool, PlanError> place_keyframes(PlanResult* r);
  Result<bool, PlanError> verify(PlanResult* r);
  void replay(PlanResult* r);
  Result<bool, PlanError> emission(PlanResult* r);
  EmissionBlock block_at(Instant t, Vec3 beam, Vec3 target, double guard_deg,
                         double* sun_sep_deg) const;

  const PlanRequest& rq_;
  const PlanBuffers& buf_;
  MountModel m_;
  PlannerSettings set_;
  PlanScratch* s_ = nullptr;
  std::size_t n_ = 0;
  std::int64_t grid_ = 0;
  std::int64_t dur_ = 0;
  double vmax_[2]{}, amax_[2]{};  // planning limits (margins applied), deg/s, deg/s^2
  std::size_t n_in_ = 0, n_out_ = 0;
  std::int64_t lead_in_us_ = 0, lead_out_us_ = 0;
  double v_start_[2]{}, v_end_[2]{};  // usteps/s at the track start / end
  Deviation dev_[kMaxDeviations]{};
  std::size_t dev_count_ = 0;
  int branch_at_[kMaxDeviations + 1]{};
  StationFrame station_{};
  // Backlash: per axis the play (microsteps), the first direction of motion, and the
  // reversals of the load trajectory with the take-up transition that starts at each.
  struct Reversal {
    std::int64_t start_us;
    int dir;  // direction of motion after it
  };
  static constexpr std::size_t kMaxReversals = 32;
  double play_[2]{};
  int dir0_[2] = {1, 1};
  bool compensate_[2]{};
  std::int64_t take_up_us_[2]{};
  Reversal rev_[2][kMaxReversals]{};
  std::size_t rev_count_[2]{};
  std::uint32_t reversals_seen_[2]{};
  BacklashLoad load_[2]{};
  std::int64_t load_t_us_ = 0;
};

void Planner::find_reversals() {
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const AxisConfig& a = m_.axis(ax);
    play_[i] = a.backlash_deg * usteps_per_deg(a);
    rev_count_[i] = 0;
    reversals_seen_[i] = 0;
    dir0_[i] = 1;
    compensate_[i] = false;
    if (!(play_[i] > 0)) continue;
    // Transition of the offset from +play/2 to -play/2 (smoothstep): peak rate 1.5 b / T,
    // peak acceleration 6 b / T^2, within half the planning limits.
    const double b = a.backlash_deg;
    const double t_s = std::fmax(std::sqrt(6.0 * b / (0.5 * amax_[i])), 1.5 * b / (0.5 * vmax_[i]));
    take_up_us_[i] = static_cast<std::int64_t>(std::ceil(t_s * 1e6 / static_cast<double>(grid_))) * grid_;
    // Reversals of the load trajectory, with a hysteresis of 1/4 microstep against noise: the
    // take-up starts at the extreme.
    constexpr double kHyst = 0.25;
    const std::size_t G = grid_count();
    const double x0 = g_pos_raw(0, ax);
    int dir = 0;
    double ext = x0;
    std::int64_t t_ext = 0;
    for (std::size_t g = 1; g < G; ++g) {
      const double x = g_pos_raw(g, ax);
      const std::int64_t t = g_time_us(g);
      if (dir == 0) {
        if (std::fabs(x - x0) > kHyst) {
          dir = x > x0 ? 1 : -1;
          dir0_[i] = dir;
          ext = x;
          t_ext = t;
        }
        continue;
      }
      if ((dir > 0 && x > ext) || (dir < 0 && x < ext)) {
        ext = x;
        t_ext = t;
      } else if (std::fabs(x - ext) > kHyst) {
        dir = -dir;
        ++reversals_seen_[i];
        if (rev_count_[i] < kMaxReversals) {
          std::int64_t start = t_ext;
          if (rev_count_[i] > 0) {
            const std::int64_t prev_end = rev_[i][rev_count_[i] - 1].start_us + take_up_us_[i];
            if (start < prev_end) start = prev_end;
          }
          rev_[i][rev_count_[i]++] = Reversal{start, dir};
        }
        ext = x;
        t_ext = t;
      }
    }
    compensate_[i] = set_.compensate_backlash;
  }
}

// Secondary axis at rest at the track's first point (clamped into the soft limits) until the
// track starts, then the profile that joins the track (position and rate) soonest while
// staying inside the limits; at_end: the mirror image, leaving the track to stop at its last
// point. Works in degrees (before the microstep conversion). false: nothing fits.
bool Planner::catch_up(bool at_end) {
  const AxisConfig& a = m_.axis(1);
  if (dev_count_ == kMaxDeviations || n_ < 3) return false;
  auto clamp_lim = [&](double x) { return x < a.min_deg ? a.min_deg : (x > a.max_deg ? a.max_deg : x); };
  auto rate = [&](std::size_t k) {
    const std::size_t lo = k > 0 ? k - 1 : 0, hi = k + 1 < n_ ? k + 1 : n_ - 1;
    return (s_[hi].motor_usteps[1] - s_[lo].motor_usteps[1]) / (track_t_s(hi) - track_t_s(lo));
  };
  const std::size_t rest = at_end ? n_ - 1 : 0;
  const double xr = clamp_lim(s_[rest].motor_usteps[1]);
  const auto step = static_cast<std::size_t>(100'000 / grid_ > 0 ? 100'000 / grid_ : 1);
  for (std::size_t w = step; w < n_ - 1; w += step) {
    const std::size_t j = at_end ? n_ - 1 - w : w;  // where the profile meets the track
    const double T = at_end ? track_t_s(n_ - 1) - track_t_s(j) : track_t_s(j);
    detail::Profile p{};
    const bool ok = at_end ? detail::solve_profile(s_[j].motor_usteps[1], rate(j), xr, 0.0, T, vmax_[1], amax_[1], &p)
                           : detail::solve_profile(xr, 0.0, s_[j].motor_usteps[1], rate(j), T, vmax_[1], amax_[1], &p);
    if (!ok) continue;
    double mn = 0, mx = 0;
    detail::profile_range(p, &mn, &mx);
    if (mn < a.min_deg || mx > a.max_deg) continue;
    const std::size_t k0 = at_end ? j : 0, k1 = at_end ? n_ - 1 : j;
    double need = 0;
    for (std::size_t k = k0; k <= k1; ++k) {
      need = std::fmax(need, std::fabs(rate(k)));
      const double t = at_end ? track_t_s(k) - track_t_s(j) : track_t_s(k);
      s_[k].motor_usteps[1] = detail::profile_state(p, t).x;
    }
    Deviation& d = dev_[dev_count_++];
    d = Deviation{};
    d.kind = at_end ? DeviationKind::kLeadOut : DeviationKind::kLeadIn;
    d.axis = 1;
    d.start_us = track_t_us(k0);  // track time; plan time added after the lead-in
    d.end_us = track_t_us(k1);
    d.start = rq_.track_start + d.start_us;
    d.end = rq_.track_start + d.end_us;
    d.needed_rate_deg_s = need;
    return true;
  }
  return false;
}

// RewindPolicy::kOutsideEmission: the primary's range does not fit the soft limits with any
// k*360 shift. One 360 deg rewind, against the track's drift, over [ia, ib]: a bang-coast-bang
// profile from the track's state at ia to the state 360 deg back at ib (the shortest feasible
// duration), the track after ib shifted by that turn. Candidates every 0.5 s; one fits when the
// whole primary range (lead-in/out included) then fits some k*360 shift. Preferred: a rewind
// where emission is blocked anyway (target below the minimum elevation or the mask, in the
// Sun cone, or in a forbidden interval, checked every 0.1 s); otherwise the latest that fits
// (emission is off during every rewind: kNotTracking). Works in degrees, before the shift.
bool Planner::plan_rewind(double pre0, double* post0, double* lo0, double* hi0) {
  const AxisConfig& a = m_.axis(0);
  if (dev_count_ == kMaxDeviations || n_ < 4) return false;
  const double drift = s_[n_ - 1].motor_usteps[0] - s_[0].motor_usteps[0];
  const double turn = drift >= 0 ? -360.0 : 360.0;  // the rewind's displacement vs the track
  auto rate = [&](std::size_t k) {
    const std::size_t lo = k > 0 ? k - 1 : 0, hi = k + 1 < n_ ? k + 1 : n_ - 1;
    return (s_[hi].motor_usteps[0] - s_[lo].motor_usteps[0]) / (track_t_s(hi) - track_t_s(lo));
  };
  const auto step = static_cast<std::size_t>(500'000 / grid_ > 0 ? 500'000 / grid_ : 1);
  const double span = a.max_deg - a.min_deg;
  double pre_lo = pre0, pre_hi = pre0;  // range of the primary before the candidate start
  bool found = false, found_blocked = false;
  std::size_t best_a = 0, best_b = 0;
  detail::Profile best_p{};
  for (std::size_t ia = 0; ia + 1 < n_; ++ia) {
    pre_lo = std::fmin(pre_lo, s_[ia].motor_usteps[0]);
    pre_hi = std::fmax(pre_hi, s_[ia].motor_usteps[0]);
    if (ia % step != 0) continue;
    // The shortest rewind from ia.
    detail::Profile p{};
    std::size_t ib = ia;
    bool ok = false;
    for (ib = ia + step; ib < n_; ib += step) {
      if (detail::solve_profile(s_[ia].motor_usteps[0], rate(ia), s_[ib].motor_usteps[0] + turn, rate(ib),
                                track_t_s(ib) - track_t_s(ia), vmax_[0], amax_[0], &p)) {
        ok = true;
        break;
      }
    }
    if (!ok) break;  // later starts have even less time
    double lo = pre_lo, hi = pre_hi, pmin = 0, pmax = 0;
    detail::profile_range(p, &pmin, &pmax);
    lo = std::fmin(lo, pmin);
    hi = std::fmax(hi, pmax);
    for (std::size_t k = ib; k < n_; ++k) {
      lo = std::fmin(lo, s_[k].motor_usteps[0] + turn);
      hi = std::fmax(hi, s_[k].motor_usteps[0] + turn);
    }
    lo = std::fmin(lo, *post0 + turn);
    hi = std::fmax(hi, *post0 + turn);
    if (hi - lo > span) continue;
    const double kl = std::ceil((a.min_deg - lo) / 360.0 - 1e-12), kh = std::floor((a.max_deg - hi) / 360.0 + 1e-12);
    if (kl > kh) continue;
    bool blocked = true;
    for (std::size_t k = ia; k <= ib && blocked; k += step / 5 > 0 ? step / 5 : 1) {
      double sep = 180;
      blocked = block_at(rq_.track_start + track_t_us(k), s_[k].enu, s_[k].enu, 0.0, &sep) != EmissionBlock::kNone;
    }
    if (found_blocked && !blocked) continue;
    found = true;
    found_blocked = found_blocked || blocked;
    best_a = ia;
    best_b = ib;
    best_p = p;
  }
  if (!found) return false;
  double need = 0;
  for (std::size_t k = best_a; k < n_; ++k) {
    if (k <= best_b) {
      need = std::fmax(need, std::fabs(rate(k)));
      s_[k].motor_usteps[0] = detail::profile_state(best_p, track_t_s(k) - track_t_s(best_a)).x;
    } else {
      s_[k].motor_usteps[0] += turn;
    }
  }
  *post0 += turn;
  double lo = pre0, hi = pre0;
  for (std::size_t k = 0; k < n_; ++k) {
    lo = std::fmin(lo, s_[k].motor_usteps[0]);
    hi = std::fmax(hi, s_[k].motor_usteps[0]);
  }
  *lo0 = std::fmin(lo, *post0);
  *hi0 = std::fmax(hi, *post0);
  Deviation& d = dev_[dev_count_++];
  d = Deviation{};
  d.kind = DeviationKind::kRewind;
  d.axis = 0;
  d.start_us = track_t_us(best_a);  // track time; plan time added after the lead-in
  d.end_us = track_t_us(best_b);
  d.start = rq_.track_start + d.start_us;
  d.end = rq_.track_start + d.end_us;
  d.needed_rate_deg_s = need;
  return true;
}

double Planner::backlash_offset(int axis, std::int64_t t_us, double* rate) const {
  const auto i = static_cast<std::size_t>(axis);
  if (rate != nullptr) *rate = 0;
  if (!compensate_[i]) return 0;
  const double hp = 0.5 * play_[i];
  double o = dir0_[i] * hp;
  int prev = dir0_[i];
  const double T = us_to_s(take_up_us_[i]);
  for (std::size_t k = 0; k < rev_count_[i]; ++k) {
    const Reversal& rv = rev_[i][k];
    if (t_us < rv.start_us) break;
    const double u = std::fmin(1.0, us_to_s(t_us - rv.start_us) / T);
    const double jump = static_cast<double>(rv.dir - prev) * hp;
    o = prev * hp + jump * u * u * (3.0 - 2.0 * u);
    if (rate != nullptr) *rate = u < 1.0 ? jump * 6.0 * u * (1.0 - u) / T : 0.0;
    prev = rv.dir;
  }
  return o;
}

void Planner::reset_load(const PlanResult& r) {
  load_t_us_ = 0;
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const double m0 = keyframe_state(buf_.keyframes, r.keyframe_count, ax, 0).pos_usteps;
    load_[i] = BacklashLoad::engaged(play_[i], m0, dir0_[i]);
  }
}

AxisAngles Planner::load_deg(const PlanResult& r, std::int64_t t_us) {
  AxisAngles out{};
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    if (play_[i] > 0) {
      // Follow the motor in steps of at most 1 ms (the play model needs the path, not just
      // the end point, where the motor turns).
      for (std::int64_t t = load_t_us_ + 1000; t < t_us; t += 1000) {
        load_[i].follow(keyframe_state(buf_.keyframes, r.keyframe_count, ax, t).pos_usteps);
      }
      out.deg[i] = deg_from_usteps(m_.axis(ax),
                                   load_[i].follow(keyframe_state(buf_.keyframes, r.keyframe_count, ax, t_us).pos_usteps));
    } else {
      out.deg[i] = deg_from_usteps(m_.axis(ax), keyframe_state(buf_.keyframes, r.keyframe_count, ax, t_us).pos_usteps);
    }
  }
  load_t_us_ = t_us;
  return out;
}

void Planner::unwrap_from(std::size_t k0, int branch, double first_primary_deg) {
  double prev = first_primary_deg;
  double prev1 = 0;
  for (std::size_t k = k0; k < n_; ++k) {
    const AxisAngles a = m_.inverse(s_[k].enu, branch);
    const double p = nearest_turn(a.deg[0], prev);
    double sec = a.deg[1];
    if (k > k0) sec = nearest_turn(sec, prev1);
    s_[k].ref_deg[0] = p;
    s_[k].ref_deg[1] = sec;
    prev = p;
    prev1 = sec;
  }
}

double Planner::ref_rate(std::size_t k, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (n_ < 2) return 0;
  if (k == 0) return (s_[1].ref_deg[i] - s_[0].ref_deg[i]) / track_t_s(1);
  if (k == n_ - 1) {
    return (s_[k].ref_deg[i] - s_[k - 1].ref_deg[i]) / (track_t_s(k) - track_t_s(k - 1));
  }
  return (s_[k + 1].ref_deg[i] - s_[k - 1].ref_deg[i]) / (track_t_s(k + 1) - track_t_s(k - 1));
}

double Planner::ref_accel(std::size_t k, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (k == 0 || k + 1 >= n_) return 0;
  const double h1 = track_t_s(k) - track_t_s(k - 1);
  const double h2 = track_t_s(k + 1) - track_t_s(k);
  const double d1 = (s_[k].ref_deg[i] - s_[k - 1].ref_deg[i]) / h1;
  const double d2 = (s_[k + 1].ref_deg[i] - s_[k].ref_deg[i]) / h2;
  return 2.0 * (d2 - d1) / (h1 + h2);
}

bool Planner::violates(std::size_t k, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  return std::fabs(ref_rate(k, axis)) > vmax_[i] || std::fabs(ref_accel(k, axis)) > amax_[i];
}

bool Planner::evaluate_cut(std::size_t ia, std::size_t ib, int branch, bool flip, Cut* out) {
  const double xa = s_[ia].ref_deg[0];
  const double va = ref_rate(ia, 0);
  double xb = s_[ib].ref_deg[0];
  const double vb = ref_rate(ib, 0);  // the other solution's primary moves at the same rate
  double sec_b = s_[ib].ref_deg[1];
  if (flip) {
    const AxisAngles o = m_.inverse(s_[ib].enu, 1 - branch);
    xb = nearest_turn(o.deg[0], xa);
    sec_b = o.deg[1];
  }
  const double T = track_t_s(ib) - track_t_s(ia);
  detail::Profile p{};
  if (!detail::solve_profile(xa, va, xb, vb, T, vmax_[0], amax_[0], &p)) return false;
  // Secondary: the closest the beam can get with the primary on the profile, inside the
  // secondary's soft limits; its motion must respect the planning limits too.
  const AxisConfig& ax1 = m_.axis(1);
  double worst = 0;
  double prev = s_[ia].ref_deg[1];
  double sec_m1 = 0, sec_m2 = 0;
  double t_m1 = 0, t_m2 = 0;
  for (std::size_t k = ia; k <= ib; ++k) {
    const double t = track_t_s(k) - track_t_s(ia);
    const double a0 = detail::profile_state(p, t).x;
    double a1 = m_.best_secondary_deg(a0, s_[k].enu, nullptr);
    a1 = nearest_turn(a1, prev);
    if (a1 > ax1.max_deg) a1 = ax1.max_deg;
    if (a1 < ax1.min_deg) a1 = ax1.min_deg;
    const double e = sep_deg(m_.forward(a0, a1), s_[k].enu);
    if (e > worst) worst = e;
    const double tk = track_t_s(k);
    if (k >= ia + 2) {
      const double r1 = (sec_m1 - sec_m2) / (t_m1 - t_m2);
      const double r2 = (a1 - sec_m1) / (tk - t_m1);
      if (std::fabs(r2) > vmax_[1]) return false;
      if (std::fabs(2.0 * (r2 - r1) / (tk - t_m2)) > amax_[1]) return false;
    }
    sec_m2 = sec_m1;
    t_m2 = t_m1;
    sec_m1 = a1;
    t_m1 = tk;
    prev = a1;
  }
  // The secondary must land on the track it continues on (same or other solution).
  if (std::fabs(wrap180_deg(prev - sec_b)) > 1e-6) return false;
  out->found = true;
  out->ia = ia;
  out->ib = ib;
  out->flip = flip;
  out->profile = p;
  out->max_error_deg = worst;
  return true;
}

Cut Planner::search_cut(std::size_t lo_allowed, std::size_t k1, std::size_t k2, int branch,
                        bool flip) {
  Cut best{};
  const std::size_t step = static_cast<std::size_t>(
      100'000 / grid_ > 0 ? 100'000 / grid_ : 1);  // widen by 0.1 s per try
  const std::size_t max_tries = 1200;              // up to 120 s on each side
  std::size_t extra_after_found = 0;
  for (std::size_t tr = 1; tr <= max_tries; ++tr) {
    const std::size_t w = tr * step;
    const std::size_t ia = (k1 >= lo_allowed + w) ? k1 - w : lo_allowed;
    const std::size_t ib = (k2 + w < n_ - 1) ? k2 + w : n_ - 1;
    Cut c{};
    if (evaluate_cut(ia, ib, branch, flip, &c)) {
      if (!best.found || c.max_error_deg < best.max_error_deg) best = c;
    }
    if (best.found && ++extra_after_found > 60) break;
    if (ia == lo_allowed && ib == n_ - 1) break;
  }
  return best;
}

void Planner::apply_cut(const Cut& c, int branch) {
  const AxisConfig& ax1 = m_.axis(1);
  double prev = s_[c.ia].ref_deg[1];
  for (std::size_t k = c.ia; k <= c.ib; ++k) {
    const double t = track_t_s(k) - track_t_s(c.ia);
    const double a0 = detail::profile_state(c.profile, t).x;
    double a1 = nearest_turn(m_.best_secondary_deg(a0, s_[k].enu, nullptr), prev);
    if (a1 > ax1.max_deg) a1 = ax1.max_deg;
    if (a1 < ax1.min_deg) a1 = ax1.min_deg;
    s_[k].motor_usteps[0] = a0;
    s_[k].motor_usteps[1] = a1;
    prev = a1;
  }
  if (c.flip) {
    const AxisAngles o = m_.inverse(s_[c.ib].enu, 1 - branch);
    unwrap_from(c.ib, 1 - branch, nearest_turn(o.deg[0], s_[c.ia].ref_deg[0]));
  }
}

std::int64_t Planner::g_time_us(std::size_t g) const {
  if (g < n_in_) return static_cast<std::int64_t>(g) * grid_;
  if (g < n_in_ + n_) return lead_in_us_ + track_t_us(g - n_in_);
  return lead_in_us_ + dur_ + static_cast<std::int64_t>(g - n_in_ - n_ + 1) * grid_;
}

double Planner::g_pos_raw(std::size_t g, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (g < n_in_) {
    const double T = us_to_s(lead_in_us_);
    const double t = us_to_s(g_time_us(g));
    const double v = v_start_[i];
    return s_[0].motor_usteps[i] - v * T / 2 + 0.5 * (v / T) * t * t;
  }
  if (g < n_in_ + n_) return s_[g - n_in_].motor_usteps[i];
  const double T = us_to_s(lead_out_us_);
  const double u = us_to_s(g_time_us(g) - lead_in_us_ - dur_);
  const double v = v_end_[i];
  return s_[n_ - 1].motor_usteps[i] + v * u - 0.5 * (v / T) * u * u;
}

double Planner::g_rate_raw(std::size_t g, int axis) const {
  const auto i = static_cast<std::size_t>(axis);
  if (g < n_in_) return v_start_[i] * us_to_s(g_time_us(g)) / us_to_s(lead_in_us_);
  if (g >= n_in_ + n_) {
    const double u = us_to_s(g_time_us(g) - lead_in_us_ - dur_);
    return v_end_[i] * (1.0 - u / us_to_s(lead_out_us_));
  }
  const std::size_t k = g - n_in_;
  if (k == 0) return v_start_[i];
  if (k == n_ - 1) return v_end_[i];
  // Three-point derivative on the (possibly non-uniform at the end) track grid.
  const double h1 = track_t_s(k) - track_t_s(k - 1);
  const double h2 = track_t_s(k + 1) - track_t_s(k);
  const double f0 = s_[k - 1].motor_usteps[i];
  const double f1 = s_[k].motor_usteps[i];
  const double f2 = s_[k + 1].motor_usteps[i];
  return -h2 / (h1 * (h1 + h2)) * f0 + (h2 - h1) / (h1 * h2) * f1 + h1 / (h2 * (h1 + h2)) * f2;
}

// Cubic Hermite through the exact knot values (unrounded) vs the trajectory on the grid.
bool Planner::segment_ok(std::size_t a, std::size_t b, double bound) const {
  const double h = us_to_s(g_time_us(b) - g_time_us(a));
  for (int ax = 0; ax < 2; ++ax) {
    const double p0 = g_pos(a, ax);
    const double dp = g_pos(b, ax) - p0;
    const double r0 = g_rate(a, ax) * h;
    const double r1 = g_rate(b, ax) * h;
    const double c2 = 3 * dp - 2 * r0 - r1;
    const double c3 = -2 * dp + r0 + r1;
    for (std::size_t g = a + 1; g < b; ++g) {
      const double s = us_to_s(g_time_us(g) - g_time_us(a)) / h;
      const double v = p0 + s * (r0 + s * (c2 + s * c3));
      if (!(std::fabs(v - g_pos(g, ax)) <= bound)) return false;
    }
  }
  return true;
}

Result<bool, PlanError> Planner::place_keyframes(PlanResult* r) {
  const std::size_t G = grid_count();
  const double bound = set_.error_bound_usteps;
  const auto max_span = static_cast<std::size_t>(set_.max_keyframe_step_us / grid_);
  const auto fixed_span = static_cast<std::size_t>(
      set_.fixed_step_us / grid_ > 0 ? set_.fixed_step_us / grid_ : 1);
  std::size_t count = 0;
  double spacing_min = 1e300, spacing_max = 0;
  auto emit = [&](std::size_t g) {
    if (count < buf_.keyframe_capacity) {
      Keyframe& k = buf_.keyframes[count];
      k.t_us = g_time_us(g);
      for (int ax = 0; ax < 2; ++ax) {
        const auto i = static_cast<std::size_t>(ax);
        k.pos_usteps[i] = plan_quantise_position(g_pos(g, ax));
        k.rate_usteps_s[i] = detail::quantise_rate(g_rate(g, ax));
      }
    }
    ++count;
  };
  auto rounding = [&](std::size_t g) {
    double e = 0;
    for (int ax = 0; ax < 2; ++ax) {
      const double p = g_pos(g, ax);
      e = std::fmax(e, std::fabs(p - plan_quantise_position(p)));
    }
    return e;
  };
  std::size_t a = 0;
  emit(0);
  std::size_t knots_over = 0;
  while (a < G - 1) {
    std::size_t b;
    if (set_.sampling == SamplingMode::kFixed) {
      b = a + fixed_span < G - 1 ? a + fixed_span : G - 1;
    } else {
      // Doubling, then bisection for the longest segment within the bound.
      std::size_t good = a + 1;
      std::size_t span = 2;
      std::size_t bad = kNoIndex;
      while (true) {
        const std::size_t c = a + span;
        if (c > G - 1 || span > max_span) {
          const std::size_t cap = a + max_span < G - 1 ? a + max_span : G - 1;
          if (segment_ok(a, cap, bound)) {
            good = cap;
          } else {
            bad = cap;
          }
          break;
        }
        if (!segment_ok(a, c, bound)) {
          bad = c;
          break;
        }
        good = c;
        span *= 2;
      }
      if (bad != kNoIndex) {
        while (bad - good > 1) {
          const std::size_t mid = good + (bad - good) / 2;
          if (segment_ok(a, mid, bound)) {
            good = mid;
          } else {
            bad = mid;
          }
        }
      }
      b = good;
      // Prefer a knot whose rounding to the format's position grid (1/256 microstep) is small
      // (up to 24 grid steps back); only matters for bounds below ~1/128 microstep.
      if (b < G - 1 && rounding(b) > bound / 2) {
        std::size_t best = b;
        double best_r = rounding(b);
        for (std::size_t c = b; c > a + 1 && c + 24 > b; --c) {
          const double rc = rounding(c - 1);
          if (rc < best_r) {
            best_r = rc;
            best = c - 1;
            if (rc <= bound / 4) break;
          }
        }
        b = best;
      }
    }
    if (rounding(b) > bound / 2) ++knots_over;
    const double sp = us_to_s(g_time_us(b) - g_time_us(a));
    spacing_min = std::fmin(spacing_min, sp);
    spacing_max = std::fmax(spacing_max, sp);
    emit(b);
    a = b;
  }
  if (count > buf_.keyframe_capacity) {
    PlanError e = error_of(PlanErrorCode::kKeyframeCapacity);
    e.needed = count;
    return fail(e);
  }
  r->keyframe_count = count;
  r->end_us = buf_.keyframes[count - 1].t_us;
  SamplingReport& sr = r->sampling;
  sr.mode = set_.sampling;
  sr.keyframes = count;
  sr.bound_usteps = bound;
  sr.spacing_min_s = count > 1 ? spacing_min : 0;
  sr.spacing_max_s = spacing_max;
  sr.spacing_median_s = count > 1 ? us_to_s(r->end_us) / static_cast<double>(count - 1) : 0;
  sr.knots_over_bound = knots_over;
  // Stored plan (rounded, quantised) vs the planned trajectory on the grid.
  for (int ax = 0; ax < 2; ++ax) sr.max_error_usteps[ax] = 0;
  for (std::size_t g = 0; g < G; ++g) {
    for (int ax = 0; ax < 2; ++ax) {
      const double st = keyframe_state(buf_.keyframes, count, ax, g_time_us(g)).pos_usteps;
      const auto i = static_cast<std::size_t>(ax);
      sr.max_error_usteps[i] = std::fmax(sr.max_error_usteps[i], std::fabs(st - g_pos(g, ax)));
    }
  }
  return true;
}

Result<bool, PlanError> Planner::verify(PlanResult* r) {
  const Keyframe* kf = buf_.keyframes;
  const std::size_t n = r->keyframe_count;
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const AxisConfig& a = m_.axis(ax);
    const double k = usteps_per_deg(a);
    double pmin = 1e300, pmax = -1e300, vpk = 0, apk = 0;
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const double h = us_to_s(kf[j + 1].t_us - kf[j].t_us);
      const double p0 = kf[j].pos_usteps[i];
      const double dp = kf[j + 1].pos_usteps[i] - p0;
      const double r0 = static_cast<double>(kf[j].rate_usteps_s[i]) * h;
      const double r1 = static_cast<double>(kf[j + 1].rate_usteps_s[i]) * h;
      const double c2 = 3 * dp - 2 * r0 - r1;
      const double c3 = -2 * dp + r0 + r1;
      // p(s) = p0 + r0 s + c2 s^2 + c3 s^3; p' = r0 + 2 c2 s + 3 c3 s^2; p'' = 2 c2 + 6 c3 s.
      auto pos = [&](double s) { return p0 + s * (r0 + s * (c2 + s * c3)); };
      auto vel = [&](double s) { return (r0 + s * (2 * c2 + s * 3 * c3)) / h; };
      double cand[4] = {0.0, 1.0, -1.0, -1.0};
      if (c3 != 0) {
        const double disc = 4 * c2 * c2 - 12 * c3 * r0;
        if (disc >= 0) {
          cand[2] = (-2 * c2 + std::sqrt(disc)) / (6 * c3);
          cand[3] = (-2 * c2 - std::sqrt(disc)) / (6 * c3);
        }
      } else if (c2 != 0) {
        cand[2] = -r0 / (2 * c2);
      }
      for (double s : cand) {
        if (s < 0 || s > 1) continue;
        pmin = std::fmin(pmin, pos(s));
        pmax = std::fmax(pmax, pos(s));
      }
      vpk = std::fmax(vpk, std::fmax(std::fabs(vel(0)), std::fabs(vel(1))));
      if (c3 != 0) {
        const double sv = -c2 / (3 * c3);
        if (sv > 0 && sv < 1) vpk = std::fmax(vpk, std::fabs(vel(sv)));
      }
      apk = std::fmax(apk, std::fmax(std::fabs(2 * c2), std::fabs(2 * c2 + 6 * c3)) / (h * h));
    }
    AxisUsage& u = r->axis[i];
    const double dmin = deg_from_usteps(a, a.direction > 0 ? pmin : pmax);
    const double dmax = deg_from_usteps(a, a.direction > 0 ? pmax : pmin);
    u.min_deg = dmin;
    u.max_deg = dmax;
    u.min_limit_deg = a.min_deg;
    u.max_limit_deg = a.max_deg;
    u.max_rate_deg_s = vpk / k;
    u.rate_limit_deg_s = a.max_rate_deg_s;
    u.max_accel_deg_s2 = apk / k;
    u.accel_limit_deg_s2 = a.max_accel_deg_s2;
    u.backlash_reversals = reversals_seen_[i];
    // Half a microstep of rounding at the knots; with backlash the motor may pass the axis's
    // soft limits by half the play (the load, dragged, stays inside; docs/mounts.md).
    const double tol_deg = 0.5 / k + 0.5 * a.backlash_deg;
    PlanError e = error_of(PlanErrorCode::kVerification);
    e.axis = static_cast<std::uint8_t>(ax);
    e.at = r->start;
    if (dmin < a.min_deg - tol_deg || dmax > a.max_deg + tol_deg) {
      e.limit_kind = dmin < a.min_deg - tol_deg ? LimitKind::kBelowMin : LimitKind::kAboveMax;
      e.value = dmin < a.min_deg - tol_deg ? dmin : dmax;
      e.limit = dmin < a.min_deg - tol_deg ? a.min_deg : a.max_deg;
      return fail(e);
    }
    if (u.max_rate_deg_s > a.max_rate_deg_s) {
      e.limit_kind = LimitKind::kRate;
      e.value = u.max_rate_deg_s;
      e.limit = a.max_rate_deg_s;
      return fail(e);
    }
    if (u.max_accel_deg_s2 > a.max_accel_deg_s2) {
      e.limit_kind = LimitKind::kAccel;
      e.value = u.max_accel_deg_s2;
      e.limit = a.max_accel_deg_s2;
      return fail(e);
    }
  }
  return true;
}

void Planner::replay(PlanResult* r) {
  const std::int64_t step = set_.replay_step_us;
  double outside = 0;
  for (std::size_t d = 0; d < dev_count_; ++d) dev_[d].max_error_deg = 0;
  reset_load(*r);
  for (std::int64_t t = 0; t <= dur_; t += step) {
    Vec3 target{};
    const std::int64_t pt = lead_in_us_ + t;
    const AxisAngles a = load_deg(*r, pt);
    if (!rq_.track(rq_.track_start + t, &target)) continue;
    const double e = sep_deg(m_.forward(a.deg[0], a.deg[1]), unit(target));
    bool in_dev = false;
    for (std::size_t d = 0; d < dev_count_; ++d) {
      if (pt >= dev_[d].start_us && pt <= dev_[d].end_us) {
        in_dev = true;
        if (e > dev_[d].max_error_deg) {
          dev_[d].max_error_deg = e;
          dev_[d].max_error_at_us = pt;
        }
      }
    }
    if (!in_dev) outside = std::fmax(outside, e);
  }
  r->sampling.max_tracking_error_deg = outside;
}

EmissionBlock Planner::block_at(Instant t, Vec3 beam, Vec3 target, double guard_deg,
                                double* sun_sep_deg) const {
  const SafetySettings& sf = rq_.safety;
  for (std::size_t i = 0; i < sf.forbidden_count; ++i) {
    if (t >= sf.forbidden[i].start && t < sf.forbidden[i].end) return EmissionBlock::kForbidden;
  }
  *sun_sep_deg = 180.0;
  if (sf.sun_exclusion_deg > 0) {
    const SunPosition sun = sun_position_at(t);
    const EarthRotation rot = earth_rotation_at(t, sf.dut1_s);
    const Vec3 sun_enu = unit(pef_to_enu(station_, teme_to_pef(rot, sun.teme_unit)));
    *sun_sep_deg = std::fmin(sep_deg(beam, sun_enu), sep_deg(target, sun_enu));
    if (*sun_sep_deg < sf.sun_exclusion_deg + guard_deg) return EmissionBlock::kSun;
  }
  const double el_beam = std::asin(std::fmax(-1.0, std::fmin(1.0, beam.z))) * kRadToDeg;
  const double el_tgt = std::asin(std::fmax(-1.0, std::fmin(1.0, target.z))) * kRadToDeg;
  if (std::fmin(el_beam, el_tgt) < sf.min_emission_elevation_deg + guard_deg) {
    return EmissionBlock::kElevation;
  }
  if (sf.horizon.count > 0) {
    double az = 0, el = 0;
    az_el_of_enu(beam, &az, &el);
    if (el < horizon_mask_elevation_deg(sf.horizon, az) + guard_deg) {
      return EmissionBlock::kHorizonMask;
    }
    az_el_of_enu(target, &az, &el);
    if (el < horizon_mask_elevation_deg(sf.horizon, az) + guard_deg) {
      return EmissionBlock::kHorizonMask;
    }
  }
  if (sep_deg(beam, target) > sf.max_emission_error_deg) return EmissionBlock::kPointingError;
  return EmissionBlock::kNone;
}

Result<bool, PlanError> Planner::emission(PlanResult* r) {
  const SafetySettings& sf = rq_.safety;
  EmissionReport& er = r->emission;
  er = EmissionReport{};
  er.min_sun_separation_deg = 180.0;
  er.min_elevation_deg = 90.0;
  // Guard: how far the beam can move between two checks (the faster axis at its full rate).
  const double guard =
      std::fmax(m_.axis(0).max_rate_deg_s, m_.axis(1).max_rate_deg_s) * us_to_s(grid_);
  std::size_t count = 0;
  bool open = false;
  std::int64_t open_at = 0, last_ok = 0;
  auto close = [&](std::int64_t end_us) {
    if (end_us - open_at >= sf.min_window_us && end_us > open_at) {
      if (count < buf_.window_capacity) buf_.windows[count] = EmissionWindow{open_at, end_us};
      ++count;
      er.emission_s += us_to_s(end_us - open_at);
    }
    open = false;
  };
  auto in_requested = [&](Instant t) {
    if (sf.requested == nullptr) return true;
    for (std::size_t i = 0; i < sf.requested_count; ++i) {
      if (t >= sf.requested[i].start && t < sf.requested[i].end) return true;
    }
    return false;
  };
  reset_load(*r);
  for (std::size_t k = 0; k < n_; ++k) {
    const Instant t = rq_.track_start + track_t_us(k);
    const std::int64_t pt = lead_in_us_ + track_t_us(k);
    const AxisAngles a = load_deg(*r, pt);
    const Vec3 beam = m_.forward(a.deg[0], a.deg[1]);
    double sun_sep = 180;
    EmissionBlock b = block_at(t, beam, s_[k].enu, guard, &sun_sep);
    if (b == EmissionBlock::kNone) {
      for (std::size_t d = 0; d < dev_count_; ++d) {
        const DeviationKind kd = dev_[d].kind;
        if ((kd == DeviationKind::kLeadIn || kd == DeviationKind::kLeadOut || kd == DeviationKind::kRewind) &&
            pt >= dev_[d].start_us && pt <= dev_[d].end_us) {
          b = EmissionBlock::kNotTracking;
        }
      }
    }
    const bool want = in_requested(t);
    if (b != EmissionBlock::kNone) {
      const double h = k + 1 < n_ ? us_to_s(track_t_us(k + 1) - track_t_us(k)) : 0.0;
      er.blocked_s[static_cast<std::size_t>(b)] += h;
      if (want && sf.requested != nullptr) {
        PlanError e = error_of(PlanErrorCode::kEmissionUnsafe);
        e.block = b;
        e.at = t;
        e.value = b == EmissionBlock::kSun ? sun_sep : beam.z;
        e.limit = b == EmissionBlock::kSun ? sf.sun_exclusion_deg : sf.min_emission_elevation_deg;
        if (b == EmissionBlock::kElevation || b == EmissionBlock::kHorizonMask) {
          e.value = std::asin(std::fmax(-1.0, std::fmin(1.0, beam.z))) * kRadToDeg;
        }
        return fail(e);
      }
    }
    const bool ok = want && b == EmissionBlock::kNone;
    if (ok) {
      if (!open) {
        open = true;
        open_at = pt;
      }
      last_ok = pt;
      er.min_sun_separation_deg = std::fmin(er.min_sun_separation_deg, sun_sep);
      er.min_elevation_deg = std::fmin(
          er.min_elevation_deg, std::asin(std::fmax(-1.0, std::fmin(1.0, beam.z))) * kRadToDeg);
      er.max_error_deg = std::fmax(er.max_error_deg, sep_deg(beam, s_[k].enu));
    } else if (open) {
      close(last_ok);
    }
  }
  if (open) close(last_ok);
  // Requested windows must lie inside the track.
  if (sf.requested != nullptr) {
    for (std::size_t i = 0; i < sf.requested_count; ++i) {
      if (sf.requested[i].start < rq_.track_start || sf.requested[i].end > rq_.track_end) {
        PlanError e = error_of(PlanErrorCode::kEmissionUnsafe);
        e.block = EmissionBlock::kOutsideTrack;
        e.at = sf.requested[i].start < rq_.track_start ? sf.requested[i].start
                                                        : sf.requested[i].end;
        return fail(e);
      }
    }
  }
  if (count > buf_.window_capacity) {
    PlanError e = error_of(PlanErrorCode::kWindowCapacity);
    e.needed = count;
    return fail(e);
  }
  er.windows = count;
  r->window_count = count;
  return true;
}

Result<PlanResult, PlanError> Planner::run() {
  grid_ = set_.grid_step_us;
  dur_ = rq_.track_end - rq_.track_start;
  s_ = buf_.scratch;
  n_ = plan_scratch_count(rq_.track_start, rq_.track_end, grid_);
  if (n_ > buf_.scratch_capacity || s_ == nullptr) {
    PlanError e = error_of(PlanErrorCode::kScratchCapacity);
    e.needed = n_;
    return fail(e);
  }
  if (buf_.keyframes == nullptr || buf_.keyframe_capacity < 2) {
    PlanError e = error_of(PlanErrorCode::kKeyframeCapacity);
    e.needed = 2;
    return fail(e);
  }
  const SafetySettings& sf = rq_.safety;
  if (sf.sun_exclusion_deg > 0) {
    if (sf.station == nullptr) {
      PlanError e = error_of(PlanErrorCode::kInvalidSafety);
      e.value = sf.sun_exclusion_deg;
      return fail(e);
    }
    station_ = *sf.station;
  }
  for (std::size_t i = 0; i + 1 < sf.horizon.count; ++i) {
    if (!(sf.horizon.az_deg[i] < sf.horizon.az_deg[i + 1])) {
      PlanError e = error_of(PlanErrorCode::kInvalidSafety);
      e.value = sf.horizon.az_deg[i + 1];
      return fail(e);
    }
  }
  for (std::size_t i = 0; i < sf.forbidden_count; ++i) {
    if (!(sf.forbidden[i].start < sf.forbidden[i].end)) {
      PlanError e = error_of(PlanErrorCode::kInvalidSafety);
      e.at = sf.forbidden[i].start;
      return fail(e);
    }
  }
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    vmax_[i] = m_.axis(ax).max_rate_deg_s * set_.rate_margin;
    amax_[i] = m_.axis(ax).max_accel_deg_s2 * set_.accel_margin;
  }

  // 1. Sample the track.
  for (std::size_t k = 0; k < n_; ++k) {
    const Instant t = rq_.track_start + track_t_us(k);
    Vec3 v{};
    if (!rq_.track(t, &v) || !(norm(v) > 0)) {
      PlanError e = error_of(PlanErrorCode::kTrack);
      e.at = t;
      return fail(e);
    }
    s_[k].enu = unit(v);
  }
  PlanResult r{};
  r.track_start = rq_.track_start;
  r.track_end = rq_.track_end;

  // 2. The direct track on the first solution; the reference rule's numbers from it.
  int branch = 0;
  unwrap_from(0, branch, m_.inverse(s_[0].enu, 0).deg[0]);
  {
    SamplingReport& sr = r.sampling;
    for (int ax = 0; ax < 2; ++ax) sr.theta_mec_deg[ax] = m_.axis(ax).deg_per_microstep();
    const double theta = std::fmin(sr.theta_mec_deg[0], sr.theta_mec_deg[1]);
    sr.reference_rule_step_s = (0.2 / 0.05) * theta;
    sr.compare_step_s = us_to_s(set_.compare_step_us);
    const double steps_s[2] = {sr.reference_rule_step_s, sr.compare_step_s};
    double* outs[2] = {sr.reference_rule_dtheta_max_deg, sr.compare_dtheta_max_deg};
    for (int w = 0; w < 2; ++w) {
      auto lag = static_cast<std::size_t>(std::nearbyint(steps_s[w] / us_to_s(grid_)));
      if (lag == 0) lag = 1;
      for (int ax = 0; ax < 2; ++ax) {
        double mx = 0;
        for (std::size_t k = 0; k + lag < n_; ++k) {
          mx = std::fmax(mx, std::fabs(s_[k + lag].ref_deg[ax] - s_[k].ref_deg[ax]));
        }
        outs[w][ax] = mx;
      }
    }
  }
  for (std::size_t k = 0; k < n_; ++k) {
    s_[k].motor_usteps[0] = s_[k].ref_deg[0];
    s_[k].motor_usteps[1] = s_[k].ref_deg[1];
  }
  r.start_solution = 0;

  // 3. Keyholes: where the direct track needs more than the planning limits.
  std::size_t k = 0;
  std::size_t lo_allowed = 0;
  while (k < n_) {
    // Copy the current solution's direct track until the next violation.
    std::size_t k1 = kNoIndex;
    for (; k < n_; ++k) {
      s_[k].motor_usteps[0] = s_[k].ref_deg[0];
      s_[k].motor_usteps[1] = s_[k].ref_deg[1];
      if (violates(k, 0) || violates(k, 1)) {
        k1 = k;
        break;
      }
    }
    if (k1 == kNoIndex) break;
    const int axis = violates(k1, 0) ? 0 : 1;
    std::size_t k2 = k1;
    double need_rate = 0, need_accel = 0;
    const auto gap = static_cast<std::size_t>(2'000'000 / grid_);
    for (std::size_t j = k1; j < n_ && j <= k2 + gap; ++j) {
      if (violates(j, axis)) {
        k2 = j;
        need_rate = std::fmax(need_rate, std::fabs(ref_rate(j, axis)));
        need_accel = std::fmax(need_accel, std::fabs(ref_accel(j, axis)));
      }
    }
    PlanError e = error_of(PlanErrorCode::kKeyhole);
    e.axis = static_cast<std::uint8_t>(axis);
    e.at = rq_.track_start + track_t_us(k1);
    const bool rate_bad = std::fabs(ref_rate(k1, axis)) > vmax_[axis];
    e.limit_kind = rate_bad ? LimitKind::kRate : LimitKind::kAccel;
    e.value = rate_bad ? std::fabs(ref_rate(k1, axis)) : std::fabs(ref_accel(k1, axis));
    e.limit = rate_bad ? m_.axis(axis).max_rate_deg_s : m_.axis(axis).max_accel_deg_s2;
    if (!set_.allow_corner_cut) return fail(e);
    if (axis == 1) {
      // The secondary alone: replace [ia, ib] around the violation by the bang-coast-bang
      // profile between the track's states there, the primary following the track. Windows
      // widen by 0.1 s; of the feasible ones that stay inside the soft limits (up to 6 s
      // wider than the first) the one of smallest maximum pointing error is kept.
      const AxisConfig& a1 = m_.axis(1);
      const std::size_t step = static_cast<std::size_t>(100'000 / grid_ > 0 ? 100'000 / grid_ : 1);
      bool done = false;
      std::size_t best_a = 0, best_b = 0, extra = 0;
      double best_err = 1e300;
      detail::Profile best_p{};
      for (std::size_t w = step; w <= 1200 * step; w += step) {
        const std::size_t ia = k1 >= lo_allowed + w ? k1 - w : lo_allowed;
        const std::size_t ib = k2 + w < n_ - 1 ? k2 + w : n_ - 1;
        detail::Profile p{};
        if (detail::solve_profile(s_[ia].ref_deg[1], ref_rate(ia, 1), s_[ib].ref_deg[1], ref_rate(ib, 1),
                                  track_t_s(ib) - track_t_s(ia), vmax_[1], amax_[1], &p)) {
          double mn = 0, mx = 0;
          detail::profile_range(p, &mn, &mx);
          if (mn >= a1.min_deg && mx <= a1.max_deg) {
            double err = 0;
            for (std::size_t j = ia; j <= ib; ++j) {
              const double a1_deg = detail::profile_state(p, track_t_s(j) - track_t_s(ia)).x;
              err = std::fmax(err, sep_deg(m_.forward(s_[j].ref_deg[0], a1_deg), s_[j].enu));
            }
            if (err < best_err) {
              best_err = err;
              best_a = ia;
              best_b = ib;
              best_p = p;
            }
            done = true;
          }
        }
        if (done && ++extra > 60) break;
        if (ia == lo_allowed && ib == n_ - 1) break;
      }
      if (done) {
        if (dev_count_ == kMaxDeviations) return fail(error_of(PlanErrorCode::kTooManyDeviations));
        for (std::size_t j = best_a; j <= best_b; ++j) {
          s_[j].motor_usteps[0] = s_[j].ref_deg[0];
          s_[j].motor_usteps[1] = detail::profile_state(best_p, track_t_s(j) - track_t_s(best_a)).x;
        }
        Deviation& d = dev_[dev_count_++];
        d = Deviation{};
        d.kind = DeviationKind::kAxisLimit;
        d.axis = 1;
        d.start_us = track_t_us(best_a);  // track time; plan time added after the lead-in
        d.end_us = track_t_us(best_b);
        d.start = rq_.track_start + d.start_us;
        d.end = rq_.track_start + d.end_us;
        d.max_error_deg = best_err;
        d.needed_rate_deg_s = need_rate;
        d.needed_accel_deg_s2 = need_accel;
        lo_allowed = best_b;
        k = best_b + 1;
      }
      if (!done) {
        e.code = PlanErrorCode::kInfeasible;
        return fail(e);
      }
      continue;
    }
    Cut best = search_cut(lo_allowed, k1, k2, branch, false);
    if (set_.allow_flip && m_.second_branch_allowed()) {
      const Cut f = search_cut(lo_allowed, k1, k2, branch, true);
      if (f.found && (!best.found || f.max_error_deg < best.max_error_deg)) best = f;
    }
    if (!best.found) {
      e.code = PlanErrorCode::kInfeasible;
      return fail(e);
    }
    if (best.max_error_deg > set_.max_keyhole_error_deg) {
      PlanError ke = error_of(PlanErrorCode::kKeyholeError);
      ke.value = best.max_error_deg;
      ke.limit = set_.max_keyhole_error_deg;
      ke.at = rq_.track_start + track_t_us(k1);
      return fail(ke);
    }
    if (dev_count_ == kMaxDeviations) return fail(error_of(PlanErrorCode::kTooManyDeviations));
    apply_cut(best, branch);
    Deviation& d = dev_[dev_count_++];
    d.kind = DeviationKind::kKeyhole;
    d.axis = 0;
    d.switches_solution = best.flip;
    d.start_us = track_t_us(best.ia);  // track time; plan time added after the lead-in
    d.end_us = track_t_us(best.ib);
    d.start = rq_.track_start + d.start_us;
    d.end = rq_.track_start + d.end_us;
    d.max_error_deg = best.max_error_deg;
    d.needed_rate_deg_s = need_rate;
    d.needed_accel_deg_s2 = need_accel;
    if (best.flip) branch = 1 - branch;
    lo_allowed = best.ib;
    k = best.ib + 1;
  }
  r.end_solution = branch;

  // 4. Lead-in / lead-out from and to rest, then the k*360 shift of the primary.
  double v0[2], v1[2];
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const double h0 = track_t_s(1);
    const double h1 = track_t_s(n_ - 1) - track_t_s(n_ - 2);
    v0[i] = (s_[1].motor_usteps[i] - s_[0].motor_usteps[i]) / h0;
    v1[i] = (s_[n_ - 1].motor_usteps[i] - s_[n_ - 2].motor_usteps[i]) / h1;
  }
  double lead_s = us_to_s(set_.min_lead_in_us);
  for (std::size_t i = 0; i < 2; ++i) {
    lead_s = std::fmax(lead_s, std::fabs(v0[i]) / amax_[i]);
    lead_s = std::fmax(lead_s, std::fabs(v1[i]) / amax_[i]);
  }
  const std::int64_t lead_steps = static_cast<std::int64_t>(std::ceil(lead_s * 1e6 / us_to_s(grid_) * 1e-6));
  n_in_ = static_cast<std::size_t>(lead_steps);
  n_out_ = n_in_;
  lead_in_us_ = lead_steps * grid_;
  lead_out_us_ = lead_in_us_;
  const double T = us_to_s(lead_in_us_);
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (std::size_t j = 0; j < n_; ++j) {
    for (std::size_t i = 0; i < 2; ++i) {
      lo[i] = std::fmin(lo[i], s_[j].motor_usteps[i]);
      hi[i] = std::fmax(hi[i], s_[j].motor_usteps[i]);
    }
  }
  // Secondary axis: where a lead-in from rest (or a lead-out to rest) outside the track would
  // leave the soft limits -- elevation 0..90 with a pass that starts at 0 -- the axis waits at
  // rest at the track's first point instead and catches up inside the track (a kLeadIn
  // deviation, emission off), or slows down to rest at its last point (kLeadOut).
  {
    const AxisConfig& a1 = m_.axis(1);
    const double pre1 = s_[0].motor_usteps[1] - v0[1] * T / 2;
    const double post1 = s_[n_ - 1].motor_usteps[1] + v1[1] * T / 2;
    for (int end = 0; end < 2; ++end) {
      const double p = end == 0 ? pre1 : post1;
      if (p >= a1.min_deg && p <= a1.max_deg) continue;
      if (!catch_up(end == 1)) {
        PlanError e = error_of(PlanErrorCode::kPositionLimit);
        e.axis = 1;
        e.value = p;
        e.limit = p < a1.min_deg ? a1.min_deg : a1.max_deg;
        e.limit_kind = p < a1.min_deg ? LimitKind::kBelowMin : LimitKind::kAboveMax;
        e.at = end == 0 ? rq_.track_start : rq_.track_end;
        return fail(e);
      }
      if (end == 0) v0[1] = 0;
      else v1[1] = 0;
    }
    lo[1] = 1e300;
    hi[1] = -1e300;
    for (std::size_t j = 0; j < n_; ++j) {
      lo[1] = std::fmin(lo[1], s_[j].motor_usteps[1]);
      hi[1] = std::fmax(hi[1], s_[j].motor_usteps[1]);
    }
  }
  double pre[2], post[2];
  for (std::size_t i = 0; i < 2; ++i) {
    pre[i] = s_[0].motor_usteps[i] - v0[i] * T / 2;
    post[i] = s_[n_ - 1].motor_usteps[i] + v1[i] * T / 2;
    lo[i] = std::fmin(lo[i], std::fmin(pre[i], post[i]));
    hi[i] = std::fmax(hi[i], std::fmax(pre[i], post[i]));
  }
  const AxisConfig& ax0 = m_.axis(0);
  const AxisConfig& ax1 = m_.axis(1);
  const double cur0 = rq_.has_current_position ? rq_.current_axis_deg[0] : ax0.home_deg;
  const double cur1 = rq_.has_current_position ? rq_.current_axis_deg[1] : ax1.home_deg;
  // Every k with lo + 360k >= min and hi + 360k <= max; the one nearest the current position.
  auto k_lo = static_cast<std::int32_t>(std::ceil((ax0.min_deg - lo[0]) / 360.0 - 1e-12));
  auto k_hi = static_cast<std::int32_t>(std::floor((ax0.max_deg - hi[0]) / 360.0 + 1e-12));
  if (k_lo > k_hi && set_.rewind == RewindPolicy::kOutsideEmission && plan_rewind(pre[0], &post[0], &lo[0], &hi[0])) {
    k_lo = static_cast<std::int32_t>(std::ceil((ax0.min_deg - lo[0]) / 360.0 - 1e-12));
    k_hi = static_cast<std::int32_t>(std::floor((ax0.max_deg - hi[0]) / 360.0 + 1e-12));
    r.rewind_count = 1;
  }
  if (k_lo > k_hi) {
    PlanError e = error_of(PlanErrorCode::kNoShiftFits);
    e.value = lo[0];
    e.value2 = hi[0];
    e.limit = ax0.max_deg - ax0.min_deg;
    e.at = rq_.track_start;
    return fail(e);
  }
  std::int32_t turns = k_lo;
  for (std::int32_t t = k_lo; t <= k_hi; ++t) {
    if (std::fabs(pre[0] + 360.0 * t - cur0) < std::fabs(pre[0] + 360.0 * turns - cur0)) turns = t;
  }
  const double shift = 360.0 * turns;
  if (lo[1] < ax1.min_deg || hi[1] > ax1.max_deg) {
    PlanError e = error_of(PlanErrorCode::kPositionLimit);
    e.axis = 1;
    const bool below = lo[1] < ax1.min_deg;
    e.value = below ? lo[1] : hi[1];
    e.limit = below ? ax1.min_deg : ax1.max_deg;
    e.limit_kind = below ? LimitKind::kBelowMin : LimitKind::kAboveMax;
    for (std::size_t j = 0; j < n_; ++j) {
      if (s_[j].motor_usteps[1] == e.value) e.at = rq_.track_start + track_t_us(j);
    }
    return fail(e);
  }
  r.turns = turns;
  r.primary_offset_deg = shift + (s_[0].motor_usteps[0] - m_.inverse(s_[0].enu, 0).deg[0]);
  const double cur[2] = {cur0, cur1};
  for (std::size_t i = 0; i < 2; ++i) {
    const double sh = i == 0 ? shift : 0.0;
    const AxisConfig& a = m_.axis(static_cast<int>(i));
    r.preposition_deg[i] = pre[i] + sh;
    r.preposition_usteps[i] = round_usteps(usteps_from_deg(a, pre[i] + sh));
    r.preposition_move_deg[i] = pre[i] + sh - cur[i];
    r.preposition_approach[i] = v0[i] >= 0 ? 1 : -1;
    v_start_[i] = usteps_from_deg(a, v0[i]);
    v_end_[i] = usteps_from_deg(a, v1[i]);
    for (std::size_t j = 0; j < n_; ++j) {
      s_[j].motor_usteps[i] = usteps_from_deg(a, s_[j].motor_usteps[i] + sh);
    }
  }
  {
    double slew = 0;
    for (int i = 0; i < 2; ++i) {
      const AxisConfig& a = m_.axis(i);
      const double dx = std::fabs(r.preposition_move_deg[i]);
      const double tv = a.max_rate_deg_s / a.max_accel_deg_s2;
      const double t = dx < a.max_rate_deg_s * tv ? 2 * std::sqrt(dx / a.max_accel_deg_s2)
                                                  : dx / a.max_rate_deg_s + tv;
      slew = std::fmax(slew, t);
    }
    r.preposition_slew_s = slew;
  }
  r.start = rq_.track_start - lead_in_us_;
  r.track_start_us = lead_in_us_;
  r.track_end_us = lead_in_us_ + dur_;
  for (std::size_t d = 0; d < dev_count_; ++d) {
    dev_[d].start_us += lead_in_us_;
    dev_[d].end_us += lead_in_us_;
  }

  // 5. Backlash: the take-up at every reversal (the pre-position moves by the first offset).
  find_reversals();
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const double o = backlash_offset(ax, 0, nullptr);
    r.preposition_usteps[i] = round_usteps(g_pos(0, ax));
    r.preposition_deg[i] += deg_from_usteps(m_.axis(ax), o);
    r.preposition_move_deg[i] += deg_from_usteps(m_.axis(ax), o);
  }

  // 6. Keyframes, verification, replay, emission.
  auto kr = place_keyframes(&r);
  if (!kr) return fail(kr.error());
  auto vr = verify(&r);
  if (!vr) {
    PlanError e = vr.error();
    e.at = r.start;
    return fail(e);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    double pr = 0, pa = 0;
    for (std::size_t j = 1; j + 1 < n_; ++j) {
      pr = std::fmax(pr, std::fabs(ref_rate(j, static_cast<int>(i))));
      pa = std::fmax(pa, std::fabs(ref_accel(j, static_cast<int>(i))));
    }
    r.axis[i].direct_peak_rate_deg_s = pr;
    r.axis[i].direct_peak_accel_deg_s2 = pa;
  }
  replay(&r);
  for (std::size_t d = 0; d < dev_count_; ++d) {
    if (dev_[d].max_error_deg > set_.max_keyhole_error_deg) {
      PlanError ke = error_of(PlanErrorCode::kKeyholeError);
      ke.value = dev_[d].max_error_deg;
      ke.limit = set_.max_keyhole_error_deg;
      ke.at = dev_[d].start;
      return fail(ke);
    }
  }
  r.deviation_count = dev_count_;
  for (std::size_t d = 0; d < dev_count_; ++d) r.deviations[d] = dev_[d];
  auto em = emission(&r);
  if (!em) return fail(em.error());
  return r;
}

}  // namespace

Result<PlanResult, PlanError> plan_pass(const PlanRequest& request, const PlanBuffers& buffers) {
  const PlannerSettings& s = request.settings;
  auto bad_setting = [](double v) {
    PlanError e = error_of(PlanErrorCode::kInvalidSettings);
    e.value = v;
    return e;
  };
  if (s.grid_step_us < 1'000 || s.grid_step_us > 100'000) {
    return fail(bad_setting(static_cast<double>(s.grid_step_us)));
  }
  if (!(s.rate_margin >= 0.5 && s.rate_margin <= 1.0)) return fail(bad_setting(s.rate_margin));
  if (!(s.accel_margin >= 0.5 && s.accel_margin <= 1.0)) return fail(bad_setting(s.accel_margin));
  if (!(s.error_bound_usteps > 0 && s.error_bound_usteps <= 100)) {
    return fail(bad_setting(s.error_bound_usteps));
  }
  if (s.fixed_step_us < s.grid_step_us || s.max_keyframe_step_us < s.grid_step_us) {
    return fail(bad_setting(static_cast<double>(s.fixed_step_us)));
  }
  if (s.replay_step_us <= 0 || s.compare_step_us <= 0 || s.min_lead_in_us < 0) {
    return fail(bad_setting(static_cast<double>(s.replay_step_us)));
  }
  if (request.track.fn == nullptr || request.track_end - request.track_start < 2 * s.grid_step_us) {
    PlanError e = error_of(PlanErrorCode::kInvalidRequest);
    e.value = us_to_s(request.track_end - request.track_start);
    return fail(e);
  }
  const auto m = MountModel::create(request.mount, request.station_lat_deg);
  if (!m) {
    PlanError e = error_of(PlanErrorCode::kInvalidMount);
    e.mount = m.error();
    return fail(e);
  }
  // The stored (Hermite) plan can exceed the planning limits where the planned trajectory
  // switches acceleration (profile corners); verification catches it and the plan is redone
  // with tighter planning margins. A violating plan is never returned.
  PlanRequest rq = request;
  for (int attempt = 0;; ++attempt) {
    Planner p(rq, buffers, *m);
    auto r = p.run();
    if (r || r.error().code != PlanErrorCode::kVerification || attempt == 5 ||
        (r.error().limit_kind != LimitKind::kAccel && r.error().limit_kind != LimitKind::kRate)) {
      return r;
    }
    const double f = r.error().limit / r.error().value * 0.97;
    if (r.error().limit_kind == LimitKind::kAccel) {
      rq.settings.accel_margin *= f;
    } else {
      rq.settings.rate_margin *= f;
    }
  }
}

}  // namespace lazo
