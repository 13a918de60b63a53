mimic_module(NAME mimic.envs.point_maze
  INTERFACES point_maze.cppm point_maze-maze.cppm point_maze-env.cppm point_maze-planner.cppm
             point_maze-experts.cppm point_maze-scratch.cppm
  SOURCES point_maze-maze.cpp point_maze-env.cpp point_maze-step.cpp point_maze-scratch.cpp
          point_maze-planner.cpp point_maze-waypoint.cpp point_maze-course.cpp
  DEPS mimic.core mimic.envs.api mimic.physics.box2d
  REGISTER point_maze-register.cpp)
