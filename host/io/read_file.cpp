// Whole-file reads (read_file.hpp).
#include "lazo/host/io/read_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "lazo/host/io/errors.hpp"

namespace lazo::host {

namespace {

template <class Out>
void read_into(const std::filesystem::path& path, std::string_view what, Out* out) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    if (!ec || ec == std::errc::no_such_file_or_directory)
      throw InputError(fmt::format("{}: no such file", name));
    throw InputError(fmt::format("{}: cannot access: {}", name, ec.message()));
  }
  if (fs::is_directory(st)) throw InputError(fmt::format("{}: is a directory, not {}", name, what));
  errno = 0;
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(name.c_str(), "rb"),
                                                          &std::fclose);
  if (!f) throw InputError(fmt::format("{}: cannot open: {}", name, std::strerror(errno)));
  if (fs::is_regular_file(st)) {
    const auto size = fs::file_size(path, ec);
    if (!ec) out->reserve(static_cast<std::size_t>(size));
  }
  char buf[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
    out->insert(out->end(), buf, buf + n);
    if (n < sizeof buf) break;
  }
  if (std::ferror(f.get()) != 0) {
    const int e = errno;
    if (out->empty()) throw InputError(fmt::format("{}: cannot read: {}", name, std::strerror(e)));
    throw RuntimeError(
        fmt::format("{}: read failed after {} bytes: {}", name, out->size(), std::strerror(e)));
  }
}

}  // namespace

std::string read_file_text(const std::filesystem::path& path, std::string_view what) {
  std::string out;
  read_into(path, what, &out);
  return out;
}

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path,
                                          std::string_view what) {
  std::vector<std::uint8_t> out;
  read_into(path, what, &out);
  return out;
}

}  // namespace lazo::host
