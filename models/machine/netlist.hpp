// The machine's socket bindings, recorded as they are made at elaboration (as
// VoxelProcessor::netlist() lists the chips' wires): each initiator socket by its full SystemC
// name and the target socket it is bound to. Div2aMachine::netlist() returns them.
//
// With checks.protocol each binding goes through a base-protocol checker of its own
// (protocol_checker/), kept here; the netlist still names the initiator and the target.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "machine/protocol_checker/protocol_checker.hpp"

namespace div2a::machine {

struct Binding {
  std::string initiator, target;
};

struct Netlist : std::vector<Binding> {
  bool check_protocol = false;
  std::vector<std::unique_ptr<ProtocolChecker>> checkers;
};

template <typename Initiator, typename Target>
void bind(Netlist& n, Initiator& i, Target& t) {
  n.push_back(Binding{i.name(), t.name()});
  if (!n.check_protocol) {
    i.bind(t);
    return;
  }
  n.checkers.push_back(std::make_unique<ProtocolChecker>(sc_core::sc_gen_unique_name("protocol_checker"),
                                                         n.back().initiator + " -> " + n.back().target));
  i.bind(n.checkers.back()->tSocket);
  n.checkers.back()->iSocket.bind(t);
}

}  // namespace div2a::machine
