axisbench_test(task_test
  SOURCES task_spec_test.cpp task_cues_test.cpp placement_test.cpp success_test.cpp predicate_test.cpp
  expert_test.cpp predicate_table_test.cpp expert_episode.cpp stages_test.cpp
  LIBS axisbench_task)
