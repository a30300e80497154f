cmake_minimum_required(VERSION 3.22)
project(axisbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AXISBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)

# GCC 12's SLP vectorizer drops a float rounding: at -O3, `out[k] = static_cast<float>(a[k])`
# over a 7-vector of doubles leaves element 4 unrounded (Debian 12's g++ 12.2), so the expert
# executed actions its demonstrations did not record and replays diverged. The option changes
# no result of correct code (x86-64 without -ffast-math: the same IEEE operations, vectorized or
# not). tests/rollout/episode_test.cpp (ExpertActionsAreTheExpertsRoundedToFloat32) fails
# where the bug is back.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-tree-slp-vectorize)
endif()

# Warnings for our own targets only.
add_library(axisbench_warnings INTERFACE)
target_compile_options(axisbench_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-unused-parameter)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)

# Bullet, double precision by default (Debian ships both builds). Kept PRIVATE to sim.
option(AXISBENCH_BULLET_DOUBLE "Use Bullet's double-precision build" ON)
find_path(BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
set(bullet_suffix "")
if(AXISBENCH_BULLET_DOUBLE)
  set(bullet_suffix "-float64")
endif()
foreach(lib BulletDynamics BulletCollision LinearMath)
  find_library(BULLET_${lib}${bullet_suffix}_LIB NAMES ${lib}${bullet_suffix} REQUIRED)
  list(APPEND BULLET_LIBS ${BULLET_${lib}${bullet_suffix}_LIB})
endforeach()
add_library(axisbench_bullet INTERFACE)
target_include_directories(axisbench_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIR})
if(AXISBENCH_BULLET_DOUBLE)
  target_compile_definitions(axisbench_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
endif()
target_link_libraries(axisbench_bullet INTERFACE ${BULLET_LIBS})
pkg_check_modules(urdfdom REQUIRED IMPORTED_TARGET urdfdom)

# The source tree is the fallback resource root (robots/, tasks/, scripts/); AXISBENCH_ROOT
# overrides it at run time.
set(AXISBENCH_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")

# axisbench_layer(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
function(axisbench_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(axisbench_${name} STATIC ${L_SOURCES})
  target_include_directories(axisbench_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(axisbench_${name} PUBLIC ${L_PUBLIC_DEPS}
                        PRIVATE ${L_PRIVATE_DEPS} axisbench_warnings)
  add_library(axisbench::${name} ALIAS axisbench_${name})
endfunction()

# Layers in dependency order (DESIGN.md): each may use only those before it.
add_subdirectory(src/core)
add_subdirectory(src/sim)
foreach(layer render cue task io policy rollout score demo suite bench)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${layer}/CMakeLists.txt)
    add_subdirectory(src/${layer})
  endif()
endforeach()
add_subdirectory(src/app)
# The Python module (axisbench._native), above every layer: python/axisbench loads it.
add_subdirectory(src/python)

if(AXISBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
