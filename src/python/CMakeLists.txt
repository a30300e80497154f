# The axisbench Python module (pybind11): axisbench._native, which python/axisbench loads from
# <build>/python/axisbench/ (axisbench.paths.NATIVE_DIR). The top layer: it uses every layer
# below it and nothing uses it. Built only where pybind11 and Python's headers are found.
set(PYBIND11_FINDPYTHON ON)
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's interpreter, which the tests run
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "axisbench: pybind11 or Python headers not found; the Python module is not built")
  return()
endif()

pybind11_add_module(axisbench_python MODULE NO_EXTRAS
  module.cpp convert.cpp env.cpp env_bind.cpp evaluate_bind.cpp cue_bind.cpp)
set_target_properties(axisbench_python PROPERTIES
  OUTPUT_NAME _native
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/axisbench)
target_link_libraries(axisbench_python PRIVATE axisbench_warnings axisbench_core axisbench_sim
  axisbench_render axisbench_cue axisbench_task axisbench_policy axisbench_rollout
  axisbench_score axisbench_suite nlohmann_json::nlohmann_json)
