nbv_add_test(test_core SOURCES test_core.cpp test_parallel.cpp test_atomic_file.cpp DEPS nbv::core)
