// The sample of ctest style.format_passes_formatted: formatted by the repository's
// .clang-format, so scripts/check-format must accept it.
namespace sample {

int twice(const int* p) { return 2 * *p; }

}  // namespace sample
