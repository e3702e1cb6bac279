// lazo align --mount NAME|FILE --station S (--rotator SPEC | --sightings FILE.csv) [--write]
//            [--sync] [--save FILE] [--min-el D] [--max-el D] [--mask AZ:EL,...]
//            [--sun-cone-deg D] [--max-mag M] [--no-bodies] [--fine-deg D] [--coarse-deg D]
//            [--plot FILE.png|svg|pdf]
// The pointing-model calibration (docs/pointing-model.md):
//   --rotator: the interactive session in the terminal (host/app/align.hpp): a target proposed
//     and slewed to, the operator centres it with the arrow keys (fine; Shift or Tab: coarse),
//     Enter records (or, finer than the set-point grid, v and h mark the moments the target
//     crosses the vertical and the horizontal wire), u undoes, n skips the target, s slews to
//     it again, f fits and shows the terms and residuals, w writes the model into the mount's
//     TOML, q quits. The sightings are saved (--save) after every change.
//   --sightings: fits recorded sightings without a mount attached and prints the terms, their
//     standard errors and correlations and every residual; --write stores the model.
//   --plot: the residual figure of the fit (sky plot of residual arrows, residual against az
//     and el; plot_figures.hpp residual_figure), with --sightings at the end of the run, in a
//     session each time w writes the model.
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "atomic_outputs.hpp"
#include "cli.hpp"
#include "lazo/host/app/align.hpp"
#include "lazo/host/app/align_fit.hpp"
#include "lazo/host/app/align_sky.hpp"
#include "lazo/host/app/observer.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "lazo/host/io/sightings.hpp"
#include "lazo/host/plot/plot.hpp"
#include "lazo/host/rotators/rotator.hpp"
#include "lazo/mount/pointing.hpp"
#include "options.hpp"

namespace lazo::cli {
namespace {

struct AlignArgs {
  std::string mount, rotator, sightings, save, mask, sky_time;
  std::string plot;                // --plot: the residual figure
  std::int64_t sky_offset_us = 0;  // --sky-time: the session's clock minus the wall clock
  bool write = false;
  bool sync = false;
  bool no_bodies = false;
  double min_el = 15, max_el = 80, sun_cone = 30, max_mag = app::kAlignDefaultMaxMag;
  double fine = 0.1, coarse = 1.0;
  int timeout_ms = 3000;
  ObserverArgs observer;
};

// "AZ:EL,AZ:EL,..." with azimuths strictly increasing in [0, 360).
void parse_mask(const std::string& text, AlignSettings* s) {
  if (text.empty()) return;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, end - pos);
    double az = NAN, el = NAN;
    char extra = 0;
    if (std::sscanf(item.c_str(), "%lf:%lf%c", &az, &el, &extra) != 2 || !(az >= 0 && az < 360) ||
        !(el >= -5 && el <= 90))
      throw host::InputError(fmt::format(
          "--mask: '{}' is not AZ:EL (azimuth 0..360 excluded, elevation -5..90 deg)", item));
    if (!s->mask_az_deg.empty() && !(az > s->mask_az_deg.back()))
      throw host::InputError(fmt::format("--mask: azimuth {:g} does not increase", az));
    s->mask_az_deg.push_back(az);
    s->mask_el_deg.push_back(el);
    pos = end + 1;
  }
}

host::NamedMount load_mount(const AlignArgs& a) {
  return host::resolve_mount(
      a.mount, a.observer.config.empty() ? std::nullopt
                                         : std::optional<std::filesystem::path>(a.observer.config));
}

// ---- The fit, printed ------------------------------------------------------------------------

std::string target_text(const host::Sighting& s) {
  return s.target.empty() ? fmt::format("ra {:.3f} dec {:.3f}", s.ra_j2000_deg, s.dec_j2000_deg)
                          : s.target;
}

// The terms, their errors and correlations, the RMS and every residual (one line each).
std::vector<std::string> fit_lines(const AlignFit& f, MountType type,
                                   const std::vector<SessionSighting>& s) {
  std::vector<std::string> out;
  out.push_back(fmt::format("fit         {} terms from {} sightings; {}", f.terms.size(), s.size(),
                            f.criterion));
  out.push_back("term        value          std_error");
  for (const FitTerm& t : f.terms) {
    const bool deg = std::string(pointing_term_unit(t.term)) == "deg";
    out.push_back(deg ? fmt::format("{:<6}  {:>+12.5f} deg  {:>10.5f} deg",
                                    pointing_term_name(t.term, type), t.value, t.std_error)
                      : fmt::format("{:<6}  {:>+12.7f}      {:>10.7f}",
                                    pointing_term_name(t.term, type), t.value, t.std_error));
  }
  std::string corr;
  for (std::size_t i = 0; i < f.terms.size(); ++i)
    for (std::size_t j = i + 1; j < f.terms.size(); ++j)
      if (std::fabs(f.correlation[i][j]) >= 0.5)
        corr += fmt::format(" {}/{} {:+.2f}", pointing_term_name(f.terms[i].term, type),
                            pointing_term_name(f.terms[j].term, type), f.correlation[i][j]);
  out.push_back("correlation" + (corr.empty() ? std::string(" none above 0.5") : corr));
  out.push_back(fmt::format("rms         {:.4f} deg ({:.1f} arcsec) on the sky", f.rms_deg,
                            f.rms_deg * 3600));
  out.push_back(
      "residuals   #  utc                       target            az       el    "
      "d_az*cos_el  d_el  (arcsec)");
  for (std::size_t i = 0; i < s.size() && i < f.residuals.size(); ++i) {
    const FitResidual& r = f.residuals[i];
    out.push_back(
        fmt::format("          {:>3}  {}  {:<14.14} {:>8.3f} {:>7.3f}  {:>+8.1f} {:>+8.1f}", i + 1,
                    iso(s[i].sighting.utc, 3), target_text(s[i].sighting), s[i].place.az_deg,
                    s[i].place.el_deg, r.d0_deg * 3600, r.d1_deg * 3600));
  }
  return out;
}

// Which of the model's terms a power cycle of the board keeps (pointing_term_persistence): with
// a home switch on the primary axis every one; without, all but the primary index, which
// `lazo align --sync` refits after a power-up.
std::string holds_line(const PointingModel& m, MountType type, bool primary_home_switch) {
  std::string lost;
  for (int i = 0; i < kPointingTermCount; ++i) {
    const auto t = static_cast<PointingTerm>(i);
    if (m.has(t) &&
        pointing_term_persistence(t, primary_home_switch) == TermPersistence::kLostAtPowerCycle)
      lost += fmt::format("{}{}", lost.empty() ? "" : ",", pointing_term_name(t, type));
  }
  const std::string axis = host::axis_table_name(type, 0);
  if (primary_home_switch)
    return fmt::format("holds       every term across power cycles (home switch on the {} axis)",
                       axis);
  if (lost.empty()) return "holds       every term across power cycles";
  return fmt::format(
      "holds       every term but {} across power cycles (no home switch on the {} axis: "
      "lazo align --sync after a power-up)",
      lost, axis);
}

// Stores the model in the mount's TOML file (its [mount.NAME.model] replaced).
std::string write_model(const host::NamedMount& m, const AlignFit& f, std::size_t n) {
  if (m.source.empty())
    throw host::InputError(
        fmt::format("--write: mount {} is built in, not from a file: give it in the config (or "
                    "a TOML file) to store its model",
                    m.name));
  host::ModelInfo info = m.model;
  info.table = true;
  info.fitted = Instant{now_utc().utc_us / 1'000'000 * 1'000'000};  // the file holds seconds
  info.rms_arcsec = std::round(f.rms_deg * 3600 * 10) / 10;
  info.sightings = static_cast<std::uint32_t>(n);
  host::write_mount_model(m.source, m.name, f.model, info);
  return fmt::format("[mount.{}.model] written to {}: {}", m.name, m.source,
                     host::format_term_list(f.model, m.config.type));
}

// The residual figure's bytes (format by the --plot extension), titled with the mount and fit.
std::vector<std::uint8_t> residual_plot(const AlignArgs& a, const host::NamedMount& m,
                                        double lat_deg, const AlignFit& f,
                                        const std::vector<SessionSighting>& s) {
  const std::string title = fmt::format(
      "Pointing-model residuals: mount {} ({}), {} sightings, {} terms fitted, RMS {:.4f}° "
      "({:.1f}″) on the sky",
      m.name, to_string(m.config.type), s.size(), f.terms.size(), f.rms_deg, f.rms_deg * 3600);
  return host::plot::render_bytes(fit_residual_figure(f, m.config, lat_deg, s, a.sync, title),
                                  host::plot::format_for_path(a.plot));
}

AlignSettings settings_of(const AlignArgs& a);

int run_sightings(const AlignArgs& a) {
  if (!a.rotator.empty())
    throw host::InputError(
        "--sightings excludes --rotator (it fits recorded sightings with no mount attached)");
  if (!a.plot.empty() && a.plot == a.sightings)
    throw host::InputError("--plot names the sightings file");
  (void)settings_of(a);
  const Observer obs(a.observer);
  const host::NamedMount mount = load_mount(a);
  const std::vector<host::Sighting> rows = host::read_sightings(a.sightings);
  const CatalogSky sky(obs, 99.0, true);
  const std::vector<SessionSighting> s = observe_sightings(sky, rows, a.sightings);
  std::vector<FitSighting> in;
  for (const SessionSighting& x : s)
    in.push_back(fit_sighting(x.place, x.sighting.axis0_deg, x.sighting.axis1_deg));
  const AlignFit f = fit_pointing(mount.config, obs.station().geodetic.lat_deg, in, a.sync);
  // The figure is written (to a temporary) before the model, so an unwritable --plot leaves the
  // mount's TOML as it was; it is renamed into place once the model is stored.
  AtomicOutputs outputs;
  if (!a.plot.empty()) {
    const std::vector<std::uint8_t> fig = residual_plot(a, mount, obs.station().geodetic.lat_deg, f,
                                                        s);
    outputs.add(a.plot, fig.data(), fig.size());
  }
  std::printf("mount       %s (%s)%s\n", mount.name.c_str(), to_string(mount.config.type),
              mount.source.empty() ? "" : fmt::format(", {}", mount.source).c_str());
  std::printf("sightings   %zu from %s, %s .. %s\n", s.size(), a.sightings.c_str(),
              shown(rows.front().utc, 0).c_str(), shown(rows.back().utc, 0).c_str());
  for (const std::string& l : fit_lines(f, mount.config.type, s)) std::printf("%s\n", l.c_str());
  std::printf("model       %s\n", host::format_term_list(f.model, mount.config.type).c_str());
  std::printf("%s\n",
              holds_line(f.model, mount.config.type, mount.model.primary_home_switch).c_str());
  if (a.write) std::printf("written     %s\n", write_model(mount, f, s.size()).c_str());
  outputs.commit();
  if (!a.plot.empty()) std::printf("plot        %s\n", a.plot.c_str());
  return 0;
}

// ---- The terminal session ----------------------------------------------------------------------

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// The terminal in raw mode (no echo, byte by byte) for as long as this lives; restored on any
// exit, with the cursor shown again.
class RawTerminal {
 public:
  RawTerminal() {
    if (::tcgetattr(STDIN_FILENO, &old_) != 0)
      throw host::InputError(
          "align: the interactive session needs a terminal on stdin (or fit a file with "
          "--sightings)");
    termios raw = old_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO | ISIG));
    raw.c_iflag &= static_cast<tcflag_t>(~(IXON | ICRNL));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    ::tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    std::fputs("\x1b[?25l", stdout);
  }
  ~RawTerminal() {
    ::tcsetattr(STDIN_FILENO, TCSANOW, &old_);
    std::fputs("\x1b[?25h\n", stdout);
    std::fflush(stdout);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  termios old_{};
};

enum class Key {
  kNone,
  kUp,
  kDown,
  kLeft,
  kRight,
  kUpCoarse,
  kDownCoarse,
  kLeftCoarse,
  kRightCoarse,
  kTab,
  kEnter,
  kChar
};

// The keys of the bytes read: arrows (ESC [ A..D), Shift+arrows (ESC [ 1 ; 2 A..D), Tab, Enter,
// and single characters.
std::vector<std::pair<Key, char>> decode_keys(const std::string& in) {
  std::vector<std::pair<Key, char>> out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (c == '\x1b' && i + 2 < in.size() && (in[i + 1] == '[' || in[i + 1] == 'O')) {
      bool coarse = false;
      std::size_t j = i + 2;
      if (in.compare(j, 3, "1;2") == 0 && j + 3 < in.size()) {
        coarse = true;
        j += 3;
      }
      const char d = in[j];
      Key k = Key::kNone;
      if (d == 'A') k = coarse ? Key::kUpCoarse : Key::kUp;
      if (d == 'B') k = coarse ? Key::kDownCoarse : Key::kDown;
      if (d == 'C') k = coarse ? Key::kRightCoarse : Key::kRight;
      if (d == 'D') k = coarse ? Key::kLeftCoarse : Key::kLeft;
      out.emplace_back(k, 0);
      i = j;
    } else if (c == '\t') {
      out.emplace_back(Key::kTab, 0);
    } else if (c == '\r' || c == '\n') {
      out.emplace_back(Key::kEnter, 0);
    } else {
      out.emplace_back(Key::kChar, c);
    }
  }
  return out;
}

struct Tui {
  const AlignArgs& a;
  const host::NamedMount& mount;
  host::Rotator& rot;
  AlignSession& session;
  std::string save_path;
  bool coarse = false;
  bool quit = false;
  std::string message;
  std::vector<std::string> panel;  // the fit, after f
  std::string written;
  double lat_deg = 0;  // the station's latitude (the residual figure's mount)

  void next_target() {
    if (!session.propose()) {
      message = "no target qualifies now (mask, keyhole limit, Sun cone, mount limits)";
      return;
    }
    session.slew();
  }

  void show_fit() {
    const AlignFit f = session.fit();
    panel = fit_lines(f, mount.config.type, session.sightings());
    message = fmt::format("fitted: {}", host::format_term_list(f.model, mount.config.type));
  }

  void key(Key k, char c) {
    const double step = coarse ? a.coarse : a.fine;
    switch (k) {
      case Key::kUp: session.jog(1, step); return;
      case Key::kDown: session.jog(1, -step); return;
      case Key::kRight: session.jog(0, step); return;
      case Key::kLeft: session.jog(0, -step); return;
      case Key::kUpCoarse: session.jog(1, a.coarse); return;
      case Key::kDownCoarse: session.jog(1, -a.coarse); return;
      case Key::kRightCoarse: session.jog(0, a.coarse); return;
      case Key::kLeftCoarse: session.jog(0, -a.coarse); return;
      case Key::kTab: coarse = !coarse; return;
      case Key::kEnter: {
        const SessionSighting& s = session.record();
        message = fmt::format("recorded {} at axis {:.4f} {:.4f}", target_text(s.sighting),
                              s.sighting.axis0_deg, s.sighting.axis1_deg);
        next_target();
        return;
      }
      case Key::kNone: return;
      case Key::kChar: break;
    }
    switch (c) {
      case 'u':
        message = session.undo() ? "undone: the last sighting dropped" : "nothing to undo";
        return;
      case 'n':
        if (!session.skip()) message = "no other target qualifies now";
        else session.slew();
        return;
      case 's': session.slew(); return;
      case 'v':
      case 'h': {
        const int axis = c == 'v' ? 0 : 1;
        if (const SessionSighting* s = session.mark(axis)) {
          message = fmt::format("both wires crossed: recorded {} at axis {:.4f} {:.4f}",
                                target_text(s->sighting), s->sighting.axis0_deg,
                                s->sighting.axis1_deg);
          next_target();
        } else {
          message = fmt::format("axis {} crossed at {}; {} when it crosses the {} wire (or Enter)",
                                axis, iso(session.crossing(axis)->utc, 3), axis == 0 ? 'h' : 'v',
                                axis == 0 ? "horizontal" : "vertical");
        }
        return;
      }
      case 'f': show_fit(); return;
      case 'w': {
        const AlignFit f = session.fit();
        // The figure first (to a temporary), as with --sightings: one that cannot be written
        // leaves the TOML as it was.
        AtomicOutputs out;
        if (!a.plot.empty()) {
          const std::vector<std::uint8_t> fig = residual_plot(a, mount, lat_deg, f,
                                                              session.sightings());
          out.add(a.plot, fig.data(), fig.size());
        }
        written = write_model(mount, f, session.sightings().size());
        out.commit();
        message = (a.plot.empty() ? std::string() : "residual plot " + a.plot + "; ") +
                  "written: " + written;
        return;
      }
      case 'q':
      case '\x03': quit = true; return;
      default: return;
    }
  }

  void draw(const std::optional<host::RotatorPosition>& rb) {
    std::string o = "\x1b[H\x1b[2J";
    const auto line = [&o](const std::string& s) { o += s + "\x1b[K\r\n"; };
    line(fmt::format("lazo align  mount {} ({})  rotator {}", mount.name,
                     to_string(mount.config.type), rot.describe()));
    const PointingModel& m = session.model();
    line(fmt::format("now         {}  sightings {}  saved to {}",
                     iso(Instant{now_utc().utc_us + a.sky_offset_us}, 0),
                     session.sightings().size(), save_path));
    line(fmt::format(
        "model       {}{}", m.empty() ? "(none)" : host::format_term_list(m, mount.config.type),
        session.last_fit() ? fmt::format("  rms {:.4f} deg", session.last_fit()->rms_deg)
                           : std::string()));
    const std::optional<SkyTarget>& t = session.target();
    const std::optional<SkyPlace> p = session.target_place();
    if (t && p)
      line(fmt::format("target      {}  mag {:.1f}  az {:.4f} el {:.4f}", t->name, t->mag,
                       p->az_deg, p->el_deg));
    else line("target      (none)");
    if (const auto pr = session.predicted_axes())
      line(fmt::format("predicted   axis0 {:.2f} axis1 {:.2f}", pr->deg[0], pr->deg[1]));
    const auto& sp = session.setpoint();
    line(fmt::format("set point   {}  read {}  {}",
                     sp ? fmt::format("axis0 {:.2f} axis1 {:.2f}", sp->deg[0], sp->deg[1]) : "-",
                     rb ? fmt::format("{:.2f} {:.2f}", rb->az_deg, rb->el_deg) : "-",
                     rb && session.arrived(*rb) ? "arrived" : "moving"));
    const auto crossed = [&](int k) {
      const std::optional<WireCrossing>& c = session.crossing(k);
      return c ? fmt::format("axis{} {} at {:.4f}", k, iso(c->utc, 3), c->axis_deg)
               : fmt::format("axis{} -", k);
    };
    line(fmt::format("crossings   {}  {}", crossed(0), crossed(1)));
    if (const auto d = session.drift_deg_s())
      line(fmt::format(
          "drift       axis0 {:+.4f} axis1 {:+.4f} deg/s: park the wires ahead with {} and {}",
          d->deg[0], d->deg[1], d->deg[0] >= 0 ? "Right" : "Left", d->deg[1] >= 0 ? "Up" : "Down"));
    line(fmt::format("jog         {} {:.2f} deg (Tab: {} {:.2f}; Shift+arrow: coarse)",
                     coarse ? "coarse" : "fine", coarse ? a.coarse : a.fine,
                     coarse ? "fine" : "coarse", coarse ? a.fine : a.coarse));
    line(
        "keys        arrows jog, Enter record, v/h the target crosses the vertical/horizontal "
        "wire now");
    line(fmt::format(
        "            u undo, n next target, s slew again, f fit, w write model{}, q quit",
        a.plot.empty() ? "" : " and residual plot"));
    line("message     " + message);
    for (const std::string& l : panel) line(l);
    std::fputs(o.c_str(), stdout);
    std::fflush(stdout);
  }

  void loop() {
    next_target();
    while (!quit && !g_stop) {
      std::optional<host::RotatorPosition> rb = session.read();
      draw(rb);
      pollfd pfd{STDIN_FILENO, POLLIN, 0};
      if (::poll(&pfd, 1, 200) <= 0) continue;
      char buf[64];
      const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) continue;
      for (const auto& [k, c] : decode_keys(std::string(buf, static_cast<std::size_t>(n)))) {
        try {
          key(k, c);
        } catch (const host::InputError& e) {
          message = e.what();
        }
      }
    }
  }
};

// lo < hi, else one line that names the option moved from its default (hi_moved: the upper
// one), with the other one's value for context.
void require_below(const char* lo_name, double lo, const char* hi_name, double hi, bool hi_moved) {
  if (lo < hi) return;
  throw host::InputError(
      hi_moved ? fmt::format("{}: {:g} is not above {} {:g}", hi_name, hi, lo_name, lo)
               : fmt::format("{}: {:g} is not below {} {:g}", lo_name, lo, hi_name, hi));
}

// The session's settings from the options, checked in both modes (a bad --mask is refused with
// --sightings too, where the session options are otherwise unused).
AlignSettings settings_of(const AlignArgs& a) {
  AlignSettings s;
  parse_mask(a.mask, &s);
  if (!a.plot.empty()) (void)host::plot::format_for_path(a.plot);  // before any work
  require_below("--fine-deg", a.fine, "--coarse-deg", a.coarse, a.coarse != AlignArgs{}.coarse);
  require_below("--min-el", a.min_el, "--max-el", a.max_el, a.max_el != AlignArgs{}.max_el);
  s.min_el_deg = a.min_el;
  s.max_el_deg = a.max_el;
  s.sun_cone_deg = a.sun_cone;
  s.sync = a.sync;
  s.setpoint_step_deg = std::min(0.1, a.fine);
  return s;
}

int run_session(const AlignArgs& a) {
  if (a.rotator.empty())
    throw host::InputError("align: give --rotator SPEC for a session, or --sightings FILE.csv");
  if (a.write)
    throw host::InputError(
        "--write excludes --rotator (it stores the fit of --sightings; in a session the w key "
        "writes)");
  AlignSettings s = settings_of(a);
  const Observer obs(a.observer);
  const host::NamedMount mount = load_mount(a);
  const std::string save = a.save.empty() ? fmt::format("lazo-align-{}.csv", iso(now_utc(), 0))
                                          : a.save;
  s.save_path = save;
  if (!a.plot.empty() && a.plot == save) throw host::InputError("--plot names the --save file");
  const CatalogSky sky(obs, a.max_mag, !a.no_bodies);
  std::unique_ptr<host::Rotator> rot =
      host::open_rotator(a.rotator, std::chrono::milliseconds(a.timeout_ms), false);
  // A rotator that sets to its microstep (the lazo board's native link): that is the grid.
  if (const double g = rot->setpoint_step_deg(); g > 0) s.setpoint_step_deg = g;
  const std::int64_t offset_us = a.sky_offset_us;
  AlignSession session(mount.config, obs.station().geodetic.lat_deg, *rot, sky, fit_pointing, s,
                       [offset_us] { return Instant{now_utc().utc_us + offset_us}; });
  Tui tui{a, mount, *rot, session, save, false, false, {}, {}, {}, obs.station().geodetic.lat_deg};
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_term {};
  sigaction(SIGTERM, &sa, &old_term);
  g_stop = 0;
  {
    const RawTerminal raw;
    try {
      tui.loop();
    } catch (...) {
      sigaction(SIGTERM, &old_term, nullptr);
      throw;
    }
  }
  sigaction(SIGTERM, &old_term, nullptr);
  std::printf("align       %zu sightings saved to %s%s\n", session.sightings().size(), save.c_str(),
              tui.written.empty() ? "; no model written" : "");
  if (!tui.written.empty()) std::printf("written     %s\n", tui.written.c_str());
  return 0;
}

}  // namespace

Command add_align(CLI::App& app) {
  auto a = std::make_shared<AlignArgs>();
  a->observer.refraction = "standard";
  CLI::App* sub = app.add_subcommand(
      "align", "Calibrate a mount: fit its pointing model from sightings (docs/pointing-model.md)");
  sub->add_option("--mount", a->mount,
                  "A mount name from the config, or a TOML file holding one [mount.X]")
      ->required();
  sub->add_option("--rotator", a->rotator,
                  "The mount as a rotator: hamlib:MODEL[:DEVICE[:SPEED]], rotctld:HOST:PORT, "
                  "or a lazo board over its native link, lazo:DEVICE[:BAUD] or "
                  "lazo-tcp:HOST:PORT (interactive session)");
  sub->add_option("--sightings", a->sightings,
                  "Fit the sightings of this CSV file (utc,target,ra_j2000_deg,dec_j2000_deg,"
                  "axis0_deg,axis1_deg) with no mount attached");
  sub->add_flag("--write", a->write, "With --sightings: store the model in the mount's TOML");
  sub->add_option("--plot", a->plot,
                  "The fit's residual figure (sky plot of residual arrows, residual against az "
                  "and el), .png, .svg or .pdf; in a session written by w with the model");
  sub->add_flag(
      "--sync", a->sync,
      "Refit only the index terms, the mount's other model terms held (start of a night)");
  sub->add_option("--sky-time", a->sky_time,
                  "Session: the sky as at this time, running on from it (a rehearsal by day, a "
                  "repeatable test); the sightings carry that time");
  sub->add_option("--save", a->save,
                  "Session: save the sightings here after every change (default "
                  "lazo-align-UTC.csv)");
  add_number(sub, "--min-el", a->min_el, "Session: propose no target lower, deg (default 15)",
             Range{0, 89, false, false, " deg"});
  add_number(sub, "--max-el", a->max_el,
             "Session: nor higher, deg (default 80: the keyhole of an az-el mount)",
             Range{1, 90, false, false, " deg"});
  sub->add_option("--mask", a->mask,
                  "Session: horizon mask AZ:EL,AZ:EL,... (deg, azimuths increasing)");
  add_number(sub, "--sun-cone-deg", a->sun_cone,
             "Session: propose no target this close to the Sun, deg (default 30)",
             Range{0, 180, false, false, " deg"});
  add_number(sub, "--max-mag", a->max_mag,
             "Session: the faintest star proposed (default 3.2: the whole catalog)", Range{-2, 6});
  sub->add_flag("--no-bodies", a->no_bodies, "Session: propose stars only (no Moon or planets)");
  add_number(sub, "--fine-deg", a->fine, "Session: the fine jog step, deg (default 0.1)",
             Range{0.001, 5, false, false, " deg"});
  add_number(sub, "--coarse-deg", a->coarse, "Session: the coarse jog step, deg (default 1)",
             Range{0.01, 30, false, false, " deg"});
  add_number(sub, "--timeout-ms", a->timeout_ms, "Per-exchange rotator timeout (default 3000)",
             Range{10, 60000});
  add_observer_options(sub, a->observer, true);
  return {sub, [a] {
            if (!a->sky_time.empty())  // checked in both modes, like the other session options
              a->sky_offset_us = parse_time_arg("--sky-time", a->sky_time).utc_us -
                                 now_utc().utc_us;
            return a->sightings.empty() ? run_session(*a) : run_sightings(*a);
          }};
}

}  // namespace lazo::cli
