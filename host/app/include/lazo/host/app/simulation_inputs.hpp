// What `lazo simulate` runs on, loaded and checked: the native plan, the element set it was
// made from (by the plan's epoch), and the truth the beam is compared with (the plan's own set,
// an ephemeris, or a newer element set). The refusals name the file and the reason, as the
// command gives them (InputError exit 2; SGP4 failing inside the plan: RuntimeError exit 1).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lazo/elements/elements.hpp"
#include "lazo/host/app/satellite.hpp"
#include "lazo/host/app/simulate.hpp"
#include "lazo/host/io/ephemeris.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::app {

// A native plan decoded into its own buffers (the view points into them: not copyable).
struct NativePlan {
  std::vector<std::uint8_t> bytes;
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
  PlanView view{};
  NativePlan() = default;
  NativePlan(const NativePlan&) = delete;
  NativePlan& operator=(const NativePlan&) = delete;
  [[nodiscard]] Instant span_from() const { return view.header.start + kf.front().t_us; }
  [[nodiscard]] Instant span_to() const { return view.header.start + kf.back().t_us; }
};
// Reads and decodes `path`; a labosat-v1 or broken file is refused naming it.
void read_native_plan(const std::string& path, NativePlan* out);

// The plan's element set (NORAD id and epoch of the plan header) among the sets of `elements`
// that `sat` selects (default: the plan's NORAD id), its age over the plan (policy) and SGP4
// over the plan's span.
struct PlanElements {
  std::vector<ElementSet> sets;
  const ElementSet* set = nullptr;  // into sets
  std::optional<sgp4::Propagator> prop;
};
void load_plan_elements(const NativePlan& plan, const std::string& elements, const std::string& sat,
                        bool no_checksum, bool strict, const ElementAgePolicy& policy,
                        PlanElements* out);

// The truth and how it is described (the report's "truth", the plot's title). The function
// points into this object: it stays where it was loaded.
struct Truth {
  std::string description;
  std::string plot_title;  // an ephemeris by its file name (a path would not fit); else empty
  std::optional<host::Ephemeris> eph;
  std::optional<host::EphemerisInterpolator> interp;
  std::vector<ElementSet> sets;
  std::optional<sgp4::Propagator> prop;
  host::TruthFunction at;
  Truth() = default;
  Truth(const Truth&) = delete;
  Truth& operator=(const Truth&) = delete;
};
// path empty: the plan's own set. Else an OEM/MEME ephemeris, or an element file whose set
// `truth_sat` selects (default the plan's NORAD id), its age and SGP4 checked over the plan.
void load_truth(const std::string& path, const std::string& truth_sat, bool no_checksum,
                const NativePlan& plan, const PlanElements& pe, const ElementAgePolicy& policy,
                Truth* out);

}  // namespace lazo::app
