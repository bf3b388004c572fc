cmake_minimum_required(VERSION 3.25)
project(samara_bench VERSION 0.1.0 LANGUAGES C CXX)

# The layout is the architecture: lib/ holds the physics and the solvers and
# knows nothing of LCM or hardware; drivers/ may use lib/models (the simulated
# bench is driven by them) but never lib/sysid; apps/ ties them together.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(SAMARA_SANITIZE "Build with AddressSanitizer (and LeakSanitizer) and UndefinedBehaviorSanitizer" OFF)
option(SAMARA_FUZZ "Also build the libFuzzer harnesses (clang; implies SAMARA_SANITIZE)" OFF)
option(SAMARA_BENCHMARKS "Build the benchmarks under test/benchmarks" ON)
option(SAMARA_TESTS "Build the tests" ON)
option(SAMARA_EMULATOR_TOOLS "Build the standalone device-emulator programs (the tests use their libraries)" ON)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# One sanitizer build serves the tests and the fuzzers (scripts/build.sh
# --sanitize): every object is compiled once with ASan (LeakSanitizer comes
# with it), UBSan and, with SAMARA_FUZZ, libFuzzer's coverage
# instrumentation; the tests link the sanitizer runtimes, the harnesses
# libFuzzer too. Any UBSan report aborts (no recovery), so a test or a
# fuzzer cannot pass over one.
if(SAMARA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SAMARA_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(SAMARA_SANITIZE ON CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SAMARA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(pugixml REQUIRED)
find_package(Threads REQUIRED)

# Debian's liblcm-dev ships no CMake package and its pkg-config file names
# glib, which the C++ API does not need at compile time.
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
# LCM's tools of the LCM the library comes from (Debian's, in /usr/bin),
# before whatever is first on PATH: `pip install lcm` puts LCM 1.5's there,
# and what is built and tested must not change with it. Each is a cache
# variable, so another LCM's tools can be tested on purpose
# (-DLCM_LOGGER_EXECUTABLE=...).
find_program(LCM_GEN_EXECUTABLE lcm-gen PATHS /usr/bin NO_DEFAULT_PATH)
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
foreach(tool logger logplayer)
  string(TOUPPER ${tool} TOOL)
  find_program(LCM_${TOOL}_EXECUTABLE lcm-${tool} PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(LCM_${TOOL}_EXECUTABLE lcm-${tool})
endforeach()
# Which LCM a tool belongs to, for the test output: the Debian package that
# owns it, else the Python package whose entry script it is (pip's lcm).
function(samara_lcm_tool_version tool out)
  set(version "unknown LCM")
  if(tool)
    file(REAL_PATH "${tool}" real)
    execute_process(COMMAND dpkg-query -S "${real}" OUTPUT_VARIABLE owner RESULT_VARIABLE rc
                    ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
    file(READ "${real}" head LIMIT 128)
    if(rc EQUAL 0 AND owner MATCHES "^([^:]+):")
      set(package "${CMAKE_MATCH_1}")
      execute_process(COMMAND dpkg-query -W "-f=\${Version}" "${package}" OUTPUT_VARIABLE v
                      RESULT_VARIABLE rc ERROR_QUIET)
      if(rc EQUAL 0)
        set(version "LCM ${v} (Debian ${package})")
      endif()
    elseif(head MATCHES "^#!([^\n ]*python[^\n ]*)")
      execute_process(COMMAND "${CMAKE_MATCH_1}" -c
                      "import importlib.metadata as m; print(m.version('lcm'))"
                      OUTPUT_VARIABLE v RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(rc EQUAL 0)
        set(version "LCM ${v} (pip)")
      endif()
    endif()
  endif()
  set(${out} "${version}" PARENT_SCOPE)
endfunction()
samara_lcm_tool_version("${LCM_LOGGER_EXECUTABLE}" LCM_LOGGER_VERSION)
samara_lcm_tool_version("${LCM_LOGPLAYER_EXECUTABLE}" LCM_LOGPLAYER_VERSION)
message(STATUS "lcm-logger: ${LCM_LOGGER_EXECUTABLE} (${LCM_LOGGER_VERSION}); "
               "lcm-logplayer: ${LCM_LOGPLAYER_EXECUTABLE} (${LCM_LOGPLAYER_VERSION})")
add_library(lcm::lcm UNKNOWN IMPORTED)
# LCM 1.3's lcm_coretypes.h decodes doubles and floats through int64_t* and
# int32_t* casts, which breaks strict aliasing: at -O2 GCC may keep a value
# stored before decode() (seen: a value-initialized turntable_state_t read
# back all zeros). Every user of LCM's headers is built without that
# assumption.
set_target_properties(lcm::lcm PROPERTIES
  IMPORTED_LOCATION "${LCM_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${LCM_INCLUDE_DIR}"
  INTERFACE_COMPILE_OPTIONS "-fno-strict-aliasing")

# Every include is rooted at the top of the tree: #include "lib/models/revolving_wing.h".
set(SAMARA_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(lcmtypes)
add_subdirectory(lib)
add_subdirectory(drivers)
add_subdirectory(apps)

if(SAMARA_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(test)
endif()
