// ARM semihosting (the "Semihosting for AArch32 and AArch64" specification): the calls a test
// image needs. BKPT 0xAB on M-profile; r0 = operation, r1 = parameter block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace lazo::qemu::semihost {

enum Op : std::uint32_t {
  kOpen = 0x01,
  kClose = 0x02,
  kWrite0 = 0x04,
  kWrite = 0x05,
  kRead = 0x06,
  kFlen = 0x0C,
  kGetCmdline = 0x15,
  kExit = 0x18,
  kExitExtended = 0x20,
};
inline constexpr std::uint32_t kModeReadBinary = 1;         // "rb"
inline constexpr std::uint32_t kModeWriteBinary = 5;        // "wb"
inline constexpr std::uint32_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit

inline std::intptr_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::intptr_t>(static_cast<std::int32_t>(r0));
}

inline int open(const char* path, std::uint32_t mode) {
  const std::uintptr_t a[3] = {reinterpret_cast<std::uintptr_t>(path), mode, std::strlen(path)};
  return static_cast<int>(call(kOpen, a));
}
inline int close(int h) {
  const std::uintptr_t a[1] = {static_cast<std::uintptr_t>(h)};
  return static_cast<int>(call(kClose, a));
}
// Both return the number of bytes NOT transferred (0: all).
inline std::size_t write(int h, const void* buf, std::size_t n) {
  const std::uintptr_t a[3] = {static_cast<std::uintptr_t>(h),
                               reinterpret_cast<std::uintptr_t>(buf), n};
  return static_cast<std::size_t>(call(kWrite, a));
}
inline std::size_t read(int h, void* buf, std::size_t n) {
  const std::uintptr_t a[3] = {static_cast<std::uintptr_t>(h),
                               reinterpret_cast<std::uintptr_t>(buf), n};
  return static_cast<std::size_t>(call(kRead, a));
}
inline long flen(int h) {
  const std::uintptr_t a[1] = {static_cast<std::uintptr_t>(h)};
  return static_cast<long>(call(kFlen, a));
}
inline void write0(const char* s) { (void)call(kWrite0, s); }
// The command line (QEMU: the image path and the -semihosting-config arg=... words).
inline bool cmdline(char* buf, std::size_t cap) {
  std::uintptr_t a[2] = {reinterpret_cast<std::uintptr_t>(buf), cap};
  return call(kGetCmdline, a) == 0;
}
// SYS_EXIT_EXTENDED: QEMU exits with `code` (plain SYS_EXIT on AArch32 carries only 0 / 1).
[[noreturn]] inline void exit(int code) {
  const std::uintptr_t a[2] = {kApplicationExit, static_cast<std::uintptr_t>(code)};
  (void)call(kExitExtended, a);
  (void)call(kExit, reinterpret_cast<const void*>(code == 0 ? kApplicationExit : 0x20023u));
  for (;;) {
  }
}

}  // namespace lazo::qemu::semihost
