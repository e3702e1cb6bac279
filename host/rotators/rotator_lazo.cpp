// A lazo board as a rotator over its native link (docs/protocol.md): POINT sets the axes, STATUS
// reads them (microsteps, converted with the microstep of its mount block), ABORT stops, PARK
// parks. The angles are the board's axis angles, as its step counts hold them: no rounding to a
// protocol's decimal as over Easycomm (0.1 deg), only to the board's microstep.
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <string>

#include "lazo/host/io/board_link.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/transport.hpp"
#include "rotator_internal.hpp"

namespace lazo::host::detail {
namespace {

constexpr std::int64_t kLinkTimeoutUs = 400'000;  // the link's retransmission interval

class LazoRotator final : public Rotator {
 public:
  LazoRotator(std::unique_ptr<Transport> t, std::chrono::milliseconds timeout)
      : t_(std::move(t)), s_(*t_, link_config(timeout)) {
    const LinkHello h = s_.hello();
    if ((h.capabilities & kCapPoint) == 0)
      throw RuntimeError(fmt::format(
          "{}: the board's firmware ({}.{}.{}) has no POINT request: update it, or drive it "
          "over Easycomm (hamlib:202:DEVICE)",
          t_->name(), h.firmware_version >> 16, (h.firmware_version >> 8) & 0xFF,
          h.firmware_version & 0xFF));
    board_id_ = h.board_id;
    firmware_ = h.firmware_version;
    read_status();
    const LinkMountStatus& m = *s_.last_mount_status();
    limits_.min_az_deg = m.min_udeg[0] * 1e-6;
    limits_.max_az_deg = m.max_udeg[0] * 1e-6;
    limits_.min_el_deg = m.min_udeg[1] * 1e-6;
    limits_.max_el_deg = m.max_udeg[1] * 1e-6;
  }

  [[nodiscard]] std::string describe() const override {
    return fmt::format("lazo board {} (id {:08X}, firmware {}.{}.{}, native link)", t_->name(),
                       board_id_, firmware_ >> 16, (firmware_ >> 8) & 0xFF, firmware_ & 0xFF);
  }
  [[nodiscard]] RotatorLimits limits() const override { return limits_; }
  void set_position(double az_deg, double el_deg) override {
    LinkPoint p;
    p.axis_udeg[0] = udeg("azimuth", az_deg);
    p.axis_udeg[1] = udeg("elevation", el_deg);
    s_.point(p);
  }
  RotatorPosition position() override {
    read_status();
    return RotatorPosition{axis_deg(0), axis_deg(1)};
  }
  // ABORT: what an Easycomm SA SE does on the board too (the motors stop, a stored plan is
  // disarmed until START or a new plan).
  void stop() override { s_.request_ok(LinkType::kAbort, {}); }
  void park() override { s_.request_ok(LinkType::kPark, {}); }
  [[nodiscard]] double setpoint_step_deg() const override {
    const LinkMountStatus& m = *s_.last_mount_status();
    return m.microstep_ndeg[0] == m.microstep_ndeg[1] ? m.microstep_ndeg[0] * 1e-9 : 0.0;
  }

 private:
  // The link's retransmissions within the rotator's timeout (at least one try).
  static LinkClientConfig link_config(std::chrono::milliseconds timeout) {
    LinkClientConfig c;
    c.timeout_us = kLinkTimeoutUs;
    const auto tries = timeout.count() * 1000 / kLinkTimeoutUs;
    c.max_tries = tries < 1 ? 1u : static_cast<std::uint32_t>(tries);
    return c;
  }
  [[nodiscard]] std::int32_t udeg(const char* what, double deg) const {
    if (!(std::fabs(deg) < 2000.0))
      throw RuntimeError(
          fmt::format("{}: POINT: {} {} deg is not an axis angle", t_->name(), what, deg));
    return static_cast<std::int32_t>(std::llround(deg * 1e6));
  }
  void read_status() {
    position_ = s_.status();
    if (!s_.last_mount_status())
      throw RuntimeError(
          fmt::format("{}: STATUS without the mount block (bytes 120..143)", t_->name()));
  }
  [[nodiscard]] double axis_deg(int i) const {
    return static_cast<double>(position_.position_usteps[i]) *
           (s_.last_mount_status()->microstep_ndeg[i] * 1e-9);
  }

  std::unique_ptr<Transport> t_;
  BoardSession s_;
  LinkBoardStatus position_{};
  RotatorLimits limits_{};
  std::uint32_t board_id_ = 0;
  std::uint32_t firmware_ = 0;
};

}  // namespace

std::unique_ptr<Rotator> open_lazo_rotator(std::string_view spec, bool tcp,
                                           std::chrono::milliseconds timeout) {
  if (tcp) {
    const std::size_t c = spec.rfind(':');
    if (c == std::string_view::npos || c == 0 || c + 1 == spec.size())
      throw InputError(
          fmt::format("--rotator: \"lazo-tcp:{}\": expected lazo-tcp:HOST:PORT", spec));
    return std::make_unique<LazoRotator>(open_tcp(std::string(spec)), timeout);
  }
  std::string device(spec);
  int baud = 115200;
  // DEVICE[:BAUD]: a trailing ":digits" is the speed (a device path holds no colon).
  if (const std::size_t c = spec.rfind(':'); c != std::string_view::npos) {
    const std::string_view b = spec.substr(c + 1);
    const auto r = std::from_chars(b.data(), b.data() + b.size(), baud);
    if (r.ec != std::errc{} || r.ptr != b.data() + b.size())
      throw InputError(
          fmt::format("--rotator: \"lazo:{}\": speed \"{}\" is not a number", spec, b));
    device = std::string(spec.substr(0, c));
  }
  if (device.empty())
    throw InputError(fmt::format("--rotator: \"lazo:{}\": expected lazo:DEVICE[:BAUD]", spec));
  validate_baud(baud);
  return std::make_unique<LazoRotator>(open_serial(device, baud), timeout);
}

}  // namespace lazo::host::detail
