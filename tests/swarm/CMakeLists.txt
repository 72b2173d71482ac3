# Tests of m2r::swarm (swarm/include/m2r/swarm/), one executable per header's algorithm.
