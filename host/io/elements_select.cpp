// Picking one satellite out of an element file: by NORAD id (digits or Alpha-5), by name
// (exact, then designator, then unique substring; ASCII case-insensitive), with the newest
// element set of a history winning. Ambiguity and no match are InputErrors, never a guess.
#include <fmt/format.h>

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lazo/base/text.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/host/io/elements_io.hpp"
#include "lazo/host/io/errors.hpp"

namespace lazo::host {
namespace {

constexpr std::size_t kListedCandidates = 10;

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A field of ElementSet without its blanks.
template <std::size_t N>
std::string_view trimmed_field(const char (&a)[N]) {
  return trim(field_view(a));
}

bool icontains(std::string_view hay, std::string_view needle) {
  if (needle.size() > hay.size()) return false;
  for (std::size_t i = 0; i + needle.size() <= hay.size(); ++i)
    if (iequals(hay.substr(i, needle.size()), needle)) return true;
  return false;
}

// "1998-067A" or "98067A" (launch piece letters 1..3).
bool looks_like_designator(std::string_view s) {
  const std::string id = omm_object_id(s);
  if (id.size() < 9 || id.size() > 11 || id[4] != '-') return false;
  for (std::size_t i = 0; i < 4; ++i)
    if (!is_digit(id[i])) return false;
  for (std::size_t i = 5; i < 8; ++i)
    if (!is_digit(id[i])) return false;
  for (std::size_t i = 8; i < id.size(); ++i)
    if (!((id[i] >= 'A' && id[i] <= 'Z') || (id[i] >= 'a' && id[i] <= 'z'))) return false;
  return true;
}

std::string candidate(const ElementSet& e) {
  const std::string_view name = trimmed_field(e.name);
  return name.empty() ? fmt::format("({})", e.norad_id) : fmt::format("{} ({})", name, e.norad_id);
}

struct Selector {
  std::string_view text;
  std::optional<std::uint32_t> id;
};

Selector parse_selector(std::string_view raw) {
  Selector s{trim(raw), std::nullopt};
  if (s.text.empty()) throw InputError("empty satellite selector: give a NORAD id or a name");
  bool digits = true;
  for (const char c : s.text) digits = digits && is_digit(c);
  if (digits) {
    std::uint64_t v = 0;
    const auto [p, ec] = std::from_chars(s.text.data(), s.text.data() + s.text.size(), v);
    if (ec != std::errc{} || v > 999'999'999 || v == 0)
      throw InputError(fmt::format("NORAD id {} is out of range 1..999999999", s.text));
    s.id = static_cast<std::uint32_t>(v);
    return s;
  }
  if (s.text.size() == 5 && !is_digit(s.text[0])) {
    char five[5];
    for (std::size_t i = 0; i < 5; ++i) five[i] = ascii_upper(s.text[i]);
    bool rest_digits = true;
    for (std::size_t i = 1; i < 5; ++i) rest_digits = rest_digits && is_digit(five[i]);
    if (rest_digits && five[0] >= 'A' && five[0] <= 'Z') {
      if (const auto v = parse_alpha5(five)) s.id = *v;
    }
  }
  return s;
}

std::vector<const ElementSet*> matching(const std::vector<ElementSet>& sets, const Selector& s) {
  std::vector<const ElementSet*> out;
  const auto collect = [&](auto pred) {
    for (const ElementSet& e : sets)
      if (pred(e)) out.push_back(&e);
    return !out.empty();
  };
  if (s.id && collect([&](const ElementSet& e) { return e.norad_id == *s.id; })) return out;
  if (collect([&](const ElementSet& e) { return iequals(trimmed_field(e.name), s.text); }))
    return out;
  if (s.id) {
    throw InputError(fmt::format(
        "no element set for NORAD id {}{} ({} element sets searched)", *s.id,
        is_digit(s.text[0]) ? std::string{} : fmt::format(" ({})", s.text), sets.size()));
  }
  if (looks_like_designator(s.text)) {
    const std::string want = omm_object_id(s.text);
    if (collect([&](const ElementSet& e) {
          return iequals(omm_object_id(trimmed_field(e.intl_designator)), want);
        }))
      return out;
  }
  if (collect([&](const ElementSet& e) { return icontains(trimmed_field(e.name), s.text); }))
    return out;
  throw InputError(
      fmt::format("no satellite named \"{}\" ({} element sets searched)", s.text, sets.size()));
}

// Every match, after checking that they all are one object.
std::vector<const ElementSet*> one_object(const std::vector<ElementSet>& sets,
                                          std::string_view selector) {
  const Selector s = parse_selector(selector);
  std::vector<const ElementSet*> all = matching(sets, s);
  std::vector<const ElementSet*> distinct;  // first element set of each NORAD id, file order
  for (const ElementSet* e : all) {
    bool seen = false;
    for (const ElementSet* d : distinct) seen = seen || d->norad_id == e->norad_id;
    if (!seen) distinct.push_back(e);
  }
  if (distinct.size() > 1) {
    std::string list;
    for (std::size_t i = 0; i < distinct.size() && i < kListedCandidates; ++i)
      list += (i == 0 ? "" : ", ") + candidate(*distinct[i]);
    if (distinct.size() > kListedCandidates)
      list += fmt::format(", and {} more", distinct.size() - kListedCandidates);
    throw InputError(fmt::format(
        "\"{}\" is ambiguous, {} satellites match: {}; give the NORAD id or the full name", s.text,
        distinct.size(), list));
  }
  return all;
}

}  // namespace

std::vector<const ElementSet*> select_all(const std::vector<ElementSet>& sets,
                                          std::string_view selector) {
  return matching(sets, parse_selector(selector));
}

const ElementSet& select(const std::vector<ElementSet>& sets, std::string_view selector) {
  const std::vector<const ElementSet*> all = one_object(sets, selector);
  const ElementSet* best = all.front();
  for (const ElementSet* e : all)
    if (e->epoch >= best->epoch) best = e;
  return *best;
}

const ElementSet& select_nearest_epoch(const std::vector<ElementSet>& sets,
                                       std::string_view selector, Instant t) {
  const std::vector<const ElementSet*> all = one_object(sets, selector);
  const auto distance = [t](const ElementSet* e) {
    const std::int64_t d = e->epoch - t;
    return d < 0 ? -static_cast<std::uint64_t>(d) : static_cast<std::uint64_t>(d);
  };
  const ElementSet* best = all.front();
  for (const ElementSet* e : all)
    if (distance(e) <= distance(best)) best = e;
  return *best;
}

}  // namespace lazo::host
