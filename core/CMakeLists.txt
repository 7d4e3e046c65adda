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
