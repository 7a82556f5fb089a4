cmake_minimum_required(VERSION 3.16...3.22)
project(nbv_explorer VERSION 0.1.0 LANGUAGES CXX)

option(NBV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NBV_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(NBV_BUILD_APPS "Build the nbv command-line tool" ON)
option(NBV_BUILD_ROS "Build the ROS 1 node (needs roscpp)" OFF)
option(NBV_BUILD_ROS2 "Build the ROS 2 front end over Cyclone DDS (needs cyclonedds-dev, rosidl; docs/ROS2.md)" OFF)
option(NBV_BUILD_PYTHON "Build the Python module nbv (needs pybind11-dev, python3-numpy; docs/PYTHON.md)" OFF)
option(NBV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NBV_BUILD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, with NBV_SANITIZE=ON)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(NBV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen would align its heap blocks by hand, while the uninstrumented orocos-KDL frees
  # Eigen memory it received with plain free(): restore Eigen's assumption that malloc already
  # aligns (true on x86-64 glibc and for ASan's allocator). Set for every target so all
  # translation units see one definition of Eigen's allocator.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(NbvModule)

nbv_dependency(engine Eigen3 3.3 NO_MODULE)
nbv_dependency(engine Threads)
nbv_dependency(engine yaml-cpp)
nbv_dependency(engine spdlog)
nbv_dependency(engine nlohmann_json 3)

# Source-tree data (scenes, robots, configs) is found through this path at run time unless
# NBV_DATA_DIR is set in the environment; installed builds use the install prefix.
set(NBV_SOURCE_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR})

if(NBV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Modules in dependency order (see docs/ARCHITECTURE.md).
# collision_reference (FCL) is linked by tests and benchmarks only, never by an engine module.
foreach(m core trajectory robot robot_meshes scene sensor sensor_sim map views evaluation scoring planning collision_reference judge
          exploration simulation io report compare)
  add_subdirectory(libs/${m})
endforeach()

if(NBV_BUILD_APPS)
  add_subdirectory(apps/nbv)
endif()
if(NBV_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(NBV_BUILD_BENCHMARKS AND NOT NBV_SANITIZE)
  add_subdirectory(benchmarks)
endif()
if(NBV_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(NBV_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(NBV_BUILD_ROS)
  add_subdirectory(ros)
endif()
if(NBV_BUILD_ROS2)
  add_subdirectory(ros2)
endif()

include(NbvPackage)
