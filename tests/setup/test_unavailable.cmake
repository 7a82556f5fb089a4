# nbv_test_unavailable in CI (CI=true) stops the configure naming the category; elsewhere it is a
# status line. Run as: cmake -DNBV_SOURCE=<repo> -P test_unavailable.cmake (it runs itself again
# with -DNBV_CALL=1 for the call under test, once with CI=true and once without).
if(NBV_CALL)
  include(${NBV_SOURCE}/cmake/NbvModule.cmake)
  nbv_test_unavailable("ROS tests" "no catkin")
  return()
endif()
foreach(ci true false)
  execute_process(
    COMMAND ${CMAKE_COMMAND} -E env CI=${ci} ${CMAKE_COMMAND} -DNBV_SOURCE=${NBV_SOURCE} -DNBV_CALL=1
            -P ${CMAKE_CURRENT_LIST_FILE}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(ci STREQUAL "true")
    if(rc EQUAL 0 OR NOT err MATCHES "ROS tests: no catkin; CI requires every test category")
      message(FATAL_ERROR "CI=true: expected a configure error naming the category, got exit ${rc}: ${err}")
    endif()
  elseif(NOT rc EQUAL 0 OR NOT "${out}${err}" MATCHES "ROS tests: skipped, no catkin")
    message(FATAL_ERROR "without CI: expected a status line, got exit ${rc}: ${out}${err}")
  endif()
endforeach()
message(STATUS "nbv_test_unavailable: an error under CI=true, a status line otherwise")
