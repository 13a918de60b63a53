# env_bench: the env_step/<env>/<n_envs> benchmarks of every environment in one binary.
# To add an environment, append its source file and its module to these two lists.
set(MIMIC_ENV_BENCH_SOURCES
  env_bench_main.cpp
  bench_reacher.cpp
  bench_inverted_pendulum.cpp
  bench_point_maze.cpp
)
set(MIMIC_ENV_BENCH_DEPS
  mimic.core
  mimic.envs.api
  mimic.envs.reacher
  mimic.envs.inverted_pendulum
  mimic.envs.point_maze
)
mimic_bench(NAME env_bench SOURCES ${MIMIC_ENV_BENCH_SOURCES} DEPS ${MIMIC_ENV_BENCH_DEPS})
