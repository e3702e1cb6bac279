// The host side of the board protocols over a Transport (docs/protocol.md):
//   BoardSession   the lazo native protocol (core/link/include/lazo/link/link.hpp's LinkClient,
//   blocking) labosat_upload the reference design's labosat-v1 upload, byte for byte
// and the plan files `lazo upload` sends (lazo native, or labosat-v1 "LABOSAT1" files).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lazo/host/io/transport.hpp"
#include "lazo/link/link.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/time/instant.hpp"
#include "lazo/wire/labosat.hpp"
#include "lazo/wire/plan_format.hpp"

namespace lazo::host {

struct BoardResponse {
  LinkStatus status;
  std::vector<std::uint8_t> body;  // after the status byte
  std::int64_t rtt_us;
};

// A refusal in words: the status, and for busy what the board is doing ("busy: the board is
// parking (ABORT stops it)"), for POINT's status 18 which axis and its limits.
std::string refusal_text(LinkType request, const BoardResponse& r);

struct ClockSync {
  std::int64_t offset_before_us;  // board - host before the correction
  std::int64_t offset_after_us;   // board - host measured after it
  std::int64_t rtt_us;            // the smallest round trip seen
  bool corrected;
};

struct UploadResult {
  std::uint32_t plan_id;
  std::uint32_t seq;
  std::uint32_t resumed_at;  // bytes the board already held (0: from the start)
  std::uint32_t retransmissions;
  std::uint32_t naks;
};

class BoardSession {
 public:
  explicit BoardSession(Transport& t, LinkClientConfig cfg = {});
  // One request and its response (retransmitted as the protocol says); RuntimeError when the
  // board does not answer.
  BoardResponse request(LinkType type, const std::vector<std::uint8_t>& payload);
  // The same, and RuntimeError unless the status is ok.
  BoardResponse request_ok(LinkType type, const std::vector<std::uint8_t>& payload);

  LinkHello hello();
  // Measures the offset (midpoint of the round trip, smallest RTT of `probes`), sets the board
  // clock to host time + RTT/2 if |offset| > threshold_us (or `force`), measures again.
  ClockSync sync_clock(int probes = 8, std::int64_t threshold_us = 500, bool force = false);
  LinkBoardStatus status();
  // The GPS block of the last status() answer (boards with GPS support; none from older ones).
  [[nodiscard]] const std::optional<LinkGpsStatus>& last_gps_status() const { return gps_; }
  // The axes in degrees of the last status() answer (boards that send them; none from older ones).
  [[nodiscard]] const std::optional<LinkMotionStatus>& last_motion_status() const {
    return motion_;
  }
  // The soft limits and microsteps of the last status() answer (boards with POINT, kCapPoint).
  [[nodiscard]] const std::optional<LinkMountStatus>& last_mount_status() const { return mount_; }
  // POINT (docs/protocol.md 2.3): the axes to these angles; where they go. RuntimeError when
  // refused (busy in a pass, outside the soft limits: refusal_text says which).
  LinkPointTarget point(const LinkPoint& p);
  void set_lead(std::uint32_t lead_s);
  UploadResult upload(const std::vector<std::uint8_t>& plan, PlanKind kind,
                      const std::function<void(std::size_t done, std::size_t total)>& progress);
  [[nodiscard]] std::uint32_t retransmissions() const { return client_.retransmissions(); }
  [[nodiscard]] std::uint32_t naks() const { return client_.naks_received(); }

 private:
  std::pair<std::int64_t, std::int64_t> probe();  // offset, rtt
  Transport& t_;
  LinkClient client_;
  std::optional<LinkGpsStatus> gps_;
  std::optional<LinkMotionStatus> motion_;
  std::optional<LinkMountStatus> mount_;
};

// ---- Plan files ---------------------------------------------------------------------------------
struct PlanFile {
  PlanKind kind;
  std::vector<std::uint8_t> bytes;   // what goes over the native link (native plan / slot form)
  LabosatHeader labosat{};           // kind == kLabosat
  std::vector<std::uint32_t> words;  // kind == kLabosat
  Instant pass_start{};
  Instant pass_end{};
  // Where the board must be at pass_start (lazo upload's "can it get there in time" check):
  // axis angles of the first keyframe / the labosat start position, deg; and for a native
  // plan the mount it was planned for (its rates, accelerations and home).
  double first_deg[2] = {0, 0};
  std::optional<MountConfig> mount;
};
// Reads a lazo native plan or a LABOSAT1 file (docs/cli-plan.md); InputError if neither.
PlanFile read_plan_file(const std::string& path);

// A lazo native plan decoded into arrays of its own: view points into kf and win.
struct NativePlanArrays {
  PlanInfo info{};
  std::vector<Keyframe> kf;
  std::vector<EmissionWindow> win;
  PlanView view{};
};
// Decodes the native plan d (what inspect_plan and decode_plan check); InputError
// "<name>: <why>" when it is not one.
void decode_native_plan(const std::vector<std::uint8_t>& d, const std::string& name,
                        NativePlanArrays* out);

// ---- labosat-v1 -------------------------------------------------------------------------------
struct LabosatUploadOptions {
  std::int64_t ack_timeout_us = 5'000'000;  // the original waited forever; we do not
  bool wait_whole_second = true;            // stage 2 at the next whole second, as the original
};
// Runs stages 1..7; returns normally when the board answered 0x01 at the end. RuntimeError
// otherwise (timeout at a stage, 0x02 EEPROM failure, an unexpected byte).
void labosat_upload(Transport& t, const LabosatHeader& h, const std::vector<std::uint32_t>& words,
                    const LabosatUploadOptions& o,
                    const std::function<void(std::size_t done, std::size_t total)>& progress);

}  // namespace lazo::host
