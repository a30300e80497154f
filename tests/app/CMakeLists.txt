axisbench_test(app_test SOURCES cli_test.cpp cues_cli_test.cpp LIBS axisbench_cue)
