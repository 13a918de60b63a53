/// mimic.learners.cli: the pieces of the `mimic` binary that are worth testing on their own — the
/// subcommand table, atomic file output, the 17-digit JSON writer, training progress on stderr and the serve protocol.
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
