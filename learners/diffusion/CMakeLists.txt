mimic_module(NAME mimic.learners.diffusion
  INTERFACES diffusion.cppm diffusion-chunks.cppm diffusion-trainer.cppm diffusion-records.cppm diffusion-resume.cppm diffusion-run.cppm
             diffusion-cli.cppm
  SOURCES diffusion-chunks.cpp diffusion-trainer.cpp diffusion-run.cpp diffusion-io.cpp diffusion-cli.cpp diffusion-resume.cpp diffusion-records.cpp
  DEPS mimic.core mimic.nn mimic.optim mimic.policies mimic.checkpoint mimic.envs.api mimic.envs.registry
       mimic.learners.common mimic.learners.resume mimic.learners.plot
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
