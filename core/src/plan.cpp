// The plan model's one out-of-line piece: the keyframe search (plan.hpp).
#include "lazo/plan.hpp"

namespace lazo {

std::size_t find_keyframe_segment(const Keyframe* kf, std::size_t n, std::int64_t t_us) {
  if (n == 0 || t_us < kf[0].t_us) return 0;
  // Last k with t_k <= t: kf[lo].t_us <= t < kf[hi].t_us, with kf[n] taken as +infinity.
  std::size_t lo = 0;
  std::size_t hi = n;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (kf[mid].t_us <= t_us) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

}  // namespace lazo
