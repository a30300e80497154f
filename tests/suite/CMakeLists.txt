axisbench_test(suite_test SOURCES suite_test.cpp LIBS axisbench_suite axisbench_render)
