// Real-time set-up of the calling thread and the facts of the machine that
// a deadline report must state. Nothing here runs in the periodic path.
#pragma once

#include <string>
#include <vector>

namespace hilsim::executive {

struct RtRequest {
  int core = -1;      // CPU to pin to; -1 leaves affinity alone
  int priority = 80;  // SCHED_FIFO priority; 0 asks for SCHED_OTHER
  bool lock_memory = true;
};

// What the thread actually got; `warnings` says what was refused and why.
struct RtObtained {
  int core = -1;
  std::string policy = "SCHED_OTHER";
  int priority = 0;
  bool memory_locked = false;
  std::vector<std::string> warnings;
};

// Pins, raises the policy and locks memory as far as permitted, and touches
// `stack_bytes` of stack so that the periodic path takes no page faults.
// Falls back (never fails) and records each refusal in `warnings`.
RtObtained make_current_thread_realtime(const RtRequest& request,
                                        std::size_t stack_bytes = 256 * 1024);

struct MachineContext {
  std::string kernel_release;
  std::string cpu_model;
  int online_cpus = 0;
  std::string isolated_cpus;      // /sys/devices/system/cpu/isolated, "" if none
  long rt_runtime_us = -1;        // /proc/sys/kernel/sched_rt_runtime_us
  long rt_period_us = -1;
  bool preempt_rt = false;        // /sys/kernel/realtime == 1
};
MachineContext read_machine_context();

// The CPUs this process may run on (its affinity mask: under `taskset -c 2,3`
// those two, whatever the machine has), and how many.
std::vector<int> usable_cpus();
int usable_cpu_count();
// Why a thread of this process cannot be pinned to `cpu`, for a config error
// ("" when it can, or for -1: no pinning).
std::string unusable_cpu_reason(int cpu);

// What a PM QoS CPU latency request obtained.
struct CpuLatencyObtained {
  int requested_us = -1;  // -1: none asked for
  bool held = false;
  std::string warning;    // why it was refused, and what to do
};

// Holds a PM QoS CPU latency request for as long as it lives: while the
// file descriptor of /dev/cpu_dma_latency stays open with a value written,
// the kernel keeps every CPU out of idle states whose exit latency exceeds
// it (cyclictest does the same for its whole run). Refusal is not an
// error: it is recorded in obtained().warning. The descriptor is
// close-on-exec, so no process this one starts inherits the request.
class CpuLatencyRequest {
 public:
  explicit CpuLatencyRequest(int max_latency_us, const std::string& device = "/dev/cpu_dma_latency");
  ~CpuLatencyRequest();
  CpuLatencyRequest(const CpuLatencyRequest&) = delete;
  CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;

  const CpuLatencyObtained& obtained() const { return obtained_; }

 private:
  int fd_ = -1;
  CpuLatencyObtained obtained_;
};

}  // namespace hilsim::executive
