// Output files of one command, all or none: each is written to "<path>.tmp.<pid>" and renamed
// into place only when every output has been written (commit); on any error before that the
// temporaries are removed and no output appears or changes. For lazo plan and lazo tle-age.
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "lazo/host/io/errors.hpp"

namespace lazo::cli {

class AtomicOutputs {
 public:
  AtomicOutputs() = default;
  AtomicOutputs(const AtomicOutputs&) = delete;
  AtomicOutputs& operator=(const AtomicOutputs&) = delete;
  ~AtomicOutputs() {
    for (const auto& [tmp, final_path] : files_) std::remove(tmp.c_str());
  }
  // InputError (exit 2) when the path names a directory or cannot be created.
  void add(const std::string& path, const void* data, std::size_t n) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      throw host::InputError(fmt::format("{}: is a directory", path));
    const std::string tmp = fmt::format("{}.tmp.{}", path, ::getpid());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr)
      throw host::InputError(fmt::format("{}: cannot create ({})", path, std::strerror(errno)));
    files_.emplace_back(tmp, path);
    const bool ok = std::fwrite(data, 1, n, f) == n;
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) throw host::RuntimeError(path + ": write error");
  }
  void add(const std::string& path, const std::string& text) {
    add(path, text.data(), text.size());
  }
  void commit() {
    for (auto& [tmp, final_path] : files_) {
      if (std::rename(tmp.c_str(), final_path.c_str()) != 0)
        throw host::RuntimeError(
            fmt::format("{}: cannot rename into place ({})", final_path, std::strerror(errno)));
      tmp.clear();
    }
    files_.clear();
  }

 private:
  std::vector<std::pair<std::string, std::string>> files_;
};

}  // namespace lazo::cli
