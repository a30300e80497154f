axisbench_layer(task
  SOURCES task_spec.cpp placement.cpp success.cpp expert.cpp
  PUBLIC_DEPS axisbench_core axisbench_sim axisbench_cue)
