mimic_bench(NAME diffusion_bench SOURCES bench_diffusion.cpp DEPS mimic.core mimic.policies mimic.learners.diffusion)
