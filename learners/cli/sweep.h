// `mimic sweep` internals shared by cmd-sweep.cpp (flags, grid, validation), sweep-pool.cpp (the
// process pool) and sweep-report.cpp (CSV, summary statistics, plot). Module-free on purpose so
// it can be included before any import.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mimic_cli::sweep {

// One swept config key and its values, in the order given (`--param key=v1,v2,…`).
struct Param {
  std::string key;
  std::vector<std::string> values;
};

// One grid cell: a value per param and a seed, run as its own `mimic train` process.
struct Cell {
  std::vector<std::string> values;  // (params) one value per Param
  std::int64_t seed = 0;
  std::string dir;                // its run folder OUT/cells/<key>=<v>…/seed-<s>
  std::vector<std::string> argv;  // the full child command line (argv[0] = the mimic binary)
  // Filled in when it has run:
  bool reused = false;       // an identical earlier run was found and kept
  int status = -1;           // exit status (-1: killed by a signal / not started)
  double seconds = 0.0;      // wall time of its process
  double cpu_seconds = 0.0;  // user + system CPU time of its process (time on one core)
  bool ok = false;           // exit 0 and an eval.json was read
  double success_rate = 0.0;
  double wilson_low = 0.0, wilson_high = 0.0;
  double avg_reward_success = 0.0, avg_reward_all = 0.0;
  int episodes = 0;
};

// Runs every cell not marked reused with at most `jobs` children at a time; each child's stdout
// and stderr go to <dir>/stdout.txt and <dir>/stderr.txt, and its command line to <dir>/command.txt.
// Progress lines go to stderr. Returns false when a child could not be started at all.
bool run_cells(std::vector<Cell>& cells, int jobs, const std::vector<Param>& params);

// The file in a cell's folder holding its process's wall and CPU seconds ("wall_seconds X\ncpu_seconds Y").
inline constexpr const char* kTimesFile = "times.txt";

// Reads a finished cell's eval.json (and times.txt, when present) into it; false (with ok = false)
// when eval.json is absent or unreadable.
bool read_cell_result(Cell& cell);

// "k1=v1, k2=v2" for progress lines and tables.
std::string cell_label(const std::vector<Param>& params, const std::vector<std::string>& values);

// Two-sided 95 % Student-t quantile with `df` degrees of freedom (df >= 1).
double t_quantile_975(int df);

// Writes OUT/sweep.csv (one row per cell), OUT/summary.csv (one row per value combination: seeds,
// mean, sd, 95 % interval) and OUT/sweep.png; prints the summary table on stdout. Returns the exit
// status (0, or 2 when a write failed).
int write_report(const std::string& out, const std::vector<Param>& params, const std::vector<Cell>& cells,
                 const std::string& caption, const std::string& title);

// The number of CPUs this process may run on (sched_getaffinity; `taskset -c 0` gives 1).
int available_cpus();

}  // namespace mimic_cli::sweep
