// lazo_stm32_selftest: the board bring-up image. At reset it reports the clock tree, the RTC
// state and the board id on USART1 (115200 8N1), writes and reads back one page at the end
// of each AT24C256 (that page is overwritten), and runs SGP4 on the ISS reference elements
// with the DWT cycle counter around each propagation (the real-hardware counterpart of the
// QEMU instruction count). Then it blinks the LED at 1 Hz, echoes every received byte and
// reports limit-switch changes; 's' prints the status again (time, stack high-water mark).
#include <cstring>

#include "lazo/base/text.hpp"
#include "lazo/elements/tle.hpp"
#include "lazo/fw/stm32f103/regs.hpp"
#include "lazo/fw/stm32f103/stm32_board.hpp"
#include "lazo/sgp4/sgp4.hpp"

namespace {
using lazo::fw::stm32::Stm32Board;
Stm32Board g_board;

void say(const char* s) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(s);
  std::size_t n = std::strlen(s);
  while (n > 0) {
    const std::size_t k = g_board.serial_write(p, n);
    p += k;
    n -= k;
  }
}
void say_kv(const char* key, std::int64_t v) {
  char buf[64];
  lazo::TextWriter w(buf, sizeof buf);
  w.put(key).put(' ').put_int(v).put("\r\n");
  say(buf);
}

bool eeprom_round_trip(std::uint32_t device) {
  const std::uint32_t page = g_board.eeprom_page_bytes();
  const std::uint32_t addr = (device + 1) * lazo::fw::stm32::kEepromDeviceBytes - page;
  std::uint8_t out[64];
  std::uint8_t in[64];
  for (std::uint32_t k = 0; k < page; ++k) {
    out[k] = static_cast<std::uint8_t>(k * 7u + device + g_board.micros());
  }
  if (!g_board.eeprom_write(addr, out, page)) return false;
  while (g_board.eeprom_write_busy()) {
  }
  if (g_board.eeprom_write_failed()) return false;
  return g_board.eeprom_read(addr, in, page) && std::memcmp(in, out, page) == 0;
}

constexpr char kIssLine1[] =
    "1 25544U 98067A   22234.80516302  .00007508  00000+0  13799-3 0  9999";
constexpr char kIssLine2[] =
    "2 25544  51.6443   6.5497 0005169 147.0432 333.3572 15.50290805355518";

void sgp4_cycles() {
  const auto el = lazo::parse_tle(kIssLine1, sizeof kIssLine1 - 1, kIssLine2, sizeof kIssLine2 - 1);
  if (!el) {
    say("sgp4: TLE parse failed\r\n");
    return;
  }
  const auto prop = lazo::sgp4::Propagator::create(*el);
  if (!prop) {
    say("sgp4: init failed\r\n");
    return;
  }
  constexpr int kN = 100;
  std::uint32_t total = 0;
  lazo::sgp4::StateTeme s{};
  for (int k = 0; k < kN; ++k) {
    const std::uint32_t c0 = lazo::fw::stm32::DWT().cyccnt;
    const auto r = prop->propagate(0.731 * k);
    s = r ? *r : r.error().state;
    total += lazo::fw::stm32::DWT().cyccnt - c0;
  }
  say_kv("sgp4_cycles_per_propagation", total / kN);
  say_kv("sgp4_r0_m_at_72.38min", static_cast<std::int64_t>(s.r_km[0] * 1000.0));
}

void status(const lazo::fw::stm32::BootInfo& boot) {
  say_kv("sysclk_hz", boot.clock->sysclk_hz);
  say_kv("lse_ok", boot.lse_ok);
  say_kv("rtc_kept", boot.backup_domain_kept);
  say_kv("rtc_valid", g_board.rtc_valid());
  say_kv("rtc_unix_ms", g_board.rtc_now().utc_us / 1000);
  say_kv("board_id", g_board.board_id());
  say_kv("home_switch", g_board.home_switch());
  say_kv("primary_home_switch", g_board.primary_home_switch());
  say_kv("stack_used_bytes", g_board.stack_used_bytes());
  say_kv("stack_reserved_bytes", g_board.stack_reserved_bytes());
}
}  // namespace

int main() {
  const lazo::fw::stm32::BootInfo boot = g_board.init();
  say("\r\nlazo stm32f103 self-test\r\n");
  status(boot);
  for (std::uint32_t d = 0; d < lazo::fw::stm32::kEepromDevices; ++d) {
    say_kv(eeprom_round_trip(d) ? "eeprom_ok" : "eeprom_FAIL", 0x50 + d);
  }
  sgp4_cycles();
  bool sw = g_board.home_switch();
  bool psw = g_board.primary_home_switch();
  std::int64_t next_blink = g_board.micros();
  bool led = false;
  for (;;) {
    std::uint8_t buf[32];
    const std::size_t n = g_board.serial_read(buf, sizeof buf);
    for (std::size_t k = 0; k < n; ++k) {
      if (buf[k] == 's') status(boot);
    }
    if (n > 0) (void)g_board.serial_write(buf, n);
    if (g_board.home_switch() != sw) {
      sw = !sw;
      say_kv("home_switch", sw);
    }
    if (g_board.primary_home_switch() != psw) {
      psw = !psw;
      say_kv("primary_home_switch", psw);
    }
    if (g_board.micros() >= next_blink) {
      led = !led;
      g_board.led(led);
      next_blink += 500'000;
    }
    g_board.idle(next_blink);
  }
}
