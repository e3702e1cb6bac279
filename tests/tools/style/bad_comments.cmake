# A sample for ctest style.comments_detects_bad (CMake comments).
set(X 1)  # Issue #9: the bad-input table
# The fuzz smoke of 2026-12-13 23:40 UTC found it.
set(Y 2)
