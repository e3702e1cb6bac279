// Atmospheric refraction for optical pointing: how much the air lifts the image of a target.
//
//   el_apparent = el_geometric + R
//
// Formulas (Meeus, "Astronomical Algorithms", 2nd ed. 1998, ch. 16), R in arcminutes, h in deg:
//   from the geometric (airless, "true") elevation h -- Saemundsson (1986):
//       R = 1.02 / tan(h + 10.3 / (h + 5.11))
//   from the apparent (observed) elevation h0 -- Bennett (1982):
//       R = 1 / tan(h0 + 7.31 / (h0 + 4.4))
// both for 1010 hPa and 10 C, scaled for pressure P (hPa) and temperature T (C) by
//       (P / 1010) * (283 / (273 + T)).
// Bennett reproduces Garfinkel's refraction within 0.07' for 0..90 deg; Saemundsson is
// consistent with Bennett within ~0.1' (so the two conversions are inverse to ~0.1', measured in
// tests/core/sky/test_refraction.cpp). Sizes: ~34.5' at the horizon, 5.3' (0.09 deg) at 10 deg,
// 1' at 45 deg, 0 at the zenith. Real low-elevation refraction varies by several arcmin with the
// temperature profile; docs/geometry.md lists the limits.
// Above 10 deg Saemundsson is 2.9-4.8 % more than ERFA's refco (dry air, 0.55 um) and libastro
// (PyEphem), which agree with each other within 0.5 %: its 1.02' is a refraction constant of
// 61.2" tan z at 1010 hPa / 10 C where refco has 58.07" (Bennett's 1' is 60"). The ratio is the
// same at 1005 hPa / -5 C, so the pressure/temperature factor is not the cause, and the
// geometric elevation is the one the formula takes. It is the formula's accuracy (0.1'), not a
// slip: 2.8" at 45 deg, 8.0" at 15 deg for 1010 hPa / 10 C.
//
// Domain: both formulas have a pole below the horizon (-5.11 / -4.4 deg). lazo clamps the
// elevation used in the formula to >= -1 deg (kRefractionMinElevationDeg), i.e. below -1 deg the
// refraction is held at its -1 deg value (~38.8' / ~49.8'), continuous and finite; and clamps R
// to >= 0 near the zenith (the formulas give -0.1" there). NaN in, NaN out.
#pragma once

#include <cstdint>

#include "lazo/base/result.hpp"

namespace lazo {

inline constexpr double kStandardPressureHpa = 1010.0;
inline constexpr double kStandardTemperatureC = 10.0;
inline constexpr double kRefractionMinElevationDeg = -1.0;

enum class RefractionModel : std::uint8_t {
  kNone,      // no refraction: apparent = geometric
  kStandard,  // 1010 hPa, 10 C
  kCustom,    // given pressure and temperature
};

struct RefractionSettings {
  RefractionModel model = RefractionModel::kNone;
  double pressure_hpa = kStandardPressureHpa;
  double temperature_c = kStandardTemperatureC;
};

// The custom model's ranges (refraction_custom).
inline constexpr double kMinPressureHpa = 0.0;
inline constexpr double kMaxPressureHpa = 1200.0;
inline constexpr double kMinTemperatureC = -90.0;
inline constexpr double kMaxTemperatureC = 60.0;

// Whether a setting's pressure (temperature) may be carried, as the wire formats check them:
// in the custom model's range for kCustom; any finite value for the other models, which ignore
// it. NaN and infinities fail.
bool refraction_pressure_ok(const RefractionSettings& r);
bool refraction_temperature_ok(const RefractionSettings& r);

enum class RefractionError : std::uint8_t {
  kNonFinite,         // NaN or infinite pressure/temperature
  kPressureRange,     // outside 0..1200 hPa
  kTemperatureRange,  // outside -90..+60 C
};
const char* to_string(RefractionError e);

constexpr RefractionSettings refraction_none() { return {RefractionModel::kNone, 0.0, 0.0}; }
constexpr RefractionSettings refraction_standard() {
  return {RefractionModel::kStandard, kStandardPressureHpa, kStandardTemperatureC};
}
Result<RefractionSettings, RefractionError> refraction_custom(double pressure_hpa,
                                                              double temperature_c);

// Standard pressure at a station height, the convention of Skyfield and NOVAS:
// 1010 hPa * exp(-height / 9.1 km). For refraction_custom() when no barometer is at hand.
double standard_pressure_hpa_at_height(double height_m);

// The factor applied to the 1010 hPa / 10 C formulas: 0 (none), 1 (standard),
// (P/1010)(283/(273+T)) (custom).
double refraction_scale(const RefractionSettings& s);

// The raw formulas at 1010 hPa / 10 C, arcminutes, with the domain rules above.
double saemundsson_arcmin(double el_geometric_deg);
double bennett_arcmin(double el_apparent_deg);

// Refraction R in degrees, from either elevation.
double refraction_from_geometric_deg(double el_geometric_deg, const RefractionSettings& s);
double refraction_from_apparent_deg(double el_apparent_deg, const RefractionSettings& s);

// The conversions (Saemundsson one way, Bennett the other).
double apparent_from_geometric_deg(double el_geometric_deg, const RefractionSettings& s);
double geometric_from_apparent_deg(double el_apparent_deg, const RefractionSettings& s);

// The astrometric model of the alignment targets (stars, planets, the Moon: core astro), the
// one of the IAU SOFA / ERFA libraries, so that a star's observed place is ERFA's atco13 to the
// arcsecond (tests/core/astro/test_apparent.cpp):
//   R = A tan z + B tan^3 z,   z the observed zenith distance,
// with the constants of dry air at 0.55 um (Green, "Spherical Astronomy", 1987, section 4.31;
// Hohenkerk & Sinclair 1985):
//   gamma = (77.53484e-6 + (4.39108e-7 + 3.666e-9 / wl^2) / wl^2) * P / T     (P hPa, T K)
//   beta  = 4.4474e-6 * T
//   A = gamma (1 - beta),   B = -gamma (beta - gamma / 2)            (radians; 58.07" and -0.065"
//                                                                     at 1010 hPa, 10 C)
// applied from the geometric zenith distance z0 by one Newton step of z0 = z + R(z):
//   R = (A + B tan^2 z0) tan z0 / (1 + (A + 3 B tan^2 z0) sec^2 z0),
// with cos z0 held >= 0.05 (below ~2.9 deg of elevation the refraction stays at that value; the
// model is meant for z < 75 deg, where it is good to ~1", and is 3-5 % below Saemundsson's
// formula, which the satellites keep: a 0.1' formula with the right shape down to the horizon).
struct TanZRefraction {
  double a_rad = 0;
  double b_rad = 0;
};
TanZRefraction tan_z_refraction(const RefractionSettings& s);
// R in degrees at a geometric elevation (0 for RefractionModel::kNone; NaN in, NaN out).
double tan_z_refraction_from_geometric_deg(double el_geometric_deg, const TanZRefraction& k);

}  // namespace lazo
