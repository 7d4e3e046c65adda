# The embeddable controller core: C99, no malloc, no globals, no I/O.
add_library(osampc_core STATIC
  src/vehicle.c
  src/mixer.c
  src/ref_filter.c
  src/box_qp4.c
  src/rotor_alloc.c
  src/osa.c
  src/osa_batch.c
  src/model.c
  src/estimator.c
  src/attitude_filter.c
  src/position_filter.c
)
target_include_directories(osampc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
if(OSA_SINGLE)
  target_compile_definitions(osampc_core PUBLIC OSA_SINGLE)
  target_compile_options(osampc_core PRIVATE -Wdouble-promotion)
endif()
target_link_libraries(osampc_core PUBLIC m)
# The block of controllers (osa_batch.c) is loops over lanes that are vector code only if a
# comparison or a square root may run on every lane: no errno from sqrt, no trapping math (the
# core sets no FP traps). Neither changes a value (docs/decisions.md); the file's GCC pragma
# says the same, for builds outside CMake.
set_source_files_properties(src/osa_batch.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
