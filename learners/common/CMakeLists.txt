mimic_module(NAME mimic.learners.common
  INTERFACES common.cppm common-format.cppm common-stats.cppm common-config.cppm common-keys.cppm
             common-aliases.cppm common-data.cppm common-rollout.cppm common-evaluate.cppm common-trainer.cppm
  SOURCES common-format.cpp common-stats.cpp common-config.cpp common-keys.cpp common-aliases.cpp
          common-data.cpp common-rollout.cpp common-evaluate.cpp common-trainer.cpp
  DEPS mimic.core mimic.nn mimic.optim mimic.policies mimic.envs.api
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
