# The strategy table is checked against the simulator's own config loader, so the test links it.
nbv_add_test(test_compare SOURCES test_compare.cpp test_registries.cpp DEPS nbv::compare nbv::simulation nlohmann_json::nlohmann_json)
target_include_directories(test_compare PRIVATE ${PROJECT_SOURCE_DIR}/tests)
