// The plan model's grids: positions in 1/256 microstep, rates in 1/256 microstep/s.
#include "lazo/plan/plan.hpp"

#include <cmath>

namespace lazo {

double plan_quantise_position(double pos_usteps) {
  std::int64_t u = 0;
  if (!plan_pos_units(pos_usteps, &u)) return pos_usteps;
  return plan_pos_from_units(u);
}

float plan_quantise_rate(float rate_usteps_s) {
  std::int64_t u = 0;
  if (!plan_rate_units(rate_usteps_s, &u)) return rate_usteps_s;
  return plan_rate_from_units(u);
}

}  // namespace lazo
