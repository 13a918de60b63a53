mimic_test(NAME test_optim SOURCES test_optimizer.cpp test_schedule_ema.cpp DEPS mimic.optim mimic.nn mimic.core)
