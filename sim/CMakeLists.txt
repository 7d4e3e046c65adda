# The simulator: plants, disturbances, noise, the N-vehicle loop (double precision).
add_library(osampc_sim STATIC
  src/rng.c
  src/wind.c
  src/plant_paper.c
  src/plant_paper_block.c
  src/plant_rigid.c
  src/plant_rigid_block.c
  src/sim.c
  src/run_metrics.c
  src/qp_batch.c
  src/estimation.c
  src/sensing.c
)
target_include_directories(osampc_sim PUBLIC include)
# No contraction into FMA: the vector kernels (built for several instruction sets, plant.h
# OSA_SIM_CLONES) then give the same bits on every x86-64, and the scalar path stays as it
# was (ISO C mode implies it; written out so that it does not hang on CMAKE_C_EXTENSIONS).
# No errno from sqrt: lets the compiler use the vector square root.
target_compile_options(osampc_sim PRIVATE -ffp-contract=off -fno-math-errno)
# The run metrics' tick over a block (run_metrics.c) and the rigid plant's block step (its
# ground contact, its quaternion's normalisation) are selects on comparisons; GCC turns some
# into branches first and will not if-convert a floating-point operation under a branch
# unless it may assume that no operation traps (the rigid block step was scalar code in
# every clone). That changes no value (no reassociation, no contraction, the rounding
# stays), only what the FP exception flags would say.
set_source_files_properties(src/run_metrics.c src/plant_rigid_block.c PROPERTIES
  COMPILE_OPTIONS -fno-trapping-math)
find_package(Threads REQUIRED)
target_link_libraries(osampc_sim PUBLIC osampc_core Threads::Threads m)
