// The paths a test program uses: the checkout, the build folder, the programs under test, the
// extended tier's data and the system Python. Every test source sees this header as a forced
// include (tests/CMakeLists.txt); the values are compiled into one object, tests/test_paths.cpp,
// and not into each test as compile definitions. A test object then holds no path of the
// checkout, so a clone at another path reuses its ccache entry (CCACHE_BASEDIR makes the
// include and source paths relative; a path inside a string literal it cannot).
#pragma once

namespace lazo::test::paths {
extern const char* const source_dir;  // the checkout
extern const char* const binary_dir;  // this preset's build folder
extern const char* const cli;         // the lazo program of this build
extern const char* const board;       // lazo-board ("" in a build without the virtual board)
extern const char* const data_dir;    // the extended tier's data (LAZO_DATA_DIR)
extern const char* const python;      // /usr/bin/python3 ("" when not installed)
}  // namespace lazo::test::paths

#define LAZO_SOURCE_DIR (::lazo::test::paths::source_dir)
#define LAZO_BINARY_DIR (::lazo::test::paths::binary_dir)
#define LAZO_CLI (::lazo::test::paths::cli)
#define LAZO_BOARD (::lazo::test::paths::board)
#define LAZO_DATA_DIR (::lazo::test::paths::data_dir)
#define LAZO_PYTHON (::lazo::test::paths::python)
