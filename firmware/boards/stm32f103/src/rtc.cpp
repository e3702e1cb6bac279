// RTC in the battery-backed domain (RM0008 18, 6, 5.4): LSE 32.768 kHz, prescaler 32767 ->
// RTC_CNT counts seconds; RTC_DIV counts the 1/32768 s ticks of the current second down.
// UTC = RTC_CNT s + (32767 - RTC_DIV) / 32768 s + offset, the offset (signed microseconds,
// 48 bits) in BKP_DR2..DR4 so that rtc_set() keeps sub-second precision although the hardware
// prescaler cannot be written. BKP_DR1 holds a magic once the clock was set; a lost backup
// domain (no VBAT) clears it and rtc_valid() is false until the next rtc_set().
// The alarm compares RTC_CNT with RTC_ALR (whole seconds, so the alarm second is rounded
// down); its flag ALRF is in the backup domain and survives a reset. BKP_DR5 marks "armed".
#include "internal.hpp"
#include "lazo/fw/stm32f103/stm32_board.hpp"

namespace lazo::fw::stm32 {
namespace {
constexpr std::uint32_t kMagic = 0x1A20;  // BKP_DR1: "time was set"
constexpr std::uint32_t kArmed = 0xA1A1;  // BKP_DR5: "alarm armed"
constexpr std::uint32_t kPrescaler = kLseHz - 1;
constexpr std::uint32_t kLseTimeoutUs = 3'000'000;  // LSE start-up is ~1 s typical
bool g_lse_ok = false;

// RTC-domain handshakes take a few LSE periods (~100 us); bounded so that a crystal that
// stopped cannot hang the tracker (the clock is then wrong, which rtc_now() shows).
constexpr std::int64_t kSyncTimeoutUs = 20'000;
template <class Done>
void wait_bounded(Done done) {
  const std::int64_t t0 = detail::micros_now();
  while (!done() && detail::micros_now() - t0 < kSyncTimeoutUs) {
  }
}
void wait_rtoff() {
  wait_bounded([] { return (RTC().crl & rtc::kCrlRtoff) != 0; });
}
void enter_config() {
  wait_rtoff();
  RTC().crl = RTC().crl | rtc::kCrlCnf;
}
// Leaves configuration mode once the writes reached the RTC domain, then waits for the APB
// copies of CNT/DIV to be resynchronised (RSF, 18.3.4): a read right after a write would
// otherwise still see the old counter.
void exit_config() {
  RTC().crl = RTC().crl & ~rtc::kCrlCnf;
  wait_rtoff();
  RTC().crl = RTC().crl & ~rtc::kCrlRsf;
  wait_bounded([] { return (RTC().crl & rtc::kCrlRsf) != 0; });
}

// The raw clock in microseconds: CNT and DIV read consistently (CNT re-read until stable).
std::int64_t raw_us() {
  Rtc& r = RTC();
  std::uint32_t hi = 0;
  std::uint32_t lo = 0;
  std::uint32_t div = 0;
  for (;;) {
    hi = r.cnth & 0xFFFF;
    lo = r.cntl & 0xFFFF;
    div = ((r.divh & 0xF) << 16) | (r.divl & 0xFFFF);
    if ((r.cnth & 0xFFFF) == hi && (r.cntl & 0xFFFF) == lo) break;
  }
  const std::int64_t s = static_cast<std::int64_t>((hi << 16) | lo);
  const std::int64_t ticks = static_cast<std::int64_t>(kPrescaler -
                                                       (div > kPrescaler ? kPrescaler : div));
  return s * 1'000'000 + ticks * 1'000'000 / static_cast<std::int64_t>(kLseHz);
}

std::int64_t offset_us() {
  const Bkp& b = BKP();
  const std::uint64_t u = (static_cast<std::uint64_t>(b.dr[3] & 0xFFFF) << 32) |
                          (static_cast<std::uint64_t>(b.dr[2] & 0xFFFF) << 16) | (b.dr[1] & 0xFFFF);
  // sign-extend 48 bits
  return static_cast<std::int64_t>(u << 16) >> 16;
}
void store_offset(std::int64_t off) {
  const auto u = static_cast<std::uint64_t>(off);
  Bkp& b = BKP();
  b.dr[1] = static_cast<std::uint32_t>(u & 0xFFFF);
  b.dr[2] = static_cast<std::uint32_t>((u >> 16) & 0xFFFF);
  b.dr[3] = static_cast<std::uint32_t>((u >> 32) & 0xFFFF);
}
}  // namespace

namespace detail {
RtcInit rtc_init() {
  Rcc& r = RCC();
  r.apb1enr = r.apb1enr | rcc::kApb1Pwr | rcc::kApb1Bkp;
  PWR().cr = PWR().cr | pwr::kCrDbp;  // backup domain writable
  RtcInit out{false, false};
  if ((r.bdcr & rcc::kBdcrRtcen) != 0 && (r.bdcr & rcc::kBdcrLserdy) != 0) {
    out.kept = true;
    out.lse_ok = true;
  } else {
    r.bdcr = rcc::kBdcrBdrst;  // a clean backup domain (time and marks lost anyway)
    r.bdcr = 0;
    r.bdcr = rcc::kBdcrLseon;
    const std::int64_t t0 = micros_now();
    while ((r.bdcr & rcc::kBdcrLserdy) == 0 && micros_now() - t0 < kLseTimeoutUs) {
    }
    out.lse_ok = (r.bdcr & rcc::kBdcrLserdy) != 0;
    if (out.lse_ok) {
      r.bdcr = rcc::kBdcrLseon | rcc::kBdcrRtcselLse | rcc::kBdcrRtcen;
    }
  }
  g_lse_ok = out.lse_ok;
  if (!out.lse_ok) return out;
  // After a reset the APB-side copies are stale until RSF (18.3.4).
  RTC().crl = RTC().crl & ~rtc::kCrlRsf;
  wait_bounded([] { return (RTC().crl & rtc::kCrlRsf) != 0; });
  if (!out.kept) {
    enter_config();
    RTC().prlh = kPrescaler >> 16;
    RTC().prll = kPrescaler & 0xFFFF;
    RTC().alrh = 0xFFFF;
    RTC().alrl = 0xFFFF;
    exit_config();
  }
  RTC().crh = rtc::kCrhAlrie;
  EXTI().imr = EXTI().imr | kExtiRtcAlarmLine;
  EXTI().rtsr = EXTI().rtsr | kExtiRtcAlarmLine;
  nvic_priority(kIrqRtcAlarm, 3);
  nvic_enable(kIrqRtcAlarm);
  return out;
}
}  // namespace detail

// The alarm only wakes the CPU; the latched state is ALRF, read by rtc_alarm_fired().
extern "C" void RTCAlarm_IRQHandler() { EXTI().pr = kExtiRtcAlarmLine; }

bool Stm32Board::rtc_valid() const { return g_lse_ok && (BKP().dr[0] & 0xFFFF) == kMagic; }

Instant Stm32Board::rtc_now() const { return Instant::from_unix_us(raw_us() + offset_us()); }

void Stm32Board::rtc_set(Instant t) {
  if (!g_lse_ok) return;
  const std::int64_t sec = t.utc_us >= 0 ? t.utc_us / 1'000'000 : 0;
  enter_config();
  RTC().cnth = static_cast<std::uint32_t>(sec >> 16) & 0xFFFF;
  RTC().cntl = static_cast<std::uint32_t>(sec) & 0xFFFF;
  exit_config();
  store_offset(t.utc_us - raw_us());
  BKP().dr[0] = kMagic;
}

void Stm32Board::rtc_set_alarm(Instant t) {
  if (!g_lse_ok) return;
  // The alarm fires when RTC_CNT reaches ALR: the raw second in which t falls (rounded down).
  std::int64_t raw = t.utc_us - offset_us();
  if (raw < 0) raw = 0;
  const auto sec = static_cast<std::uint32_t>(raw / 1'000'000);
  enter_config();
  RTC().alrh = sec >> 16;
  RTC().alrl = sec & 0xFFFF;
  exit_config();
  RTC().crl = RTC().crl & ~rtc::kCrlAlrf;
  BKP().dr[4] = kArmed;
}

void Stm32Board::rtc_clear_alarm() {
  BKP().dr[4] = 0;
  if (!g_lse_ok) return;
  enter_config();
  RTC().alrh = 0xFFFF;
  RTC().alrl = 0xFFFF;
  exit_config();
  RTC().crl = RTC().crl & ~rtc::kCrlAlrf;
}

bool Stm32Board::rtc_alarm_fired() const {
  return g_lse_ok && (BKP().dr[4] & 0xFFFF) == kArmed && (RTC().crl & rtc::kCrlAlrf) != 0;
}

}  // namespace lazo::fw::stm32
