# A front end outside the tree (ctest install_consumer): find_package(nbv) from an install prefix.
# Engine only by default, which must configure and link with the simulator's dependencies (Embree,
# assimp, FCL, libpng, OpenSSL) made unfindable, and a URDF with meshes refused with a named error; WITH_SIMULATION asks for the simulation component.
cmake_minimum_required(VERSION 3.16)
project(nbv_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(WITH_SIMULATION "also use find_package(nbv COMPONENTS simulation)" OFF)
if(WITH_SIMULATION)
  find_package(nbv 0.1 REQUIRED COMPONENTS simulation)
else()
  find_package(nbv 0.1 REQUIRED)
endif()

add_executable(engine_user engine_user.cpp)
target_link_libraries(engine_user PRIVATE nbv::io nbv::robot nbv::trajectory)
target_compile_definitions(engine_user PRIVATE NBV_DATA="${nbv_DATA_DIR}")
if(WITH_SIMULATION)
  add_executable(sim_user sim_user.cpp)
  # The simulation component brings the URDF mesh loader with it.
  target_link_libraries(sim_user PRIVATE nbv::simulation nbv::scene nbv::robot_meshes)
endif()
