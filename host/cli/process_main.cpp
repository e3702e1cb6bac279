// The `lazo` executable: the command line of run.hpp (main.cpp) as the process.
#include "run.hpp"

int main(int argc, char** argv) { return lazo::cli::run(argc, argv); }
