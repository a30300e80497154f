axisbench_test(suite_test SOURCES spec_test.cpp manifest_test.cpp fingerprint_test.cpp
  LIBS axisbench_suite axisbench_render)
