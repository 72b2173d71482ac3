# Planner tests (label unit unless a case says otherwise; docs/testing.md).
set(M2R_TEST_TIMEOUT 60)
# Scenes, world state, world collision.
m2r_add_test(planner_world_state_test SOURCES world_state_test.cpp LIBS m2r::planner)
m2r_add_test(planner_world_collision_test SOURCES world_collision_test.cpp LIBS m2r::planner)
m2r_add_test(planner_scene_test SOURCES scene_test.cpp LIBS m2r::planner)
# Motion planning (OMPL).
m2r_add_test(planner_drive_planner_test SOURCES drive_planner_test.cpp LIBS m2r::planner)
m2r_add_test(planner_joint_planner_test SOURCES joint_planner_test.cpp LIBS m2r::planner)
# Plans and replay.
m2r_add_test(planner_plan_test SOURCES plan_test.cpp LIBS m2r::planner)
m2r_add_test(planner_replay_test SOURCES replay_test.cpp LIBS m2r::planner)
# Floor docking, mapping bound, sequence search.
m2r_add_test(planner_floor_docking_test SOURCES floor_docking_test.cpp LIBS m2r::planner)
m2r_add_test(planner_dock_mapping_test SOURCES dock_mapping_test.cpp LIBS m2r::planner)
# The brute-force comparisons with four modules (uniform cost expands up to 390 states; about 10 s in
# Release, ten times that under the sanitizers) are label slow; the two- and three-module comparison stays unit.
m2r_add_test(planner_sequence_test SOURCES sequence_test.cpp LIBS m2r::planner TIMEOUT 60
             GROUP "*BruteForce*" slow 120)
