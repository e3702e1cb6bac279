// What the command line's definitions (CLI11) say about themselves, for the messages of bad
// usage and for the generated man page and bash completion: every text here comes from the
// options as the add_* functions define them, so an option a colleague adds is covered
// without touching this file.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "cli.hpp"

namespace lazo::cli {

// The names of o as typed: "--elements", "-o" (none for a positional).
std::vector<std::string> option_names(const CLI::Option* o);
// Every option name of a command ("--help" included).
std::vector<std::string> option_names(const CLI::App* sub);

// The candidate word is the start of, when only one is; else the nearest one by edits
// (optimal string alignment distance: at most a third of the word's length, 1 to 3
// edits; none for words of under 3 letters); "" when none is near.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

// "lazo: unknown command "pases" (did you mean passes?)" when argv[1] names no command (or
// "lazo: a command is required ..." when there is none); "" when argv[1] is a command or an
// option of lazo itself (--help, --version).
std::string command_problem(const CLI::App& app, const std::vector<Command>& commands, int argc,
                            char** argv);

// One line (no "\n") for a CLI11 parse error of `lazo ARGV`: an unknown option is named as
// unknown with the nearest option of that command, whatever CLI11 complained of first (a
// missing required option, an extra argument); every other kind of ParseError is told in
// lazo's words. Never CLI11's own text.
std::string parse_error_message(const CLI::App& app, const std::vector<Command>& commands, int argc,
                                char** argv, const CLI::ParseError& e);

// Hidden: `lazo --generate man` / `lazo --generate bash-completion` prints the man page (roff)
// or the bash completion script made from the definitions (CMake runs it at build time).
int generate(const CLI::App& app, const std::vector<Command>& commands, const std::string& what);

}  // namespace lazo::cli
