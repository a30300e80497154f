axisbench_layer(eval
  SOURCES bench_render.cpp
  PUBLIC_DEPS axisbench_core axisbench_sim axisbench_render axisbench_cue)
