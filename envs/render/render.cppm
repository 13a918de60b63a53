/// mimic.envs.render: top-down 2D drawings of an env's state (cairo) and the frame sinks that
/// turn them into .mp4 / .gif (the ffmpeg binary) or a directory of PNG frames.
export module mimic.envs.render;
export import :draw;
export import :sink;
