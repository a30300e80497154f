axisbench_layer(demo
  SOURCES demo.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS axisbench_sim axisbench_cue axisbench_task axisbench_io axisbench_rollout
               axisbench_score)
