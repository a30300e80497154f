axisbench_layer(score
  SOURCES funnel.cpp report.cpp report_page.cpp scorecard.cpp scorecard_page.cpp
  PUBLIC_DEPS axisbench_core axisbench_task
  PRIVATE_DEPS axisbench_rollout axisbench_io)
