/// mimic.learners.tensorboard: TensorBoard event files (`tensorboard --logdir runs`) of a run's scalars.
export module mimic.learners.tensorboard;
export import :crc32c;
export import :events;
