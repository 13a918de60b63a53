mimic_test(NAME test_autodiff SOURCES test_gradcheck.cpp test_tape.cpp DEPS mimic.autodiff mimic.tensor mimic.core)
# Tape overhead on a Gaussian-NLL MLP step (forward + backward).
if(COMMAND mimic_bench)
  mimic_bench(NAME autodiff_tape_bench SOURCES bench_tape.cpp DEPS mimic.autodiff mimic.tensor mimic.core)
endif()
