// Planner with a pointing model in the mount: the plan carries the readings that point the
// modelled mount at the track (and so differs from the plan of the same mount without one),
// an empty model leaves the plan as it is, bit for bit, and the keyhole corner cut (which
// works through best_secondary_deg) states the error its replay shows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/mount/hand_aligned_model.hpp"
#include "core/plan/planner_fixtures.hpp"
#include "core/reference_iss.hpp"
#include "lazo/plan/planner.hpp"

namespace lazo {
namespace {

using test::Buffers;
using test::great_circle;
using test::GreatCircle;
using test::iso;
using test::iss_request;
using test::iss_track;
using test::IssTrack;
using test::replay_error;
using test::test_mount;

PointingModel test_model() { return test::hand_aligned_model(); }

TEST(PlannerModel, EmptyModelPlanIsBitIdenticalAndAModelChangesIt) {
  IssTrack iss = iss_track();
  PlanRequest rq = iss_request(iss);
  Buffers plain, empty, modelled;
  const auto r0 = plan_pass(rq, plain.view());
  ASSERT_TRUE(r0.has_value());
  // An empty model whose values are set but not present: the same plan, byte for byte.
  rq.mount.model = test_model();
  rq.mount.model.present = 0;
  const auto r1 = plan_pass(rq, empty.view());
  ASSERT_TRUE(r1.has_value());
  ASSERT_EQ(r1->keyframe_count, r0->keyframe_count);
  EXPECT_EQ(std::memcmp(plain.kf.data(), empty.kf.data(), r0->keyframe_count * sizeof(Keyframe)),
            0);
  EXPECT_EQ(r1->window_count, r0->window_count);

  rq.mount.model = test_model();
  const auto r2 = plan_pass(rq, modelled.view());
  ASSERT_TRUE(r2.has_value());
  const MountModel with = *MountModel::create(rq.mount);
  rq.mount.model = PointingModel{};
  const MountModel without = *MountModel::create(rq.mount);
  // The modelled plan points the modelled mount at the ISS; the plain plan on the modelled
  // mount misses by about the model's size (the 1.3 deg azimuth index).
  const double err_with = replay_error(with, *r2, modelled.kf.data(), rq.track, r2->track_start_us,
                                       r2->track_end_us);
  const double err_plain = replay_error(with, *r0, plain.kf.data(), rq.track, r0->track_start_us,
                                        r0->track_end_us);
  const double err_plain_ideal = replay_error(without, *r0, plain.kf.data(), rq.track,
                                              r0->track_start_us, r0->track_end_us);
  std::printf(
      "ISS with model: %.4f deg; plain plan on the modelled mount %.4f deg (on the "
      "ideal mount %.4f deg)\n",
      err_with, err_plain, err_plain_ideal);
  EXPECT_LT(err_with, 2.0 * err_plain_ideal + 1e-3);
  EXPECT_GT(err_plain, 0.8);
  double moved = 0;
  for (std::int64_t t = r2->track_start_us; t < r2->track_end_us; t += 1'000'000) {
    const AxisAngles a = keyframe_axis_deg(with, modelled.kf.data(), r2->keyframe_count, t);
    const AxisAngles b = keyframe_axis_deg(without, plain.kf.data(), r0->keyframe_count, t);
    moved = std::fmax(moved, std::fabs(a.deg[0] - b.deg[0]));
  }
  EXPECT_GT(moved, 1.0);  // the azimuth readings carry the index
}

TEST(PlannerModel, KeyholeCornerCutWithAModelStatesItsReplayedError) {
  const Instant t0 = iso("2022-08-22T19:45:00Z");
  GreatCircle gc = great_circle(t0, 90.0, 89.5, 1.05);
  PlanRequest rq{};
  rq.mount = test_mount();
  rq.mount.model = test_model();
  rq.track = track_function(gc);
  rq.track_start = t0 - 75'000'000;
  rq.track_end = t0 + 75'000'000;
  rq.safety.sun_exclusion_deg = 0;
  rq.safety.max_emission_error_deg = 0.1;
  Buffers b;
  const auto r = plan_pass(rq, b.view());
  ASSERT_TRUE(r.has_value());
  ASSERT_EQ(r->deviation_count, 1u);
  const Deviation& d = r->deviations[0];
  EXPECT_EQ(d.kind, DeviationKind::kKeyhole);
  const MountModel mm = *MountModel::create(rq.mount);
  const double replayed = replay_error(mm, *r, b.kf.data(), rq.track, d.start_us, d.end_us + 1000);
  std::printf("keyhole with model: stated %.4f deg, replayed %.4f deg\n", d.max_error_deg,
              replayed);
  EXPECT_NEAR(replayed, d.max_error_deg, 1e-6);
  EXPECT_LT(replay_error(mm, *r, b.kf.data(), rq.track, r->track_start_us, d.start_us), 0.1);
}

}  // namespace
}  // namespace lazo
