// Runs a `lazo` command line in this process (lazo::cli::run of the lazo_cli library, run.hpp)
// with stdout and stderr captured, for tables of many command lines: a sanitizer build of lazo
// costs ~0.2 s of CPU per process start, a call costs what the command does. The arguments are
// the shell text cli_runner.hpp's run_lazo takes (words, '...' and "..." quoting, backslash), so
// a case runs either way; shell syntax beyond that (redirections, pipes, variables) is refused.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "../../host/cli/run.hpp"
#include "tools/cli_runner.hpp"

namespace lazo::test {

// The words /bin/sh would make of `args`, or nullopt where it holds syntax this splitter does
// not implement (so a case is never run with other arguments than the shell would give).
inline std::optional<std::vector<std::string>> shell_words(const std::string& args) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const char c = args[i];
    if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(w);
      w.clear();
      in_word = false;
    } else if (c == '\'') {
      const std::size_t end = args.find('\'', i + 1);
      if (end == std::string::npos) return std::nullopt;
      w += args.substr(i + 1, end - i - 1);
      i = end;
      in_word = true;
    } else if (c == '"') {
      std::size_t j = i + 1;
      for (; j < args.size() && args[j] != '"'; ++j) {
        if (args[j] == '$' || args[j] == '`') return std::nullopt;
        if (args[j] == '\\' && j + 1 < args.size() &&
            std::string("\"\\$`").find(args[j + 1]) != std::string::npos)
          ++j;
        w += args[j];
      }
      if (j == args.size()) return std::nullopt;
      i = j;
      in_word = true;
    } else if (c == '\\') {
      if (i + 1 == args.size()) return std::nullopt;
      w += args[++i];
      in_word = true;
    } else if (std::string("|&;<>()$`*?[").find(c) != std::string::npos ||
               (!in_word && (c == '#' || c == '~'))) {
      return std::nullopt;  // '#' and '~' are special at the start of a word only
    } else {
      w += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(w);
  return words;
}

// One file descriptor pointed at a file for the life of the object, then put back.
class FdCapture {
 public:
  FdCapture(int fd, const std::string& path) : fd_(fd), saved_(::dup(fd)) {
    const int f = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    ok_ = saved_ >= 0 && f >= 0 && ::dup2(f, fd) == fd;
    if (f >= 0) ::close(f);
  }
  ~FdCapture() {
    if (saved_ >= 0) {
      ::dup2(saved_, fd_);
      ::close(saved_);
    }
  }
  FdCapture(const FdCapture&) = delete;
  FdCapture& operator=(const FdCapture&) = delete;
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  int fd_;
  int saved_;
  bool ok_ = false;
};

// `args` as run_lazo takes them (without the program name). A command line the splitter cannot
// take is a test failure (rc -1), not a silent other command.
inline CliResult run_lazo_in_process(const std::string& args) {
  CliResult r;
  const std::optional<std::vector<std::string>> words = shell_words(args);
  if (!words) {
    ADD_FAILURE() << "not a command line the in-process runner splits like the shell: " << args;
    return r;
  }
  std::vector<std::string> storage{"lazo"};
  storage.insert(storage.end(), words->begin(), words->end());
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);

  static int counter = 0;
  const std::string base = ::testing::TempDir() + "lazo_inproc_" + std::to_string(::getpid()) +
                           "_" + std::to_string(counter++);
  const std::string out_path = base + ".out", err_path = base + ".err";
  std::cout.flush();
  std::cerr.flush();
  std::fflush(stdout);
  std::fflush(stderr);
  {
    FdCapture out(STDOUT_FILENO, out_path), err(STDERR_FILENO, err_path);
    if (out.ok() && err.ok()) r.rc = lazo::cli::run(static_cast<int>(storage.size()), argv.data());
    std::cout.flush();
    std::cerr.flush();
    std::fflush(stdout);
    std::fflush(stderr);
  }
  // A failed write (a full disk) leaves the stream's error flag set: the next call starts clean.
  std::clearerr(stdout);
  std::clearerr(stderr);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  if (r.rc == -1) ADD_FAILURE() << "could not capture stdout/stderr in " << base;
  return r;
}

}  // namespace lazo::test
