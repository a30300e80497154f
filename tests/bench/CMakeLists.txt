axisbench_test(bench_test SOURCES observation_test.cpp LIBS axisbench_bench)
