# mimic.learners.plot: line charts as PNG through cairo (Debian libcairo2-dev) — the loss and
# success curves of every run, overlays of several runs, and sweep plots. cairo stays inside the
# implementation units; no cairo type is exported.
pkg_check_modules(MIMIC_PLOT_CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)
find_package(nlohmann_json 3.10 REQUIRED)
mimic_module(NAME mimic.learners.plot
  INTERFACES plot.cppm plot-chart.cppm plot-metrics.cppm plot-runs.cppm plot-draw.cppm
  SOURCES plot-ticks.cpp plot-draw.cpp plot-chart.cpp plot-metrics.cpp plot-runs.cpp
  DEPS mimic.core mimic.checkpoint
  PRIVATE_LIBS PkgConfig::MIMIC_PLOT_CAIRO nlohmann_json::nlohmann_json)
