probgrasp_add_test(NAME test_core
  SOURCES test_camera_model.cpp test_transform.cpp test_intrinsics.cpp test_atomic_file.cpp test_output_set.cpp
          test_mesh_scene.cpp test_stage_timer.cpp test_parallel_random.cpp test_look_at.cpp
  DEPS probgrasp::core)
