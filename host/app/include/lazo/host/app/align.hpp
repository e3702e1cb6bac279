// lazo align: the session of a pointing-model calibration, without a terminal (the TUI of
// host/cli/cmd_align.cpp drives it; the tests drive it with a fake rotator and a fake sky).
//
// The mount is driven through any Rotator (rotator.hpp): its (az, el) are the mount's own axis
// angles (axis0, axis1) -- for the lazo board (over Easycomm or its native link) exactly its
// step counts, for an az-el Hamlib rotator its readings. A session:
//   1. proposes a target (propose): among the sky's targets above the horizon mask and below
//      the keyhole limit (now and lookahead_s later), outside the Sun cone and inside the
//      mount's soft limits, the first the brightest, each next the one after whose sighting the
//      fitted model's worst prediction over the sky (horizon to keyhole limit) is smallest
//      (lazo/calib/design.hpp: greedy G-optimal over the basic terms), the brightest of those
//      within kAlignShortlist of the best;
//   2. slews to where the model predicts it (slew): the observed az/el -> the mount's inverse
//      with the current model (from the mount's TOML, then refitted after every sighting once
//      there are model_after of them), rounded to the set-point grid (Easycomm carries one
//      decimal: 0.1 deg; the board's native link its microstep);
//   3. jogs (jog) while the operator centres the target, by whole steps of that grid;
//   4. records (record): the time, the target and the axis angles -- the set point as the
//      mount's step counts hold it (rounded to its microstep), once the read-back agrees with it
//      within arrive_tolerance_deg (the read-back itself has one decimal over Easycomm);
//      or, finer than the grid (mark): the operator parks the mount just ahead of the target
//      and marks the moment the target crosses each axis's wire (the axis then matches the set
//      point exactly); the sighting takes each marked axis from its crossing, carried to the
//      sighting's time along the target's own motion through the model (motion_deg);
//   5. undo drops the last sighting; fit fits every sighting (AlignFitter); the sightings go to
//      save_path after every change.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lazo/base/math.hpp"
#include "lazo/calib/design.hpp"
#include "lazo/host/io/sightings.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/mount/pointing.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::app {

// A target of the sky: a catalog star, a planet, the Moon or the Sun by name, or (name empty) a
// bare J2000 position.
struct SkyTarget {
  std::string name;
  double ra_j2000_deg = NAN;  // the catalog place of a star or a field centre; NaN for bodies
  double dec_j2000_deg = NAN;
  double mag = 0;  // visual magnitude (ordering of proposals only)
};

// Where a target is observed: azimuth from north through east, elevation with refraction.
struct SkyPlace {
  double az_deg = 0;
  double el_deg = 0;
};

// The sky as the session needs it (align_sky.cpp has the real one: the bundled star catalog,
// the Moon and the planets, the Sun, with the station's Earth orientation and refraction).
class AlignSky {
 public:
  virtual ~AlignSky() = default;
  AlignSky() = default;
  AlignSky(const AlignSky&) = delete;
  AlignSky& operator=(const AlignSky&) = delete;
  // The targets worth proposing.
  [[nodiscard]] virtual std::vector<SkyTarget> targets() const = 0;
  // A target by the name a sightings file gives (case-insensitive); nullopt when unknown.
  [[nodiscard]] virtual std::optional<SkyTarget> find(const std::string& name) const = 0;
  // Where a target is at t (nullopt when its name is not known).
  [[nodiscard]] virtual std::optional<SkyPlace> observe(const SkyTarget& target,
                                                        Instant t) const = 0;
  [[nodiscard]] virtual SkyPlace sun(Instant t) const = 0;
};

// One sighting as the fit takes it: the axis readings and the observed direction (ENU unit).
struct FitSighting {
  double axis0_deg = 0;
  double axis1_deg = 0;
  Vec3 enu{};
};
struct FitTerm {
  PointingTerm term{};
  double value = 0;      // deg (the step scales: dimensionless)
  double std_error = 0;  // same unit
};
struct FitResidual {
  double d0_deg = 0;   // axis 0 residual (observed - model) times cos(axis 1): on the sky
  double d1_deg = 0;   // axis 1 residual
  double sky_deg = 0;  // the angle between the sighted and the modelled direction
};
struct AlignFit {
  PointingModel model;
  std::vector<FitTerm> terms;                    // in the order of the model's terms
  std::vector<std::vector<double>> correlation;  // terms x terms
  std::vector<FitResidual> residuals;            // one per sighting
  double rms_deg = 0;                            // of residuals[].sky_deg
  std::string criterion;                         // how the terms were chosen, one line
};
// The fit of a set of sightings for a mount (its alignment kept, its model replaced; sync: only
// the index terms refitted, the mount's other model terms kept). Throws host::InputError when
// the sightings cannot determine a model.
using AlignFitter = std::function<AlignFit(const MountConfig& mount, double station_lat_deg,
                                           const std::vector<FitSighting>& sightings, bool sync)>;

// The proposal: the brightest of the targets after whose sighting the worst prediction over
// the sky is within this factor of the best one's (a bright star is found faster).
inline constexpr double kAlignShortlist = 1.05;
// A sighting's uncertainty for the design is the set-point grid's rounding, step / sqrt(12),
// but never below this (a centring by eye).
inline constexpr double kAlignMinSigmaDeg = 0.01;

struct AlignSettings {
  std::vector<double> mask_az_deg;  // horizon mask (planner.hpp HorizonMask); empty: min_el_deg
  std::vector<double> mask_el_deg;
  double min_el_deg = 15;    // never propose lower (refraction grows uncertain)
  double max_el_deg = 80;    // nor higher (the keyhole of an az-el mount)
  double sun_cone_deg = 30;  // nor this close to the Sun
  double lookahead_s = 300;  // nor a target that leaves those limits within this time (setting)
  double setpoint_step_deg = 0.1;
  double arrive_tolerance_deg = 0.15;
  std::size_t model_after = 3;      // sightings before the fitted model drives the slews
  bool sync = false;                // fits refit the index terms only (AlignFitter)
  std::filesystem::path save_path;  // empty: the sightings are not saved as they are taken
};

// A sighting in the session: what the CSV holds, and where the target was.
struct SessionSighting {
  host::Sighting sighting;
  SkyPlace place;  // observed at sighting.utc
};

// A wire crossing: at utc the target crossed the wire of one axis (the line along which the
// other axis moves the field: for an az-el mount axis 0's wire is the vertical one), so that
// axis's true angle for the target was axis_deg, the set point as the step counts hold it.
struct WireCrossing {
  Instant utc{};
  double axis_deg = 0;
  SkyPlace place;  // the target, observed at utc
};

class AlignSession {
 public:
  // mount: the mount as configured (its model, if any, predicts the first slews); the clock
  // gives the session's now.
  AlignSession(const MountConfig& mount, double station_lat_deg, host::Rotator& rotator,
               const AlignSky& sky, AlignFitter fitter, AlignSettings settings,
               std::function<Instant()> clock);

  // The next target (also the current one), or nullopt when no target qualifies.
  std::optional<SkyTarget> propose();
  // Leave the current target out of the proposals from now on and propose the next.
  std::optional<SkyTarget> skip();
  [[nodiscard]] const std::optional<SkyTarget>& target() const { return target_; }
  // Where the current target is now, and where the model points the mount for it.
  [[nodiscard]] std::optional<SkyPlace> target_place() const;
  [[nodiscard]] std::optional<AxisAngles> predicted_axes() const;

  // Slew to the model's prediction for the current target (InputError when there is none or
  // it is outside the mount's limits).
  void slew();
  // Move an axis by delta (deg) from the present set point.
  void jog(int axis, double delta_deg);
  [[nodiscard]] const std::optional<AxisAngles>& setpoint() const { return setpoint_; }
  // The read-back, and whether it is at the set point (within arrive_tolerance_deg).
  host::RotatorPosition read();
  [[nodiscard]] bool arrived(const host::RotatorPosition& p) const;

  // Record the current target now: each axis whose crossing is marked from its crossing, the
  // others at the set point. InputError when there is no target or set point, or the mount has
  // not arrived.
  const SessionSighting& record();
  // Mark that the current target crosses the wire of axis (0 or 1) now (same errors as record).
  // Once both axes are marked the sighting is recorded at the later crossing and returned;
  // until then nullptr. A new target, a record or an undo clears the marks.
  const SessionSighting* mark(int axis);
  [[nodiscard]] const std::optional<WireCrossing>& crossing(int axis) const {
    return crossing_[axis == 0 ? 0 : 1];
  }
  // How fast the current target drifts along each axis now (deg/s, through the model's inverse
  // over the next second): where to park a wire ahead of it. nullopt without a target.
  [[nodiscard]] std::optional<AxisAngles> drift_deg_s() const;
  // Drop the last sighting (false when there is none).
  bool undo();
  [[nodiscard]] const std::vector<SessionSighting>& sightings() const { return sightings_; }

  // Fit every sighting; from model_after sightings on, the fitted model drives the slews (the
  // session refits after every record and undo itself).
  AlignFit fit();
  [[nodiscard]] const std::optional<AlignFit>& last_fit() const { return fit_; }
  // The model the slews use now (the mount's own before model_after sightings).
  [[nodiscard]] const PointingModel& model() const { return model_; }

 private:
  // The mount with the model the slews use now.
  [[nodiscard]] Result<MountModel, MountError> slew_model() const;
  // Where the current target is at t (InputError when the sky does not know it).
  [[nodiscard]] SkyPlace place_at(Instant t) const;
  [[nodiscard]] std::optional<AxisAngles> axes_for(const SkyPlace& p) const;
  // How far the axes move for the target to go from one place to the other, through the slews'
  // model's inverse (on the branch of the set point): the target's own motion in axis angles.
  [[nodiscard]] AxisAngles motion_deg(const SkyPlace& from, const SkyPlace& to) const;
  void clear_marks();
  // The current target's sighting at t (place: where it is then), from the marks and the set
  // point; requires the set point and, for an axis not marked, the arrival at it.
  const SessionSighting& record_at(Instant t, const SkyPlace& place);
  void check_at_setpoint(const char* what);
  [[nodiscard]] bool above_mask(const SkyPlace& p) const;
  // The design of the sightings so far, for the proposal (nullopt: the mount cannot be moved
  // by a term's step -- never for a valid mount).
  [[nodiscard]] std::optional<PointingDesign> design() const;
  void command(const AxisAngles& a);
  void save() const;
  void refit();

  MountConfig mount_;
  double lat_deg_;
  host::Rotator& rotator_;
  const AlignSky& sky_;
  AlignFitter fitter_;
  AlignSettings settings_;
  std::function<Instant()> clock_;
  host::RotatorLimits limits_;
  PointingModel model_;
  std::optional<SkyTarget> target_;
  std::vector<std::string> skipped_;
  std::optional<AxisAngles> setpoint_;
  std::optional<WireCrossing> crossing_[2];
  std::vector<SessionSighting> sightings_;
  std::optional<AlignFit> fit_;
};

// The angle between two az/el directions, deg.
double separation_deg(const SkyPlace& a, const SkyPlace& b);
// A plain spread of places, deg (the synthetic nights of the CLI tests spread their stars by
// it; the session proposes by the design instead): the azimuth difference times the cosine of
// the mean elevation, and the elevation difference times kAlignElevationWeight (the terms that
// grow with elevation -- collimation ~ sec E, non-perpendicularity ~ tan E -- are told from the
// azimuth index only by sightings at different elevations, and the sky above 60 deg is a small
// cap).
inline constexpr double kAlignElevationWeight = 2.0;
double proposal_distance_deg(const SkyPlace& a, const SkyPlace& b);
// The FitSighting of an observed place and axis readings (the refracted direction: the beam's).
FitSighting fit_sighting(const SkyPlace& place, double axis0_deg, double axis1_deg);

}  // namespace lazo::app
