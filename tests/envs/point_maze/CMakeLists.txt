mimic_test(NAME test_envs_point_maze_golden
  SOURCES test_point_maze_golden.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.point_maze
  LABELS golden)
mimic_test(NAME test_envs_point_maze
  SOURCES test_point_maze_maze.cpp test_point_maze_env.cpp test_point_maze_step.cpp test_point_maze_experts.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.point_maze)
mimic_test(NAME test_envs_point_maze_alloc
  SOURCES test_point_maze_alloc.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.point_maze)
