# One build for everything native: the embeddable controller core, the
# simulator, the Python extension (the binding generated from the headers), and the C tests.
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

# The Python extension osampc._osampc_cffi (pip install . / scikit-build-core only):
# binding/generate_cffi.py makes its C source from the public headers at build time
# (cffi API mode), so the binding declares nothing the headers do not.
if(SKBUILD)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  set(OSA_API_INCLUDES core/include sim/include baselines/include binding)
  set(OSA_API_HEADER ${CMAKE_CURRENT_SOURCE_DIR}/binding/osampc_api.h)
  file(GLOB OSA_API_HEADERS CONFIGURE_DEPENDS
    core/include/osampc/*.h sim/include/osampc/*.h baselines/include/osampc/*.h)
  set(OSA_CFFI_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/_osampc_cffi.c)
  set(OSA_CFFI_ARGS --cc ${CMAKE_C_COMPILER} --header ${OSA_API_HEADER} --out ${OSA_CFFI_SOURCE})
  foreach(dir IN LISTS OSA_API_INCLUDES)
    list(APPEND OSA_CFFI_ARGS -I ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
  endforeach()
  if(OSA_SINGLE)
    list(APPEND OSA_CFFI_ARGS -D OSA_SINGLE)
  endif()
  add_custom_command(OUTPUT ${OSA_CFFI_SOURCE}
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/binding/generate_cffi.py ${OSA_CFFI_ARGS}
    DEPENDS binding/generate_cffi.py ${OSA_API_HEADER} ${OSA_API_HEADERS}
    COMMENT "Generating the cffi binding from the headers")
  Python_add_library(_osampc_cffi MODULE ${OSA_CFFI_SOURCE})
  target_include_directories(_osampc_cffi PRIVATE binding)
  # cffi's generated code does not pass -Wall -Wextra -Werror cleanly; the core does.
  target_compile_options(_osampc_cffi PRIVATE -Wno-error -Wno-unused-parameter)
  target_link_libraries(_osampc_cffi PRIVATE osampc_sim osampc_baselines osampc_core m)
  # cffi compiles against the stable ABI (it defines Py_LIMITED_API): one module for
  # every CPython >= 3.11, named as such.
  if(NOT WIN32)
    set_target_properties(_osampc_cffi PROPERTIES SUFFIX ".abi3.so")
  endif()
  install(TARGETS _osampc_cffi LIBRARY DESTINATION osampc)
endif()

# `cmake --install`: headers, static libraries, CMake package, pkg-config (not in the wheel).
if(NOT SKBUILD)
  include(cmake/osampc_install.cmake)
endif()

if(OSA_BUILD_TESTS AND NOT SKBUILD)
  enable_testing()
  add_subdirectory(tests/c)
endif()
