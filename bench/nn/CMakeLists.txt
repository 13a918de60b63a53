mimic_bench(NAME nn_bench SOURCES bench_nn.cpp bench_peak.cpp DEPS mimic.nn mimic.optim mimic.dist mimic.tensor mimic.core)
