mimic_module(NAME mimic.learners.diffusion
  INTERFACES diffusion.cppm diffusion-chunks.cppm diffusion-trainer.cppm
  SOURCES diffusion-chunks.cpp diffusion-trainer.cpp
  DEPS mimic.core mimic.nn mimic.optim mimic.policies)
