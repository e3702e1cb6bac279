// Mount configuration: [mount.NAME] tables of the TOML config, --mount NAME|FILE, and the
// messages of bad input (file:line: key: problem).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/mount/mount.hpp"

namespace lazo::host {
namespace {

std::string error_of(const std::string& toml) {
  try {
    parse_mounts(toml, "m.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const char* kGood = R"(
[station.unsam]
latitude = -34.587353
longitude = -58.520116

[mount.labosat]
type = "az-el"
az = { microsteps_per_rev = 6400, min_deg = -270, max_deg = 270, max_rate_deg_s = 30, max_accel_deg_s2 = 20, backlash_deg = 0 }
el = { microsteps_per_rev = 6400, min_deg = 0, max_deg = 90, max_rate_deg_s = 30, max_accel_deg_s2 = 20 }

[mount.eq]
type = "equatorial"
ha = { full_steps_per_rev = 200, microsteps = 8, gear_ratio = 100, direction = -1, min_deg = -100, max_deg = 100, max_rate_deg_s = 5, max_accel_deg_s2 = 2 }
dec = { full_steps_per_rev = 200, microsteps = 8, microsteps_per_rev = 80000, min_deg = -90, max_deg = 90, max_rate_deg_s = 5, max_accel_deg_s2 = 2, home_deg = 0 }
alignment = { az_offset_deg = 1.5, tilt_north_deg = 0.2 }
)";

TEST(MountConfig, ParsesAxesTypesAndAlignment) {
  const MountSet s = parse_mounts(kGood, "m.toml");
  ASSERT_EQ(s.mounts.size(), 2u);
  const MountConfig& l = s.mounts.at("labosat").config;
  EXPECT_EQ(l.type, MountType::kAzEl);
  EXPECT_DOUBLE_EQ(l.axis[0].microsteps_per_rev(), 6400.0);
  EXPECT_DOUBLE_EQ(l.axis[0].deg_per_microstep(), 0.05625);
  EXPECT_EQ(l.axis[1].min_deg, 0.0);
  EXPECT_EQ(l.axis[1].max_deg, 90.0);
  const MountConfig& q = s.mounts.at("eq").config;
  EXPECT_EQ(q.type, MountType::kEquatorial);
  EXPECT_EQ(q.axis[0].direction, -1);
  EXPECT_DOUBLE_EQ(q.axis[0].microsteps_per_rev(), 160000.0);
  EXPECT_DOUBLE_EQ(q.axis[1].gear_ratio, 50.0);  // derived from microsteps_per_rev
  EXPECT_DOUBLE_EQ(q.alignment.az_offset_deg, 1.5);
  EXPECT_DOUBLE_EQ(q.alignment.tilt_north_deg, 0.2);
  EXPECT_EQ(s.mounts.at("eq").source, "m.toml");
}

TEST(MountConfig, ShippedReferenceMountMatchesTheCore) {
  const MountSet s = load_mounts(std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml");
  ASSERT_EQ(s.mounts.count("labosat"), 1u);
  const MountConfig& m = s.mounts.at("labosat").config;
  const MountConfig r = reference_mount_config();
  EXPECT_EQ(m.type, r.type);
  for (int ax = 0; ax < 2; ++ax) {
    EXPECT_EQ(m.axis[ax].full_steps_per_rev, r.axis[ax].full_steps_per_rev);
    EXPECT_EQ(m.axis[ax].microsteps, r.axis[ax].microsteps);
    EXPECT_EQ(m.axis[ax].gear_ratio, r.axis[ax].gear_ratio);
    EXPECT_EQ(m.axis[ax].direction, r.axis[ax].direction);
    EXPECT_EQ(m.axis[ax].min_deg, r.axis[ax].min_deg);
    EXPECT_EQ(m.axis[ax].max_deg, r.axis[ax].max_deg);
    EXPECT_EQ(m.axis[ax].max_rate_deg_s, r.axis[ax].max_rate_deg_s);
    EXPECT_EQ(m.axis[ax].max_accel_deg_s2, r.axis[ax].max_accel_deg_s2);
    EXPECT_EQ(m.axis[ax].backlash_deg, r.axis[ax].backlash_deg);
    EXPECT_EQ(m.axis[ax].home_deg, r.axis[ax].home_deg);
    EXPECT_DOUBLE_EQ(m.axis[ax].deg_per_microstep(), 0.05625);
  }
  EXPECT_EQ(m.alignment.az_offset_deg, 0.0);
}

TEST(MountConfig, ErrorsNameFileLineAndKey) {
  const std::string head = "[mount.m]\ntype = \"az-el\"\n";
  const std::string el = "el = { min_deg = 0, max_deg = 90 }\n";
  EXPECT_EQ(error_of(head + "az = { max_rate_deg_s = -3 }\n" + el),
            "m.toml:3: mount.m.az.max_rate_deg_s: must be > 0, got -3");
  EXPECT_EQ(error_of(head + "az = { speed = 3 }\n" + el).substr(0, 27),
            "m.toml:3: mount.m.az.speed:");
  EXPECT_NE(error_of(head + "az = { speed = 3 }\n" + el).find("unknown key"), std::string::npos);
  EXPECT_EQ(error_of(head + "az = { direction = 2 }\n" + el),
            "m.toml:3: mount.m.az.direction: must be 1 or -1, got 2");
  EXPECT_EQ(error_of(head + "az = {}\nel = { min_deg = 10, max_deg = 5 }\n"),
            "m.toml:4: mount.m.el.max_deg: min_deg (10) must be below max_deg (5)");
  EXPECT_EQ(error_of(head + "az = {}\nel = { min_deg = 0, max_deg = 90, home_deg = -2 }\n"),
            "m.toml:4: mount.m.el.home_deg: -2 is outside the soft limits 0..90 deg");
  EXPECT_EQ(error_of(head + "az = { microsteps = \"16\" }\n" + el),
            "m.toml:3: mount.m.az.microsteps: expected a whole number");
  EXPECT_EQ(error_of(head +
                     "az = { microsteps_per_rev = 6400, full_steps_per_rev = 400, microsteps = 16, "
                     "gear_ratio = 2 }\n" +
                     el),
            "m.toml:3: mount.m.az.microsteps_per_rev: 6400 disagrees with full_steps_per_rev * "
            "microsteps * gear_ratio = 12800");
  EXPECT_EQ(error_of(head + el), "m.toml:1: mount.m: needs an axis table \"az\"");
  EXPECT_EQ(error_of("[mount.m]\ntype = \"alt-az\"\n"),
            "m.toml:2: mount.m.type: unknown mount type \"alt-az\" (az-el, az-el-flip, equatorial, "
            "xy-ns, xy-ew)");
  EXPECT_EQ(error_of("[mount.m]\nax = 1\n"),
            "m.toml:1: mount.m: needs type (az-el, az-el-flip, equatorial, xy-ns, xy-ew)");
  // Axis names follow the type.
  EXPECT_NE(error_of("[mount.m]\ntype = \"xy-ns\"\naz = {}\n")
                .find("m.toml:3: mount.m.az: unknown key for a xy-ns mount"),
            std::string::npos);
  EXPECT_EQ(error_of(head + "az = {}\n" + el + "alignment = { tilt_east_deg = 12 }\n"),
            "m.toml:5: mount.m.alignment.tilt_east_deg: |12| deg is more than 10 deg");
  // TOML syntax errors keep line and column.
  EXPECT_EQ(error_of("[mount.m\n").substr(0, 9), "m.toml:1:");
  // Every message is one line.
  EXPECT_EQ(error_of(head + "az = { max_rate_deg_s = -3 }\n" + el).find('\n'), std::string::npos);
}

TEST(MountConfig, ResolveByNameOrFile) {
  const std::string cfg = ::testing::TempDir() + "mount_cfg_test.toml";
  std::ofstream(cfg) << kGood;
  EXPECT_EQ(resolve_mount("eq", cfg).config.type, MountType::kEquatorial);
  try {
    resolve_mount("nope", cfg);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--mount: unknown mount \"nope\""), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("known: eq, labosat"), std::string::npos) << e.what();
  }
  // A file with two mounts is not a mount file.
  EXPECT_THROW(resolve_mount(cfg, std::nullopt), InputError);
  // The shipped file holds exactly one.
  const NamedMount m = resolve_mount(std::string(LAZO_SOURCE_DIR) + "/data/mounts.toml",
                                     std::nullopt);
  EXPECT_EQ(m.name, "labosat");
  EXPECT_THROW(resolve_mount("/nonexistent/m.toml", std::nullopt), InputError);
  std::remove(cfg.c_str());
}

}  // namespace
}  // namespace lazo::host

namespace lazo::host {
namespace {
// Decoder audit: microsteps_per_rev with microsteps and a gear_ratio (no
// full_steps_per_rev) derives full steps = n / (microsteps * gear_ratio) and converted it to
// uint32 after checking only that it is whole: a tiny gear ratio made it 1e300 or inf, and
// that conversion is undefined behaviour (UBSan "outside the range of representable values").
// It is now refused, naming file, line and key; the largest uint32 below the bound still reads.
TEST(MountConfig, DerivedFullStepsBeyondUint32AreRefused) {
  const std::string head = "[mount.m]\ntype = \"az-el\"\n";
  const std::string el = "el = { min_deg = 0, max_deg = 90 }\n";
  for (const char* gear : {"1e-300", "5e-324", "1e-9"}) {
    const std::string msg = error_of(
        head + "az = { microsteps_per_rev = 6400, microsteps = 16, gear_ratio = " + gear + " }\n" +
        el);
    EXPECT_EQ(
        msg.rfind("m.toml:3: mount.m.az.microsteps_per_rev: 6400 / (microsteps 16 * gear_ratio ",
                  0),
        0u)
        << msg;
    EXPECT_NE(msg.find("full steps is beyond 4294967295"), std::string::npos) << msg;
  }
}
}  // namespace
}  // namespace lazo::host
