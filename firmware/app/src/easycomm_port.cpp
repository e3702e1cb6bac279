// The non-template part of the tracker's Easycomm port (easycomm_port.hpp).
#include "lazo/fw/easycomm_port.hpp"

namespace lazo::fw {

easycomm::Position easycomm_position(const MountConfig& mount, const std::int32_t pos_usteps[2]) {
  double az = static_cast<double>(pos_usteps[0]) * mount.axis[0].deg_per_microstep();
  az -= 360.0 * static_cast<double>(static_cast<std::int64_t>(az / 360.0));
  if (az < 0) az += 360.0;
  if (az >= 359.95) az -= 360.0;
  return easycomm::Position{az,
                            static_cast<double>(pos_usteps[1]) * mount.axis[1].deg_per_microstep()};
}

}  // namespace lazo::fw
