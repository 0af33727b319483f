// The pause in a polling loop: tells the CPU this is a spin-wait (less
// power, no memory-order stall on exit, the SMT sibling gets the pipeline).
#pragma once

namespace hilsim::executive {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace hilsim::executive
