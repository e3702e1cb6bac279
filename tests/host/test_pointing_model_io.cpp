// The pointing model in text: term lists (--truth-model), the [mount.NAME.model] table of the
// mount config, and the writer that stores a model in an existing TOML file keeping the rest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lazo/host/io/errors.hpp"
#include "lazo/host/io/mount_config.hpp"
#include "lazo/host/io/pointing_model_io.hpp"
#include "lazo/mount/mount.hpp"
#include "lazo/time/instant.hpp"

namespace lazo::host {
namespace {

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const char* kAxes = R"(
az = { microsteps_per_rev = 6400, min_deg = -270, max_deg = 270, max_rate_deg_s = 30, max_accel_deg_s2 = 20 }
el = { microsteps_per_rev = 6400, min_deg = 0, max_deg = 90, max_rate_deg_s = 30, max_accel_deg_s2 = 20 }
)";

std::string mount_with(const std::string& model) {
  return std::string("[mount.m]\ntype = \"az-el\"") + kAxes + "\n[mount.m.model]\n" + model;
}

TEST(TermList, ParsesNamesOfTheMountTypeCaseInsensitive) {
  const PointingModel m = parse_term_list(
      "IA=1.3, IE=-0.4,AN=0.2,aw=-0.15,CA=+0.05,NPAE=0.03,TF=0.02", MountType::kAzEl, "--t");
  EXPECT_EQ(m.present, 0x7F);  // the first seven terms
  EXPECT_DOUBLE_EQ(m.get(PointingTerm::kIndex0), static_cast<double>(1.3F));
  EXPECT_DOUBLE_EQ(m.get(PointingTerm::kTilt1), static_cast<double>(-0.15F));
  EXPECT_DOUBLE_EQ(m.get(PointingTerm::kNonPerp), static_cast<double>(0.03F));
  // The equatorial names of the same terms.
  const PointingModel q = parse_term_list("IH=0.5,ME=0.1,SD=0.001", MountType::kEquatorial, "--t");
  EXPECT_TRUE(q.has(PointingTerm::kIndex0));
  EXPECT_TRUE(q.has(PointingTerm::kTilt0));
  EXPECT_DOUBLE_EQ(q.get(PointingTerm::kScale1), static_cast<double>(0.001F));
}

TEST(TermList, RoundTripsBitForBit) {
  const PointingModel m = parse_term_list("IA=1.3,IE=-0.4,TF=0.0213,SA=0.00037,HACA2=-0.004",
                                          MountType::kAzEl, "--t");
  const std::string text = format_term_list(m, MountType::kAzEl);
  EXPECT_EQ(text, "IA=1.3,IE=-0.4,TF=0.0213,SA=0.00037,HACA2=-0.004");
  const PointingModel back = parse_term_list(text, MountType::kAzEl, "--t");
  EXPECT_EQ(back.present, m.present);
  for (int i = 0; i < kPointingTermCount; ++i) EXPECT_EQ(back.value[i], m.value[i]) << i;
  EXPECT_EQ(format_term_list(PointingModel{}, MountType::kAzEl), "");
}

TEST(TermList, BadListsGiveOneLineNamingTheOption) {
  const auto err = [](const char* list, MountType t = MountType::kAzEl) {
    return error_of([&] { parse_term_list(list, t, "--truth-model"); });
  };
  EXPECT_EQ(err(""),
            "--truth-model: \"\": no terms (expected NAME=VALUE,NAME=VALUE,..., e.g. "
            "IA=1.3,IE=-0.4)");
  EXPECT_NE(err("IA").find("\"IA\": no '='"), std::string::npos);
  EXPECT_NE(err("IA=1.3,").find("\"\": no '='"), std::string::npos);
  EXPECT_NE(err("=1").find("no term name"), std::string::npos);
  EXPECT_NE(err("IA=x").find("\"IA=x\": the value is not a number"), std::string::npos);
  EXPECT_NE(err("IA=1e999").find("not a number"), std::string::npos);
  EXPECT_NE(err("IA=1,ia=2").find("given twice"), std::string::npos);
  EXPECT_EQ(err("IH=1"),
            "--truth-model: unknown term \"IH\" for a az-el mount (IA, IE, AN, AW, CA, NPAE, TF, "
            "SA, SE, HASA2, HACA2, HESA2, HECA2)");
  EXPECT_NE(err("IA=1", MountType::kEquatorial).find("unknown term \"IA\" for a equatorial"),
            std::string::npos);
  EXPECT_EQ(err("IA=10.5"), "--truth-model: IA=10.5: must be within -10..10 deg, got 10.5");
  EXPECT_NE(err("SA=0.06").find("SA=0.06: must be within -0.05..0.05 (a scale"), std::string::npos);
}

TEST(ModelTable, ReadsTermsAndFitData) {
  const MountSet s = parse_mounts(mount_with("fitted_utc = \"2026-12-24T21:30:00Z\"\n"
                                             "rms_arcsec = 11.8\nsightings = 12\n"
                                             "primary_home_switch = true\nIA = 1.3\nNPAE = 0.03\n"),
                                  "m.toml");
  const NamedMount& m = s.mounts.at("m");
  EXPECT_TRUE(m.model.table);
  ASSERT_TRUE(m.model.fitted);
  char t[40];
  format_iso8601(*m.model.fitted, 0, t, sizeof t);
  EXPECT_STREQ(t, "2026-12-24T21:30:00Z");
  EXPECT_EQ(m.model.rms_arcsec, 11.8);
  EXPECT_EQ(m.model.sightings, 12u);
  EXPECT_TRUE(m.model.primary_home_switch);
  // on the wire with the model (the board homes the primary axis on it)
  EXPECT_EQ(m.config.model.flags, kModelFlagPrimaryHomeSwitch);
  EXPECT_EQ(m.config.model.present, (1u << 0) | (1u << 5));
  EXPECT_EQ(m.config.model.value[0], 1.3F);
}

TEST(ModelTable, EmptyOrAbsentModelIsTheUncalibratedMount) {
  const NamedMount a = parse_mounts(mount_with(""), "m.toml").mounts.at("m");
  const NamedMount b =
      parse_mounts(std::string("[mount.m]\ntype = \"az-el\"") + kAxes, "m.toml").mounts.at("m");
  EXPECT_TRUE(a.model.table);
  EXPECT_FALSE(b.model.table);
  EXPECT_TRUE(a.config.model.empty());
  EXPECT_TRUE(b.config.model.empty());
}

TEST(ModelTable, BadKeysAndValuesNameFileLineAndKey) {
  const auto err = [](const std::string& model) {
    return error_of([&] { parse_mounts(mount_with(model), "m.toml"); });
  };
  // The model table starts on line 6: its first key is line 7.
  EXPECT_EQ(err("IH = 1\n"),
            "m.toml:7: mount.m.model.IH: unknown key for a az-el mount's model (fitted_utc, "
            "rms_arcsec, sightings, primary_home_switch, or a term: IA, IE, AN, AW, CA, NPAE, TF, "
            "SA, SE, HASA2, HACA2, HESA2, HECA2)");
  EXPECT_EQ(err("IA = 11\n"), "m.toml:7: mount.m.model.IA: must be within -10..10 deg, got 11");
  EXPECT_EQ(err("IA = \"1\"\n"), "m.toml:7: mount.m.model.IA: expected a number");
  EXPECT_EQ(err("IA = 1\nia = 2\n"), "m.toml:8: mount.m.model.ia: term IA given twice");
  EXPECT_EQ(err("rms_arcsec = -1\n"), "m.toml:7: mount.m.model.rms_arcsec: must be >= 0, got -1");
  EXPECT_EQ(err("sightings = 2.5\n"), "m.toml:7: mount.m.model.sightings: expected a whole number");
  EXPECT_EQ(err("primary_home_switch = 1\n"),
            "m.toml:7: mount.m.model.primary_home_switch: expected true or false");
  EXPECT_EQ(err("fitted_utc = \"yesterday\"\n"),
            "m.toml:7: mount.m.model.fitted_utc: expected an ISO-8601 UTC time as a string "
            "(\"2026-12-24T21:30:00Z\")");
  EXPECT_EQ(error_of([] {
              parse_mounts(std::string("[mount.m]\ntype = \"az-el\"\nmodel = 3") + kAxes, "m.toml");
            }),
            "m.toml:3: mount.m.model: expected a table");
}

// A config with comments, a station and two mounts; the model goes into the first.
const char* kConfig = R"(# my station config
[station.home]   # where I observe
latitude = -34.5
longitude = -58.5

# the reference mount
[mount.labosat]
type = "az-el"  # az-el
az = { microsteps_per_rev = 6400, min_deg = -270, max_deg = 270, max_rate_deg_s = 30, max_accel_deg_s2 = 20 }
el = { microsteps_per_rev = 6400, min_deg = 0, max_deg = 90, max_rate_deg_s = 30, max_accel_deg_s2 = 20 }

# a second mount, with its axes as tables
[mount.big]
type = "equatorial"
[mount.big.ha]
microsteps_per_rev = 64000
min_deg = -100
max_deg = 100
max_rate_deg_s = 5
max_accel_deg_s2 = 2
[mount.big.dec]
microsteps_per_rev = 64000
min_deg = -90
max_deg = 90
max_rate_deg_s = 5
max_accel_deg_s2 = 2
)";

ModelInfo fit_info() {
  ModelInfo i;
  i.fitted = *parse_iso8601("2026-12-24T21:30:00Z", 20);
  i.rms_arcsec = 11.8;
  i.sightings = 12;
  return i;
}

TEST(ModelWriter, AddsAModelKeepingEveryOtherByte) {
  const std::string cfg = kConfig;
  const PointingModel m = parse_term_list("IA=1.3,IE=-0.4", MountType::kAzEl, "t");
  const std::string out = replace_mount_model(cfg, "c.toml", "labosat", m, fit_info());
  const std::string table =
      "[mount.labosat.model]\n"
      "# pointing model (docs/pointing-model.md): terms in deg, scales dimensionless\n"
      "fitted_utc = \"2026-12-24T21:30:00Z\"\nrms_arcsec = 11.8\nsightings = 12\n"
      "primary_home_switch = false\nIA = 1.3\nIE = -0.4\n";
  // Inserted after the mount's last line, before the blank line and comment of the next mount.
  const std::size_t at = cfg.find("\n\n# a second mount") + 1;
  EXPECT_EQ(out, cfg.substr(0, at) + "\n" + table + cfg.substr(at));
  const MountSet s = parse_mounts(out, "c.toml");
  EXPECT_EQ(s.mounts.at("labosat").config.model.present, 3u);
  EXPECT_TRUE(s.mounts.at("big").config.model.empty());

  // Replaced in place the second time: the old terms gone, the rest byte for byte.
  const PointingModel m2 = parse_term_list("IA=0.7,TF=0.02", MountType::kAzEl, "t");
  ModelInfo i2 = fit_info();
  i2.primary_home_switch = true;
  const std::string out2 = replace_mount_model(out, "c.toml", "labosat", m2, i2);
  std::string table2 = table;
  table2.replace(table2.find("false\nIA = 1.3\nIE = -0.4"), 24, "true\nIA = 0.7\nTF = 0.02");
  EXPECT_EQ(out2, cfg.substr(0, at) + "\n" + table2 + cfg.substr(at));
  const NamedMount l = parse_mounts(out2, "c.toml").mounts.at("labosat");
  EXPECT_FALSE(l.config.model.has(PointingTerm::kIndex1));
  EXPECT_EQ(l.config.model.value[static_cast<int>(PointingTerm::kFlexure)], 0.02F);
  EXPECT_TRUE(l.model.primary_home_switch);
}

TEST(ModelWriter, SubTableMountsAndTheLastTableOfTheFile) {
  const std::string cfg = kConfig;
  const PointingModel m = parse_term_list("IH=0.25,ID=-0.1", MountType::kEquatorial, "t");
  const std::string out = replace_mount_model(cfg, "c.toml", "big", m, ModelInfo{});
  EXPECT_EQ(out.substr(0, cfg.size()), cfg);  // appended after the mount's last sub-table
  EXPECT_EQ(out.substr(cfg.size()),
            "\n[mount.big.model]\n"
            "# pointing model (docs/pointing-model.md): terms in deg, scales dimensionless\n"
            "primary_home_switch = false\nIH = 0.25\nID = -0.1\n");
  // An existing model between two sub-tables is replaced there.
  const std::string mid = R"([mount.big]
type = "equatorial"
[mount.big.model]
IH = 3   # old
# about dec:
[mount.big.ha]
microsteps_per_rev = 64000
[mount.big.dec]
microsteps_per_rev = 64000
)";
  const std::string out2 = replace_mount_model(mid, "c.toml", "big", m, ModelInfo{});
  EXPECT_EQ(out2, std::string("[mount.big]\ntype = \"equatorial\"\n") + out.substr(cfg.size() + 1) +
                      "# about dec:\n[mount.big.ha]\nmicrosteps_per_rev = 64000\n"
                      "[mount.big.dec]\nmicrosteps_per_rev = 64000\n");
}

TEST(ModelWriter, RefusesWhatItCannotEditSafely) {
  const PointingModel m = parse_term_list("IA=1", MountType::kAzEl, "t");
  const std::string base = std::string("[mount.m]\ntype = \"az-el\"") + kAxes;
  EXPECT_EQ(error_of([&] { replace_mount_model(base, "c.toml", "x", m, ModelInfo{}); }),
            "c.toml: no [mount.x] to store the model in");
  EXPECT_NE(error_of([&] {
              replace_mount_model(base + "model = { IA = 2 }\n", "c.toml", "m", m, ModelInfo{});
            }).find("is not a [mount.m.model] table (inline or dotted keys)"),
            std::string::npos);
  // A mount written as an inline table cannot take a sub-table: refused by the check.
  const std::string inline_mount =
      "[mount]\nm = { type = \"az-el\", az = { microsteps_per_rev = 6400, max_rate_deg_s = 30, "
      "max_accel_deg_s2 = 20 }, el = { microsteps_per_rev = 6400, min_deg = 0, max_deg = 90, "
      "max_rate_deg_s = 30, max_accel_deg_s2 = 20 } }\n";
  EXPECT_NE(error_of([&] {
              replace_mount_model(inline_mount, "c.toml", "m", m, ModelInfo{});
            }).find("c.toml: cannot store the model of mount m in this file"),
            std::string::npos);
}

TEST(ModelWriter, MultiLineStringsAreNotHeaders) {
  // A '[' line inside a multi-line string of another table is not a table header.
  const std::string cfg = std::string("[mount.m]\ntype = \"az-el\"") + kAxes +
                          "\n[station.s]\nlatitude = 1\nlongitude = 2\nnote = \"\"\"\n"
                          "[mount.m.model]\nIA = 5\n\"\"\"\n";
  const PointingModel m = parse_term_list("IA=1", MountType::kAzEl, "t");
  const std::string out = replace_mount_model(cfg, "c.toml", "m", m, ModelInfo{});
  EXPECT_NE(out.find("\"\"\"\n[mount.m.model]\nIA = 5\n\"\"\"\n"), std::string::npos);
  EXPECT_EQ(parse_mounts(out, "c.toml").mounts.at("m").config.model.value[0], 1.0F);
}

TEST(ModelWriter, WritesTheFileAtomicallyKeepingItsMode) {
  const std::filesystem::path p = std::filesystem::path(::testing::TempDir()) /
                                  ("model_writer_" + std::to_string(getpid()) + ".toml");
  const std::string cfg = kConfig;
  {
    std::ofstream f(p);
    f << cfg;
  }
  std::filesystem::permissions(p, std::filesystem::perms::owner_read |
                                      std::filesystem::perms::owner_write);
  const PointingModel m = parse_term_list("IA=1.3", MountType::kAzEl, "t");
  write_mount_model(p, "labosat", m, fit_info());
  std::stringstream got;
  got << std::ifstream(p).rdbuf();
  EXPECT_EQ(got.str(), replace_mount_model(cfg, p.string(), "labosat", m, fit_info()));
  EXPECT_EQ(std::filesystem::status(p).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  EXPECT_FALSE(std::filesystem::exists(p.string() + ".tmp"));
  const MountSet s = load_mounts(p);
  EXPECT_EQ(s.mounts.at("labosat").model.rms_arcsec, 11.8);
  std::filesystem::remove(p);
}

}  // namespace
}  // namespace lazo::host
