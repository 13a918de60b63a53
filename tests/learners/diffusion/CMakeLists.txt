mimic_test(NAME test_learners_diffusion SOURCES test_chunks.cpp DEPS mimic.learners.diffusion)
mimic_test(NAME test_learning_diffusion SOURCES test_learning.cpp DEPS mimic.learners.diffusion LABELS learning
           TIMEOUT 900)
