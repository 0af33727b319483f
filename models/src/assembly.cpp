#include "hilsim/models/assembly.hpp"

#include <set>

#include "hilsim/models/diagram.hpp"

namespace hilsim::models {

std::size_t find_port(std::span<const Port> ports, std::string_view name) {
  for (std::size_t i = 0; i < ports.size(); ++i)
    if (ports[i].name == name) return i;
  return npos;
}

std::size_t Assembly::partition_index(std::string_view name) const {
  for (std::size_t i = 0; i < partitions.size(); ++i)
    if (partitions[i].name == name) return i;
  return npos;
}

Grouping one_partition_per_component(const Model& model) {
  Grouping g;
  for (const auto& c : model.components) g[std::string(c->name())] = {std::string(c->name())};
  return g;
}

Grouping single_partition(const Model& model, const std::string& name) {
  Grouping g;
  for (const auto& c : model.components) g[name].push_back(std::string(c->name()));
  return g;
}

Grouping partitioned(const Model& model) {
  return model.partitions.empty() ? one_partition_per_component(model) : model.partitions;
}

namespace {

struct PortRef {
  std::size_t component, port;
};

PortRef resolve(const Model& model, const std::string& qualified, bool output) {
  auto dot = qualified.find('.');
  std::string comp = qualified.substr(0, dot);
  std::string port = dot == std::string::npos ? "" : qualified.substr(dot + 1);
  for (std::size_t i = 0; i < model.components.size(); ++i) {
    const Subsystem& s = *model.components[i];
    if (s.name() != comp) continue;
    std::size_t j = find_port(output ? s.outputs() : s.inputs(), port);
    if (j == npos) {
      throw AssemblyError("component '" + comp + "' has no " +
                          (output ? "output" : "input") + " called '" + port + "'");
    }
    return {i, j};
  }
  throw AssemblyError("no component called '" + comp + "' (in '" + qualified + "')");
}

}  // namespace

Assembly assemble(const Model& model, const Grouping& grouping) {
  // component index -> (partition index, position inside the partition)
  std::vector<std::pair<std::size_t, std::size_t>> home(model.components.size(),
                                                        {npos, npos});
  std::vector<std::string> names;
  for (const auto& [pname, members] : grouping) {
    for (std::size_t k = 0; k < members.size(); ++k) {
      std::size_t c = npos;
      for (std::size_t i = 0; i < model.components.size(); ++i)
        if (model.components[i]->name() == members[k]) c = i;
      if (c == npos) throw AssemblyError("partition '" + pname + "': no component called '" + members[k] + "'");
      if (home[c].first != npos)
        throw AssemblyError("component '" + members[k] + "' is in two partitions");
      home[c] = {names.size(), k};
    }
    names.push_back(pname);
  }
  for (std::size_t i = 0; i < home.size(); ++i)
    if (home[i].first == npos)
      throw AssemblyError("component '" + std::string(model.components[i]->name()) +
                          "' is in no partition");

  std::vector<std::vector<Wire>> wires(names.size());
  struct CrossLink { PortRef from, to; bool sample; };
  std::vector<CrossLink> cross;
  std::set<std::pair<std::size_t, std::size_t>> fed;
  for (const Connection& c : model.connections) {
    PortRef from = resolve(model, c.from, true);
    PortRef to = resolve(model, c.to, false);
    if (!fed.insert({to.component, to.port}).second)
      throw AssemblyError("input '" + c.to + "' is connected twice");
    if (home[from.component].first == home[to.component].first) {
      wires[home[to.component].first].push_back(
          Wire{home[from.component].second, from.port, home[to.component].second, to.port});
    } else {
      cross.push_back({from, to, c.sample});
    }
  }

  Assembly a;
  std::size_t p = 0;
  for (const auto& [pname, members] : grouping) {
    std::vector<std::shared_ptr<const Subsystem>> parts;
    for (const auto& m : members)
      for (const auto& c : model.components)
        if (c->name() == m) parts.push_back(c);
    a.partitions.push_back({pname, std::make_shared<Diagram>(pname, std::move(parts), wires[p])});
    ++p;
  }
  auto partition_port = [&](PortRef r, bool output) {
    const Subsystem& comp = *model.components[r.component];
    const auto& port = (output ? comp.outputs() : comp.inputs())[r.port];
    const Subsystem& part = *a.partitions[home[r.component].first].system;
    return find_port(output ? part.outputs() : part.inputs(),
                     std::string(comp.name()) + "." + port.name);
  };
  for (CrossLink l : cross) {
    const Subsystem& producer = *model.components[l.from.component];
    const std::string integral = l.sample ? "" : producer.outputs()[l.from.port].integral;
    if (!integral.empty()) {
      l.from.port = find_port(producer.outputs(), integral);
      if (l.from.port == npos)
        throw AssemblyError("component '" + std::string(producer.name()) + "': output '" + integral +
                            "', named as an integral, does not exist");
    }
    a.links.push_back(Link{home[l.from.component].first, partition_port(l.from, true),
                           home[l.to.component].first, partition_port(l.to, false), !integral.empty()});
  }
  for (std::size_t i = 0; i < a.partitions.size(); ++i) {
    const Subsystem& s = *a.partitions[i].system;
    for (std::size_t j = 0; j < s.num_inputs(); ++j) {
      bool linked = false;
      for (const Link& l : a.links) linked |= (l.to == i && l.to_input == j);
      if (!linked) a.externals.push_back({s.inputs()[j].name, s.inputs()[j].unit, i, j, s.inputs()[j].start});
    }
  }
  return a;
}

}  // namespace hilsim::models
