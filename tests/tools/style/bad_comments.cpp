// A sample for ctest style.comments_detects_bad: each comment below must be reported.
namespace sample {

// The pass search (issue 3) walks in steps of the shortest pass.
int a = 1;
/* Fixed in #14: the board answers 02 when the host goes silent. */
int b = 2;
int c = 3;  // issues 5 and 8: the footprint images
// The whole catalog in 9.8 s (measured 2026-12-14 on the CI machine).
int d = 4;
// 2026-12-14: 3.2 s for the suite.
int e = 5;
// Slower than in the last round, so the limit is 4 s.
int f = 6;

}  // namespace sample
