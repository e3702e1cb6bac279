// Planner step 5 (planner.hpp): backlash compensation -- the reversals of the planned load
// trajectory, the motor offset of +-play/2 switched smoothly (smoothstep) at each, and the
// load replayed from stored keyframes through the play model (BacklashLoad).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "planner_impl.hpp"

namespace lazo::planner_impl {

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
    // peak acceleration 6 b / T^2, within kTakeUpLimitFraction of the planning limits.
    const double b = a.backlash_deg;
    const double t_s = std::fmax(std::sqrt(6.0 * b / (kTakeUpLimitFraction * amax_[i])),
                                 1.5 * b / (kTakeUpLimitFraction * vmax_[i]));
    take_up_us_[i] = static_cast<std::int64_t>(std::ceil(t_s * 1e6 / static_cast<double>(grid_))) *
                     grid_;
    // Reversals of the load trajectory, with a hysteresis against noise: the take-up starts at
    // the extreme.
    const std::size_t G = grid_count();
    const double x0 = g_pos_raw(0, ax);
    int dir = 0;
    double ext = x0;
    std::int64_t t_ext = 0;
    for (std::size_t g = 1; g < G; ++g) {
      const double x = g_pos_raw(g, ax);
      const std::int64_t t = g_time_us(g);
      if (dir == 0) {
        if (std::fabs(x - x0) > kReversalHysteresisUsteps) {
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
      } else if (std::fabs(x - ext) > kReversalHysteresisUsteps) {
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

// Returns the pre-position `pp` moved by the first offset (the motor starts on the side of the
// play the plan's first motion takes up).
Preposition Planner::compensate_preposition(Preposition pp) const {
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const double o = backlash_offset(ax, 0).usteps;
    pp.usteps[i] = round_usteps(g_pos(0, ax));
    pp.deg[i] += deg_from_usteps(m_.axis(ax), o);
    pp.move_deg[i] += deg_from_usteps(m_.axis(ax), o);
  }
  return pp;
}

BacklashOffset Planner::backlash_offset(int axis, std::int64_t t_us) const {
  const auto i = static_cast<std::size_t>(axis);
  double rate = 0;
  if (!compensate_[i]) return {0, 0};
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
    rate = u < 1.0 ? jump * 6.0 * u * (1.0 - u) / T : 0.0;
    prev = rv.dir;
  }
  return {o, rate};
}

void Planner::reset_load() {
  load_t_us_ = 0;
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    const double m0 = keyframe_state(buf_.keyframes, kf_count_, ax, 0).pos_usteps;
    load_[i] = BacklashLoad::engaged(play_[i], m0, dir0_[i]);
  }
}

AxisAngles Planner::load_deg(std::int64_t t_us) {
  AxisAngles out{};
  for (int ax = 0; ax < 2; ++ax) {
    const auto i = static_cast<std::size_t>(ax);
    if (play_[i] > 0) {
      for (std::int64_t t = load_t_us_ + kLoadFollowStepUs; t < t_us; t += kLoadFollowStepUs) {
        load_[i].follow(keyframe_state(buf_.keyframes, kf_count_, ax, t).pos_usteps);
      }
      out.deg[i] = deg_from_usteps(
          m_.axis(ax),
          load_[i].follow(keyframe_state(buf_.keyframes, kf_count_, ax, t_us).pos_usteps));
    } else {
      out.deg[i] = deg_from_usteps(m_.axis(ax),
                                   keyframe_state(buf_.keyframes, kf_count_, ax, t_us).pos_usteps);
    }
  }
  load_t_us_ = t_us;
  return out;
}

}  // namespace lazo::planner_impl
