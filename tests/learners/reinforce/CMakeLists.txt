mimic_test(NAME test_learners_reinforce SOURCES test_reinforce.cpp DEPS mimic.learners.reinforce mimic.learners.common mimic.policies mimic.envs.api)
# The issue's learning table: runs the mimic binary (ctest label learning).
if(TARGET mimic)
  mimic_test(NAME test_learning_reinforce SOURCES test_learning_pg.cpp LABELS learning)
  add_dependencies(test_learning_reinforce mimic)
endif()
# Diagnostic only (DISABLED_ test): dumps one iteration for bench/peers' PyTorch replay.
mimic_test(NAME test_pg_dump SOURCES test_pg_dump.cpp DEPS mimic.learners.reinforce mimic.learners.common mimic.envs.registry mimic.policies mimic.nn mimic.optim)
# Golden: five iterations of the 571 loop end on PyTorch's weights (testdata/course/pg571_torch_replay.npz).
mimic_test(NAME test_pg_torch_replay SOURCES test_pg_torch_replay.cpp
  DEPS mimic.learners.reinforce mimic.learners.common mimic.envs.registry mimic.policies mimic.nn mimic.checkpoint mimic.core LABELS golden)
