// skein-agent: one UAV. Runs the hybrid-delay formation protocol (paper Eq. 12/21) every sigma,
// publishing its state over Fast DDS and taking its neighbours' samples from netem (or directly
// from their states).

#include "agent/agent_node.h"

int main(int argc, char** argv) { return skein::agent::AgentMain(argc, argv); }
