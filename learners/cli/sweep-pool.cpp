// `mimic sweep`'s process pool: every cell is `mimic train …` in its own process (the same
// binary, re-executed through /proc/self/exe), so a cell is bitwise the run it would be alone.
#include "sweep.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace mimic_cli::sweep {
namespace {

using Clock = std::chrono::steady_clock;

// fork + exec with the child's output in files. PR_SET_PDEATHSIG stops the child when the sweep
// dies (Ctrl-C, SIGKILL), so an interrupted sweep leaves no orphans training in the background.
pid_t spawn(const Cell& cell) {
  const std::string out = cell.dir + "/stdout.txt", err = cell.dir + "/stderr.txt";
  std::vector<char*> argv;
  std::vector<std::string> args = cell.argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // parent (or -1)
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
  const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fi = ::open("/dev/null", O_RDONLY);
  if (fo < 0 || fe < 0 || fi < 0) ::_exit(126);
  ::dup2(fi, 0);
  ::dup2(fo, 1);
  ::dup2(fe, 2);
  ::execv("/proc/self/exe", argv.data());
  ::_exit(127);
}

std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

}  // namespace

int available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

bool run_cells(std::vector<Cell>& cells, int jobs, const std::vector<Param>& params) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!cells[i].reused) todo.push_back(i);
  }
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0, done = cells.size() - todo.size();
  bool all_started = true;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
      Cell& c = cells[todo[next]];
      std::error_code ec;
      std::filesystem::remove_all(c.dir, ec);  // an unfinished earlier attempt
      std::filesystem::create_directories(c.dir, ec);
      {
        std::ofstream cmd(c.dir + "/command.txt");
        for (std::size_t a = 1; a < c.argv.size(); ++a) cmd << (a > 1 ? "\n" : "") << c.argv[a];
        cmd << "\n";
      }
      const pid_t pid = spawn(c);
      if (pid < 0) {
        std::fprintf(stderr, "sweep: cannot start a process for %s: %s\n", c.dir.c_str(), std::strerror(errno));
        all_started = false;
        ++next;
        continue;
      }
      running[pid] = {todo[next], Clock::now()};
      ++next;
    }
    if (running.empty()) break;
    int st = 0;
    struct rusage usage{};
    const pid_t pid = ::wait4(-1, &st, 0, &usage);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Cell& c = cells[it->second.first];
    c.seconds = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    // The child's own CPU time (user + system): what the run costs on one core, whatever else the
    // machine is doing; kept beside the run so a reused cell reports it too.
    c.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                    1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    {
      std::ofstream times(c.dir + "/" + kTimesFile);
      times.precision(17);  // read back exactly, so a reused cell's CSV row is the same
      times << "wall_seconds " << c.seconds << "\ncpu_seconds " << c.cpu_seconds << "\n";
    }
    c.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    running.erase(it);
    ++done;
    const std::string label = cell_label(params, c.values) + " seed " + std::to_string(c.seed);
    if (c.status == 0 && read_cell_result(c)) {
      std::fprintf(stderr, "sweep [%zu/%zu] %s: success rate %.3g (%.1f s, %.1f CPU s)\n", done, cells.size(),
                   label.c_str(), c.success_rate, c.seconds, c.cpu_seconds);
    } else {
      const std::string why = last_line(c.dir + "/stderr.txt");
      std::fprintf(stderr, "sweep [%zu/%zu] %s: FAILED (%s) %s\n", done, cells.size(), label.c_str(),
                   c.status < 0 ? "killed" : ("exit " + std::to_string(c.status)).c_str(), why.c_str());
    }
  }
  return all_started;
}

}  // namespace mimic_cli::sweep
