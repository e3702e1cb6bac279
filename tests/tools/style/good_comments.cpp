// A sample for ctest style.comments_passes_good: comments that must NOT be reported.
// Hoots & Roehrich, Spacetrack Report #3 (1980): the mean motion n0'' of STR#3.
// The ISS elements of 2022-08-22 seen from Madrid, 2022-08-23 07:26:48 .. 07:36:16 UTC.
// 2022-08-22T19:39:57.824Z: 1661197197 s since 1970; the leap second of 2016-12-31.
// Words of a labosat-v1 session; stale answers of an earlier session are discarded.
#include <cstdio>

namespace sample {

// Text in strings is not a comment: the checker must not look inside them.
const char* const kText = "issue 8, measured 2026-12-14: 3.2 s, this session, #14";
const char* const kRaw = R"(// issue 9 inside a raw string)";
int g = 1'000;  // a digit separator is not a character literal

}  // namespace sample
