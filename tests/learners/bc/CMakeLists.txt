mimic_test(NAME test_learners_bc SOURCES test_bc.cpp DEPS mimic.learners.bc mimic.learners.common mimic.policies mimic.envs.api)
# The issue's learning table: runs the mimic binary (ctest label learning).
if(TARGET mimic)
  mimic_test(NAME test_learning_bc SOURCES test_learning_bc.cpp LABELS learning)
  add_dependencies(test_learning_bc mimic)
endif()
if(TARGET mimic)
  mimic_test(NAME test_cli_train SOURCES test_cli_train.cpp)
  add_dependencies(test_cli_train mimic)
endif()
# Golden: the 579 Gaussian BC step from PyTorch's seed-0 init on the handout's batches reproduces the
# handout's printed epochs 0-9 (testdata/course/bc579_handout_trace.npz).
mimic_test(NAME test_bc_handout_trace SOURCES test_bc_handout_trace.cpp
  DEPS mimic.learners.common mimic.policies mimic.optim mimic.checkpoint mimic.core LABELS golden)
if(TARGET mimic)
  mimic_test(NAME test_learning_ar SOURCES test_learning_ar.cpp LABELS learning)
  add_dependencies(test_learning_ar mimic)
endif()
