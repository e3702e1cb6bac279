// The sample of ctest style.format_detects_unformatted: NOT formatted on purpose (4-space
// indentation, a brace on its own line, pointer bound to the name), so scripts/check-format must
// list it. tests/tools/style/ is left out of the tree check and of `make format`.
namespace sample
{
int  twice(const int *p)
{
    return 2 * *p;
}
}
