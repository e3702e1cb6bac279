// Streaming plans: open_plan + KeyframeReader decode a native plan from its bytes one
// keyframe at a time, and the executor over such a stream must behave exactly as over the
// decode_plan() array. If streaming broke (a wrong predictor state after a cache refill, a
// segment picked one keyframe late, a rewind that lost the state), these tests fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/reference_iss.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/executor/executor.hpp"
#include "lazo/sgp4/sgp4.hpp"
#include "lazo/sky/frames.hpp"
#include "lazo/wire/plan_format.hpp"

namespace {

using namespace lazo;

constexpr double kPer = 0.05625;  // deg per microstep of the reference mount

PlanHeader reference_header() {
  PlanHeader h{};
  h.start = test::iso("2022-08-22T19:38:00Z");
  h.norad_id = 25544;
  h.station = Geodetic{-34.587353, -58.520116, 25.0};
  h.mount.axis[0].min_deg = -720;
  h.mount.axis[0].max_deg = 720;
  h.mount.axis[1].min_deg = -10;
  h.mount.axis[1].max_deg = 190;
  return h;
}

// The reference ISS pass (reference_iss.hpp) sampled every step_ms from AOS to LOS: positions on
// the format's grid, rates by central differences -- a fixed-cadence plan like `lazo plan
// --dt-ms`.
std::vector<Keyframe> iss_keyframes(std::int64_t step_ms) {
  const test::IssTrack track = test::iss_track();
  auto look = [&](Instant t, double* az, double* el) {
    const auto dir = track(t);
    EXPECT_TRUE(dir);
    const Vec3 enu = dir ? *dir : Vec3{};
    const double h = std::sqrt(enu.x * enu.x + enu.y * enu.y);
    *az = std::atan2(enu.x, enu.y) * 180.0 / M_PI;
    *el = std::atan2(enu.z, h) * 180.0 / M_PI;
  };
  Instant t = test::iso("2022-08-22T19:40:00Z");
  double az = 0, el = 0;
  for (look(t, &az, &el); el <= 0.0; look(t, &az, &el)) t = t + 1'000'000;
  const Instant aos = t;
  std::vector<Keyframe> kf;
  double prev = az, unwrapped = az;
  for (; el > 0.0; t = t + step_ms * 1000) {
    look(t, &az, &el);
    if (el <= 0.0) break;
    unwrapped += std::fmod(az - prev + 540.0, 360.0) - 180.0;
    prev = az;
    double a1, e1, a0, e0;
    look(t + 50'000, &a1, &e1);
    look(t - 50'000, &a0, &e0);
    Keyframe k{};
    k.t_us = t - aos + 60'000'000;
    k.pos_usteps[0] = plan_quantise_position(unwrapped / kPer);
    k.pos_usteps[1] = plan_quantise_position(el / kPer);
    k.rate_usteps_s[0] = plan_quantise_rate(
        static_cast<float>((std::fmod(a1 - a0 + 540.0, 360.0) - 180.0) / 0.1 / kPer));
    k.rate_usteps_s[1] = plan_quantise_rate(static_cast<float>((e1 - e0) / 0.1 / kPer));
    kf.push_back(k);
  }
  return kf;
}

// Irregular keyframe steps (microsecond and millisecond coded), reversals, a still stretch.
std::vector<Keyframe> irregular_keyframes() {
  std::vector<Keyframe> kf;
  std::int64_t t = -5'000'123;
  for (int k = 0; k < 300; ++k) {
    Keyframe f{};
    f.t_us = t;
    const double s = static_cast<double>(t) * 1e-6;
    const bool still = k > 120 && k < 150;
    f.pos_usteps[0] = plan_quantise_position(still ? 800.0 : 800.0 + 300.0 * std::sin(0.3 * s));
    f.pos_usteps[1] = plan_quantise_position(500.0 + 120.0 * std::cos(0.7 * s));
    f.rate_usteps_s[0] = plan_quantise_rate(
        static_cast<float>(still ? 0.0 : 90.0 * std::cos(0.3 * s)));
    f.rate_usteps_s[1] = plan_quantise_rate(static_cast<float>(-84.0 * std::sin(0.7 * s)));
    kf.push_back(f);
    t += (k % 3 == 0) ? 1'000'000 : (k % 3 == 1 ? 333'337 : 250'000);
  }
  return kf;
}

std::vector<std::uint8_t> encode(const PlanHeader& h, const std::vector<Keyframe>& kf,
                                 const std::vector<EmissionWindow>& win = {}) {
  const PlanView v{h, kf.data(), kf.size(), win.empty() ? nullptr : win.data(), win.size()};
  const auto n = encoded_plan_size(v);
  EXPECT_TRUE(n.has_value());
  std::vector<std::uint8_t> out(n.has_value() ? *n : 0);
  const auto r = encode_plan(v, out.data(), out.size());
  EXPECT_TRUE(r.has_value());
  return out;
}

// A source that counts its reads and can be told to fail after a number of them.
struct CountingSource {
  const std::vector<std::uint8_t>* bytes;
  mutable std::size_t reads = 0;
  mutable std::size_t max_n = 0;
  std::size_t fail_after = SIZE_MAX;
  static bool read(const void* ctx, std::size_t off, std::uint8_t* out, std::size_t n) {
    const auto* s = static_cast<const CountingSource*>(ctx);
    if (s->reads >= s->fail_after) return false;
    ++s->reads;
    if (n > s->max_n) s->max_n = n;
    std::memcpy(out, s->bytes->data() + off, n);
    return true;
  }
  [[nodiscard]] PlanSource source() const {
    PlanSource p;
    p.read = &CountingSource::read;
    p.ctx = this;
    p.size = bytes->size();
    return p;
  }
};

std::vector<StepEvent> run_all(Executor& ex) {
  std::vector<StepEvent> ev;
  for (std::int64_t h = -60'000'000; !ex.done(); h += 37'000) {
    while (const auto e = ex.next(h)) ev.push_back(*e);
  }
  return ev;
}

void expect_same_events(const PlanHeader& h, const std::vector<Keyframe>& kf, const char* name) {
  const std::vector<std::uint8_t> bytes = encode(h, kf);
  std::vector<Keyframe> arr(kf.size());
  const auto view = decode_plan(bytes.data(), bytes.size(), arr.data(), arr.size(), nullptr, 0);
  ASSERT_TRUE(view.has_value()) << name;
  CountingSource cs{&bytes};
  const auto stream = open_plan(cs.source(), nullptr, 0);
  ASSERT_TRUE(stream.has_value()) << name;
  EXPECT_EQ(stream->keyframe_count, kf.size());
  EXPECT_EQ(stream->total_bytes, bytes.size());
  EXPECT_EQ(std::memcmp(&stream->first, &arr.front(), sizeof(Keyframe)), 0);
  EXPECT_EQ(std::memcmp(&stream->last, &arr.back(), sizeof(Keyframe)), 0);
  EXPECT_LE(cs.max_n, kPlanHeadPayloadBytes);  // chunks, never the whole plan

  const std::int32_t start[2] = {0, 0};
  auto a = Executor::create(*view, start, -60'000'000);
  auto b = Executor::create(*stream, start, -60'000'000);
  ASSERT_TRUE(a.has_value() && b.has_value()) << name;
  const std::vector<StepEvent> ea = run_all(*a);
  const std::vector<StepEvent> eb = run_all(*b);
  ASSERT_GT(ea.size(), 1000u) << name;
  ASSERT_EQ(ea.size(), eb.size()) << name;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < ea.size(); ++i) {
    if (ea[i].t_us != eb[i].t_us || ea[i].axis != eb[i].axis || ea[i].dir != eb[i].dir) ++differ;
  }
  EXPECT_EQ(differ, 0u) << name;
  EXPECT_FALSE(b->stream_failed());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a->status().axis[i].position_usteps, b->status().axis[i].position_usteps);
    EXPECT_EQ(a->status().axis[i].max_lag_usteps, b->status().axis[i].max_lag_usteps);
    EXPECT_EQ(a->status().axis[i].lag_ticks, b->status().axis[i].lag_ticks);
  }
  // The const reference query (a rewound copy of the stream) agrees bit for bit too.
  for (std::int64_t t = kf.front().t_us - 2'000'000; t < kf.back().t_us + 3'000'000; t += 777'777) {
    for (int i = 0; i < 2; ++i) {
      const AxisSample ra = a->reference(i, t), rb = b->reference(i, t);
      EXPECT_EQ(ra.pos_usteps, rb.pos_usteps) << name << " t " << t;
      EXPECT_EQ(ra.rate_usteps_s, rb.rate_usteps_s) << name << " t " << t;
      EXPECT_EQ(ra.accel_usteps_s2, rb.accel_usteps_s2) << name << " t " << t;
    }
  }
  std::printf("[ stream ] %s: %zu keyframes, %zu bytes, %zu events identical, %zu source reads\n",
              name, kf.size(), bytes.size(), ea.size(), cs.reads);
}

TEST(plan_stream, ReaderReturnsTheDecodedKeyframesInOrder) {
  const std::vector<Keyframe> kf = irregular_keyframes();
  const std::vector<std::uint8_t> bytes = encode(reference_header(), kf,
                                                 {{1'000, 2'000}, {5'000, 9'000}});
  std::vector<Keyframe> arr(kf.size());
  EmissionWindow wa[4], wb[4];
  const auto view = decode_plan(bytes.data(), bytes.size(), arr.data(), arr.size(), wa, 4);
  ASSERT_TRUE(view.has_value());
  auto s = open_plan(plan_source_memory(bytes.data(), bytes.size()), wb, 4);
  ASSERT_TRUE(s.has_value());
  ASSERT_EQ(s->window_count, 2u);
  EXPECT_EQ(wb[1].end_us, wa[1].end_us);
  EXPECT_EQ(std::memcmp(&s->header, &view->header, sizeof(PlanHeader)), 0);
  for (int pass = 0; pass < 2; ++pass) {  // the second time after a rewind
    std::size_t i = 0;
    auto k = s->keys.next();
    for (; k; k = s->keys.next()) {
      ASSERT_LT(i, arr.size());
      EXPECT_EQ(std::memcmp(&*k, &arr[i], sizeof(Keyframe)), 0) << i;
      ++i;
    }
    EXPECT_EQ(i, arr.size());
    EXPECT_EQ(k.error(), NoKeyframe::kEnd);
    EXPECT_FALSE(s->keys.failed());
    s->keys.rewind();
  }
}

TEST(plan_stream, ExecutorOverStreamIsBitIdenticalIssOneHertz) {
  const std::vector<Keyframe> kf = iss_keyframes(1000);
  ASSERT_GT(kf.size(), 600u);  // the whole reference pass at 1 Hz
  expect_same_events(reference_header(), kf, "ISS reference pass, 1 Hz");
}

TEST(plan_stream, ExecutorOverStreamIsBitIdenticalIssTenHertzAndBacklash) {
  PlanHeader h = reference_header();
  h.mount.axis[0].backlash_deg = 0.4;
  h.mount.axis[1].backlash_deg = 0.2;
  h.time_bias_s = 0.25;
  expect_same_events(h, iss_keyframes(100), "ISS reference pass, 10 Hz, backlash, time bias");
}

TEST(plan_stream, ExecutorOverStreamIsBitIdenticalIrregularSteps) {
  expect_same_events(reference_header(), irregular_keyframes(), "irregular steps");
}

TEST(plan_stream, OpenChecksLikeDecode) {
  const std::vector<std::uint8_t> good = encode(reference_header(), irregular_keyframes());
  // Every single-byte corruption: open_plan and decode_plan give the same error (code, offset).
  std::vector<Keyframe> arr(400);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < good.size(); i += 7) {
    std::vector<std::uint8_t> bad = good;
    bad[i] ^= 0x5A;
    const auto d = decode_plan(bad.data(), bad.size(), arr.data(), arr.size(), nullptr, 0);
    const auto o = open_plan(plan_source_memory(bad.data(), bad.size()), nullptr, 0);
    ASSERT_EQ(d.has_value(), o.has_value()) << i;
    if (!d) {
      EXPECT_EQ(d.error().code, o.error().code) << i;
      EXPECT_EQ(d.error().offset, o.error().offset) << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, good.size() / 8);
  // A source that cannot be read: an error, not garbage.
  std::vector<std::uint8_t> copy = good;
  CountingSource cs{&copy};
  cs.fail_after = 3;
  const auto o = open_plan(cs.source(), nullptr, 0);
  ASSERT_FALSE(o.has_value());
  EXPECT_EQ(o.error().code, PlanFormatErrorCode::kReadFailed);
}

// A read failure part-way: next() says the error (not the end), and keeps saying it.
TEST(plan_stream, ReaderReadFailureIsAnErrorNotTheEnd) {
  const std::vector<Keyframe> kf = iss_keyframes(1000);
  const std::vector<std::uint8_t> bytes = encode(reference_header(), kf);
  CountingSource cs{&bytes};
  auto s = open_plan(cs.source(), nullptr, 0);
  ASSERT_TRUE(s.has_value());
  cs.fail_after = cs.reads + 5;
  std::size_t n = 0;
  auto k = s->keys.next();
  for (; k; k = s->keys.next()) ++n;
  EXPECT_GT(n, 0u);
  EXPECT_LT(n, kf.size());
  EXPECT_EQ(k.error(), NoKeyframe::kError);
  EXPECT_TRUE(s->keys.failed());
  EXPECT_EQ(s->keys.error().code, PlanFormatErrorCode::kReadFailed);
  const auto again = s->keys.next();
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error(), NoKeyframe::kError);
  EXPECT_EQ(s->keys.error().code, PlanFormatErrorCode::kReadFailed);
  EXPECT_STREQ(to_string(NoKeyframe::kEnd), "end of the keyframes");
}

TEST(plan_stream, ReadFailureWhileExecutingIsReportedAndHeld) {
  const std::vector<Keyframe> kf = iss_keyframes(1000);
  const std::vector<std::uint8_t> bytes = encode(reference_header(), kf);
  CountingSource cs{&bytes};
  auto s = open_plan(cs.source(), nullptr, 0);
  ASSERT_TRUE(s.has_value());
  cs.fail_after = cs.reads + 40;  // the stream dies part-way through the pass
  const std::int32_t start[2] = {0, 0};
  auto ex = Executor::create(*s, start, -60'000'000);
  ASSERT_TRUE(ex.has_value());
  for (std::int64_t h = -60'000'000; h < kf.back().t_us && !ex->stream_failed(); h += 20'000) {
    while (ex->next(h)) {
    }
  }
  EXPECT_TRUE(ex->stream_failed());
}

}  // namespace

namespace {

using namespace lazo;

// Collects what a PlanEncoder sends, in the sizes it sends them.
struct CollectSink {
  std::vector<std::uint8_t> bytes;
  std::size_t writes = 0;
  std::size_t max_write = 0;
  std::size_t fail_at = SIZE_MAX;  // fail the write that would pass this many bytes
  static bool write(void* ctx, const std::uint8_t* d, std::size_t n) {
    auto* c = static_cast<CollectSink*>(ctx);
    if (c->bytes.size() + n > c->fail_at) return false;
    c->bytes.insert(c->bytes.end(), d, d + n);
    ++c->writes;
    c->max_write = n > c->max_write ? n : c->max_write;
    return true;
  }
};

std::vector<std::uint8_t> encode_incrementally(const PlanHeader& h, const std::vector<Keyframe>& kf,
                                               const std::vector<EmissionWindow>& win,
                                               CollectSink* c) {
  PlanSink sink;
  sink.write = &CollectSink::write;
  sink.ctx = c;
  PlanEncoder enc;
  EXPECT_TRUE(enc.begin(h, kf.size(), sink).has_value());
  for (const Keyframe& k : kf) EXPECT_TRUE(enc.add(k).has_value());
  PlanPatch patch[2];
  const auto n = enc.finish(win.empty() ? nullptr : win.data(), win.size(), patch);
  EXPECT_TRUE(n.has_value());
  EXPECT_EQ(n.has_value() ? *n : 0, c->bytes.size());
  // Before the patches the two length fields are zero.
  for (const PlanPatch& p : patch) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(c->bytes[p.offset + static_cast<std::size_t>(i)], 0);
      c->bytes[p.offset + static_cast<std::size_t>(i)] = p.bytes[i];
    }
  }
  return c->bytes;
}

TEST(plan_encoder, IncrementalBytesEqualEncodePlan) {
  struct Case {
    const char* name;
    PlanHeader h;
    std::vector<Keyframe> kf;
    std::vector<EmissionWindow> win;
  };
  PlanHeader hb = reference_header();
  hb.mount.axis[0].backlash_deg = 0.4;
  hb.time_bias_s = -0.125;
  const std::vector<Keyframe> iss1 = iss_keyframes(1000);
  const std::vector<Case> cases = {
      {"ISS 1 Hz", reference_header(), iss1, {}},
      {"ISS 1 Hz, windows", hb, iss1, {{60'000'000, 200'000'000}, {250'000'000, 300'000'000}}},
      {"ISS 10 Hz (6233 keyframes, 37 KB)", reference_header(), iss_keyframes(100), {{1, 2}}},
      {"irregular steps", reference_header(), irregular_keyframes(), {}},
      {"one keyframe", reference_header(), {irregular_keyframes().front()}, {}},
  };
  for (const Case& c : cases) {
    const std::vector<std::uint8_t> ref = encode(c.h, c.kf, c.win);
    CollectSink cs;
    const std::vector<std::uint8_t> inc = encode_incrementally(c.h, c.kf, c.win, &cs);
    ASSERT_EQ(inc.size(), ref.size()) << c.name;
    EXPECT_TRUE(inc == ref) << c.name;
    EXPECT_LE(cs.max_write, kPlanEncoderStageBytes) << c.name;
    std::printf(
        "[ encoder ] %s: %zu bytes identical to encode_plan, in %zu writes of <= %zu bytes\n",
        c.name, ref.size(), cs.writes, cs.max_write);
  }
}

TEST(plan_encoder, RefusesWhatEncodePlanRefuses) {
  std::vector<Keyframe> kf = irregular_keyframes();
  CollectSink cs;
  PlanSink sink;
  sink.write = &CollectSink::write;
  sink.ctx = &cs;
  PlanEncoder enc;
  ASSERT_TRUE(enc.begin(reference_header(), kf.size(), sink).has_value());
  ASSERT_TRUE(enc.add(kf[0]).has_value());
  Keyframe back = kf[1];
  back.t_us = kf[0].t_us;  // not later
  const auto r = enc.add(back);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, PlanFormatErrorCode::kNonMonotonicTime);
  // finish before every announced keyframe was added
  PlanPatch patch[2];
  EXPECT_FALSE(enc.finish(nullptr, 0, patch).has_value());
  // a bad header
  PlanHeader h = reference_header();
  h.mount.axis[1].max_rate_deg_s = 0;
  EXPECT_FALSE(enc.begin(h, 3, sink).has_value());
  // a sink that fails: an error, never a plan
  CollectSink full;
  full.fail_at = 1000;
  sink.ctx = &full;
  ASSERT_TRUE(enc.begin(reference_header(), kf.size(), sink).has_value());
  bool failed = false;
  for (const Keyframe& k : kf) failed = failed || !enc.add(k).has_value();
  EXPECT_TRUE(failed || !enc.finish(nullptr, 0, patch).has_value());
}

}  // namespace

#include "lazo/base/crc32.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/onboard/onboard.hpp"
#include "lazo/wire/element_record.hpp"

namespace {

using namespace lazo;

using test::iss_elements;
using test::unsam_station;

struct OnboardCase {
  const char* name;
  MountConfig mount;
  OnboardSettings settings;
};
std::vector<OnboardCase> onboard_cases() {
  std::vector<OnboardCase> c;
  c.push_back({"1 Hz", reference_mount_config(), OnboardSettings{}});
  OnboardSettings two{};
  two.keyframe_step_us = 500'000;
  c.push_back({"2 Hz", reference_mount_config(), two});
  // The azimuth range of the 1 Hz plan, for a park one turn away and a mount whose azimuth
  // limits fit only the second (flipped) solution.
  std::vector<Keyframe> kf(2000);
  std::vector<EmissionWindow> win(16);
  std::vector<std::uint8_t> plan(20000);
  const OnboardBuffers b{kf.data(), kf.size(), win.data(), win.size(), plan.data(), plan.size()};
  const auto base = plan_onboard(iss_elements(), unsam_station(), reference_mount_config(),
                                 test::iso("2022-08-22T19:20:00Z"), OnboardSettings{}, b);
  EXPECT_TRUE(base.has_value());
  double lo = 1e9, hi = -1e9;
  const AxisConfig& az = reference_mount_config().axis[0];
  for (std::size_t k = 1; base && k + 1 < base->keyframe_count; ++k) {
    lo = std::min(lo, deg_from_usteps(az, kf[k].pos_usteps[0]));
    hi = std::max(hi, deg_from_usteps(az, kf[k].pos_usteps[0]));
  }
  MountConfig wide = reference_mount_config();
  wide.axis[0].min_deg = lo - 370.0;
  wide.axis[0].max_deg = hi + 370.0;
  OnboardSettings park{};
  park.has_current_position = true;
  park.current_axis_deg[0] = deg_from_usteps(az, kf[1].pos_usteps[0]) + 360.0;
  c.push_back({"park one turn away", wide, park});
  MountConfig flip = reference_mount_config();
  flip.type = MountType::kAzElFlip;
  flip.axis[0].min_deg = lo + 180.0 - 360.0 - 2.0;
  flip.axis[0].max_deg = hi + 180.0 - 360.0 + 2.0;
  flip.axis[0].home_deg = 0.5 * (flip.axis[0].min_deg + flip.axis[0].max_deg);
  flip.axis[1].max_deg = 180.0;
  c.push_back({"flip", flip, OnboardSettings{}});
  return c;
}

// Size and CRC-32 of the on-board planner's plan for these cases as the array implementation
// produced them before streaming (commit ecbb9d1, printed by this test then): the streaming
// planner must give the same bytes, through plan_onboard (memory sink) and plan_onboard_stream.
struct Golden {
  std::size_t keyframes;
  std::size_t bytes;
  std::uint32_t crc;
  int solution;
  int turns;
};
constexpr Golden kGolden[] = {
    {649, 4893, 0x24b268c0u, 0, 0},
    {1294, 9522, 0x8f1edbceu, 0, 0},
    {649, 4894, 0x74de9a31u, 0, 1},
    {649, 4898, 0xe05a5afbu, 1, -1},
};

struct VectorSink {
  std::vector<std::uint8_t> bytes;
  std::size_t max_write = 0;
  static bool write(void* ctx, const std::uint8_t* d, std::size_t n) {
    auto* v = static_cast<VectorSink*>(ctx);
    v->bytes.insert(v->bytes.end(), d, d + n);
    if (n > v->max_write) v->max_write = n;
    return true;
  }
};

TEST(plan_onboard_stream, SameBytesAsTheArrayPlannerBeforeStreaming) {
  const std::vector<OnboardCase> cases = onboard_cases();
  ASSERT_EQ(cases.size(), std::size(kGolden));
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const OnboardCase& oc = cases[c];
    std::vector<Keyframe> kf(2000);
    std::vector<EmissionWindow> win(16);
    std::vector<std::uint8_t> plan(20000);
    const OnboardBuffers b{kf.data(), kf.size(), win.data(), win.size(), plan.data(), plan.size()};
    const Instant now = test::iso("2022-08-22T19:20:00Z");
    const auto r = plan_onboard(iss_elements(), unsam_station(), oc.mount, now, oc.settings, b);
    ASSERT_TRUE(r.has_value()) << oc.name;
    EXPECT_EQ(r->keyframe_count, kGolden[c].keyframes) << oc.name;
    EXPECT_EQ(r->plan_bytes, kGolden[c].bytes) << oc.name;
    EXPECT_EQ(crc32(plan.data(), r->plan_bytes), kGolden[c].crc) << oc.name;
    EXPECT_EQ(r->solution, kGolden[c].solution) << oc.name;
    EXPECT_EQ(r->turns, kGolden[c].turns) << oc.name;

    VectorSink vs;
    OnboardStreamOutput out;
    out.sink.write = &VectorSink::write;
    out.sink.ctx = &vs;
    EmissionWindow w2[16];
    out.windows = w2;
    out.window_capacity = 16;
    const auto s = plan_onboard_stream(iss_elements(), unsam_station(), oc.mount, now, oc.settings,
                                       &out);
    ASSERT_TRUE(s.has_value()) << oc.name;
    ASSERT_EQ(vs.bytes.size(), r->plan_bytes) << oc.name;
    for (const PlanPatch& p : out.patches) {
      for (std::size_t i = 0; i < 4; ++i) vs.bytes[p.offset + i] = p.bytes[i];
    }
    EXPECT_EQ(std::memcmp(vs.bytes.data(), plan.data(), r->plan_bytes), 0) << oc.name;
    EXPECT_LE(vs.max_write, kPlanEncoderStageBytes);
    // The stored keyframes decode to the planner's keyframes.
    std::vector<Keyframe> dec(r->keyframe_count);
    const auto v = decode_plan(vs.bytes.data(), vs.bytes.size(), dec.data(), dec.size(), win.data(),
                               win.size());
    ASSERT_TRUE(v.has_value()) << oc.name;
    EXPECT_EQ(std::memcmp(dec.data(), kf.data(), dec.size() * sizeof(Keyframe)), 0) << oc.name;
    std::printf(
        "[ onboard ] %s: %zu keyframes, %zu bytes identical (array / stream), %u SGP4 calls\n",
        oc.name, r->keyframe_count, r->plan_bytes, s->evaluations);
  }
}

}  // namespace
