// The `mimic` executable. Every subcommand is a cmd-<name>.cpp in this folder that registers
// itself with cli::add_command, so main only dispatches.
import mimic.learners.cli;

int main(int argc, char** argv) { return mimic::learners::cli::dispatch(argc, argv); }
