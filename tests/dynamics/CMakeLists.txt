if(NOT TARGET GTest::gtest)
  find_package(GTest REQUIRED)
endif()
# Label unit; every case takes < 0.5 s in Release: 30 s leaves room for the sanitizer build (docs/testing.md).
set(M2R_TEST_TIMEOUT 30)

m2r_add_test(dynamics_rnea_test SOURCES rnea_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_crba_test SOURCES crba_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_coriolis_test SOURCES coriolis_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_aba_test SOURCES aba_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_global_form_test SOURCES global_form_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_gravity_test SOURCES gravity_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_hand_cases_test SOURCES hand_cases_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_no_alloc_test SOURCES no_alloc_test.cpp LIBS m2r::dynamics)
# Independent libraries on our exported URDF (test-only dependencies, cmake/M2rPeers.cmake).
include(${PROJECT_SOURCE_DIR}/cmake/M2rPeers.cmake)
m2r_add_test(dynamics_peer_oracle_test SOURCES peer_oracle_test.cpp LIBS m2r::dynamics m2r_peer_kdl m2r_peer_dart
             TIMEOUT 60)
m2r_add_test(dynamics_simulation_test SOURCES simulation_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_trajectory_test SOURCES trajectory_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_feasibility_test SOURCES feasibility_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_data_check_test SOURCES data_check_test.cpp LIBS m2r::dynamics)
# CLP directly: the independent formulation of the contact LP (a different LP, solved from scratch).
m2r_add_test(dynamics_contact_statics_test SOURCES contact_statics_test.cpp LIBS m2r::dynamics PkgConfig::CLP)
