// hilsim check-host: what decides real-time quality on this host, each item
// OK, WARN or FAIL with its fix; exit 1 if any FAILs.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "hilsim/host/host_check.hpp"

namespace hilsim::app {

namespace {

int check_host(const std::string& cpu_list) {
  std::vector<int> cpus;
  try {
    if (!cpu_list.empty()) cpus = host::parse_cpu_list(cpu_list);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hilsim check-host: --cpus " << e.what() << "\n";
    return 2;
  }
  const auto findings = host::check_host(cpus);
  std::cout << "hilsim check-host: what decides real-time quality here (for the CPUs that carry workers)\n";
  host::print_findings(std::cout, findings);
  const host::Counts n = host::count(findings);
  std::cout << n.ok << " OK, " << n.warn << " WARN, " << n.fail << " FAIL\n";
  return n.fail ? 1 : 0;
}

const Registration check_host_command{
    {2, "check-host",
     "what decides real-time quality on this host: each item OK, WARN or FAIL with its fix; exit 1 if any FAILs",
     [](CLI::App& cli) -> Action {
       auto cpus = std::make_shared<std::string>();
       cli.add_option("--cpus", *cpus, "the CPUs that will carry workers, e.g. 0,1 or 2-3 (default: all online)");
       return [cpus] { return check_host(*cpus); };
     }}};

}  // namespace

}  // namespace hilsim::app
