// The pass filters and the pass a command works on, shared by every command that picks passes
// (`lazo passes`, `next`, `plan`, `budget`, `track`): one mechanism, docs/passes.md "Lighting
// and visibility".
//
// Words, one meaning each:
//   sunlit     the Sun's centre is above the Earth's limb as seen from the satellite (spherical
//              Earth of 6378.137 km, no atmosphere: Skyfield's is_sunlit test). "In shadow" is
//              its negation. The conical model's penumbra detail is JSON "penumbra".
//   dark       the station's Sun (geometric elevation of its centre) is at or below a limit.
//   visible    above the pass threshold AND sunlit AND the station's Sun at or below the
//              twilight limit (--twilight, else --dark, else -6 deg), all at the same instant.
//
// The one pass of `lazo plan` / `lazo budget` / `lazo track`:
//   --pass-at T   the pass in progress at T (above the threshold at T); when the satellite is
//                 below it at T, the first pass that rises after T (within 7 days).
//   --next        the first pass that rises after --from (default now): a pass already in
//                 progress at --from is skipped (it cannot be planned from its start).
// Either way the pass must pass the filters and be complete (rise and set) within the search:
// a satellite that stays above the threshold for hours is refused, as is none within 7 days.
// docs/cli-plan.md.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/passes/passes.hpp"
#include "lazo/sgp4/sgp4.hpp"

namespace lazo::app {

// ---- Lighting and visibility of one pass -------------------------------------------------------
inline constexpr double kDefaultTwilightDeg = -6.0;  // civil twilight

struct LitSpan {  // a sub-interval of [AOS, LOS]
  Instant from;
  Instant to;
  bool at_aos;  // starts at AOS (the condition held already)
  bool at_los;  // ends at LOS
};

struct VisibleInterval {
  PassEvent start;  // first instant of the first visible interval
  PassEvent max;    // highest elevation inside it
  PassEvent end;
  double duration_s;
};

struct PassLighting {
  bool sunlit_at_tca = false;
  std::vector<LitSpan> shadow;  // where the satellite is in shadow inside [AOS, LOS]
  bool sunlit_some_time = false;
  std::optional<VisibleInterval> visible;  // the first visible interval, if any
  std::size_t visible_intervals = 0;       // how many (normally 0 or 1)
  std::optional<double> magnitude;         // at visible.max, when a standard magnitude is known
};

// What the lighting computation needs of the command line.
struct LightingContext {
  const StationFrame* frame;
  double dut1_s;
  RefractionSettings refraction;
  double twilight_deg = kDefaultTwilightDeg;
};

// Sunlit/shadow and visible boundaries are found by root finding to 1 ms (lazo::search), on a
// scan with a 30 s step (at most one extremum of either margin per 30 s for any orbit above
// ~8 min period; LEO passes have one shadow crossing at most).
PassLighting pass_lighting(const sgp4::Propagator& sat, const Pass& pass,
                           const LightingContext& ctx, std::optional<double> standard_magnitude);

// Apparent magnitude of a diffusely reflecting sphere: standard magnitude std_mag (at 1000 km,
// phase angle 90 deg), range in km, phase angle (Sun-satellite-observer) in radians:
//   m = std_mag - 15 + 5 log10(range_km) - 2.5 log10(sin(phi) + (pi - phi) cos(phi)).
// NaN when the phase function is 0 (phi = 180 deg, the unlit side).
double satellite_magnitude(double std_mag, double range_km, double phase_rad);

// ---- Filters
// -------------------------------------------------------------------------------------
struct FilterArgs {
  double min_el_deg = 0.0;
  std::optional<double> dark_sun_el_deg;  // --dark DEG: the station's Sun <= DEG at TCA
  bool sunlit = false;                    // --sunlit: sunlit some time above the threshold
  bool eclipsed = false;                  // --eclipsed: in shadow some time above the threshold
  bool visible = false;                   // --visible: a visible interval exists
  std::optional<double> twilight_deg;     // --twilight DEG: the Sun limit of "visible"
};
// The search settings: threshold, refraction, dut1 (the filters themselves are PassFilter's).
// The ranges of the values are the options' (host/cli add_filter_options).
PassSettings make_pass_settings(const FilterArgs& a, const RefractionSettings& refraction,
                                double dut1_s);
double twilight_limit(const FilterArgs& a);

// Applies the filters in a fixed order (--dark, --sunlit/--eclipsed, --visible); a pass removed
// is counted against the first filter that removes it.
class PassFilter {
 public:
  enum Reason : std::size_t { kDark, kSunlit, kEclipsed, kVisible, kReasons };
  explicit PassFilter(const FilterArgs& a);
  [[nodiscard]] bool active() const;
  // The reason the first filter rejects the pass for, or nullopt when it is kept.
  [[nodiscard]] std::optional<Reason> reject(const Pass& p, const PassLighting& l) const;
  // Counts a rejection (reject() is const and thread-safe; counting is the caller's).
  void count(Reason r) { ++removed_[r]; }
  void merge(const PassFilter& o) {
    for (std::size_t k = 0; k < kReasons; ++k) removed_[k] += o.removed_[k];
  }
  [[nodiscard]] std::size_t removed_total() const;
  // "--dark -6 (5) and --sunlit (3)"; empty when nothing was removed.
  [[nodiscard]] std::string removed_text() const;
  [[nodiscard]] const FilterArgs& args() const { return args_; }

 private:
  FilterArgs args_;
  std::array<std::size_t, kReasons> removed_{};
};

// A PassSettings::accept hook running a PassFilter inside the core's search (`lazo next`,
// find_soonest_pass): one per thread; counts into `filter`.
struct FilterHook {
  PassFilter filter;
  LightingContext ctx;
  static bool accept(void* self, const sgp4::Propagator& sat, const Pass& p);
};

// ---- The one pass of plan / budget / track
// -------------------------------------------------------
struct PassChoice {
  std::string pass_at;  // --pass-at T (exclusive with next)
  bool next = false;    // --next
  std::string from;     // with --next; empty: now
  double min_el_deg = 0.0;
  const FilterArgs* filter = nullptr;  // the lighting filters (min_el_deg above is the threshold)
};

// The chosen pass, and the instant the choice refers to (T, or --from). settings: the pass
// search settings (threshold, refraction); dut1 is taken from the observer at that instant.
// InputError (exit 2) naming the option when there is no such pass (and which filters removed
// the passes there were).
Pass select_pass(const sgp4::Propagator& sat, const ElementSet& e, const Observer& obs,
                 PassSettings settings, const PassChoice& choice, Instant* reference = nullptr);

}  // namespace lazo::app
