/// mimic.learners.cli: the pieces of the `mimic` binary that are worth testing on their own — the
/// subcommand table, atomic file output, the 17-digit JSON writer, training progress on stderr, a training run's
/// config, folder and periodic evaluation, and the serve protocol.
export module mimic.learners.cli;
export import :command;
export import :files;
export import :json;
export import :progress;
export import :serve;
export import :setup;
#ifdef MIMIC_CLI_HAVE_DATA
export import :record;  // collect/replay recording (needs mimic.data)
#endif
#ifdef MIMIC_CLI_HAVE_VIDEO
export import :video;  // evaluation videos (needs mimic.envs.render and mimic.policies)
#endif
#ifdef MIMIC_CLI_HAVE_ACTOR
export import :actor;  // a trained policy as render's / serve's Expert (needs mimic.policies)
#endif
#ifdef MIMIC_CLI_HAVE_TRAINING
export import :run_config;  // a training run's config and policy spec
export import :run_folder;  // its runs/NAME/ (needs mimic.learners.common and mimic.learners.plot)
export import :monitor;     // its periodic evaluation and final summary
#endif
