// STM32F103 (medium density) registers this board uses, written from the reference manual
// RM0008 (rev 21) and the Cortex-M3 / ARMv7-M architecture manual. Only what lazo needs;
// addresses, offsets and bit positions are as the manual gives them (section in brackets).
#pragma once

#include <cstdint>

namespace lazo::fw::stm32 {

using reg = volatile std::uint32_t;

// ---- RCC (7.3) --------------------------------------------------------------------------
struct Rcc {
  reg cr, cfgr, cir, apb2rstr, apb1rstr, ahbenr, apb2enr, apb1enr, bdcr, csr;
};
namespace rcc {
inline constexpr std::uint32_t kCrHsion = 1u << 0, kCrHsirdy = 1u << 1, kCrHseon = 1u << 16,
                               kCrHserdy = 1u << 17, kCrPllon = 1u << 24, kCrPllrdy = 1u << 25;
inline constexpr std::uint32_t kCfgrSwMask = 3u << 0, kCfgrSwPll = 2u << 0, kCfgrSwsMask = 3u << 2,
                               kCfgrSwsPll = 2u << 2;
inline constexpr unsigned kCfgrHprePos = 4, kCfgrPpre1Pos = 8, kCfgrPpre2Pos = 11,
                          kCfgrAdcprePos = 14, kCfgrPllmulPos = 18;
inline constexpr std::uint32_t kCfgrPllsrcHse = 1u << 16, kCfgrPllxtpre = 1u << 17,
                               kCfgrUsbpre = 1u << 22;
// APB2ENR (7.3.7), APB1ENR (7.3.8), APB1RSTR (7.3.5)
inline constexpr std::uint32_t kApb2Afio = 1u << 0, kApb2Gpioa = 1u << 2, kApb2Gpiob = 1u << 3,
                               kApb2Gpioc = 1u << 4, kApb2Usart1 = 1u << 14;
inline constexpr std::uint32_t kApb1Tim2 = 1u << 0, kApb1I2c1 = 1u << 21, kApb1Bkp = 1u << 27,
                               kApb1Pwr = 1u << 28;
inline constexpr std::uint32_t kApb1Usart2 = 1u << 17;
// BDCR (7.3.9)
inline constexpr std::uint32_t kBdcrLseon = 1u << 0, kBdcrLserdy = 1u << 1,
                               kBdcrRtcselMask = 3u << 8, kBdcrRtcselLse = 1u << 8,
                               kBdcrRtcen = 1u << 15, kBdcrBdrst = 1u << 16;
}  // namespace rcc

// ---- FLASH access control (3.3.3) -------------------------------------------------------
struct Flash {
  reg acr;
};
namespace flash {
inline constexpr std::uint32_t kAcrLatencyMask = 7u, kAcrPrftbe = 1u << 4, kAcrPrftbs = 1u << 5;
}

// ---- GPIO (9.2) ---------------------------------------------------------------------------
struct Gpio {
  reg crl, crh, idr, odr, bsrr, brr, lckr;
};
namespace gpio {
// CNF[1:0] MODE[1:0] nibbles of CRL/CRH (9.2.1)
inline constexpr std::uint32_t kOutPushPull2MHz = 0x2, kOutPushPull50MHz = 0x3,
                               kAfPushPull50MHz = 0xB, kAfOpenDrain50MHz = 0xF, kInFloating = 0x4,
                               kInPull = 0x8;
}  // namespace gpio

// ---- USART (27.6) -------------------------------------------------------------------------
struct Usart {
  reg sr, dr, brr, cr1, cr2, cr3, gtpr;
};
namespace usart {
inline constexpr std::uint32_t kSrOre = 1u << 3, kSrRxne = 1u << 5, kSrTc = 1u << 6,
                               kSrTxe = 1u << 7;
inline constexpr std::uint32_t kCr1Re = 1u << 2, kCr1Te = 1u << 3, kCr1Rxneie = 1u << 5,
                               kCr1Txeie = 1u << 7, kCr1Ue = 1u << 13;
}  // namespace usart

// ---- I2C (26.6) ---------------------------------------------------------------------------
struct I2c {
  reg cr1, cr2, oar1, oar2, dr, sr1, sr2, ccr, trise;
};
namespace i2c {
inline constexpr std::uint32_t kCr1Pe = 1u << 0, kCr1Start = 1u << 8, kCr1Stop = 1u << 9,
                               kCr1Ack = 1u << 10, kCr1Pos = 1u << 11, kCr1Swrst = 1u << 15;
inline constexpr std::uint32_t kSr1Sb = 1u << 0, kSr1Addr = 1u << 1, kSr1Btf = 1u << 2,
                               kSr1Rxne = 1u << 6, kSr1Txe = 1u << 7, kSr1Berr = 1u << 8,
                               kSr1Arlo = 1u << 9, kSr1Af = 1u << 10;
inline constexpr std::uint32_t kSr2Busy = 1u << 1;
inline constexpr std::uint32_t kCcrFast = 1u << 15;
}  // namespace i2c

// ---- RTC (18.4), BKP (6.4), PWR (5.4) -------------------------------------------------------
struct Rtc {
  reg crh, crl, prlh, prll, divh, divl, cnth, cntl, alrh, alrl;
};
namespace rtc {
inline constexpr std::uint32_t kCrhAlrie = 1u << 1;
inline constexpr std::uint32_t kCrlSecf = 1u << 0, kCrlAlrf = 1u << 1, kCrlRsf = 1u << 3,
                               kCrlCnf = 1u << 4, kCrlRtoff = 1u << 5;
}  // namespace rtc
struct Bkp {
  reg reserved0;
  reg dr[10];  // BKP_DR1 .. BKP_DR10: 16 bits each, kept by VBAT
  reg rtccr, cr, csr;
};
struct Pwr {
  reg cr, csr;
};
namespace pwr {
inline constexpr std::uint32_t kCrDbp = 1u << 8;
}

// ---- General-purpose timer TIM2 (15.4) ----------------------------------------------------
struct Tim {
  reg cr1, cr2, smcr, dier, sr, egr, ccmr1, ccmr2, ccer, cnt, psc, arr, rcr, ccr1, ccr2, ccr3, ccr4;
};
namespace tim {
inline constexpr std::uint32_t kCr1Cen = 1u << 0, kCr1Urs = 1u << 2;
inline constexpr std::uint32_t kDierUie = 1u << 0, kDierCc1ie = 1u << 1;
inline constexpr std::uint32_t kSrUif = 1u << 0, kSrCc1if = 1u << 1;
inline constexpr std::uint32_t kEgrUg = 1u << 0;
}  // namespace tim

// ---- EXTI (10.3) --------------------------------------------------------------------------
struct Exti {
  reg imr, emr, rtsr, ftsr, swier, pr;
};
inline constexpr std::uint32_t kExtiRtcAlarmLine = 1u << 17;

// ---- AFIO (9.4): EXTICR1..4 select the port of EXTI lines 0..15 (4 bits each) ---------------
struct Afio {
  reg evcr, mapr, exticr[4], reserved, mapr2;
};

// ---- Cortex-M3 core peripherals -------------------------------------------------------------
struct SysTick {
  reg csr, rvr, cvr, calib;
};
struct Scb {
  reg cpuid, icsr, vtor, aircr, scr, ccr, shpr[3], shcsr;
};
struct Dwt {
  reg ctrl, cyccnt;
};

inline Rcc& RCC() { return *reinterpret_cast<Rcc*>(0x40021000u); }
inline Flash& FLASH() { return *reinterpret_cast<Flash*>(0x40022000u); }
inline Gpio& GPIOA() { return *reinterpret_cast<Gpio*>(0x40010800u); }
inline Gpio& GPIOB() { return *reinterpret_cast<Gpio*>(0x40010C00u); }
inline Gpio& GPIOC() { return *reinterpret_cast<Gpio*>(0x40011000u); }
inline Usart& USART1() { return *reinterpret_cast<Usart*>(0x40013800u); }
inline Usart& USART2() { return *reinterpret_cast<Usart*>(0x40004400u); }
inline Afio& AFIO() { return *reinterpret_cast<Afio*>(0x40010000u); }
inline I2c& I2C1() { return *reinterpret_cast<I2c*>(0x40005400u); }
inline Rtc& RTC() { return *reinterpret_cast<Rtc*>(0x40002800u); }
inline Bkp& BKP() { return *reinterpret_cast<Bkp*>(0x40006C00u); }
inline Pwr& PWR() { return *reinterpret_cast<Pwr*>(0x40007000u); }
inline Tim& TIM2() { return *reinterpret_cast<Tim*>(0x40000000u); }
inline Exti& EXTI() { return *reinterpret_cast<Exti*>(0x40010400u); }
inline SysTick& SYSTICK() { return *reinterpret_cast<SysTick*>(0xE000E010u); }
inline Scb& SCB() { return *reinterpret_cast<Scb*>(0xE000ED00u); }
inline Dwt& DWT() { return *reinterpret_cast<Dwt*>(0xE0001000u); }
inline reg& DEMCR() { return *reinterpret_cast<reg*>(0xE000EDFCu); }
inline constexpr std::uint32_t kDemcrTrcena = 1u << 24;
inline constexpr std::uint32_t kDwtCtrlCyccntena = 1u << 0;
// 96-bit unique device ID (30.2), flash size in KiB (30.1)
inline const volatile std::uint32_t* unique_id() {
  return reinterpret_cast<const volatile std::uint32_t*>(0x1FFFF7E8u);
}

// NVIC (ARMv7-M B3.4): enable, clear pending, priority (4 bits implemented on STM32F1).
inline void nvic_enable(unsigned irq) {
  reinterpret_cast<reg*>(0xE000E100u)[irq / 32] = 1u << (irq % 32);
}
inline void nvic_disable(unsigned irq) {
  reinterpret_cast<reg*>(0xE000E180u)[irq / 32] = 1u << (irq % 32);
}
inline void nvic_clear_pending(unsigned irq) {
  reinterpret_cast<reg*>(0xE000E280u)[irq / 32] = 1u << (irq % 32);
}
inline void nvic_priority(unsigned irq, std::uint8_t prio) {
  reinterpret_cast<volatile std::uint8_t*>(0xE000E400u)[irq] = static_cast<std::uint8_t>(prio << 4);
}

// Interrupt numbers of the vector table (RM0008 table 63).
inline constexpr unsigned kIrqRtc = 3, kIrqTim2 = 28, kIrqI2c1Ev = 31, kIrqI2c1Er = 32,
                          kIrqUsart1 = 37, kIrqRtcAlarm = 41;
inline constexpr unsigned kIrqExti1 = 7, kIrqUsart2 = 38;
inline constexpr unsigned kIrqCount = 60;

inline std::uint32_t irq_save() {
  std::uint32_t primask = 0;
  __asm__ volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void irq_restore(std::uint32_t primask) {
  __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
}
// Interrupts off for the lifetime of the object.
class IrqGuard {
 public:
  IrqGuard() : saved_(irq_save()) {}
  ~IrqGuard() { irq_restore(saved_); }
  IrqGuard(const IrqGuard&) = delete;
  IrqGuard& operator=(const IrqGuard&) = delete;

 private:
  std::uint32_t saved_;
};

}  // namespace lazo::fw::stm32
