# Planner tests (label unit unless a case says otherwise; docs/testing.md).
set(M2R_TEST_TIMEOUT 60)
# Scenes, world state, world collision.
# Motion planning (OMPL).
# Plans and replay.
# Floor docking, mapping bound, sequence search.
