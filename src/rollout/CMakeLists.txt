axisbench_layer(rollout
  SOURCES episode.cpp evaluate.cpp observer.cpp provenance.cpp records.cpp render_views.cpp
          sweep.cpp workers.cpp
  PUBLIC_DEPS axisbench_core axisbench_sim axisbench_cue axisbench_task axisbench_policy
  PRIVATE_DEPS axisbench_render axisbench_io)
