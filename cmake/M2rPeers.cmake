# Independent libraries used as oracles (tests) and peers (benchmarks). Never linked into m2r's libraries.
# Defines m2r_peer_kdl (Orocos KDL + kdl_parser + urdfdom) and m2r_peer_mujoco when found.
#
# kdl_parser's own CMake config drags in ROS's ament machinery (it needs a Python module that a plain
# machine lacks), so the libraries are located directly instead.
include_guard(GLOBAL)

find_path(M2R_KDL_INCLUDE kdl/tree.hpp)
find_path(M2R_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp)
find_path(M2R_URDFDOM_INCLUDE urdf_parser/urdf_parser.h PATH_SUFFIXES urdfdom)
find_path(M2R_URDFDOM_HEADERS_INCLUDE urdf_model/model.h PATH_SUFFIXES urdfdom_headers)
find_library(M2R_KDL_LIB orocos-kdl)
find_library(M2R_KDL_PARSER_LIB kdl_parser)
find_library(M2R_URDFDOM_LIB urdfdom_model)
if(M2R_KDL_INCLUDE AND M2R_KDL_PARSER_INCLUDE AND M2R_URDFDOM_INCLUDE AND M2R_KDL_LIB AND M2R_KDL_PARSER_LIB
   AND M2R_URDFDOM_LIB AND NOT TARGET m2r_peer_kdl)
  add_library(m2r_peer_kdl INTERFACE)
  target_include_directories(m2r_peer_kdl SYSTEM INTERFACE ${M2R_KDL_INCLUDE} ${M2R_KDL_PARSER_INCLUDE}
                             ${M2R_URDFDOM_INCLUDE} ${M2R_URDFDOM_HEADERS_INCLUDE})
  target_link_libraries(m2r_peer_kdl INTERFACE ${M2R_KDL_PARSER_LIB} ${M2R_URDFDOM_LIB} ${M2R_KDL_LIB}
                        Eigen3::Eigen)
elseif(NOT TARGET m2r_peer_kdl)
  message(FATAL_ERROR "Orocos KDL, kdl_parser or urdfdom not found: run scripts/setup-deps.sh")
endif()

find_package(mujoco QUIET)
if(mujoco_FOUND AND NOT TARGET m2r_peer_mujoco)
  add_library(m2r_peer_mujoco INTERFACE)
  target_link_libraries(m2r_peer_mujoco INTERFACE mujoco::mujoco)
elseif(NOT TARGET m2r_peer_mujoco)
  message(FATAL_ERROR "MuJoCo not found: run scripts/setup-deps.sh")
endif()

# DART (inverse dynamics, mass matrix) with its URDF loader: dynamics oracle tests and benchmark peer.
find_package(DART 6 QUIET CONFIG COMPONENTS utils-urdf)
if(DART_FOUND AND NOT TARGET m2r_peer_dart)
  add_library(m2r_peer_dart INTERFACE)
  target_link_libraries(m2r_peer_dart INTERFACE dart dart-utils-urdf)
elseif(NOT TARGET m2r_peer_dart)
  message(FATAL_ERROR "DART (libdart-dev, libdart-utils-urdf-dev) not found: run scripts/setup-deps.sh")
endif()
