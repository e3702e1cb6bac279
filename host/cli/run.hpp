// The whole `lazo` command line as a function: parses argv, runs the command, writes to stdout
// and stderr, and returns the process exit status (0, 1 runtime, 2 input; never calls exit()).
// Process-wide state one call sets (the output zone, the config defaults' registrations) is
// reset at the start of the next, so tests call it once per case in one process
// (tests/tools/test_bad_input.cpp). `lazo` itself is process_main.cpp.
#pragma once

namespace lazo::cli {

int run(int argc, char** argv);

}  // namespace lazo::cli
