// SPDX-License-Identifier: GPL-3.0-or-later
// run_limited SECONDS REPORT COMMAND [ARGS...]: runs COMMAND, killing it (and its process
// group) after SECONDS, and writes one line to the file REPORT:
//   exit=N | signal=NAME | timeout   rss_kb=K ms=T
// K is the command's peak resident memory (getrusage of the child). Used by the bad-input
// catalogue (tests/bad_inputs.sh) to tell a crash, a hang and a memory bomb from an answer.
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: run_limited SECONDS REPORT COMMAND [ARGS...]\n");
    return 2;
  }
  const double seconds = std::atof(argv[1]);
  std::FILE* report = std::fopen(argv[2], "w");
  if (!report) {
    std::perror("run_limited: the report file");
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t child = fork();
  if (child < 0) {
    std::perror("run_limited: fork");
    return 2;
  }
  if (child == 0) {
    setpgid(0, 0);
    execvp(argv[3], argv + 3);
    std::perror("run_limited: exec");
    _exit(127);
  }
  setpgid(child, child);
  int status = 0;
  struct rusage usage {};
  bool timed_out = false;
  for (;;) {
    const pid_t r = wait4(child, &status, WNOHANG, &usage);
    if (r == child) break;
    if (r < 0 && errno != EINTR) {
      std::perror("run_limited: wait");
      return 2;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (elapsed > seconds && !timed_out) {
      timed_out = true;
      kill(-child, SIGKILL);
    }
    usleep(2000);
  }
  const long ms = static_cast<long>(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  if (timed_out)
    std::fprintf(report, "timeout");
  else if (WIFSIGNALED(status))
    std::fprintf(report, "signal=%s", strsignal(WTERMSIG(status)));
  else
    std::fprintf(report, "exit=%d", WEXITSTATUS(status));
  std::fprintf(report, " rss_kb=%ld ms=%ld\n", usage.ru_maxrss, ms);
  return std::fclose(report) == 0 ? 0 : 2;
}
