#include "firmware/boards/stm32f405/timing.hpp"

#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/regs/rcc.hpp"
#include "firmware/boards/stm32f405/regs/tim.hpp"

namespace tn::board {

void SysTickClock::Start(std::uint32_t cpu_hz) {
  reload_ = cpu_hz / kTickHz - 1u;  // 24-bit: fine up to 16.7 GHz / 1000
  auto& st = regs::SYSTICK();
  st.CSR = 0;
  st.RVR = reload_;
  st.CVR = 0;
  st.CSR = regs::kSysTickEnable | regs::kSysTickTickInt | regs::kSysTickClkSourceCpu;
}

std::uint64_t SysTickClock::Ticks() const {
  std::uint64_t a;
  do {
    a = ticks_;
  } while (a != ticks_);  // 64-bit read is two loads; retry if the interrupt changed it in between
  return a;
}

std::uint64_t SysTickClock::DoNowUs() const {
  std::uint64_t t;
  std::uint32_t val;
  do {
    t = Ticks();
    val = regs::SYSTICK().CVR;
  } while (t != Ticks());
  const std::uint32_t elapsed = reload_ - (val > reload_ ? reload_ : val);  // counts since the last reload
  return t * (1000000u / kTickHz) + static_cast<std::uint64_t>(elapsed) * (1000000u / kTickHz) /
                                        (static_cast<std::uint64_t>(reload_) + 1u);
}

void SysTickClock::DoDelayUs(std::uint32_t us) {
  const std::uint64_t end = DoNowUs() + us;
  while (DoNowUs() < end) {
  }
}

std::uint64_t CounterClock::Extended() const {
  const std::uint32_t primask = regs::SavePrimask();
  regs::DisableIrq();
  const std::uint32_t now = counter_.Now();
  const std::uint64_t total = total_ + static_cast<std::uint32_t>(now - last_);
  total_ = total;
  last_ = now;
  regs::RestorePrimask(primask);
  return total;
}

void CounterClock::Update() { static_cast<void>(Extended()); }

std::uint64_t CounterClock::DoNowUs() const {
  const std::uint32_t hz = counter_.HzValue();
  const std::uint64_t counts = Extended();
  return hz == 0 ? 0u : (counts / hz) * 1000000u + ((counts % hz) * 1000000u) / hz;
}

void CounterClock::DoDelayUs(std::uint32_t us) {
  const std::uint64_t end = DoNowUs() + us;
  while (DoNowUs() < end) {
  }
}

void DwtCycleCounter::Start(std::uint32_t cpu_hz) {
  hz_ = cpu_hz;
  regs::DEMCR() |= regs::kDemcrTrcena;
  regs::DWT_CYCCNT() = 0;
  regs::DWT_CTRL() |= regs::kDwtCtrlCyccntena;
}

std::uint32_t DwtCycleCounter::DoNow() const { return regs::DWT_CYCCNT(); }

void Tim2CycleCounter::Start(std::uint32_t input_hz, std::uint32_t prescaler) {
  if (prescaler < 1u) prescaler = 1u;
  if (prescaler > 65536u) prescaler = 65536u;
  hz_ = input_hz / prescaler;
  regs::RCC().APB1ENR |= regs::kRccApb1Tim2En;
  auto& t = regs::TIM2();
  t.CR1 = 0;
  t.PSC = prescaler - 1u;
  t.ARR = 0xFFFFFFFFu;
  t.EGR = regs::kTimEgrUg;  // load PSC/ARR now
  t.CNT = 0;
  t.CR1 = regs::kTimCr1Cen;
}

std::uint32_t Tim2CycleCounter::DoNow() const { return regs::TIM2().CNT; }

}  // namespace tn::board
