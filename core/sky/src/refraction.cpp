// Atmospheric refraction (Bennett 1982, Saemundsson 1986). See refraction.hpp.
#include "lazo/sky/refraction.hpp"

#include <cfloat>
#include <cmath>

#include "lazo/base/math.hpp"
#include "lazo/base/range.hpp"

namespace lazo {

namespace {

inline double clamp_domain(double h_deg) {
  return h_deg < kRefractionMinElevationDeg ? kRefractionMinElevationDeg : h_deg;
}
inline double non_negative(double r) { return r < 0.0 ? 0.0 : r; }
}  // namespace

const char* to_string(RefractionError e) {
  switch (e) {
    case RefractionError::kNonFinite: return "pressure or temperature is not a finite number";
    case RefractionError::kPressureRange: return "pressure outside 0..1200 hPa";
    case RefractionError::kTemperatureRange: return "temperature outside -90..60 C";
  }
  return "unknown refraction error";
}

bool refraction_pressure_ok(const RefractionSettings& r) {
  const bool custom = r.model == RefractionModel::kCustom;
  return within(r.pressure_hpa, custom ? kMinPressureHpa : -DBL_MAX,
                custom ? kMaxPressureHpa : DBL_MAX);
}

bool refraction_temperature_ok(const RefractionSettings& r) {
  const bool custom = r.model == RefractionModel::kCustom;
  return within(r.temperature_c, custom ? kMinTemperatureC : -DBL_MAX,
                custom ? kMaxTemperatureC : DBL_MAX);
}

Result<RefractionSettings, RefractionError> refraction_custom(double pressure_hpa,
                                                              double temperature_c) {
  if (!std::isfinite(pressure_hpa) || !std::isfinite(temperature_c)) {
    return fail(RefractionError::kNonFinite);
  }
  if (pressure_hpa < kMinPressureHpa || pressure_hpa > kMaxPressureHpa) {
    return fail(RefractionError::kPressureRange);
  }
  if (temperature_c < kMinTemperatureC || temperature_c > kMaxTemperatureC) {
    return fail(RefractionError::kTemperatureRange);
  }
  return RefractionSettings{RefractionModel::kCustom, pressure_hpa, temperature_c};
}

double standard_pressure_hpa_at_height(double height_m) {
  return kStandardPressureHpa * std::exp(-height_m / 9100.0);
}

double refraction_scale(const RefractionSettings& s) {
  switch (s.model) {
    case RefractionModel::kNone: return 0.0;
    case RefractionModel::kStandard: return 1.0;
    case RefractionModel::kCustom:
      return (s.pressure_hpa / kStandardPressureHpa) * (283.0 / (273.0 + s.temperature_c));
  }
  return 0.0;
}

double saemundsson_arcmin(double el_geometric_deg) {
  const double h = clamp_domain(el_geometric_deg);
  return non_negative(1.02 / std::tan((h + 10.3 / (h + 5.11)) * kDegToRad));
}

double bennett_arcmin(double el_apparent_deg) {
  const double h0 = clamp_domain(el_apparent_deg);
  return non_negative(1.0 / std::tan((h0 + 7.31 / (h0 + 4.4)) * kDegToRad));
}

double refraction_from_geometric_deg(double el_geometric_deg, const RefractionSettings& s) {
  const double k = refraction_scale(s);
  if (k == 0.0) return 0.0 * el_geometric_deg;  // keeps NaN a NaN
  return k * saemundsson_arcmin(el_geometric_deg) / 60.0;
}

double refraction_from_apparent_deg(double el_apparent_deg, const RefractionSettings& s) {
  const double k = refraction_scale(s);
  if (k == 0.0) return 0.0 * el_apparent_deg;
  return k * bennett_arcmin(el_apparent_deg) / 60.0;
}

double apparent_from_geometric_deg(double el_geometric_deg, const RefractionSettings& s) {
  return el_geometric_deg + refraction_from_geometric_deg(el_geometric_deg, s);
}

double geometric_from_apparent_deg(double el_apparent_deg, const RefractionSettings& s) {
  return el_apparent_deg - refraction_from_apparent_deg(el_apparent_deg, s);
}

TanZRefraction tan_z_refraction(const RefractionSettings& s) {
  if (s.model == RefractionModel::kNone) return {};
  constexpr double kWavelengthUm = 0.55;
  constexpr double kWl2 = kWavelengthUm * kWavelengthUm;
  const double t_k = s.temperature_c + 273.15;
  const double gamma = (77.53484e-6 + (4.39108e-7 + 3.666e-9 / kWl2) / kWl2) * s.pressure_hpa / t_k;
  const double beta = 4.4474e-6 * t_k;
  return TanZRefraction{gamma * (1.0 - beta), -gamma * (beta - 0.5 * gamma)};
}

double tan_z_refraction_from_geometric_deg(double el_geometric_deg, const TanZRefraction& k) {
  if (std::isnan(el_geometric_deg)) return el_geometric_deg;
  constexpr double kMinCosZ = 0.05;
  const double e = el_geometric_deg * kDegToRad;
  const double cos_z = std::fmax(std::sin(e), kMinCosZ);
  const double sin_z = std::fmax(std::cos(e), 1e-6);
  const double tan_z = sin_z / cos_z;
  const double w = k.b_rad * tan_z * tan_z;
  return (k.a_rad + w) * tan_z / (1.0 + (k.a_rad + 3.0 * w) / (cos_z * cos_z)) * kRadToDeg;
}

}  // namespace lazo
