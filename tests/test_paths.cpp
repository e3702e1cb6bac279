// The one object that holds the test programs' paths (tests/test_paths.hpp says why).
#include "test_paths.hpp"

namespace lazo::test::paths {
const char* const source_dir = LAZO_PATH_SOURCE_DIR;
const char* const binary_dir = LAZO_PATH_BINARY_DIR;
const char* const cli = LAZO_PATH_CLI;
const char* const board = LAZO_PATH_BOARD;
const char* const data_dir = LAZO_PATH_DATA_DIR;
const char* const python = LAZO_PATH_PYTHON;
}  // namespace lazo::test::paths
