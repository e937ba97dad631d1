probgrasp_add_module(NAME core
  SOURCES
    src/error.cpp
    src/intrinsics.cpp
    src/transform.cpp
    src/camera_model.cpp
    src/triangle_mesh.cpp
    src/scene.cpp
    src/sequence.cpp
    src/atomic_file.cpp
    src/interrupt.cpp
    src/output_set.cpp
    src/progress.cpp
    src/stage_timer.cpp
    src/parallel.cpp
    src/cpu_dispatch.cpp
    src/look_at.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt TBB::tbb)
