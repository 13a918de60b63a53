/// mimic.learners.plot: PNG line charts (cairo) of training runs — loss and success curves written
/// into every runs/NAME/, overlays of several runs (`mimic plot`) and sweep plots (`mimic sweep`).
export module mimic.learners.plot;
export import :chart;
export import :metrics;
export import :runs;
