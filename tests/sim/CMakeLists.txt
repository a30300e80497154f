axisbench_test(sim_test
  SOURCES urdf_test.cpp kinematics_test.cpp world_test.cpp bench_physics_test.cpp
  LIBS axisbench_sim)
