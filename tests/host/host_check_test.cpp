#include "hilsim/host/host_check.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>

namespace hilsim::host {
namespace {

namespace fs = std::filesystem;

// A faked /proc, /sys and /dev: each test writes the files of the host it
// describes, nothing else exists.
class FakeHost : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("hilsim_host_" + std::to_string(getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    roots_ = {(root_ / "proc").string(), (root_ / "sys").string(), (root_ / "dev").string(), false};
  }
  void TearDown() override { fs::remove_all(root_); }

  void file(const std::string& path, const std::string& text) {
    fs::create_directories((root_ / path).parent_path());
    std::ofstream(root_ / path) << text << "\n";
  }
  void latency_request(std::int32_t us) {
    fs::create_directories(root_ / "dev");
    std::ofstream(root_ / "dev/cpu_dma_latency", std::ios::binary).write(reinterpret_cast<const char*>(&us), sizeof us);
  }
  void idle_state(int cpu, int k, const std::string& name, int latency_us, bool disabled) {
    const std::string dir = "sys/devices/system/cpu/cpu" + std::to_string(cpu) + "/cpuidle/state" + std::to_string(k);
    file(dir + "/name", name);
    file(dir + "/latency", std::to_string(latency_us));
    file(dir + "/disable", disabled ? "1" : "0");
  }
  void limits(const std::string& memlock, const std::string& rtprio, const std::string& cap_eff) {
    file("proc/self/limits",
         "Limit                     Soft Limit           Hard Limit           Units     \n"
         "Max locked memory         " + memlock + "              " + memlock + "              bytes     \n"
         "Max realtime priority     " + rtprio + "                    " + rtprio + "                    ");
    file("proc/self/status", "Name:\thilsim\nCapEff:\t" + cap_eff);
  }

  std::map<std::string, Finding> check(const std::vector<int>& cpus) {
    std::map<std::string, Finding> by_item;
    for (auto& f : check_host(cpus, roots_)) by_item.emplace(f.item, f);
    return by_item;
  }

  fs::path root_;
  HostRoots roots_;
};

// A bench PC tuned as tuned's realtime profile would: workers on isolated,
// tickless CPUs 2-3 of a PREEMPT_RT kernel.
TEST_F(FakeHost, ATunedRealTimeHostIsAllOk) {
  file("sys/devices/system/cpu/online", "0-3");
  file("proc/sys/kernel/version", "#1 SMP PREEMPT_RT Debian 6.1.0-rt");
  file("sys/kernel/realtime", "1");
  file("proc/cmdline", "BOOT_IMAGE=/vmlinuz isolcpus=domain,managed_irq,2-3 nohz_full=2-3 rcu_nocbs=2-3 quiet");
  file("sys/devices/system/cpu/isolated", "2-3");
  file("sys/devices/system/cpu/nohz_full", "2-3");
  file("proc/sys/kernel/sched_rt_runtime_us", "-1");
  file("proc/sys/kernel/sched_rt_period_us", "1000000");
  file("sys/devices/system/cpu/cpuidle/current_driver", "intel_idle");
  file("sys/devices/system/cpu/cpuidle/current_governor", "menu");
  for (int cpu : {2, 3}) {
    idle_state(cpu, 0, "POLL", 0, false);
    idle_state(cpu, 1, "C1", 2, true);
    idle_state(cpu, 2, "C6", 170, true);
    file("sys/devices/system/cpu/cpu" + std::to_string(cpu) + "/cpufreq/scaling_governor", "performance");
    file("sys/devices/system/cpu/cpu" + std::to_string(cpu) + "/topology/thread_siblings_list", std::to_string(cpu));
  }
  latency_request(2'000'000'000);
  file("proc/interrupts",
       "           CPU0       CPU1       CPU2       CPU3\n"
       "  30:       1200        300          0          0  IR-PCI-MSI 327680-edge      xhci_hcd\n"
       " LOC:       9999       9999        100        100  Local timer interrupts");
  file("proc/irq/30/smp_affinity_list", "0-1");
  file("proc/self/timerslack_ns", "50000");
  limits("unlimited", "99", "0000000000000000");
  file("proc/cpuinfo", "processor\t: 0\nflags\t\t: fpu vme de pse tsc msr sse sse2");

  const auto f = check({2, 3});
  EXPECT_EQ(f.size(), 15u);
  for (const auto& [item, finding] : f) {
    EXPECT_EQ(finding.status, Status::ok) << item << ": " << finding.detail;
    EXPECT_TRUE(finding.fix.empty()) << item;
  }
}

// A shared VM like the development machine, one worker CPU of two, no
// privileges, an SMT sibling, a slow governor and deep idle states.
TEST_F(FakeHost, AnUntunedHostGetsEachProblemNamedWithItsFix) {
  file("sys/devices/system/cpu/online", "0-3");
  file("proc/sys/kernel/version", "#1 SMP PREEMPT_DYNAMIC Debian 6.1.0");
  file("proc/cmdline", "BOOT_IMAGE=/vmlinuz quiet");
  file("sys/devices/system/cpu/isolated", "");
  file("sys/devices/system/cpu/nohz_full", "(null)");
  file("proc/sys/kernel/sched_rt_runtime_us", "950000");
  file("proc/sys/kernel/sched_rt_period_us", "1000000");
  file("sys/devices/system/cpu/cpuidle/current_driver", "haltpoll");
  file("sys/devices/system/cpu/cpuidle/current_governor_ro", "haltpoll");
  idle_state(1, 0, "POLL", 0, false);
  idle_state(1, 1, "haltpoll idle", 1, false);
  latency_request(2'000'000'000);
  file("sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "powersave");
  file("sys/devices/system/cpu/cpu1/topology/thread_siblings_list", "1,3");
  file("proc/interrupts",
       "           CPU0       CPU1       CPU2       CPU3\n"
       "  36:          0      69416          0          0  PCI-MSIX-0000:00:02.0   1-edge      virtio1-req.0\n"
       "  39:       2347          0          0          0  PCI-MSIX-0000:00:03.0   2-edge      virtio2-output.0");
  file("proc/irq/36/smp_affinity_list", "0-3");
  file("proc/irq/39/smp_affinity_list", "0-3");
  limits("8388608", "0", "0000000000000000");
  file("proc/cpuinfo", "processor\t: 0\nflags\t\t: fpu sse2 hypervisor lahf_lm");

  auto f = check({1});
  auto expect = [&](const std::string& item, Status status, const std::string& detail, const std::string& fix) {
    ASSERT_TRUE(f.count(item)) << item;
    const Finding& x = f.at(item);
    EXPECT_EQ(x.status, status) << item << ": " << x.detail;
    EXPECT_NE(x.detail.find(detail), std::string::npos) << item << ": " << x.detail;
    EXPECT_NE(x.fix.find(fix), std::string::npos) << item << ": " << x.fix;
  };
  expect("worker CPUs", Status::ok, "1 of online 0-3", "");
  expect("virtual machine", Status::warn, "hypervisor", "bare metal");
  expect("kernel preemption", Status::warn, "not PREEMPT_RT", "preempt=full");
  expect("isolated CPUs", Status::warn, "CPU 1 is not in isolcpus", "isolcpus=domain,managed_irq,1");
  expect("tickless CPUs", Status::warn, "not in nohz_full", "nohz_full=1");
  expect("RCU callbacks", Status::warn, "not in rcu_nocbs", "rcu_nocbs=1");
  expect("real-time throttling", Status::warn, "950000 of 1000000", "sysctl -w kernel.sched_rt_runtime_us=-1");
  expect("idle states", Status::warn, "haltpoll idle (exit 1 us)", "executive.cpu_latency_us");
  expect("PM QoS CPU latency", Status::ok, "no request held now", "");
  expect("frequency governor", Status::warn, "powersave", "cpupower -c 1 frequency-set -g performance");
  expect("SMT siblings", Status::warn, "CPU 1 with CPU 3", "cpu3/online");
  expect("IRQ affinity", Status::warn, "36 (virtio1-req.0, 69416 so far)", "irqaffinity=0,2-3");
  expect("RLIMIT_MEMLOCK", Status::warn, "8192 KiB", "memlock unlimited");
  expect("RLIMIT_RTPRIO", Status::fail, "SCHED_FIFO is refused", "rtprio 95");
  // IRQ 39 never reached CPU 1: not listed.
  EXPECT_EQ(f.at("IRQ affinity").detail.find("virtio2-output"), std::string::npos);

  // A held request deep enough takes the idle states off the list of problems.
  latency_request(0);
  f = check({1});
  expect("idle states", Status::ok, "held off now by a PM QoS request of 0 us", "");
  expect("PM QoS CPU latency", Status::ok, "a request of 0 us is held now", "");
  // A CPU that is not there fails, naming the ones that are.
  f = check({1, 7});
  expect("worker CPUs", Status::fail, "CPU 7 is not online (online: 0-3)", "choose CPUs among 0-3");
  f = check({1, 6, 7});
  expect("worker CPUs", Status::fail, "CPUs 6-7 are not online (online: 0-3)", "choose CPUs among 0-3");
  // Capabilities lift the limits.
  limits("8388608", "0", "0000000000804000");  // CAP_IPC_LOCK, CAP_SYS_NICE
  f = check({1});
  expect("RLIMIT_MEMLOCK", Status::ok, "CAP_IPC_LOCK", "");
  expect("RLIMIT_RTPRIO", Status::ok, "CAP_SYS_NICE", "");
}

// Files that are empty, odd or missing never stop the check: each item it
// cannot read says so, and the others are still checked.
TEST_F(FakeHost, EmptyOrOddFilesAreReportedNotFatal) {
  file("sys/devices/system/cpu/online", "");
  file("proc/sys/kernel/sched_rt_runtime_us", "");
  file("proc/sys/kernel/sched_rt_period_us", "x");
  file("proc/cmdline", "rcu_nocbs=1-7:2/4 isolcpus=");
  idle_state(1, 0, "C1", 0, false);
  file("sys/devices/system/cpu/cpu1/cpuidle/state0/latency", "");
  file("sys/devices/system/cpu/cpu1/topology/thread_siblings_list", "");
  file("proc/interrupts", "           CPUx       CPU\n  36:   x  y  virtio\n");
  file("proc/irq/36/smp_affinity_list", "");
  file("proc/self/status", "CapEff:");
  file("proc/self/limits", "Max locked memory         lots");
  std::map<std::string, Finding> f;
  ASSERT_NO_THROW(f = check({1}));
  EXPECT_EQ(f.at("online CPUs").status, Status::warn);
  EXPECT_NE(f.at("online CPUs").detail.find("cannot read"), std::string::npos);
  EXPECT_EQ(f.at("real-time throttling").status, Status::warn);
  EXPECT_NE(f.at("real-time throttling").detail.find("cannot read"), std::string::npos);
  EXPECT_EQ(f.at("RCU callbacks").status, Status::ok) << f.at("RCU callbacks").detail;  // 1 is in 1-7
  EXPECT_EQ(f.at("RLIMIT_RTPRIO").status, Status::fail);  // nothing readable grants it
  EXPECT_NO_THROW(check({}));
}

TEST(CpuList, ParsesAndFormatsKernelCpuLists) {
  EXPECT_EQ(parse_cpu_list("0-2,5"), (std::vector<int>{0, 1, 2, 5}));
  EXPECT_EQ(parse_cpu_list("3,1,1"), (std::vector<int>{1, 3}));
  EXPECT_EQ(format_cpu_list({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
  EXPECT_EQ(format_cpu_list({}), "none");
  for (const char* bad : {"", "a", "1-", "3-1", "1,,2", "-1", "1x"}) EXPECT_THROW(parse_cpu_list(bad), std::invalid_argument) << bad;
}

// This host, whatever it has: every item is there, and what the check says
// of throttling is what the kernel says.
TEST(CheckHost, ThisHostGetsEveryItem) {
  const auto f = check_host({});
  EXPECT_EQ(f.size(), 16u);  // with the SCHED_FIFO probe
  std::ifstream rt("/proc/sys/kernel/sched_rt_runtime_us");
  std::string runtime;
  rt >> runtime;
  for (const auto& x : f)
    if (x.item == "real-time throttling" && runtime != "-1") {
      EXPECT_NE(x.detail.find("= " + runtime + " of"), std::string::npos) << x.detail;
    }
}

}  // namespace
}  // namespace hilsim::host
