# The snapshot envelope's building blocks (the SIGKILL resume tests through the binary are in
# tests/learners/cli/test_cli_resume.cpp).
mimic_test(NAME test_learners_resume SOURCES test_envelope.cpp
           DEPS mimic.learners.resume mimic.checkpoint mimic.optim mimic.core)
