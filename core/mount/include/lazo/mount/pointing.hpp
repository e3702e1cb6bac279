// The pointing model of a mount: the small geometric and mechanical errors of a real gimbal,
// as terms with TPOINT's names, fitted from sightings (core calib module) and applied by
// MountModel wherever the mount is driven (docs/pointing-model.md).
//
// One set of terms serves every mount type; each term has the name TPOINT gives it for that
// type (az-el IA/IE/AN/AW/CA/NPAE/TF, equatorial IH/ID/ME/MA/CH/NP/TF; X-Y has no TPOINT
// convention, lazo names its terms IX/IY/XT/XA/CY/NPXY/TF). The terms act on the generic gimbal
// of mount.hpp (primary axis P, secondary axis, beam; triad P, U0, U90):
//
//   kIndex0       primary axis zero: true a0 = reading a0 + value
//   kIndex1       secondary axis zero: true a1 = reading a1 + value
//   kTilt0        the primary axis tilted towards U0 (a rotation of the gimbal about U90)
//   kTilt1        the primary axis tilted towards U90 (a rotation of the gimbal about U0)
//   kCollimation  the beam not perpendicular to the secondary axis: tilted towards it by value
//   kNonPerp      the secondary axis not perpendicular to the primary: tilted towards P by value
//   kFlexure      the beam droops towards the horizon by value * cos(elevation)
//   kScale0/1     step-scale error of an axis: true angle = reading * (1 + value) (from the
//                 axis zero; dimensionless, e.g. 1e-3 for a 0.1 % gear-ratio error)
//   kHarm*        second harmonics of the primary angle (eccentric gears, cable drag):
//                 true a0 (kHarm0*) or a1 (kHarm1*) += value * sin/cos(2 a0)
//
// Angles are degrees. A term takes part only when its bit is set in `present` (a fit decides
// which terms the data supports); an empty model (present == 0) leaves MountModel exactly as it
// is without one, bit for bit.
//
// Freestanding: no heap, no exceptions, no I/O.
#pragma once

#include <cstdint>

#include "lazo/base/result.hpp"

namespace lazo {

enum class MountType : std::uint8_t;

enum class PointingTerm : std::uint8_t {
  kIndex0 = 0,
  kIndex1 = 1,
  kTilt0 = 2,
  kTilt1 = 3,
  kCollimation = 4,
  kNonPerp = 5,
  kFlexure = 6,
  kScale0 = 7,
  kScale1 = 8,
  kHarm0Sin2 = 9,
  kHarm0Cos2 = 10,
  kHarm1Sin2 = 11,
  kHarm1Cos2 = 12,
};
inline constexpr int kPointingTermCount = 13;

// Which model terms hold across a power cycle: without an azimuth (primary) home switch the
// primary axis is taken as 0 at every wake-up, so its index is lost; every other term holds.
enum class TermPersistence : std::uint8_t { kHolds, kLostAtPowerCycle };

// PointingModel::flags: what the mount has that decides which terms a power cycle keeps.
// kModelFlagPrimaryHomeSwitch: the primary axis homes on a switch at every pass (its home angle,
// AxisConfig::home_deg of axis 0), so the switch's offset from the true zero is what kIndex0
// measures and it holds; without it the primary axis is taken as 0 at every wake-up.
inline constexpr std::uint16_t kModelFlagPrimaryHomeSwitch = 1;
inline constexpr std::uint16_t kModelFlagsKnown = kModelFlagPrimaryHomeSwitch;

// Stored as float (the board keeps several copies of its mount in 20 KiB of RAM): terms stay
// under 10 deg, so storage rounds them by < 1e-6 deg; every computation with them is double.
struct PointingModel {
  float value[kPointingTermCount] = {};  // deg, but kScale0/1 dimensionless
  std::uint16_t present = 0;             // bit i: term i takes part
  std::uint16_t flags = 0;               // kModelFlag* (no effect on the terms' arithmetic)

  // No term: MountModel as without a model (the flags may still be set).
  [[nodiscard]] bool empty() const { return present == 0; }
  [[nodiscard]] bool primary_home_switch() const {
    return (flags & kModelFlagPrimaryHomeSwitch) != 0;
  }
  [[nodiscard]] bool has(PointingTerm t) const {
    return (present >> static_cast<int>(t) & 1U) != 0;
  }
  [[nodiscard]] double get(PointingTerm t) const {
    return has(t) ? static_cast<double>(value[static_cast<int>(t)]) : 0.0;
  }
  void set(PointingTerm t, double v) {
    value[static_cast<int>(t)] = static_cast<float>(v);
    present = static_cast<std::uint16_t>(present | (1U << static_cast<int>(t)));
  }
  void clear(PointingTerm t) {
    value[static_cast<int>(t)] = 0.0F;
    present = static_cast<std::uint16_t>(present & ~(1U << static_cast<int>(t)));
  }
};

// The term's name for a mount type (TPOINT's where it has one), e.g. kIndex0 -> "IA" (az-el),
// "IH" (equatorial), "IX" (X-Y). Names are upper case and unique within a type.
const char* pointing_term_name(PointingTerm t, MountType type);
// The term of a name for a mount type, case-insensitive; or no name at all (null or empty), or
// a name the type has no term of.
enum class TermNameError : std::uint8_t { kNoName, kUnknown };
const char* to_string(TermNameError e);
Result<PointingTerm, TermNameError> pointing_term_from_name(const char* name, MountType type);
// "deg" or "" (dimensionless: the scale terms).
const char* pointing_term_unit(PointingTerm t);
// Whether a term survives a power cycle (kIndex0 is lost without a primary home switch).
TermPersistence pointing_term_persistence(PointingTerm t, bool primary_home_switch);

}  // namespace lazo
