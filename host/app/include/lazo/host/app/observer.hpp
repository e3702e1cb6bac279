// The observing context shared by look/passes/next/plan: station, Earth orientation (UT1 and
// polar motion) and refraction, from the command line and the config file.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "lazo/host/app/satellite.hpp"
#include "lazo/host/io/config.hpp"
#include "lazo/host/io/eop.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/sky/refraction.hpp"

namespace lazo::app {

struct ObserverArgs {
  std::string station;
  std::string config;
  std::optional<double> dut1_s;
  std::string eop;
  std::string refraction = "none";
  bool allow_old_elements = false;
};

class Observer {
 public:
  explicit Observer(const ObserverArgs& args);

  [[nodiscard]] const host::StationConfig& station() const { return station_; }
  [[nodiscard]] const RefractionSettings& refraction() const { return refraction_; }
  [[nodiscard]] bool ut1_given() const { return eop_.has_value() || dut1_s_.has_value(); }
  // UT1-UTC and polar motion at t (EOP file, --dut1, or 0).
  [[nodiscard]] double dut1_at(Instant t) const;
  [[nodiscard]] PolarMotion polar_motion_at(Instant t) const;
  // The station frame with the polar motion of instant t.
  [[nodiscard]] StationFrame frame_at(Instant t) const;
  // One line describing where UT1 came from (a warning when it was not given).
  [[nodiscard]] std::string ut1_note() const;
  // The element-age limits (config [elements]) and --allow-old-elements.
  [[nodiscard]] const ElementAgePolicy& element_age_policy() const { return age_policy_; }
  // The standard magnitude of a satellite from the config's [magnitude] table, if given.
  [[nodiscard]] std::optional<double> standard_magnitude(std::uint32_t norad) const {
    const auto it = magnitudes_.find(norad);
    if (it == magnitudes_.end()) return std::nullopt;
    return it->second;
  }
  // check_element_age of e over [from, to] with that policy (satellite.hpp).
  void check_elements(const ElementSet& e, Instant from, Instant to) const {
    check_element_age(e, from, to, age_policy_);
  }

 private:
  host::StationConfig station_;
  RefractionSettings refraction_{};
  std::optional<double> dut1_s_;
  std::optional<host::EopTable> eop_;
  ElementAgePolicy age_policy_;
  std::map<std::uint32_t, double> magnitudes_;
};

}  // namespace lazo::app
