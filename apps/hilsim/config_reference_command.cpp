// hilsim config-reference: every configuration key, the core's and each run
// plugin's, printed from their declarations (docs/configuration.md holds it).
#include <iostream>

#include "command.hpp"
#include "hilsim/config/run_config.hpp"
#include "plugins.hpp"

namespace hilsim::app {

namespace {

const Registration config_reference_command{
    {6, "config-reference", "every configuration key with its type, default and meaning (docs/configuration.md)",
     [](CLI::App&) -> Action {
       return [] {
         std::vector<const config::KeyTable*> tables = config::core_keys();
         const auto setups = plugin_setups();
         for (const auto& s : setups) tables.push_back(&s->keys());
         config::print_reference(std::cout, tables);
         return 0;
       };
     }}};

}  // namespace

}  // namespace hilsim::app
