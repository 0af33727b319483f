#include "hilsim/host/host_check.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace hilsim::host {

namespace {

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) return std::nullopt;
  std::stringstream s;
  s << f.rdbuf();
  std::string text = s.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// The whole of `text` as an integer; nullopt for anything else (an empty
// or odd file must not stop the check).
std::optional<long long> to_number(const std::string& text, int base = 10) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used, base);
    if (used == text.size()) return v;
  } catch (const std::logic_error&) {
  }
  return std::nullopt;
}

std::optional<std::vector<int>> cpu_list_or_none(const std::string& text) {
  try {
    return parse_cpu_list(text);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

std::string cpu_dir(const HostRoots& r, int cpu) { return r.sys + "/devices/system/cpu/cpu" + std::to_string(cpu); }

// The value of `name=` on the kernel command line, if given.
std::optional<std::string> boot_parameter(const std::string& cmdline, const std::string& name) {
  std::istringstream words(cmdline);
  for (std::string w; words >> w;)
    if (w.rfind(name + "=", 0) == 0) return w.substr(name.size() + 1);
  return std::nullopt;
}

// The CPU list of isolcpus=/nohz_full=/rcu_nocbs=, whose value may start
// with flags ("domain,managed_irq,2-3") and whose ranges may carry a group
// stride ("1-7:2/4", read here as the whole range).
std::vector<int> cpus_of_parameter(const std::string& value) {
  std::string list;
  std::istringstream parts(value);
  for (std::string p; std::getline(parts, p, ',');)
    if (!p.empty() && std::isdigit(static_cast<unsigned char>(p[0])))
      list += (list.empty() ? "" : ",") + p.substr(0, p.find(':'));
  return cpu_list_or_none(list).value_or(std::vector<int>{});
}

std::vector<int> missing_from(const std::vector<int>& cpus, const std::vector<int>& set) {
  std::vector<int> out;
  for (int c : cpus)
    if (std::find(set.begin(), set.end(), c) == set.end()) out.push_back(c);
  return out;
}

// A field of /proc/self/limits: the soft limit, "unlimited" as -1.
std::optional<long long> soft_limit(const HostRoots& r, const std::string& name) {
  std::ifstream f(r.proc + "/self/limits");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind(name, 0) != 0) continue;
    std::istringstream rest(line.substr(name.size()));
    std::string soft;
    rest >> soft;
    if (soft == "unlimited") return -1;
    return to_number(soft);
  }
  return std::nullopt;
}

bool has_capability(const HostRoots& r, int cap) {
  std::ifstream f(r.proc + "/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("CapEff:", 0) == 0) {
      std::string hex = line.substr(7);
      hex.erase(0, hex.find_first_not_of(" \t"));
      const auto bits = to_number(hex, 16);
      return bits && ((static_cast<std::uint64_t>(*bits) >> cap) & 1u);
    }
  return false;
}

constexpr int kCapIpcLock = 14, kCapSysNice = 23;  // linux/capability.h
constexpr std::int32_t kNoLatencyRequest = 2'000'000'000;  // PM_QOS_CPU_LATENCY_DEFAULT_VALUE, us

struct IdleState {
  int cpu;
  std::string name;
  long exit_latency_us;
};

// The enabled idle states deeper than polling on the worker CPUs.
std::vector<IdleState> deep_idle_states(const HostRoots& r, const std::vector<int>& cpus) {
  std::vector<IdleState> out;
  for (int cpu : cpus) {
    for (int k = 0;; ++k) {
      const std::string dir = cpu_dir(r, cpu) + "/cpuidle/state" + std::to_string(k);
      auto name = read_text(dir + "/name");
      if (!name) break;
      if (read_text(dir + "/disable").value_or("0") == "1" || *name == "POLL") continue;
      out.push_back({cpu, *name, static_cast<long>(to_number(read_text(dir + "/latency").value_or("")).value_or(0))});
    }
  }
  return out;
}

Finding preemption(const HostRoots& r) {
  const std::string version = read_text(r.proc + "/sys/kernel/version").value_or("?");
  if (read_text(r.sys + "/kernel/realtime").value_or("0") == "1" || version.find("PREEMPT_RT") != std::string::npos)
    return {"kernel preemption", Status::ok, "PREEMPT_RT (" + version + ")", ""};
  const bool dynamic = version.find("PREEMPT_DYNAMIC") != std::string::npos;
  return {"kernel preemption", Status::warn,
          "not PREEMPT_RT (" + version + "): the kernel can hold a CPU in a non-preemptible section for "
          "milliseconds, so no deadline is guaranteed; the measured figures hold for what was measured",
          std::string("boot a PREEMPT_RT kernel (Debian: apt-get install linux-image-rt-amd64)") +
              (dynamic ? "; until then, kernel parameter preempt=full" : "")};
}

Finding cpu_set_from_boot(const std::vector<int>& cpus, std::size_t online, const std::string& cmdline,
                          const char* item, const char* param, const std::vector<int>& in_effect,
                          const std::string& why, const std::string& fix_flags) {
  const std::vector<int> missing = missing_from(cpus, in_effect);
  const std::string given = boot_parameter(cmdline, param).value_or("");
  if (missing.empty())
    return {item, Status::ok, "worker CPUs " + format_cpu_list(cpus) + " are in " + param + " (" +
                                  format_cpu_list(in_effect) + ")", ""};
  return {item, Status::warn,
          (missing.size() == 1 ? "CPU " + format_cpu_list(missing) + " is" : "CPUs " + format_cpu_list(missing) + " are") +
              " not in " + param +
              (given.empty() ? std::string(" (not on the kernel command line)") : " (" + given + ")") + ": " + why,
          std::string("kernel command line: ") + param + "=" + fix_flags + format_cpu_list(cpus) +
              (cpus.size() >= online ? "; but with a worker on every online CPU none can be set apart: leave one "
                                       "CPU for the system and give the parameter the others"
                                     : "")};
}

Finding throttling(const HostRoots& r) {
  const auto runtime = read_text(r.proc + "/sys/kernel/sched_rt_runtime_us");
  const auto period = read_text(r.proc + "/sys/kernel/sched_rt_period_us");
  const auto rt_or = runtime ? to_number(*runtime) : std::nullopt, per_or = period ? to_number(*period) : std::nullopt;
  if (!rt_or || !per_or)
    return {"real-time throttling", Status::warn,
            "cannot read kernel.sched_rt_runtime_us and sched_rt_period_us ('" + runtime.value_or("missing") + "', '" +
                period.value_or("missing") + "')",
            "check /proc/sys/kernel/sched_rt_runtime_us"};
  const long long rt = *rt_or, per = *per_or;
  if (rt < 0)
    return {"real-time throttling", Status::ok,
            "off (kernel.sched_rt_runtime_us = -1): a polling worker keeps its CPU; keep one CPU without a worker "
            "for the system",
            ""};
  std::ostringstream d;
  d << "kernel.sched_rt_runtime_us = " << rt << " of " << per << ": SCHED_FIFO threads get at most that share of "
    << "each CPU, so a polling worker (executive.pacing: spin, or hybrid with a margin as long as the period) is "
    << "stopped for " << (per - rt) / 1000 << " ms of every " << per / 1000 << " ms; sleeping workers are not "
    << "affected unless a step never ends";
  return {"real-time throttling", Status::warn, d.str(),
          "for polling runs: sysctl -w kernel.sched_rt_runtime_us=-1 (and keep one CPU without a worker)"};
}

Finding idle_states(const HostRoots& r, const std::vector<int>& cpus, std::optional<std::int32_t> qos_us) {
  const std::string driver = read_text(r.sys + "/devices/system/cpu/cpuidle/current_driver").value_or("none");
  const std::string governor = read_text(r.sys + "/devices/system/cpu/cpuidle/current_governor")
                                   .value_or(read_text(r.sys + "/devices/system/cpu/cpuidle/current_governor_ro")
                                                 .value_or("none"));
  const auto deep = deep_idle_states(r, cpus);
  std::ostringstream d;
  d << "driver " << driver << ", governor " << governor;
  if (deep.empty()) {
    d << ": the worker CPUs have no idle state deeper than polling";
    return {"idle states", Status::ok, d.str(), ""};
  }
  long shallowest = deep.front().exit_latency_us;
  d << "; enabled on the worker CPUs:";
  std::vector<std::string> seen;
  for (const auto& s : deep) {
    shallowest = std::min(shallowest, s.exit_latency_us);
    const std::string one = s.name + " (exit " + std::to_string(s.exit_latency_us) + " us)";
    if (std::find(seen.begin(), seen.end(), one) == seen.end()) seen.push_back(one);
  }
  for (std::size_t i = 0; i < seen.size(); ++i) d << (i ? ", " : " ") << seen[i];
  const char* vm_note = driver == "haltpoll" ? " (haltpoll: a virtual machine, where an idle vCPU is halted to the "
                                               "hypervisor and waking it costs far more than that)"
                                             : "";
  if (qos_us && *qos_us < shallowest) {
    d << vm_note << "; held off now by a PM QoS request of " << *qos_us << " us";
    return {"idle states", Status::ok, d.str(), ""};
  }
  d << ": each wake-up from them adds its exit latency" << vm_note;
  return {"idle states", Status::warn, d.str(),
          "hilsim holds them off for its real-time runs (executive.cpu_latency_us, default 0); for the whole machine: "
          "kernel parameter idle=poll, or processor.max_cstate=1 intel_idle.max_cstate=0, or `cpupower idle-set -D 0`"};
}

Finding qos_request(std::optional<std::int32_t> qos_us, const std::string& dev, const std::string& error) {
  if (!qos_us)
    return {"PM QoS CPU latency", Status::warn, "cannot read " + dev + " (" + error + ")",
            "run as root, or check that the kernel has CONFIG_PM (the device is /dev/cpu_dma_latency)"};
  if (*qos_us >= kNoLatencyRequest)
    return {"PM QoS CPU latency", Status::ok,
            "no request held now; a hilsim real-time run holds executive.cpu_latency_us (default 0 us) while it runs, "
            "as cyclictest does",
            ""};
  return {"PM QoS CPU latency", Status::ok, "a request of " + std::to_string(*qos_us) + " us is held now", ""};
}

Finding frequency(const HostRoots& r, const std::vector<int>& cpus) {
  std::vector<int> slow, none;
  std::string governors;
  for (int cpu : cpus) {
    const auto g = read_text(cpu_dir(r, cpu) + "/cpufreq/scaling_governor");
    if (!g) none.push_back(cpu);
    else if (*g != "performance") {
      slow.push_back(cpu);
      if (governors.find(*g) == std::string::npos) governors += (governors.empty() ? "" : ", ") + *g;
    }
  }
  if (!slow.empty())
    return {"frequency governor", Status::warn,
            "CPUs " + format_cpu_list(slow) + " run the " + governors +
                " governor: the clock drops while a worker sleeps and each step starts slow",
            "cpupower -c " + format_cpu_list(slow) + " frequency-set -g performance"};
  if (none.size() == cpus.size())
    return {"frequency governor", Status::ok,
            "no cpufreq driver: the frequency is set by the firmware or the hypervisor, nothing to tune here", ""};
  return {"frequency governor", Status::ok, "performance on the worker CPUs", ""};
}

Finding smt(const HostRoots& r, const std::vector<int>& cpus) {
  std::vector<std::string> shared;
  std::vector<int> siblings;
  for (int cpu : cpus) {
    const auto list = read_text(cpu_dir(r, cpu) + "/topology/thread_siblings_list");
    if (!list) continue;
    for (int s : cpu_list_or_none(*list).value_or(std::vector<int>{}))
      if (s != cpu) {
        shared.push_back("CPU " + std::to_string(cpu) + " with CPU " + std::to_string(s) +
                         (std::find(cpus.begin(), cpus.end(), s) != cpus.end() ? " (also a worker's)" : ""));
        siblings.push_back(s);
      }
  }
  if (shared.empty()) return {"SMT siblings", Status::ok, "no worker CPU shares its core", ""};
  std::string offline;
  for (int c : siblings)
    offline += (offline.empty() ? "" : "; ") + std::string("echo 0 > /sys/devices/system/cpu/cpu") + std::to_string(c) + "/online";
  std::string d = "worker CPUs share a core: ";
  for (std::size_t i = 0; i < shared.size(); ++i) d += (i ? ", " : "") + shared[i];
  return {"SMT siblings", Status::warn, d + ": the sibling's work slows each step",
          "keep the siblings idle (isolate them too), take them offline (" + offline + "), or boot with nosmt"};
}

Finding irqs(const HostRoots& r, const std::vector<int>& cpus, const std::vector<int>& online) {
  // Names and per-CPU counts from /proc/interrupts, affinity from /proc/irq/N.
  std::ifstream f(r.proc + "/interrupts");
  std::string header;
  std::getline(f, header);
  std::vector<int> columns;  // CPU number of each count column
  {
    std::istringstream h(header);
    for (std::string c; h >> c;)
      columns.push_back(c.rfind("CPU", 0) == 0 ? static_cast<int>(to_number(c.substr(3)).value_or(-1)) : -1);
  }
  std::vector<std::string> hits;
  for (std::string line; std::getline(f, line);) {
    std::istringstream row(line);
    std::string label;
    row >> label;
    if (label.empty() || !std::isdigit(static_cast<unsigned char>(label[0]))) continue;
    const std::string irq = label.substr(0, label.size() - 1);
    const auto affinity = read_text(r.proc + "/irq/" + irq + "/smp_affinity_list");
    if (!affinity) continue;
    const auto aff_or = cpu_list_or_none(*affinity);
    if (!aff_or) continue;
    const std::vector<int>& aff = *aff_or;
    std::uint64_t on_workers = 0;
    for (int c : columns) {
      std::uint64_t n = 0;
      if (!(row >> n)) break;
      if (std::find(cpus.begin(), cpus.end(), c) != cpus.end()) on_workers += n;
    }
    std::string name, word;
    while (row >> word) name = word;  // the last word: the device
    if (missing_from(cpus, aff).size() < cpus.size() && on_workers > 0)
      hits.push_back(irq + " (" + name + ", " + std::to_string(on_workers) + " so far)");
  }
  if (hits.empty()) return {"IRQ affinity", Status::ok, "no device interrupt has reached a worker CPU", ""};
  std::string d = std::to_string(hits.size()) + " device interrupts are delivered to worker CPUs " +
                  format_cpu_list(cpus) + ": ";
  for (std::size_t i = 0; i < hits.size() && i < 6; ++i) d += (i ? ", " : "") + hits[i];
  if (hits.size() > 6) d += ", ...";
  const std::vector<int> others = missing_from(online, cpus);
  if (others.empty())
    return {"IRQ affinity", Status::warn, d + "; every online CPU carries a worker, so there is nowhere to move them",
            "leave one CPU without a worker and move the interrupts there"};
  return {"IRQ affinity", Status::warn, d,
          "echo " + format_cpu_list(others) + " > /proc/irq/N/smp_affinity_list for each, or kernel parameter irqaffinity=" +
              format_cpu_list(others) + " (isolcpus=managed_irq,... for managed interrupts)"};
}

Finding timer_slack(const HostRoots& r) {
  const std::string slack = read_text(r.proc + "/self/timerslack_ns").value_or("?");
  return {"timer slack", Status::ok,
          slack + " ns for this process: a SCHED_OTHER sleep may end that much late; the kernel gives SCHED_FIFO "
                  "sleeps none, and hilsim's workers set theirs to 1 ns",
          ""};
}

Finding memlock(const HostRoots& r) {
  const auto limit = soft_limit(r, "Max locked memory");
  if (has_capability(r, kCapIpcLock)) return {"RLIMIT_MEMLOCK", Status::ok, "CAP_IPC_LOCK: mlockall is not limited", ""};
  if (limit && *limit < 0) return {"RLIMIT_MEMLOCK", Status::ok, "unlimited", ""};
  return {"RLIMIT_MEMLOCK", Status::warn,
          (limit ? std::to_string(*limit / 1024) + " KiB" : std::string("unknown")) +
              ": executive.lock_memory locks the process only if it fits, and an allocation beyond it then fails",
          "ulimit -l unlimited before the run, or `USER - memlock unlimited` in /etc/security/limits.d/99-hilsim.conf"};
}

Finding rtprio(const HostRoots& r) {
  const std::string fix = "run as root, `setcap cap_sys_nice,cap_ipc_lock+ep build/hilsim`, or `USER - rtprio 95` in "
                          "/etc/security/limits.d/99-hilsim.conf";
  if (has_capability(r, kCapSysNice)) return {"RLIMIT_RTPRIO", Status::ok, "CAP_SYS_NICE: any SCHED_FIFO priority", ""};
  const auto limit = soft_limit(r, "Max realtime priority");
  if (limit && (*limit < 0 || *limit >= 80))
    return {"RLIMIT_RTPRIO", Status::ok, "SCHED_FIFO allowed up to priority " + (*limit < 0 ? std::string("99") : std::to_string(*limit)), ""};
  if (limit && *limit > 0)
    return {"RLIMIT_RTPRIO", Status::warn,
            "SCHED_FIFO allowed up to priority " + std::to_string(*limit) + ", below the default executive.priority 80",
            fix + ", or set executive.priority to at most " + std::to_string(*limit)};
  return {"RLIMIT_RTPRIO", Status::fail,
          "0 and no CAP_SYS_NICE: SCHED_FIFO is refused and the workers run SCHED_OTHER, with its latencies", fix};
}

Finding fifo_permission() {
  int err = 0;
  std::thread([&err] {
    sched_param sp{};
    sp.sched_priority = 1;
    err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  }).join();
  if (err == 0) return {"SCHED_FIFO permission", Status::ok, "granted (tried at priority 1 on a helper thread)", ""};
  return {"SCHED_FIFO permission", Status::fail,
          std::string("refused (pthread_setschedparam: ") + std::strerror(err) +
              "): the workers will run SCHED_OTHER",
          "as for RLIMIT_RTPRIO; in a container also --cap-add SYS_NICE --ulimit rtprio=99, and real-time runtime "
          "for its cgroup (cpu.rt_runtime_us) where the kernel has RT group scheduling"};
}

Finding virtual_machine(const HostRoots& r) {
  std::ifstream f(r.proc + "/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("flags", 0) == 0) {
      if ((line + " ").find(" hypervisor ") == std::string::npos) break;
      return {"virtual machine", Status::warn,
              "the CPU reports a hypervisor: it schedules this machine's vCPUs, and its stalls (milliseconds on shared "
              "hosts) reach every thread, whatever is set here",
              "for a bench: bare metal, or a VM with dedicated, pinned vCPUs and the host tuned as above"};
    }
  return {"virtual machine", Status::ok, "no hypervisor reported", ""};
}

std::optional<std::int32_t> read_qos(const std::string& dev, std::string& error) {
  std::ifstream f(dev, std::ios::binary);
  std::int32_t v = 0;
  if (!f || !f.read(reinterpret_cast<char*>(&v), sizeof v)) {
    error = std::strerror(errno);
    return std::nullopt;
  }
  return v;
}

}  // namespace

const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "OK";
    case Status::warn: return "WARN";
    case Status::fail: return "FAIL";
  }
  return "?";
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::vector<int> out;
  std::istringstream parts(text);
  auto bad = [&] { return std::invalid_argument("'" + text + "': expected a CPU list such as 0,1 or 2-5"); };
  if (text.empty() || text.back() == ',') throw bad();
  for (std::string p; std::getline(parts, p, ',');) {
    if (p.empty()) throw bad();
    const auto dash = p.find('-');
    try {
      std::size_t used = 0;
      const int lo = std::stoi(p.substr(0, dash), &used);
      if (used != (dash == std::string::npos ? p.size() : dash) || lo < 0) throw bad();
      int hi = lo;
      if (dash != std::string::npos) {
        hi = std::stoi(p.substr(dash + 1), &used);
        if (used != p.size() - dash - 1 || hi < lo) throw bad();
      }
      for (int c = lo; c <= hi; ++c) out.push_back(c);
    } catch (const std::logic_error&) {
      throw bad();
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string format_cpu_list(const std::vector<int>& cpus) {
  std::string out;
  for (std::size_t i = 0; i < cpus.size();) {
    std::size_t j = i;
    while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) ++j;
    out += (out.empty() ? "" : ",") + std::to_string(cpus[i]) + (j > i ? "-" + std::to_string(cpus[j]) : "");
    i = j + 1;
  }
  return out.empty() ? "none" : out;
}

std::vector<Finding> check_host(const std::vector<int>& requested, const HostRoots& r) {
  std::vector<Finding> out;
  const std::string online_text = read_text(r.sys + "/devices/system/cpu/online").value_or("");
  const auto online_or = cpu_list_or_none(online_text);
  if (!online_or)
    out.push_back({"online CPUs", Status::warn,
                   "cannot read " + r.sys + "/devices/system/cpu/online ('" + online_text +
                       "'): the CPUs asked for are taken as online",
                   "check that /sys is mounted"});
  const std::vector<int> online = online_or ? *online_or : requested.empty() ? std::vector<int>{0} : requested;
  std::vector<int> cpus = requested.empty() ? online : requested;
  const std::vector<int> absent = missing_from(cpus, online);
  if (!absent.empty()) {
    out.push_back({"worker CPUs", Status::fail,
                   (absent.size() == 1 ? "CPU " + format_cpu_list(absent) + " is" : "CPUs " + format_cpu_list(absent) + " are") +
                       " not online (online: " + format_cpu_list(online) + ")",
                   "choose CPUs among " + format_cpu_list(online)});
    cpus = missing_from(cpus, absent);
  } else {
    out.push_back({"worker CPUs", Status::ok,
                   format_cpu_list(cpus) + " of online " + format_cpu_list(online) +
                       (requested.empty() ? " (all: no --cpus given)" : ""),
                   ""});
  }
  const std::string cmdline = read_text(r.proc + "/cmdline").value_or("");
  out.push_back(virtual_machine(r));
  out.push_back(preemption(r));
  // A CPU list file of /sys; empty (or "(null)") when the feature is off.
  auto sys_cpus = [&](const char* file) {
    const std::string t = read_text(r.sys + "/devices/system/cpu/" + file).value_or("");
    return t == "(null)" ? std::vector<int>{} : cpu_list_or_none(t).value_or(std::vector<int>{});
  };
  out.push_back(cpu_set_from_boot(cpus, online.size(), cmdline, "isolated CPUs", "isolcpus", sys_cpus("isolated"),
                                  "the scheduler puts other tasks on them", "domain,managed_irq,"));
  const std::vector<int> nohz = sys_cpus("nohz_full");
  out.push_back(cpu_set_from_boot(cpus, online.size(), cmdline, "tickless CPUs", "nohz_full", nohz,
                                  "the scheduler tick interrupts each worker every 1-4 ms", ""));
  // nohz_full implies rcu_nocbs for the same CPUs.
  std::vector<int> nocbs = cpus_of_parameter(boot_parameter(cmdline, "rcu_nocbs").value_or(""));
  nocbs.insert(nocbs.end(), nohz.begin(), nohz.end());
  std::sort(nocbs.begin(), nocbs.end());
  out.push_back(cpu_set_from_boot(cpus, online.size(), cmdline, "RCU callbacks", "rcu_nocbs", nocbs,
                                  "RCU callbacks run on them between steps", ""));
  out.push_back(throttling(r));
  std::string qos_error;
  const std::string dev = r.dev + "/cpu_dma_latency";
  const auto qos = read_qos(dev, qos_error);
  out.push_back(idle_states(r, cpus, qos && *qos < kNoLatencyRequest ? qos : std::nullopt));
  out.push_back(qos_request(qos, dev, qos_error));
  out.push_back(frequency(r, cpus));
  out.push_back(smt(r, cpus));
  out.push_back(irqs(r, cpus, online));
  out.push_back(timer_slack(r));
  out.push_back(memlock(r));
  out.push_back(rtprio(r));
  if (r.probe_scheduler) out.push_back(fifo_permission());
  return out;
}

Counts count(const std::vector<Finding>& findings) {
  Counts c;
  for (const auto& f : findings) ++(f.status == Status::ok ? c.ok : f.status == Status::warn ? c.warn : c.fail);
  return c;
}

void print_findings(std::ostream& out, const std::vector<Finding>& findings) {
  for (const auto& f : findings) {
    out << "  " << std::left << std::setw(5) << to_string(f.status) << std::setw(22) << f.item << f.detail << "\n";
    if (!f.fix.empty()) out << "  " << std::setw(27) << "" << "fix: " << f.fix << "\n";
  }
  out << std::right;
}

nlohmann::json to_json(const std::vector<Finding>& findings) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& f : findings)
    j.push_back({{"item", f.item}, {"status", to_string(f.status)}, {"detail", f.detail}, {"fix", f.fix}});
  return j;
}

}  // namespace hilsim::host
