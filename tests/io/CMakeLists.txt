axisbench_test(io_test
  SOURCES demo_file_test.cpp html_test.cpp
  LIBS axisbench_io)
