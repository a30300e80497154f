axisbench_test(core_test SOURCES camera_test.cpp rng_test.cpp se3_test.cpp json_test.cpp fields_test.cpp mesh_test.cpp
  resources_test.cpp)
