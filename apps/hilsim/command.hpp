// hilsim's subcommands. Each command's file defines one and registers it
// (a static Registration), so that main() names none of them: it makes the
// command line from commands(), parses it and runs the command given.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace hilsim::app {

// What a parsed command does: its exit code. Errors are thrown
// (hilsim::Error); main() turns them into exit codes in one place.
using Action = std::function<int()>;

struct Command {
  int order = 0;  // its place in `hilsim --help` and in the list of commands
  std::string name, description;
  // Adds the command's options to `cli`, bound to state the returned action
  // keeps, and returns what runs once the command line is parsed.
  std::function<Action(CLI::App& cli)> define;
};

// Every registered command, by order.
std::vector<const Command*> commands();

struct Registration {
  explicit Registration(Command command);
};

// A number of seconds above 0, said in those words (CLI11's range text prints DBL_MAX).
const CLI::Validator& seconds();

}  // namespace hilsim::app
