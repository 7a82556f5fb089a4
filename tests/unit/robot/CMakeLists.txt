nbv_add_test(test_robot SOURCES test_robot.cpp DEPS nbv::robot)
