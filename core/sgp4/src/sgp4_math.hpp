// Private to the SGP4 sources (sgp4.cpp, sgp4_deep.cpp): the math functions and constants both
// halves of the propagator use.
#pragma once

namespace lazo::sgp4 {

// Math through the __builtin_ spellings: lazo_core is compiled with -ffreestanding, which
// implies -fno-builtin, so plain calls would stay libm calls even for sqrt, fabs and floor,
// and sin/cos of one argument could not be fused into one sincos. Same libm functions,
// bit-identical results (glibc's sincos equals its sin and cos).
inline double m_sin(double x) { return __builtin_sin(x); }
inline double m_cos(double x) { return __builtin_cos(x); }
inline double m_sqrt(double x) { return __builtin_sqrt(x); }
inline double m_fabs(double x) { return __builtin_fabs(x); }
inline double m_floor(double x) { return __builtin_floor(x); }
inline double m_fmod(double x, double y) { return __builtin_fmod(x, y); }
inline double m_pow(double x, double y) { return __builtin_pow(x, y); }
inline double m_atan2(double y, double x) { return __builtin_atan2(y, x); }

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kTwoThirds = 2.0 / 3.0;

}  // namespace lazo::sgp4
