nbv_add_test(test_report SOURCES test_report.cpp DEPS nbv::report nlohmann_json::nlohmann_json)
# The private encoders (encode.hpp) are tested directly.
target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR}/libs/report/src)
