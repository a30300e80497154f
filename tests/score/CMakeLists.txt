axisbench_test(score_test SOURCES report_test.cpp scorecard_test.cpp funnel_test.cpp LIBS axisbench_score axisbench_rollout)
