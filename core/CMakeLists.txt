# Host build of the cfql core and its unit tests.
#   cmake -S core -B build/core -DCFQL_SANITIZE=ON && cmake --build build/core && ctest --test-dir build/core
# Every core/tests/test_*.c is one test executable linked against the library.
cmake_minimum_required(VERSION 3.16)
project(cfql_core C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

option(CFQL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(CFQL_DEFINES "" CACHE STRING "Extra compile-time options, e.g. CFQL_X=1;CFQL_Y=2")
set(CFQL_PROFILE "" CACHE STRING "Build profile whose -D options join CFQL_DEFINES (default, size, fixed, ...)")
# The profiles' options, generated from src/cfql/mcu/targets.py (their one home).
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/cfql_profiles.cmake)
if(CFQL_PROFILE)
  string(TOUPPER "${CFQL_PROFILE}" cfql_profile_var)
  string(REPLACE "-" "_" cfql_profile_var "${cfql_profile_var}")
  if(NOT DEFINED CFQL_PROFILE_${cfql_profile_var}_DEFINES)
    message(FATAL_ERROR "CFQL_PROFILE=${CFQL_PROFILE}: no such profile (core/cmake/cfql_profiles.cmake)")
  endif()
  list(APPEND CFQL_DEFINES ${CFQL_PROFILE_${cfql_profile_var}_DEFINES})
endif()

add_compile_options(-Wall -Wextra -Werror -Wshadow -Wconversion -Wno-sign-conversion)
if(CFQL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

file(GLOB CFQL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(cfql STATIC ${CFQL_SOURCES})
target_include_directories(cfql PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(cfql PUBLIC ${CFQL_DEFINES})

enable_testing()
# The plain reference CFQL, the tests' oracle of the tuned one: host-only, not in the library.
add_library(cfql_reference STATIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/cfql_reference.c)
target_link_libraries(cfql_reference PUBLIC cfql)
file(GLOB CFQL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.c)
# With fixed behaviour parameters the tests that set them are left out; the MCU benchmark
# (bench/run_bench.py) checks that build's controller against the default, bit for bit.
if(CFQL_FIXED_BEHAVIOURS_DEFINE IN_LIST CFQL_DEFINES)
  list(FILTER CFQL_TESTS EXCLUDE REGEX "test_(behaviours|robot|subsumption)\\.c$")
endif()
foreach(test_src ${CFQL_TESTS})
  get_filename_component(test_name ${test_src} NAME_WE)
  add_executable(${test_name} ${test_src})
  target_link_libraries(${test_name} PRIVATE cfql cfql_reference m)
  add_test(NAME ${test_name} COMMAND ${test_name})
endforeach()
# The CFQL learner's decay schedule (CFQL_CFQL_SCHEDULE=1, as the Python bindings build it):
# the learner tests once more with it compiled in, against the reference built the same way.
if(NOT "CFQL_CFQL_SCHEDULE=1" IN_LIST CFQL_DEFINES)
  add_library(cfql_schedule STATIC ${CFQL_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/tests/cfql_reference.c)
  target_include_directories(cfql_schedule PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(cfql_schedule PUBLIC ${CFQL_DEFINES} CFQL_CFQL_SCHEDULE=1)
  foreach(test_name test_cfql test_cfql_reference)
    add_executable(${test_name}_schedule ${CMAKE_CURRENT_SOURCE_DIR}/tests/${test_name}.c)
    target_link_libraries(${test_name}_schedule PRIVATE cfql_schedule m)
    add_test(NAME ${test_name}_schedule COMMAND ${test_name}_schedule)
  endforeach()
endif()
