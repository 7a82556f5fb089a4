nbv_dependency(engine TBB)
nbv_add_module(core
  SOURCES src/types.cpp src/error.cpp src/rng.cpp src/parallel.cpp src/yaml.cpp src/config.cpp src/ply.cpp
          src/data_path.cpp src/atomic_file.cpp
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS yaml-cpp TBB::tbb)
target_compile_definitions(nbv_core PRIVATE
  NBV_SOURCE_DATA_DIR="${NBV_SOURCE_DATA_DIR}"
  NBV_INSTALL_DATA_DIR="${CMAKE_INSTALL_PREFIX}/share/nbv")
