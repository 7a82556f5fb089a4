nbv_add_test(test_scene SOURCES test_scene.cpp test_ray_caster.cpp test_generate.cpp DEPS nbv::scene nbv::judge nbv::robot)
