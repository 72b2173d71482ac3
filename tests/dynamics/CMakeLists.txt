if(NOT TARGET GTest::gtest)
  find_package(GTest REQUIRED)
endif()

m2r_add_test(dynamics_rnea_test SOURCES rnea_test.cpp LIBS m2r::dynamics)
m2r_add_test(dynamics_crba_test SOURCES crba_test.cpp LIBS m2r::dynamics)
