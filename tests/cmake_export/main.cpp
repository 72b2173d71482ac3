// Loads an assembly through an installed m2r and prints its joint count and total mass.
#include <iostream>

#include "m2r/dynamics/model.hpp"
#include "m2r/topology/kinematic_tree.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const m2r::Assembly a = m2r::loadAssembly(argv[1]);
  const m2r::dynamics::Model model = m2r::dynamics::buildModel(m2r::buildKinematicTree(a));
  std::cout << model.nq << " joints, " << model.totalMass() << " kg\n";
  return 0;
}
