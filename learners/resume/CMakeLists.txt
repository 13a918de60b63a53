# mimic.learners.resume: the periodic snapshot behind `mimic train|main --resume runs/NAME`
# (weights, optimiser moments and step, data-order RNG, DAgger's aggregated data, run bookkeeping).
mimic_module(NAME mimic.learners.resume
  INTERFACES resume.cppm
  SOURCES resume.cpp
  DEPS mimic.core mimic.checkpoint mimic.nn mimic.optim mimic.policies mimic.learners.common)
