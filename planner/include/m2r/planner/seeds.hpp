#pragma once
// Derived seeds (SplitMix64): the seed of step k of a computation from the computation's seed, so that each
// drive, joint path, plan or group gets its own stream and the result does not depend on the order or the
// thread that runs it. The sequence search (planner/src/sequence.cpp) and the swarm simulator
// (swarm/src/simulator.cpp) derive their OMPL seeds with it.
#include <cstdint>

namespace m2r::planner {

/// SplitMix64 of seed + golden-ratio increment * (step + 1); never 0 (OMPL refuses a zero seed).
inline std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t step) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (step + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z = z ^ (z >> 31);
  return z == 0 ? 1 : z;
}

}  // namespace m2r::planner
