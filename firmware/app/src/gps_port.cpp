// The non-template part of the tracker's GPS (gps_port.hpp): its STATUS block.
#include "lazo/fw/gps_port.hpp"

#include <cstdint>

namespace lazo::fw {

LinkGpsStatus GpsPort::status_at(std::int64_t now) const {
  LinkGpsStatus g;
  g.state = static_cast<std::uint8_t>(d_.state(now));
  g.quality = d_.quality();
  g.satellites = d_.satellites();
  if (d_.pps_seen()) {
    const std::int64_t age_ms = (now - d_.last_pps_us()) / 1000;
    g.pps_age_ms = age_ms >= 0xFFFFFFFELL ? 0xFFFFFFFEu : static_cast<std::uint32_t>(age_ms);
  }
  g.rtc_ppm_milli = d_.ppm_milli();
  const std::int64_t e = d_.last_error_us();
  g.last_error_us = static_cast<std::int32_t>(e > INT32_MAX ? INT32_MAX
                                                            : (e < -INT32_MAX ? -INT32_MAX : e));
  g.pps_edges = d_.pps_edges();
  Geodetic p;
  if (d_.position(now, &p)) {
    g.flags = static_cast<std::uint8_t>(g.flags | kGpsFlagPosition);
    g.lat_e7_deg = static_cast<std::int32_t>(p.lat_deg * 1e7 + (p.lat_deg < 0 ? -0.5 : 0.5));
    g.lon_e7_deg = static_cast<std::int32_t>(p.lon_deg * 1e7 + (p.lon_deg < 0 ? -0.5 : 0.5));
    g.height_mm = static_cast<std::int32_t>(p.height_m * 1e3 + (p.height_m < 0 ? -0.5 : 0.5));
  }
  if (d_.rtc_set_by_gps()) g.flags = static_cast<std::uint8_t>(g.flags | kGpsFlagRtcFromGps);
  if (station_) g.flags = static_cast<std::uint8_t>(g.flags | kGpsFlagStationFromGps);
  return g;
}

}  // namespace lazo::fw
