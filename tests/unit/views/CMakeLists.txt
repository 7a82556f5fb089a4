nbv_add_test(test_views SOURCES test_views.cpp DEPS nbv::views)
