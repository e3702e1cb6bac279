// GPS time and position for the tracker (gps.hpp). Freestanding.
#include "lazo/fw/gps.hpp"

namespace lazo::fw {

namespace {
std::int64_t floor_s(std::int64_t us) {
  return us - (((us % kMicrosPerSecond) + kMicrosPerSecond) % kMicrosPerSecond);
}
std::int64_t round_s(std::int64_t us) { return floor_s(us + kMicrosPerSecond / 2); }
std::int64_t abs64(std::int64_t v) { return v < 0 ? -v : v; }
}  // namespace

const char* to_string(GpsState s) {
  switch (s) {
    case GpsState::kNone: return "none";
    case GpsState::kNoData: return "no-data";
    case GpsState::kNoFix: return "no-fix";
    case GpsState::kFix: return "fix";
    case GpsState::kDisciplined: return "disciplined";
  }
  return "unknown";
}

void GpsDiscipline::on_bytes(const std::uint8_t* p, std::size_t n, std::int64_t now_us) {
  if (n > 0) any_bytes_ = true;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ev = asm_.push(p[i]);
    if (ev == nmea::SentenceAssembler::Event::kError) ++bad_;
    if (ev == nmea::SentenceAssembler::Event::kSentence) on_sentence(now_us);
  }
}

void GpsDiscipline::on_sentence(std::int64_t now_us) {
  const char* b = asm_.body();
  const std::size_t n = asm_.body_size();
  const auto a = nmea::parse_address(b, n);
  if (!a) {
    ++bad_;
    return;
  }
  ++sentences_;
  last_sentence_us_ = now_us;
  if (a->type == nmea::SentenceType::kRmc) {
    const auto r = nmea::parse_rmc(b, n);
    if (!r) {
      ++bad_;
      return;
    }
    rmc_ = *r;
    rmc_us_ = now_us;
  } else if (a->type == nmea::SentenceType::kGga) {
    const auto g = nmea::parse_gga(b, n);
    if (!g) {
      ++bad_;
      return;
    }
    gga_ = *g;
    gga_us_ = now_us;
  }
}

bool GpsDiscipline::fix(std::int64_t now_us) const {
  return rmc_us_ >= 0 && gga_us_ >= 0 && now_us - rmc_us_ <= cfg_.fix_timeout_us &&
         now_us - gga_us_ <= cfg_.fix_timeout_us && rmc_.valid && rmc_.has_time &&
         gga_.quality >= 1 && gga_.time_of_day_us == rmc_.time_of_day_us;
}

bool GpsDiscipline::position(std::int64_t now_us, Geodetic* out) const {
  if (!fix(now_us) || !gga_.has_position || !gga_.has_altitude) return false;
  out->lat_deg = gga_.lat_deg();
  out->lon_deg = gga_.lon_deg();
  // ellipsoidal height h = H (MSL) + N; a receiver without the separation gives H only
  out->height_m = gga_.has_geoid ? gga_.ellipsoid_height_m()
                                 : static_cast<double>(gga_.altitude_e4_m) * 1e-4;
  return true;
}

GpsState GpsDiscipline::state(std::int64_t now_us) const {
  if (!any_bytes_) return GpsState::kNone;
  if (sentences_ == 0 || now_us - last_sentence_us_ > cfg_.fix_timeout_us) return GpsState::kNoData;
  if (!fix(now_us)) return GpsState::kNoFix;
  if (last_corrected_us_ >= 0 && now_us - last_corrected_us_ <= cfg_.pps_timeout_us)
    return GpsState::kDisciplined;
  return GpsState::kFix;
}

std::int32_t GpsDiscipline::ppm_milli() const {
  if (ppm_published_ != kPpmUnknown) return ppm_published_;
  if (win_span_us_ <= 0) return kPpmUnknown;
  return static_cast<std::int32_t>(win_drift_us_ * 1'000'000'000 / win_span_us_);
}

void GpsDiscipline::rtc_changed() { residual_known_ = false; }

void GpsDiscipline::timing_lost() {
  rmc_us_ = -1;  // no sentence read before this point is associated with an edge
  prev_assigned_ = false;
}

GpsDiscipline::Correction GpsDiscipline::on_pps(std::int64_t edge_us, Instant rtc_at_edge,
                                                bool rtc_valid, bool ambiguous) {
  ++edges_;
  Correction c{};
  const std::int64_t before = last_edge_us_;
  last_edge_us_ = edge_us;
  pending_ = false;
  // The sentence of this edge: the newest RMC, read after the previous edge and before this one.
  const bool fresh = !ambiguous && rmc_us_ >= 0 && rmc_us_ <= edge_us &&
                     (before < 0 || rmc_us_ > before);
  if (!fix(edge_us)) {
    prev_assigned_ = false;
    return c;
  }
  bool have_utc = false;
  std::int64_t g = 0;
  if (fresh) {
    g = floor_s(rmc_.utc.utc_us) + cfg_.edge_after_sentence_s * kMicrosPerSecond;
    have_utc = true;
  }
  // Two consecutive edges agree: whole seconds between them on both clocks.
  bool consistent = false;
  if (have_utc && prev_assigned_ && before >= 0) {
    const std::int64_t dt = edge_us - before;
    const std::int64_t n = round_s(dt) / kMicrosPerSecond;
    consistent = n >= 1 && abs64(dt - n * kMicrosPerSecond) <= 1000 * n &&
                 g == prev_edge_utc_.utc_us + n * kMicrosPerSecond;
  }
  if (have_utc) {
    prev_assigned_ = true;
    prev_edge_utc_ = Instant{g};
  } else {
    prev_assigned_ = false;
  }
  const std::int64_t r = rtc_at_edge.utc_us;
  const bool step = have_utc && consistent &&
                    (!rtc_valid || !rtc_set_ || abs64(r - g) >= kCoarseUs);
  if (rtc_valid && rtc_set_ && !step) {
    // Disciplined: the edge is the whole second nearest the RTC. A sentence that disagrees by
    // kCoarseUs or more is not followed until the next edge's sentence agrees with it.
    if (!have_utc || abs64(r - g) >= kCoarseUs) g = round_s(r);
    const std::int64_t e = r - g;
    if (residual_known_) {
      const std::int64_t span = g - ref_utc_us_;
      // More than 2000 ppm (+1 ms) since the reference edge: not a clock's drift but a spurious
      // edge (noise on the PPS line); it is counted and ignored.
      if (span >= 0 && abs64(e - residual_us_) > kMaxPhaseUs + span / 500) {
        ++outliers_;
        return c;
      }
      if (span > 0 && span <= 3600 * kMicrosPerSecond) {
        win_drift_us_ += e - residual_us_;
        win_span_us_ += span;
        if (win_span_us_ >= kPpmWindowUs) {
          ppm_published_ = static_cast<std::int32_t>(win_drift_us_ * 1'000'000'000 / win_span_us_);
          win_drift_us_ = 0;
          win_span_us_ = 0;
        }
      }
    }
    last_error_us_ = e;
    c.set = true;
    c.coarse = false;
    c.utc_at_edge = Instant{g};
    pending_ = true;
    pending_error_us_ = e;
    return c;
  }
  if (!step) return c;  // a step needs two agreeing edges
  last_error_us_ = rtc_valid ? r - g : 0;
  c.set = true;
  c.coarse = true;
  c.utc_at_edge = Instant{g};
  pending_ = true;
  pending_error_us_ = last_error_us_;
  return c;
}

void GpsDiscipline::applied(const Correction& c, bool done, std::int64_t now_us) {
  if (!c.set || !pending_) return;
  pending_ = false;
  if (done) {
    rtc_set_ = true;
    residual_known_ = true;
    residual_us_ = 0;
    ref_utc_us_ = c.utc_at_edge.utc_us;
    last_corrected_us_ = now_us;
    if (c.coarse) {  // a new clock: the rate windows start again
      win_drift_us_ = 0;
      win_span_us_ = 0;
    }
  } else if (!c.coarse) {
    residual_known_ = true;
    residual_us_ = pending_error_us_;
    ref_utc_us_ = c.utc_at_edge.utc_us;
  } else {
    residual_known_ = false;
  }
}

}  // namespace lazo::fw
