# Benchmarks: libraries that `pse bench …` runs; each prints ratios against a
# baseline measured in the same run.
pse_library(pse_bench SRCS bus_bench.cc chunk_fixture.cc sim_bench.cc DEPS pse_core pse_sim)
