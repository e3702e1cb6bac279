// The host helper of the element record: TLE and OMM of the same object give the same record
// bytes (the readers produce the same doubles), the record decodes to the selected set, and
// errors are InputError with the field.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "lazo/host/io/element_record_io.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"
#include "lazo/wire/element_record.hpp"

namespace fs = std::filesystem;
using namespace lazo;
using namespace lazo::host;

namespace {

fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(ElementRecordIo, ReferenceTleToRecordAndBack) {
  const fs::path tle = fs::path(LAZO_SOURCE_DIR) / "data" / "reference.tle";
  const auto bytes = element_record_from_file(tle, "25544");
  ASSERT_EQ(bytes.size(), kElementRecordBytes);
  ElementSet back{};
  ASSERT_TRUE(decode_element_record(bytes.data(), bytes.size(), &back).has_value());
  const auto sets = read_elements(tle);
  const ElementSet& e = select(sets, "25544");
  EXPECT_EQ(back.norad_id, 25544u);
  EXPECT_EQ(back.epoch.utc_us, e.epoch.utc_us);
  EXPECT_EQ(std::memcmp(&back.mean_motion_rev_day, &e.mean_motion_rev_day, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&back.bstar_per_earth_radii, &e.bstar_per_earth_radii, sizeof(double)), 0);
  EXPECT_STREQ(back.name, "ISS (ZARYA)");
}

TEST(ElementRecordIo, OmmAndTleGiveTheSameRecord) {
  const fs::path tle = fs::path(LAZO_SOURCE_DIR) / "data" / "reference.tle";
  const auto sets = read_elements(tle);
  const ElementSet& e = select(sets, "25544");
  const std::vector<ElementSet> one{e};
  const fs::path omm = temp_file("iss.xml", format_omm_xml(one));
  const auto from_tle = element_record_from_file(tle, "25544");
  const auto from_omm = element_record_from_file(omm, "25544");
  fs::remove(omm);
  EXPECT_EQ(from_tle, from_omm);
}

TEST(ElementRecordIo, UnrepresentableSetIsAnInputError) {
  ElementSet e{};
  e.norad_id = 25544;
  e.mean_motion_rev_day = 15.5;
  e.eccentricity = 1.5;
  std::strcpy(e.name, "BAD");
  try {
    (void)element_record_bytes(e);
    FAIL() << "no exception";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("eccentricity"), std::string::npos) << err.what();
  }
}

}  // namespace
