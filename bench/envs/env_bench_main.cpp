// env_bench's main; each bench_<env>.cpp registers its own benchmarks at static initialisation.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
