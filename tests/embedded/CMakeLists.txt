# Host half of the Cortex-M4F test: the float build of the core (and of the
# simulator's plant, which only feeds it states) and record_vectors, which
# writes vectors.c for the M4F test binary. Driven by qemu_test.sh.
cmake_minimum_required(VERSION 3.24)
project(osampc_embedded_vectors LANGUAGES C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)   # ISO C: no FMA contraction (GCC's default outside GNU modes)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)

set(OSA_SINGLE ON)
get_filename_component(root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
add_subdirectory(${root}/core core)
add_subdirectory(${root}/sim sim)

# Two vector sets: "native" with glibc's float libm (the M4F replays it with
# newlib's), "reference" with reference_math.c on both sides (the strict check).
foreach(libm native reference)
  add_executable(record_vectors_${libm} record_vectors.c replay.c)
  if(libm STREQUAL "reference")
    target_sources(record_vectors_${libm} PRIVATE reference_math.c)
  endif()
  target_link_libraries(record_vectors_${libm} PRIVATE osampc_sim osampc_core m)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/vectors_${libm}.c
    COMMAND record_vectors_${libm} ${CMAKE_CURRENT_BINARY_DIR}/vectors_${libm}.c
    DEPENDS record_vectors_${libm}
    COMMENT "Recording the ${libm}-libm replay vectors from the host float build")
  list(APPEND vector_files ${CMAKE_CURRENT_BINARY_DIR}/vectors_${libm}.c)
endforeach()
add_custom_target(vectors ALL DEPENDS ${vector_files})
