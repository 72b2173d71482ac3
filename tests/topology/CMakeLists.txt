# Topology tests: one executable per source file of topology/src (the export tests live with the exporters).
m2r_add_test(topology_docking_test SOURCES docking_test.cpp LIBS m2r::topology)
m2r_add_test(topology_module_spec_test SOURCES module_spec_test.cpp LIBS m2r::topology)
m2r_add_test(topology_assembly_test SOURCES assembly_test.cpp LIBS m2r::topology)
