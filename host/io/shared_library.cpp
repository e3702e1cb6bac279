// Optional shared libraries (shared_library.hpp).
#include "lazo/host/io/shared_library.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include "lazo/host/io/errors.hpp"

namespace lazo::host::detail {

SharedLibrary::SharedLibrary(const char* soname, const char* purpose) : soname_(soname) {
  handle_ = ::dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr) {
    const char* why = ::dlerror();
    throw RuntimeError(
        fmt::format("{} needs {}: {}", purpose, soname, why != nullptr ? why : "cannot load it"));
  }
}

void* SharedLibrary::find(const char* symbol) const {
  ::dlerror();
  void* p = ::dlsym(handle_, symbol);
  if (p == nullptr)
    throw RuntimeError(fmt::format("{} has no {}: a different version than lazo was built with?",
                                   soname_, symbol));
  return p;
}

}  // namespace lazo::host::detail
