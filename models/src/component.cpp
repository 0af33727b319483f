#include "hilsim/models/component.hpp"

namespace hilsim::models {

namespace {
Port make_port(const PortSpec& s, std::string_view suffix = {}) {
  return {std::string(s.name).append(suffix), std::string(s.unit), std::string(s.integral), s.nominal, s.start, s.held};
}
}  // namespace

std::vector<Port> make_ports(std::span<const PortSpec> fixed, std::span<const PortSpec> repeated,
                             std::size_t times) {
  std::vector<Port> ports;
  ports.reserve(fixed.size() + repeated.size() * times);
  for (const PortSpec& s : fixed) ports.push_back(make_port(s));
  for (std::size_t k = 1; k <= times; ++k) {
    const std::string suffix = "_" + std::to_string(k);
    for (const PortSpec& s : repeated) ports.push_back(make_port(s, suffix));
  }
  return ports;
}

}  // namespace hilsim::models
