// hilsim: the command-line entry point. The commands register themselves
// (command.hpp; one file each), and this is the one place where errors
// become exit codes: 0 the command did its work (a run completed, or ended
// by its model), 1 a run ended early (solver failure, stopped), 2 bad usage,
// configuration or input, 3 the environment cannot do it (no SocketCAN, an
// unwritable output).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/models/error.hpp"

#ifndef HILSIM_VERSION
#define HILSIM_VERSION "unknown"
#endif

namespace {

using namespace hilsim;

// Each kind of hilsim::Error with its exit code and the first words of its message.
struct Said {
  int exit_code;
  const char* prefix;
};

Said said(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::configuration: return {2, "configuration error: "};
    case ErrorKind::input: return {2, ""};
    case ErrorKind::environment: return {3, ""};
  }
  return {1, "error: "};
}

int exit_code_of(const app::Action& action) {
  try {
    return action();
  } catch (const Error& e) {
    const Said s = said(e.kind());
    std::cerr << "hilsim: " << s.prefix << e.what() << "\n";
    return s.exit_code;
  } catch (const std::exception& e) {
    // Anything not foreseen still reaches the user as one line, not a trace.
    std::cerr << "hilsim: error: " << e.what() << "\n";
    return 1;
  }
}

// After a parse error: each option the parsed command does not have, with the closest one it has.
void offer_closest_options(const CLI::App& app) {
  for (const CLI::App* c : app.get_subcommands()) {
    std::vector<std::string> options;
    for (const CLI::Option* o : c->get_options())
      for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
    for (const std::string& extra : c->remaining()) {
      const std::string name = extra.substr(0, extra.find('='));
      if (name.rfind("--", 0) != 0) continue;
      if (const std::string hint = did_you_mean(name, options); !hint.empty())
        std::cerr << "hilsim " << c->get_name() << ": no option " << name << hint << "\n";
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"hilsim: real-time partitioned engine simulator"};
  cli.set_version_flag("--version", std::string("hilsim ") + HILSIM_VERSION);
  cli.require_subcommand(1);
  std::vector<std::pair<CLI::App*, app::Action>> defined;
  std::vector<std::string> names;
  for (const app::Command* c : app::commands()) {
    CLI::App* sub = cli.add_subcommand(c->name, c->description);
    defined.emplace_back(sub, c->define(*sub));
    names.push_back(c->name);
  }
  // An unknown command: said with the closest name (CLI11 would only say that one is required).
  if (argc > 1 && argv[1][0] != '-' && std::find(names.begin(), names.end(), argv[1]) == names.end()) {
    std::cerr << "hilsim: '" << argv[1] << "' is not a command" << did_you_mean(argv[1], names)
              << "; the commands: " << config::join(names) << " (hilsim --help)\n";
    return 2;
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    cli.exit(e);
    offer_closest_options(cli);
    return 2;
  }
  for (auto& [sub, action] : defined)
    if (sub->parsed()) return exit_code_of(action);
  return 2;  // require_subcommand(1) makes this unreachable
}
