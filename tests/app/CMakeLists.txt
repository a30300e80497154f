axisbench_test(app_test SOURCES cli_test.cpp)
