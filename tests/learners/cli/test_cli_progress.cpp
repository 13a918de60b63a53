// `mimic train` / `mimic main` output channels through the built binary: progress goes to stderr
// only (plain lines in a file, a redrawn bar on a terminal, driven here through a pseudo-terminal),
// stdout carries the handout's lines and the summary exactly once, and on a terminal the bar never
// lands in front of a handout line.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "run_mimic.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

namespace {

int count(const std::string& s, const std::string& needle) {
  int n = 0;
  for (auto p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == '\n') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// What a terminal shows for `raw`: '\r' returns to column 0, ESC[K erases to the end of the line,
// other bytes overwrite; one string per screen line.
std::vector<std::string> screen(const std::string& raw) {
  std::vector<std::string> lines(1);
  std::size_t col = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    std::string& line = lines.back();
    if (raw[i] == '\r') {
      col = 0;
    } else if (raw[i] == '\n') {
      lines.emplace_back();
      col = 0;
    } else if (raw.compare(i, 3, "\x1b[K") == 0) {
      line.resize(std::min(line.size(), col));
      i += 2;
    } else {
      if (col < line.size()) {
        line[col] = raw[i];
      } else {
        line.push_back(raw[i]);
      }
      ++col;
    }
  }
  return lines;
}

struct PtyRun {
  int status = -1;
  std::string terminal;  // everything written to the pseudo-terminal
  std::string out;       // stdout when it was not the terminal
};

// Runs mimic with stderr (and with `stdout_too` also stdout) on a new pseudo-terminal, TERM=xterm.
PtyRun run_on_pty(const std::vector<std::string>& args, bool stdout_too) {
  PtyRun r;
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return r;
  const std::string slave = ::ptsname(master);
  char out_t[] = "/tmp/mimic-pty-out-XXXXXX";
  const int out_fd = ::mkstemp(out_t);
  const run_mimic::Argv argv(args);
  std::vector<std::string> env_strings = {"TERM=xterm"};
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "TERM=", 5) != 0) env_strings.emplace_back(*e);
  }
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, slave.c_str(), O_RDWR, 0);
  if (stdout_too) {
    posix_spawn_file_actions_adddup2(&fa, 2, 1);
  } else {
    posix_spawn_file_actions_adddup2(&fa, out_fd, 1);
  }
  posix_spawn_file_actions_addclose(&fa, master);
  pid_t pid = -1;
  const bool spawned = ::posix_spawn(&pid, argv.data()[0], &fa, nullptr, argv.data(), envp.data()) == 0;
  posix_spawn_file_actions_destroy(&fa);
  if (spawned) {
    // Drain the terminal while the child runs (a full pty buffer would block it); EIO once it closed.
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        r.terminal.append(buf, static_cast<std::size_t>(n));
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        break;
      }
    }
    int st = 0;
    ::waitpid(pid, &st, 0);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  ::close(master);
  ::lseek(out_fd, 0, SEEK_SET);
  r.out = run_mimic::slurp(out_fd);
  ::close(out_fd);
  ::unlink(out_t);
  return r;
}

std::string scratch(const std::string& name) {
  return "/tmp/mimic-cli-progress-" + std::to_string(::getpid()) + "-" + name;
}

const std::vector<std::string> kBc = {"train",         "--env",    "reacher-v4",        "--algo", "bc",
                                      "--policy",      "gaussian", "--expert-episodes", "2",      "--set",
                                      "num_epochs=20", "--set",    "eval_episodes=4"};

}  // namespace

TEST(CliProgress, PlainLinesOnStderrOnlyAndTheSummaryOnceOnStdout) {
  auto args = kBc;
  args.insert(args.end(), {"--out", scratch("plain")});
  const auto r = run_mimic::run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count(r.out, "Success rate:"), 1) << r.out;
  EXPECT_EQ(count(r.out, "Average reward (success only):"), 1);
  EXPECT_EQ(count(r.out, "Average reward (all):"), 1);
  EXPECT_EQ(r.out.find("bc: epoch"), std::string::npos);
  EXPECT_EQ(r.out.find("ETA"), std::string::npos);
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos);
  std::vector<std::string> progress;
  for (const auto& line : split_lines(r.err)) {
    if (line.rfind("bc: epoch ", 0) == 0) progress.push_back(line);
  }
  ASSERT_EQ(progress.size(), 10u) << r.err;  // one per tenth of 20 epochs
  for (const auto& line : progress) {
    EXPECT_NE(line.find(" steps/s, "), std::string::npos) << line;
    EXPECT_NE(line.find(" elapsed, ETA "), std::string::npos) << line;
  }
  EXPECT_EQ(progress.front().rfind("bc: epoch 2/20, ", 0), 0u) << progress.front();
  EXPECT_EQ(progress.back().rfind("bc: epoch 20/20, ", 0), 0u) << progress.back();
  // 2 episodes x 50 steps = 100 samples: 3 batches of 32 per epoch.
  EXPECT_NE(progress.back().find(", 60 steps, "), std::string::npos) << progress.back();
  auto quiet = kBc;
  quiet.insert(quiet.end(), {"--out", scratch("off"), "--progress", "off"});
  const auto off = run_mimic::run(quiet);
  ASSERT_EQ(off.status, 0) << off.err;
  EXPECT_EQ(off.err.find("bc: epoch"), std::string::npos) << off.err;
  EXPECT_EQ(off.out, r.out);  // the same run: progress never changes stdout
}

TEST(CliProgress, BarOnATerminalAndStdoutUntouched) {
  auto args = kBc;
  args.insert(args.end(), {"--out", scratch("bar")});
  const auto r = run_on_pty(args, /*stdout_too=*/false);
  ASSERT_EQ(r.status, 0) << r.terminal;
  EXPECT_NE(r.terminal.find("\r["), std::string::npos) << r.terminal;
  EXPECT_NE(r.terminal.find("\x1b[K"), std::string::npos);
  EXPECT_NE(r.terminal.find("] 100% bc: epoch 20/20, "), std::string::npos) << r.terminal;
  EXPECT_EQ(r.terminal.find("Success rate:"), std::string::npos);
  EXPECT_EQ(count(r.out, "Success rate:"), 1) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
  EXPECT_EQ(r.out.find("bc: epoch"), std::string::npos);
  // On screen the bar is one line, not one per redraw.
  int bar_lines = 0;
  for (const auto& line : screen(r.terminal)) bar_lines += line.find("bc: epoch") != std::string::npos ? 1 : 0;
  EXPECT_EQ(bar_lines, 1) << r.terminal;
}

TEST(CliProgress, OnOneTerminalHandoutLinesStartTheirOwnLines) {
  // The 579 reacher BC alias prints a loss line every epoch; stdout and stderr share the terminal.
  const auto r = run_on_pty({"main", "--env", "reacher", "--train", "behavior_cloning", "--set", "num_epochs=30",
                             "--set", "eval_episodes=3", "--out", scratch("shared")},
                            /*stdout_too=*/true);
  ASSERT_EQ(r.status, 0) << r.terminal;
  int loss_lines = 0, summary = 0;
  for (const auto& line : screen(r.terminal)) {
    if (line.find("loss:") != std::string::npos) {
      ++loss_lines;
      EXPECT_EQ(line.front(), '[') << "a handout line behind the bar: '" << line << "'";
      EXPECT_EQ(line.find("bc: epoch"), std::string::npos) << line;
    }
    summary += line.rfind("Success rate:", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(loss_lines, 30) << r.terminal;
  EXPECT_EQ(summary, 1) << r.terminal;
}
