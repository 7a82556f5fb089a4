nbv_add_test(test_evaluation SOURCES test_evaluation.cpp DEPS nbv::evaluation)
if(TARGET nbv_sensor_sim AND TARGET nbv_robot)
  nbv_add_test(test_evaluation_realised SOURCES test_realised.cpp DEPS nbv::evaluation nbv::sensor_sim nbv::robot)
endif()
