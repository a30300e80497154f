axisbench_test(cue_test
  SOURCES axis_cue_test.cpp cue_spec_test.cpp perturb_test.cpp plucker_test.cpp png_test.cpp
    reticle_test.cpp trace_test.cpp
  LIBS axisbench_cue)
# Render and cue together: the two must agree on where the TCP is.
axisbench_test(cue_render_test
  SOURCES render_agreement_test.cpp
  LIBS axisbench_cue axisbench_render)
