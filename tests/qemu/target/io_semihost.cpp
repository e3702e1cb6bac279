// Cortex-M3 back end of io.hpp for qemu-system-arm -M mps2-an385 with
// -semihosting-config enable=on,target=native: ARM semihosting calls (BKPT 0xAB) for files,
// the command line and the exit status; SysTick as instruction counter under -icount.
#include <cstdint>

#include "../io_common.hpp"
#include "semihost.hpp"

namespace lazo::qemu {

bool read_file(const char* path, std::uint8_t* buf, std::size_t cap, std::size_t* size) {
  const int h = semihost::open(path, semihost::kModeReadBinary);
  if (h < 0) return false;
  const long len = semihost::flen(h);
  bool ok = len >= 0 && static_cast<std::size_t>(len) <= cap;
  if (ok) {
    ok = semihost::read(h, buf, static_cast<std::size_t>(len)) == 0;
    *size = static_cast<std::size_t>(len);
  }
  semihost::close(h);
  return ok;
}

bool Output::open(const char* path) {
  handle_ = semihost::open(path, semihost::kModeWriteBinary);
  return handle_ >= 0;
}
void Output::flush() {
  if (len_ > 0 && (handle_ < 0 || semihost::write(static_cast<int>(handle_), buf_, len_) != 0)) {
    failed_ = true;
  }
  len_ = 0;
}
bool Output::close() {
  flush();
  if (handle_ < 0 || semihost::close(static_cast<int>(handle_)) != 0) failed_ = true;
  handle_ = -1;
  return !failed_;
}

void log(const char* s) { semihost::write0(s); }

// ---- SysTick (ARMv7-M architecture, B3.3), reload 2^24 - 1, wraps counted in the ISR.
namespace {
struct SysTickRegs {
  volatile std::uint32_t csr;
  volatile std::uint32_t rvr;
  volatile std::uint32_t cvr;
  volatile std::uint32_t calib;
};
SysTickRegs* const kSysTick = reinterpret_cast<SysTickRegs*>(0xE000E010u);
constexpr std::uint32_t kReload = 0x00FFFFFFu;
volatile std::uint32_t g_wraps = 0;
bool g_started = false;
double g_per_tick = 0;

void start_systick() {
  if (g_started) return;
  kSysTick->rvr = kReload;
  kSysTick->cvr = 0;
  kSysTick->csr = 0x7;  // processor clock, interrupt on wrap, enabled
  g_started = true;
}

// 4 * kLoops + a few instructions: SUBS + BNE per iteration, unrolled twice.
constexpr std::uint32_t kLoops = 1u << 20;
void known_instructions() {
  std::uint32_t n = kLoops;
  __asm__ volatile(
      "1: subs %0, %0, #1\n"
      "   nop\n"
      "   nop\n"
      "   bne 1b\n"
      : "+r"(n)::"cc");
}
}  // namespace

extern "C" void SysTick_Handler() { g_wraps = g_wraps + 1; }

std::uint64_t counter_now() {
  start_systick();
  std::uint32_t hi = 0;
  std::uint32_t v = 0;
  do {
    hi = g_wraps;
    v = kSysTick->cvr;
  } while (hi != g_wraps);
  return static_cast<std::uint64_t>(hi) * (kReload + 1ull) + (kReload - v);
}

// Under -icount shift=0 the virtual clock advances 1 ns per instruction and SysTick counts
// it at the machine's CPU clock: calibrated here against a loop of known length.
double counter_instructions_per_tick() {
  if (g_per_tick == 0) {
    const std::uint64_t c0 = counter_now();
    known_instructions();
    const std::uint64_t c1 = counter_now();
    g_per_tick = c1 > c0 ? 4.0 * kLoops / static_cast<double>(c1 - c0) : 0.0;
  }
  return g_per_tick;
}

extern const std::uint32_t kStackPaint;
extern const std::uint32_t kStackPaintBytes;
std::uint32_t stack_high_water_bytes() {
  extern std::uint32_t __stack_top __asm__("__stack_top");
  const std::uintptr_t top = reinterpret_cast<std::uintptr_t>(&__stack_top);
  const auto* p = reinterpret_cast<const std::uint32_t*>(top - kStackPaintBytes);
  while (reinterpret_cast<std::uintptr_t>(p) < top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(top - reinterpret_cast<std::uintptr_t>(p));
}

void stack_repaint() {
  extern std::uint32_t __stack_top __asm__("__stack_top");
  std::uint32_t sp = 0;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  auto* p = reinterpret_cast<volatile std::uint32_t*>(
      reinterpret_cast<std::uintptr_t>(&__stack_top) - kStackPaintBytes);
  for (; reinterpret_cast<std::uintptr_t>(p) + 256 < sp; ++p) *p = kStackPaint;
}

bool counter_available() {
  start_systick();
  const std::uint64_t c0 = counter_now();
  known_instructions();
  return counter_now() != c0;
}

}  // namespace lazo::qemu
