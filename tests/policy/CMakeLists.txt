# Unit tests of values, codec and action parsing.
axisbench_test(policy_test
  SOURCES value_test.cpp codec_test.cpp policy_test.cpp
  LIBS axisbench_policy)
# Tests that run Python: the codec against serve_policy.py's, the client against the server.
axisbench_test(policy_integration_test
  SOURCES codec_python_test.cpp client_test.cpp
  LIBS axisbench_policy)
