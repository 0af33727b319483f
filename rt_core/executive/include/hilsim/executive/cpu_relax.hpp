// Polling loops between threads of the executive: the pause that tells
// the CPU this is a spin-wait (less power, no memory-order stall on exit,
// the SMT sibling gets the pipeline), and the wait that spins first, then
// yields.
#pragma once

#include <sched.h>

namespace hilsim::executive {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Polls `done()` until it is true. Spins first (the other thread is on
// another core and normally a few microseconds away), then yields so that
// threads sharing a CPU still make progress.
template <class Done>
void spin_then_yield_until(Done&& done) {
  for (unsigned spins = 0; !done(); ++spins) {
    if (spins < 2000) cpu_relax();
    else sched_yield();
  }
}

}  // namespace hilsim::executive
