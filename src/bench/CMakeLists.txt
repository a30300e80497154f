axisbench_layer(bench
  SOURCES closed_loop.cpp observation.cpp stages.cpp
  PUBLIC_DEPS axisbench_cue axisbench_render
  PRIVATE_DEPS axisbench_core axisbench_sim axisbench_task axisbench_policy axisbench_rollout
               axisbench_score)
