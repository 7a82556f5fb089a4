nbv_add_test(test_io SOURCES test_io.cpp test_checkpoint.cpp DEPS nbv::io)
