# mimic.learners.plot: tick maths, metrics.csv parsing, rendered PNGs decoded back (cairo) and
# the run-folder plots.
mimic_test(NAME test_learners_plot
  SOURCES test_ticks.cpp test_metrics.cpp test_chart.cpp test_runs.cpp
  DEPS mimic.learners.plot mimic.core
  LIBS PkgConfig::MIMIC_PLOT_CAIRO)
