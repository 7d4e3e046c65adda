# The simulator: plants, disturbances, noise, the N-vehicle loop (double precision).
add_library(osampc_sim STATIC
  src/rng.c
  src/wind.c
  src/plant_paper.c
  src/plant_rigid.c
  src/sim.c
  src/run_metrics.c
  src/qp_batch.c
  src/estimation.c
  src/sensing.c
)
target_include_directories(osampc_sim PUBLIC include)
target_link_libraries(osampc_sim PUBLIC osampc_core m)
