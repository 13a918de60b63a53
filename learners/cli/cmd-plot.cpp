// `mimic plot runs/NAME … [--out F.png] [--caption "…"]`: redraws each run's loss.png and
// success.png from its metrics.csv (and eval.json); with several runs (or --out) also one
// overlay PNG with both panels, every run a colour.
#include "parse_args.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>
import mimic.core;
import mimic.learners.plot;
import mimic.learners.cli;

namespace {
namespace core = mimic::core;
namespace cli = mimic::learners::cli;
namespace plot = mimic::learners::plot;

// runs/a + runs/b → runs/overlay.png: next to the runs, never in an unrelated working directory.
std::string default_overlay(const std::string& first_run) {
  std::filesystem::path p(first_run);
  while (!p.empty() && p.filename().empty()) p = p.parent_path();
  const auto parent = p.parent_path();
  return (parent.empty() ? std::filesystem::path("overlay.png") : parent / "overlay.png").string();
}

int run(int argc, char** argv) {
  CLI::App app{"Redraw the loss and success plots of runs from their metrics.csv, and overlay several runs.",
               "mimic plot"};
  std::vector<std::string> runs;
  std::string out, caption;
  bool no_redraw = false;
  app.add_option("runs", runs, "run folders (runs/NAME) written by mimic train / main / sweep")->required();
  app.add_option("--out", out, "overlay PNG of all runs (default with several runs: overlay.png beside the first run)");
  app.add_option("--caption", caption, "text under the overlay");
  app.add_flag("--no-redraw", no_redraw, "only write the overlay; leave each run's own PNGs alone");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;
  // Read every run first, so a bad folder fails before anything is written.
  for (const auto& r : runs) {
    if (auto info = plot::read_run(r); !info) return cli::report(info.error());
  }
  if (!no_redraw) {
    for (const auto& r : runs) {
      if (auto ok = plot::write_run_plots(r); !ok) return cli::report(ok.error());
      std::printf("wrote %s/loss.png and %s/success.png\n", r.c_str(), r.c_str());
    }
  }
  if (runs.size() > 1 || !out.empty()) {
    if (out.empty()) out = default_overlay(runs.front());
    if (auto ok = plot::write_overlay_plot(runs, out, caption); !ok) return cli::report(ok.error());
    std::printf("wrote %s (%zu runs)\n", out.c_str(), runs.size());
  }
  return 0;
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"plot", "redraw loss/success PNGs of runs and overlay several runs", &run});

}  // namespace
