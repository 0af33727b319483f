#include "command.hpp"

#include <algorithm>
#include <string>

namespace hilsim::app {

namespace {

// Filled by the static Registrations before main(); built on first use, so
// that the order in which the files' statics are made does not matter.
std::vector<Command>& registry() {
  static std::vector<Command> all;
  return all;
}

}  // namespace

Registration::Registration(Command command) { registry().push_back(std::move(command)); }

std::vector<const Command*> commands() {
  std::vector<const Command*> out;
  for (const Command& c : registry()) out.push_back(&c);
  std::sort(out.begin(), out.end(), [](const Command* a, const Command* b) { return a->order < b->order; });
  return out;
}

const CLI::Validator& seconds() {
  static const CLI::Validator validator(
      [](std::string& text) {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        return used == text.size() && v > 0 ? std::string() : "expected a number of seconds above 0, got '" + text + "'";
      },
      "SECONDS");
  return validator;
}

}  // namespace hilsim::app
