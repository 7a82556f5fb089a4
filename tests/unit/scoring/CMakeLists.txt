nbv_add_test(test_scoring SOURCES test_scoring.cpp DEPS nbv::scoring)
