#include "lazo/mount/pointing.hpp"

#include "lazo/base/text.hpp"
#include "lazo/mount/mount.hpp"

namespace lazo {
namespace {

enum class NameFamily : std::uint8_t { kAzEl, kEquatorial, kXy };

NameFamily family_of(MountType type) {
  switch (type) {
    case MountType::kEquatorial: return NameFamily::kEquatorial;
    case MountType::kXyNorthSouth:
    case MountType::kXyEastWest: return NameFamily::kXy;
    case MountType::kAzEl:
    case MountType::kAzElFlip: break;
  }
  return NameFamily::kAzEl;
}

// Rows: PointingTerm; columns: az-el, equatorial, X-Y.
constexpr const char* kNames[kPointingTermCount][3] = {
    {"IA", "IH", "IX"},          {"IE", "ID", "IY"},          {"AN", "ME", "XT"},
    {"AW", "MA", "XA"},          {"CA", "CH", "CY"},          {"NPAE", "NP", "NPXY"},
    {"TF", "TF", "TF"},          {"SA", "SH", "SX"},          {"SE", "SD", "SY"},
    {"HASA2", "HHSH2", "HXSX2"}, {"HACA2", "HHCH2", "HXCX2"}, {"HESA2", "HDSH2", "HYSX2"},
    {"HECA2", "HDCH2", "HYCX2"},
};

}  // namespace

const char* pointing_term_name(PointingTerm t, MountType type) {
  const int i = static_cast<int>(t);
  if (i < 0 || i >= kPointingTermCount) return "?";
  return kNames[i][static_cast<int>(family_of(type))];
}

const char* to_string(TermNameError e) {
  switch (e) {
    case TermNameError::kNoName: return "no term name";
    case TermNameError::kUnknown: return "not a term of this mount type";
  }
  return "unknown term name error";
}

Result<PointingTerm, TermNameError> pointing_term_from_name(const char* name, MountType type) {
  if (name == nullptr || name[0] == '\0') return fail(TermNameError::kNoName);
  const int f = static_cast<int>(family_of(type));
  for (int i = 0; i < kPointingTermCount; ++i) {
    if (iequals(name, kNames[i][f])) return static_cast<PointingTerm>(i);
  }
  return fail(TermNameError::kUnknown);
}

const char* pointing_term_unit(PointingTerm t) {
  return t == PointingTerm::kScale0 || t == PointingTerm::kScale1 ? "" : "deg";
}

TermPersistence pointing_term_persistence(PointingTerm t, bool primary_home_switch) {
  if (t == PointingTerm::kIndex0 && !primary_home_switch) return TermPersistence::kLostAtPowerCycle;
  return TermPersistence::kHolds;
}

}  // namespace lazo
