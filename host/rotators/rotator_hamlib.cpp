// A Hamlib rotator backend in this process (libhamlib's rot_* API).
#include <fmt/format.h>
#include <hamlib/rotator.h>

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <string>

#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/shared_library.hpp"
#include "rotator_internal.hpp"

namespace lazo::host::detail {
namespace {

// libhamlib, loaded the first time a hamlib: rotator is opened (shared_library.hpp says why).
struct Hamlib {
  decltype(&rig_set_debug) set_debug = nullptr;
  decltype(&rot_init) init = nullptr;
  decltype(&rot_open) open = nullptr;
  decltype(&rot_close) close = nullptr;
  decltype(&rot_cleanup) cleanup = nullptr;
  decltype(&rot_set_position) set_position = nullptr;
  decltype(&rot_get_position) get_position = nullptr;
  decltype(&rot_stop) stop = nullptr;
  decltype(&rot_park) park = nullptr;
  decltype(&rot_token_lookup) token_lookup = nullptr;
  decltype(&rot_set_conf) set_conf = nullptr;
};

const Hamlib& hamlib() {
  static const Hamlib api = [] {
    static const SharedLibrary lib(LAZO_HAMLIB_SONAME, "--rotator hamlib:MODEL");
    Hamlib h;
    lib.bind(h.set_debug, "rig_set_debug");
    lib.bind(h.init, "rot_init");
    lib.bind(h.open, "rot_open");
    lib.bind(h.close, "rot_close");
    lib.bind(h.cleanup, "rot_cleanup");
    lib.bind(h.set_position, "rot_set_position");
    lib.bind(h.get_position, "rot_get_position");
    lib.bind(h.stop, "rot_stop");
    lib.bind(h.park, "rot_park");
    lib.bind(h.token_lookup, "rot_token_lookup");
    lib.bind(h.set_conf, "rot_set_conf");
    h.set_debug(RIG_DEBUG_NONE);  // Hamlib logs to stderr by default
    return h;
  }();
  return api;
}

// The text of a Hamlib error code. Not rigerror(): Hamlib 4.5 appends to it the debug messages
// it saved since the last call (rot_init, rot_register (201) ...), whatever the debug level.
std::string error_text(int rc) {
  static constexpr const char* kText[] = {"OK",
                                          "invalid parameter",
                                          "invalid configuration",
                                          "out of memory",
                                          "not implemented by the backend",
                                          "communication timed out",
                                          "IO error",
                                          "internal Hamlib error",
                                          "protocol error",
                                          "command rejected by the rotator",
                                          "argument truncated",
                                          "not available",
                                          "target not available",
                                          "bus error",
                                          "bus collision",
                                          "invalid handle or argument",
                                          "invalid VFO",
                                          "argument out of domain",
                                          "deprecated",
                                          "security error",
                                          "not powered on",
                                          "limit exceeded",
                                          "access denied"};
  const int i = rc < 0 ? -rc : rc;
  if (i >= static_cast<int>(sizeof kText / sizeof kText[0]))
    return fmt::format("Hamlib error {}", rc);
  return fmt::format("{} (Hamlib {})", kText[i], rc);
}

bool parse_int(std::string_view s, int* out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

class HamlibRotator final : public Rotator {
 public:
  HamlibRotator(int model, const std::string& device, int speed, std::chrono::milliseconds timeout)
      : model_(model) {
    rot_ = hamlib().init(static_cast<rot_model_t>(model));
    if (rot_ == nullptr)
      throw InputError(
          fmt::format("--rotator: hamlib model {} is unknown (rotctl -l lists them)", model));
    name_ = rot_->caps->model_name != nullptr ? rot_->caps->model_name : "?";
    if (!device.empty()) conf("rot_pathname", device);
    if (speed > 0) conf("serial_speed", std::to_string(speed));
    conf("timeout", std::to_string(timeout.count()));
    if (const int rc = hamlib().open(rot_); rc != RIG_OK) {
      hamlib().cleanup(rot_);
      rot_ = nullptr;
      // The cause Hamlib only puts in its debug trace: a serial device that does not open.
      std::string cause;
      if (device.starts_with("/") && ::access(device.c_str(), R_OK | W_OK) != 0)
        cause = fmt::format(" ({}: {})", device, std::strerror(errno));
      throw RuntimeError(fmt::format("hamlib model {} ({}){}: cannot open: {}{}", model, name_,
                                     device.empty() ? "" : " on " + device, error_text(rc), cause));
    }
    limits_.min_az_deg = static_cast<double>(rot_->state.min_az);
    limits_.max_az_deg = static_cast<double>(rot_->state.max_az);
    limits_.min_el_deg = static_cast<double>(rot_->state.min_el);
    limits_.max_el_deg = static_cast<double>(rot_->state.max_el);
    limits_.south_zero = rot_->state.south_zero != 0;
    if (!(limits_.min_az_deg < limits_.max_az_deg) || !(limits_.min_el_deg < limits_.max_el_deg))
      throw RuntimeError(fmt::format("{}: unusable limits az {}..{} el {}..{}", describe(),
                                     limits_.min_az_deg, limits_.max_az_deg, limits_.min_el_deg,
                                     limits_.max_el_deg));
  }
  ~HamlibRotator() override {
    if (rot_ != nullptr) {
      hamlib().close(rot_);
      hamlib().cleanup(rot_);
    }
  }
  [[nodiscard]] std::string describe() const override {
    return fmt::format("hamlib model {} ({})", model_, name_);
  }
  [[nodiscard]] RotatorLimits limits() const override { return limits_; }
  void set_position(double az_deg, double el_deg) override {
    check(hamlib().set_position(rot_, static_cast<azimuth_t>(az_deg),
                                static_cast<elevation_t>(el_deg)),
          "set_position");
  }
  RotatorPosition position() override {
    azimuth_t az = 0;
    elevation_t el = 0;
    check(hamlib().get_position(rot_, &az, &el), "get_position");
    return {static_cast<double>(az), static_cast<double>(el)};
  }
  void stop() override { check(hamlib().stop(rot_), "stop"); }
  void park() override { check(hamlib().park(rot_), "park"); }

 private:
  void conf(const char* token, const std::string& value) {
    const token_t t = hamlib().token_lookup(rot_, token);
    if (t == RIG_CONF_END || hamlib().set_conf(rot_, t, value.c_str()) != RIG_OK)
      throw InputError(fmt::format("--rotator: hamlib model {} ({}) does not accept {}={}", model_,
                                   name_, token, value));
  }
  void check(int rc, const char* what) const {
    if (rc != RIG_OK)
      throw RuntimeError(fmt::format("{}: {}: {}", describe(), what, error_text(rc)));
  }

  int model_;
  std::string name_;
  ROT* rot_ = nullptr;
  RotatorLimits limits_{};
};

}  // namespace

std::unique_ptr<Rotator> open_hamlib_rotator(std::string_view spec,
                                             std::chrono::milliseconds timeout, bool verbose) {
  const std::size_t c1 = spec.find(':');
  const std::string_view model_s = spec.substr(0, c1);
  std::string device;
  int speed = 0;
  if (c1 != std::string_view::npos) {
    std::string_view rest = spec.substr(c1 + 1);
    // A serial DEVICE is a path (/dev/ttyUSB0) and may be followed by :SPEED; any other DEVICE
    // (host:port of Hamlib's network backend, model 2) is taken whole.
    const std::size_t c2 = rest.rfind(':');
    if (rest.starts_with("/") && c2 != std::string_view::npos) {
      if (!parse_int(rest.substr(c2 + 1), &speed) || speed <= 0)
        throw InputError(fmt::format("--rotator: \"hamlib:{}\": SPEED must be a baud rate", spec));
      rest = rest.substr(0, c2);
    }
    device = std::string(rest);
  }
  int model = 0;
  if (!parse_int(model_s, &model) || model <= 0)
    throw InputError(fmt::format(
        "--rotator: \"hamlib:{}\": MODEL must be a Hamlib rotator model number (rotctl -l)", spec));
  hamlib().set_debug(verbose ? RIG_DEBUG_TRACE : RIG_DEBUG_NONE);
  return std::make_unique<HamlibRotator>(model, device, speed, timeout);
}

}  // namespace lazo::host::detail
