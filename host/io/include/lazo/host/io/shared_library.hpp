// Optional shared libraries, opened the first time they are needed (dlopen): libcurl for
// `lazo fetch` and celestrak: sources, libhamlib for `--rotator hamlib:MODEL`. Linked the usual
// way, they and the ~35 libraries they pull in (TLS, Kerberos, LDAP, SSH, libusb, INDI...) cost
// every lazo process about 40 ms of loading before main() -- two thirds of the run time of a
// command such as `lazo tle` -- for the two commands that use them.
#pragma once

#include <string>

namespace lazo::host::detail {

class SharedLibrary {
 public:
  // Opens soname (the SONAME the build linked against, e.g. libcurl.so.4); RuntimeError
  // "PURPOSE needs SONAME: REASON" when it cannot be loaded.
  SharedLibrary(const char* soname, const char* purpose);
  SharedLibrary(const SharedLibrary&) = delete;
  SharedLibrary& operator=(const SharedLibrary&) = delete;
  // fn = the library's function `symbol`, declared with the type of fn (decltype(&curl_easy_init));
  // RuntimeError naming the symbol when the library does not have it.
  template <class F>
  void bind(F*& fn, const char* symbol) const {
    fn = reinterpret_cast<F*>(find(symbol));
  }

 private:
  void* find(const char* symbol) const;
  void* handle_ = nullptr;  // never closed: the functions are used until the process ends
  std::string soname_;
};

}  // namespace lazo::host::detail
