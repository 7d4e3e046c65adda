# The libFuzzer harnesses, one executable per fuzz/fuzz_*.c (docs/fuzzing.md).
# Built with clang by `make fuzz` (OSA_FUZZ=ON: the whole tree carries
# -fsanitize=fuzzer-no-link,address,undefined, so the core is instrumented).
file(GLOB harnesses CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
foreach(src ${harnesses})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE osampc_sim osampc_baselines osampc_core m)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
