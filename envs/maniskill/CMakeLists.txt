mimic_module(NAME mimic.envs.maniskill
  INTERFACES maniskill.cppm maniskill-spec.cppm maniskill-controller.cppm maniskill-task.cppm maniskill-env.cppm
             maniskill-scratch.cppm
  SOURCES maniskill-spec.cpp maniskill-controller.cpp maniskill-task.cpp maniskill-env.cpp maniskill-scratch.cpp
  DEPS mimic.core mimic.envs.api mimic.physics.bullet)
