mimic_module(NAME mimic.optim
  INTERFACES optim.cppm optim-optimizer.cppm optim-schedule.cppm optim-ema.cppm
  SOURCES optim-optimizer.cpp optim-schedule.cpp optim-ema.cpp
  DEPS mimic.core mimic.nn)
