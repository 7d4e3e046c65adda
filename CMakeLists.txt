# One build for everything native: the embeddable controller core, the
# simulator, the shared library the Python package loads, and the C tests.
# scikit-build-core drives this file for `pip install .`; `make test` drives
# it directly for ctest.
cmake_minimum_required(VERSION 3.24)
project(osampc LANGUAGES C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(OSA_SINGLE "Build the controller core in single precision" OFF)
option(OSA_BUILD_TESTS "Build the C tests" ON)

add_compile_options(-Wall -Wextra -Werror)

# Sanitizers (docs/fuzzing.md): ASan + UBSan, undefined behaviour is fatal.
option(OSA_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OSA_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; implies OSA_SANITIZE)" OFF)
if(OSA_SANITIZE OR OSA_FUZZ)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(OSA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(baselines)
if(OSA_FUZZ)
  add_subdirectory(fuzz)
endif()

# The library the Python package loads with ctypes (plain C ABI).
add_library(osampc_c SHARED sim/src/python_abi.c)
# Whole archives: every public osa_* symbol of the core and simulator is exported.
target_link_libraries(osampc_c PRIVATE
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,osampc_sim>"
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,osampc_baselines>"
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,osampc_core>" m)
# osampc_sim also links osampc_core (PUBLIC): make every occurrence whole-archive.
set_target_properties(osampc_c PROPERTIES LINK_LIBRARY_OVERRIDE_osampc_core WHOLE_ARCHIVE)
if(SKBUILD)
  install(TARGETS osampc_c LIBRARY DESTINATION osampc)
endif()

# `cmake --install`: headers, static libraries, CMake package, pkg-config (not in the wheel).
if(NOT SKBUILD)
  include(cmake/osampc_install.cmake)
endif()

if(OSA_BUILD_TESTS AND NOT SKBUILD)
  enable_testing()
  add_subdirectory(tests/c)
endif()
