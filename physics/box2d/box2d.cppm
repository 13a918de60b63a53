/// mimic.physics.box2d: Box2D 2.4.1 worlds behind mimic's own handles (static chains and boxes,
/// dynamic circles), used by the PointMaze envs.
export module mimic.physics.box2d;
export import :world;
