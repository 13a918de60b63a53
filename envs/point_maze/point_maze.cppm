/// mimic.envs.point_maze: Gymnasium-Robotics PointMaze (v3) and the course's fixed-goal MEDIUM
/// variant on Box2D, with the Minari waypoint planner and the course's route controller.
export module mimic.envs.point_maze;
export import :maze;
export import :env;
export import :planner;
export import :experts;
