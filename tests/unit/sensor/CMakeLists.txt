nbv_add_test(test_sensor SOURCES test_camera.cpp DEPS nbv::sensor)
