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
# Floor docking, mapping bound, state keys, sequence search.
m2r_add_test(planner_floor_docking_test SOURCES floor_docking_test.cpp LIBS m2r::planner)
m2r_add_test(planner_dock_mapping_test SOURCES dock_mapping_test.cpp LIBS m2r::planner)
m2r_add_test(planner_state_key_test SOURCES state_key_test.cpp LIBS m2r::planner)
# The brute-force comparisons with four modules (uniform cost expands up to 70 states) take 0.2-0.9 s each in
# Release since the state key merges re-described states (planner/state_key.hpp), so they stay unit.
m2r_add_test(planner_sequence_test SOURCES sequence_test.cpp LIBS m2r::planner TIMEOUT 60)
