mimic_test(NAME test_learners_diffusion SOURCES test_chunks.cpp DEPS mimic.learners.diffusion)
mimic_test(NAME test_learning_diffusion SOURCES test_learning.cpp DEPS mimic.learners.diffusion mimic.envs.registry
           LABELS learning
           TIMEOUT 900)
# The diffusion policy through the shared Policy interface, evaluation and CLI helpers (integration).
mimic_test(NAME test_diffusion_integration SOURCES test_integration.cpp
           DEPS mimic.learners.diffusion mimic.learners.common mimic.learners.cli mimic.envs.registry mimic.policies
                mimic.checkpoint)
add_executable(diffusion_experiment diffusion_experiment.cpp)
target_link_libraries(diffusion_experiment PRIVATE mimic_learners_diffusion mimic_envs_all)  # envs named by string
mimic_test(NAME test_diffusion_bf16_learning SOURCES test_bf16_learning.cpp
           DEPS mimic.learners.diffusion mimic.envs.registry mimic.policies LABELS learning TIMEOUT 600)
# The handout alias through the built binary: its handout-named checkpoint and --video films.
mimic_test(NAME test_diffusion_cli SOURCES test_cli_run.cpp DEPS mimic.core)
target_include_directories(test_diffusion_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/learners/cli)  # run_mimic.h
add_dependencies(test_diffusion_cli mimic)
