axisbench_layer(core
  SOURCES camera.cpp error.cpp fields.cpp mesh.cpp json.cpp resources.cpp rng.cpp se3.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(axisbench_core PRIVATE
  AXISBENCH_SOURCE_ROOT="${AXISBENCH_SOURCE_ROOT}"
  AXISBENCH_VERSION="${PROJECT_VERSION}")
