axisbench_test(sim_test
  SOURCES urdf_test.cpp kinematics_test.cpp world_test.cpp bench_physics_test.cpp
  LIBS axisbench_sim)
# bench_physics_test reaches World's benchmark-only hooks through src/sim/bench_access.hpp.
target_include_directories(sim_test PRIVATE ${PROJECT_SOURCE_DIR}/src/sim)
