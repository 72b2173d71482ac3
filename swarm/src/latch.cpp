// Filled in by its header's implementation (swarm/include/m2r/swarm/).
