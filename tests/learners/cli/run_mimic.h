// Runs the built `mimic` binary as a child process: one-shot (argv, stdin text) -> (status,
// stdout, stderr), or an interactive line session for the serve protocol.
#pragma once
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace run_mimic {

inline std::string binary() { return std::string(MIMIC_BINARY_DIR) + "/mimic"; }

// {binary(), args...} as the NULL-terminated argv posix_spawn takes (the strings live here).
class Argv {
 public:
  explicit Argv(const std::vector<std::string>& args) : strings_{binary()} {
    strings_.insert(strings_.end(), args.begin(), args.end());
    for (auto& a : strings_) ptrs_.push_back(a.data());
    ptrs_.push_back(nullptr);
  }
  Argv(const Argv&) = delete;
  Argv& operator=(const Argv&) = delete;
  char* const* data() const { return ptrs_.data(); }

 private:
  std::vector<std::string> strings_;
  std::vector<char*> ptrs_;
};

struct Result {
  int status = -1;  // exit status, or -1 when killed by a signal
  std::string out, err;
};

inline std::string slurp(int fd) {
  std::string s;
  char buf[8192];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
  return s;
}

// Runs mimic with `args`; stdin from `input`. stdout and stderr go to temp files (no deadlock).
inline Result run(const std::vector<std::string>& args, const std::string& input = "") {
  char out_t[] = "/tmp/mimic-test-out-XXXXXX", err_t[] = "/tmp/mimic-test-err-XXXXXX",
       in_t[] = "/tmp/mimic-test-in-XXXXXX";
  const int out_fd = ::mkstemp(out_t), err_fd = ::mkstemp(err_t), in_fd = ::mkstemp(in_t);
  if (::write(in_fd, input.data(), input.size()) != static_cast<ssize_t>(input.size())) return {};
  ::lseek(in_fd, 0, SEEK_SET);
  const Argv argv(args);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in_fd, 0);
  posix_spawn_file_actions_adddup2(&fa, out_fd, 1);
  posix_spawn_file_actions_adddup2(&fa, err_fd, 2);
  pid_t pid = -1;
  Result r;
  if (::posix_spawn(&pid, argv.data()[0], &fa, nullptr, argv.data(), environ) == 0) {
    int st = 0;
    ::waitpid(pid, &st, 0);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  posix_spawn_file_actions_destroy(&fa);
  ::lseek(out_fd, 0, SEEK_SET);
  ::lseek(err_fd, 0, SEEK_SET);
  r.out = slurp(out_fd);
  r.err = slurp(err_fd);
  for (int fd : {out_fd, err_fd, in_fd}) ::close(fd);
  for (const char* p : {out_t, err_t, in_t}) ::unlink(p);
  return r;
}

// An interactive `mimic serve` child: ask() writes one line and reads one reply line.
class Session {
 public:
  explicit Session(const std::vector<std::string>& args) {
    int to_child[2], from_child[2];
    if (::pipe(to_child) != 0 || ::pipe(from_child) != 0) return;
    const Argv argv(args);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, to_child[0], 0);
    posix_spawn_file_actions_adddup2(&fa, from_child[1], 1);
    posix_spawn_file_actions_addclose(&fa, to_child[1]);
    posix_spawn_file_actions_addclose(&fa, from_child[0]);
    if (::posix_spawn(&pid_, argv.data()[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    ::close(to_child[0]);
    ::close(from_child[1]);
    in_ = ::fdopen(to_child[1], "w");
    out_ = ::fdopen(from_child[0], "r");
  }
  ~Session() {
    if (in_) std::fclose(in_);
    if (out_) std::fclose(out_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool ok() const { return pid_ > 0 && in_ && out_; }
  // One request line -> one reply line (without the newline); "" when the child closed stdout.
  std::string ask(const std::string& line) {
    std::fputs((line + "\n").c_str(), in_);
    std::fflush(in_);
    std::string reply;
    int c;
    while ((c = std::fgetc(out_)) != EOF && c != '\n') reply.push_back(static_cast<char>(c));
    return reply;
  }
  // Closes stdin and returns the exit status.
  int finish() {
    std::fclose(in_);
    in_ = nullptr;
    extra_ = slurp(::fileno(out_));
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  // Whatever the child wrote after the last reply (must be nothing).
  const std::string& trailing_output() const { return extra_; }

 private:
  pid_t pid_ = -1;
  std::FILE* in_ = nullptr;
  std::FILE* out_ = nullptr;
  std::string extra_;
};

}  // namespace run_mimic
