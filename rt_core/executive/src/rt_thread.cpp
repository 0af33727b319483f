#include "hilsim/executive/rt_thread.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/mman.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hilsim::executive {

namespace {

std::string errno_text(const char* call, int err) {
  return std::string(call) + ": " + std::strerror(err);
}

// Writes each page of a stack buffer so the kernel maps it now, not at the
// first deep call inside the periodic path.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  volatile char* buf = static_cast<volatile char*>(__builtin_alloca(bytes));
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) buf[i] = 0;
}

std::string read_first_line(const char* path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}

}  // namespace

RtObtained make_current_thread_realtime(const RtRequest& req, std::size_t stack_bytes) {
  RtObtained got;
  if (req.core >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(req.core, &set);
    if (int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set); err == 0) {
      got.core = req.core;
    } else {
      got.warnings.push_back("pinning to CPU " + std::to_string(req.core) +
                             " refused (" + errno_text("pthread_setaffinity_np", err) + ")");
    }
  }
  if (req.priority > 0) {
    sched_param sp{};
    sp.sched_priority = req.priority;
    if (int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); err == 0) {
      got.policy = "SCHED_FIFO";
      got.priority = req.priority;
    } else {
      got.warnings.push_back("SCHED_FIFO priority " + std::to_string(req.priority) +
                             " refused (" + errno_text("pthread_setschedparam", err) +
                             "); running SCHED_OTHER: deadlines will be looser");
    }
  }
  if (req.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      got.memory_locked = true;
    } else {
      got.warnings.push_back("memory not locked (" + errno_text("mlockall", errno) +
                             "): page faults may delay steps");
    }
  }
  // A SCHED_OTHER sleep may otherwise end up to the slack (50 us) late;
  // the kernel gives SCHED_FIFO sleeps none.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  prefault_stack(stack_bytes);
  return got;
}

MachineContext read_machine_context() {
  MachineContext m;
  utsname u{};
  if (uname(&u) == 0) m.kernel_release = u.release;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      m.cpu_model = line.substr(line.find(':') + 2);
      break;
    }
  }
  m.online_cpus = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  m.isolated_cpus = read_first_line("/sys/devices/system/cpu/isolated");
  std::string rt = read_first_line("/proc/sys/kernel/sched_rt_runtime_us");
  if (!rt.empty()) m.rt_runtime_us = std::stol(rt);
  std::string per = read_first_line("/proc/sys/kernel/sched_rt_period_us");
  if (!per.empty()) m.rt_period_us = std::stol(per);
  m.preempt_rt = read_first_line("/sys/kernel/realtime") == "1";
  return m;
}

std::vector<int> usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return {0};
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  return cpus;
}

int usable_cpu_count() { return static_cast<int>(usable_cpus().size()); }

std::string unusable_cpu_reason(int cpu) {
  const std::vector<int> usable = usable_cpus();
  if (cpu < 0 || std::find(usable.begin(), usable.end(), cpu) != usable.end()) return "";
  std::string names;
  for (int c : usable) names += (names.empty() ? "" : ", ") + std::to_string(c);
  return "CPU " + std::to_string(cpu) + " does not exist here or is outside this process's affinity (it may use CPUs " +
         names + "; or -1 for no pinning)";
}

CpuLatencyRequest::CpuLatencyRequest(int max_latency_us, const std::string& device) {
  obtained_.requested_us = max_latency_us;
  if (max_latency_us < 0) return;
  auto refused = [&](const char* call, int err) {
    obtained_.warning = "CPU latency request of " + std::to_string(max_latency_us) + " us refused (" +
                        errno_text((std::string(call) + " " + device).c_str(), err) +
                        "): idle states may add their exit latency to every wake-up; " +
                        (err == EACCES || err == EPERM ? "run as root or give this user write access to " + device
                                                       : std::string("this kernel may offer no PM QoS device")) +
                        ", or set executive.cpu_latency_us: -1 to run without it";
  };
  fd_ = open(device.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) {
    refused("open", errno);
    return;
  }
  // The kernel takes a binary s32; the request lasts while fd_ is open.
  const std::int32_t value = max_latency_us;
  const ssize_t n = write(fd_, &value, sizeof value);
  if (n != static_cast<ssize_t>(sizeof value)) {
    refused("write", n < 0 ? errno : EIO);
    close(fd_);
    fd_ = -1;
    return;
  }
  obtained_.held = true;
}

CpuLatencyRequest::~CpuLatencyRequest() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace hilsim::executive
