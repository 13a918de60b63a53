/// mimic.optim: SGD/Adam/AdamW with PyTorch's update formulas, gradient clipping, learning-rate
/// schedules and weight EMA, all single loops over a ParamSet slab.
export module mimic.optim;
export import :optimizer;
export import :schedule;
export import :ema;
