axisbench_test(rollout_test
  SOURCES observer_test.cpp episode_test.cpp evaluate_test.cpp sweep_test.cpp
  LIBS axisbench_rollout axisbench_render axisbench_score)
