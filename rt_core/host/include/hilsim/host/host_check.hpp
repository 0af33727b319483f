// What decides real-time quality on this host, checked and explained (after
// tuned's realtime profiles and rteval): kernel preemption, isolated CPUs,
// real-time throttling, idle states and PM QoS, the frequency governor, SMT
// siblings and IRQ affinity of the worker CPUs, timer slack, the limits and
// capabilities behind SCHED_FIFO and mlockall. Every finding reads files
// under /proc, /sys and /dev (the roots can be moved, for tests), says OK,
// WARN or FAIL, and names the kernel parameter or command that fixes it.
// Nothing here runs in the periodic path.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace hilsim::host {

enum class Status { ok, warn, fail };
// "OK", "WARN", "FAIL"
const char* to_string(Status status);

struct Finding {
  std::string item;    // what was checked: "kernel preemption"
  Status status;
  std::string detail;  // what was found, and why it matters
  std::string fix;     // the parameter or command that fixes it ("" when OK)
};

struct HostRoots {
  std::string proc = "/proc", sys = "/sys", dev = "/dev";
  bool probe_scheduler = true;  // also try SCHED_FIFO on a helper thread (off for a faked tree)
};

// The CPUs that will carry workers (empty: every online CPU); the roots to
// read. Throws std::invalid_argument for a CPU list that cannot be parsed.
std::vector<Finding> check_host(const std::vector<int>& cpus, const HostRoots& roots = {});

// "0-3,5" -> {0, 1, 2, 3, 5}; throws std::invalid_argument naming the text.
std::vector<int> parse_cpu_list(const std::string& text);
// {0, 1, 2, 5} -> "0-2,5"
std::string format_cpu_list(const std::vector<int>& cpus);

struct Counts {
  std::size_t ok = 0, warn = 0, fail = 0;
};
Counts count(const std::vector<Finding>& findings);

// One line per finding, its fix indented below it.
void print_findings(std::ostream& out, const std::vector<Finding>& findings);
// [{item, status, detail, fix}]
nlohmann::json to_json(const std::vector<Finding>& findings);

}  // namespace hilsim::host
