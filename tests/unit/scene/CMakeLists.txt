nbv_add_test(test_scene SOURCES test_scene.cpp test_ray_caster.cpp DEPS nbv::scene)
