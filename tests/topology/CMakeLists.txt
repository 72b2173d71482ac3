# Topology tests: one executable per source file of topology/src (the export tests live with the exporters).
# Label unit; every case takes < 0.2 s in Release: 30 s leaves room for the sanitizer build (docs/testing.md).
set(M2R_TEST_TIMEOUT 30)
m2r_add_test(topology_docking_test SOURCES docking_test.cpp LIBS m2r::topology)
m2r_add_test(topology_module_spec_test SOURCES module_spec_test.cpp LIBS m2r::topology)
m2r_add_test(topology_assembly_test SOURCES assembly_test.cpp LIBS m2r::topology)
m2r_add_test(topology_text_test SOURCES text_test.cpp LIBS m2r::topology)
m2r_add_test(topology_forward_kinematics_test SOURCES forward_kinematics_test.cpp LIBS m2r::topology)
# Exporters, checked by independent readers (urdfdom, Orocos KDL, MuJoCo): test-only dependencies.
include(${PROJECT_SOURCE_DIR}/cmake/M2rPeers.cmake)
m2r_add_test(topology_export_urdf_test SOURCES export_urdf_test.cpp LIBS m2r::topology m2r_peer_kdl)
m2r_add_test(topology_export_mjcf_test SOURCES export_mjcf_test.cpp LIBS m2r::topology m2r_peer_mujoco)
m2r_add_test(topology_kinematic_tree_test SOURCES kinematic_tree_test.cpp LIBS m2r::topology)
m2r_add_test(topology_collision_test SOURCES collision_test.cpp LIBS m2r::topology)
m2r_add_test(topology_random_assembly_test SOURCES random_assembly_test.cpp LIBS m2r::topology)
m2r_add_test(topology_module_spec_floor_test SOURCES module_spec_floor_test.cpp LIBS m2r::topology)
m2r_add_test(topology_floor_contact_test SOURCES floor_contact_test.cpp LIBS m2r::topology)
