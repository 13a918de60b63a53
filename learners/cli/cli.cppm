/// mimic.learners.cli: the pieces of the `mimic` binary that are worth testing on their own — the
/// subcommand table, atomic file output, the 17-digit JSON writer and the serve protocol.
export module mimic.learners.cli;
export import :command;
export import :files;
export import :json;
export import :serve;
export import :setup;
#ifdef MIMIC_CLI_HAVE_DATA
export import :record;  // collect/replay recording (needs mimic.data)
#endif
