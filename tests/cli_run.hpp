#pragma once
// Runs the built dualmap program (DUALMAP_BINARY) for the CLI tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace dualmap::testing_cli {

struct CliRun {
  int status = -1;  ///< exit code; -1 when the program could not run or died by a signal
  std::string out;  ///< stdout and stderr together
};

/// Runs shell command `command` and collects its output (stdout and stderr) and exit code.
inline CliRun run_dualmap_command(const std::string& command) {
  CliRun r;
  const std::string cmd = "{ " + command + " ; } 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// Runs `dualmap ARGS` through the shell and collects its output and exit code.
inline CliRun run_dualmap(const std::string& args) {
  return run_dualmap_command(std::string(DUALMAP_BINARY) + " " + args);
}

/// Runs `ENV dualmap ARGS` in folder `dir` (so messages name paths relative to it); `env` is
/// a shell environment prefix such as "VK_DRIVER_FILES=/x.json", or "".
inline CliRun run_dualmap_in(const std::string& dir, const std::string& env, const std::string& args) {
  return run_dualmap_command("cd '" + dir + "' && " + env + (env.empty() ? "" : " ") +
                             std::string(DUALMAP_BINARY) + " " + args);
}

}  // namespace dualmap::testing_cli
