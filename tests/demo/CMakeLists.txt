axisbench_test(demo_test SOURCES demo_test.cpp cue_table_test.cpp
  LIBS axisbench_demo axisbench_rollout axisbench_score axisbench_io)
