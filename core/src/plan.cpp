// The plan model's stored position grid (plan.hpp).
#include <cmath>
#include <cstdint>

#include "lazo/plan.hpp"

namespace lazo {

bool plan_position_units(double pos_usteps, std::int64_t* units) {
  const double v = pos_usteps * static_cast<double>(kPlanPosUnitsPerUstep);
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(kPlanMaxPosUnits)) return false;
  const double r = v >= 0.0 ? std::floor(v + 0.5) : -std::floor(-v + 0.5);
  *units = static_cast<std::int64_t>(r);
  return true;
}

double plan_quantise_position(double pos_usteps) {
  std::int64_t u = 0;
  if (!plan_position_units(pos_usteps, &u)) return pos_usteps;
  return static_cast<double>(u) / static_cast<double>(kPlanPosUnitsPerUstep);
}

}  // namespace lazo
