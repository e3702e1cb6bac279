// A rotator that answers as the board's Easycomm port does: one decimal, the azimuth in 0..360.
// Its axes get exactly where they are sent; it keeps every set point it was sent.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "lazo/host/rotators/rotator.hpp"

namespace lazo::test {

class GridRotator : public host::Rotator {
 public:
  explicit GridRotator(host::RotatorPosition start = {0, 0}) : at(start) {}
  [[nodiscard]] std::string describe() const override { return "grid"; }
  [[nodiscard]] host::RotatorLimits limits() const override { return {0, 360, 0, 90, false}; }
  void set_position(double az, double el) override {
    sets.push_back({az, el});
    at = {az, el};
  }
  host::RotatorPosition position() override {
    double az = std::fmod(at.az_deg, 360.0);
    if (az < 0) az += 360.0;
    return {std::round(az * 10) / 10, std::round(at.el_deg * 10) / 10};
  }
  void stop() override {}
  void park() override {}
  std::vector<host::RotatorPosition> sets;
  host::RotatorPosition at;
};

}  // namespace lazo::test
