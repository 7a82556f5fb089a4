find_package(octomap REQUIRED)
set(_map_test_sources test_map.cpp)
set(_map_test_deps nbv::map octomap octomath)
# The shelf_cabinet agreement test needs the scene and sensor_sim modules.
if(TARGET nbv_sensor_sim AND TARGET nbv_scene AND EXISTS ${NBV_SOURCE_DATA_DIR}/scenes/shelf_cabinet.yaml)
  list(APPEND _map_test_sources test_map_scene.cpp)
  list(APPEND _map_test_deps nbv::scene nbv::sensor_sim)
endif()
nbv_add_test(test_map SOURCES ${_map_test_sources} DEPS ${_map_test_deps})
