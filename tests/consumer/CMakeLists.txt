# A project outside osampc that uses the installed C library through
# find_package (tests/consumer/run.sh builds it against an install prefix).
cmake_minimum_required(VERSION 3.24)
project(osampc_consumer LANGUAGES C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

find_package(osampc 0.1 REQUIRED)
# The build that was installed must be the one the test expects.
if(DEFINED EXPECT_REAL AND NOT osampc_REAL STREQUAL EXPECT_REAL)
  message(FATAL_ERROR "osampc_REAL is ${osampc_REAL}, expected ${EXPECT_REAL}")
endif()
get_target_property(core_real osampc::core OSAMPC_REAL)
message(STATUS "osampc ${osampc_VERSION}: osampc_REAL = ${osampc_REAL}, osampc::core OSAMPC_REAL = ${core_real}")

add_executable(consumer main.c)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(consumer PRIVATE EXPECT_REAL_${osampc_REAL})
target_link_libraries(consumer PRIVATE osampc::core osampc::baselines)
