find_package(GTest REQUIRED)
include(GoogleTest)

add_library(axisbench_test_common INTERFACE)
target_include_directories(axisbench_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(axisbench_test_common INTERFACE GTest::gtest GTest::gtest_main
                      axisbench_core axisbench_warnings)
target_compile_definitions(axisbench_test_common INTERFACE
  AXISBENCH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  AXISBENCH_BINARY="$<TARGET_FILE:axisbench>")

# axisbench_test(NAME SOURCES ... LIBS ...): one GoogleTest binary, its cases registered in
# CTest. Tests never depend on the working directory: paths come from the definitions above.
function(axisbench_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE axisbench_test_common ${T_LIBS})
  add_dependencies(${name} axisbench)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
                       PROPERTIES ENVIRONMENT "AXISBENCH_ROOT=${PROJECT_SOURCE_DIR}")
endfunction()

foreach(layer core sim render cue task io policy rollout score demo suite bench app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
