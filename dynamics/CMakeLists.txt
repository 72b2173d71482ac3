# m2r::dynamics — the automatic model of any tree assembly (the paper's Section 3, Eq. 4–25, and its example, Section 4). Links topology only.
add_library(m2r_dynamics
  src/model.cpp
  src/data.cpp
  src/rnea.cpp
  src/crba.cpp
  src/coriolis.cpp
  src/aba.cpp
  src/gravity.cpp
  src/static_holding.cpp
  src/energy.cpp
  src/global_form.cpp
  src/trajectory.cpp
  src/feasibility.cpp
  src/simulation.cpp
  src/jacobian.cpp
  src/floating_data.cpp
  src/floating_rnea.cpp
  src/floating_gravity.cpp
  src/floating_crba.cpp
  src/floating_aba.cpp
  src/loop_constraints.cpp
  src/constrained_forward_dynamics.cpp
  src/constrained_inverse_dynamics.cpp
  src/constrained_simulation.cpp
  src/constrained_min_max_torque.cpp
  src/torque_lp.cpp
  src/contact_statics.cpp
  src/enumeration_verdicts.cpp)
add_library(m2r::dynamics ALIAS m2r_dynamics)
target_include_directories(m2r_dynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# CLP (coinor-libclp) solves the contact statics LP (src/torque_lp.cpp); its headers stay private.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET GLOBAL clp)  # GLOBAL: the tests use it too
target_link_libraries(m2r_dynamics PUBLIC m2r::topology PRIVATE PkgConfig::CLP)
