axisbench_test(core_test SOURCES rng_test.cpp se3_test.cpp json_test.cpp)
