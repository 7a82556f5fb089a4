# nbv::collision_reference: FCL's self-collision verdicts, the reference of the pair rule.
nbv_add_test(test_robot SOURCES test_robot.cpp test_ur_ik.cpp test_arms.cpp DEPS nbv::robot nbv::robot_meshes nbv::collision_reference)
# test_ur_ik.cpp checks the private analytic FK (libs/robot/src/ur_kinematics.hpp) directly.
target_include_directories(test_robot PRIVATE ${PROJECT_SOURCE_DIR}/libs/robot/src)
