#include "poses/colmap_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>

#include "core/error.h"

extern char** environ;

namespace slowmark {

void ColmapRunnerOptions::Check() const {
  if (executable.empty()) throw UsageError("colmap: the executable name is empty");
  if (log_file.empty()) throw UsageError("colmap: a log file is required");
}

namespace {

// A spawned child with its merged stdout/stderr on a pipe.
struct Child {
  pid_t pid = -1;
  int read_fd = -1;
};

Child Spawn(const std::vector<std::string>& argv) {
  int fds[2];
  if (pipe(fds) != 0) throw Error(std::string("colmap: pipe failed: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  Child child;
  const int rc = posix_spawnp(&child.pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw Error("cannot start '" + argv[0] + "': " + std::strerror(rc));
  }
  child.read_fd = fds[0];
  return child;
}

// Reads the child's output to the end, line by line ('\r' also ends a line).
void Pump(int fd, const std::function<void(const std::string&)>& on_line) {
  std::string pending;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (ssize_t i = 0; i < n; ++i) {
      if (buffer[i] == '\n' || buffer[i] == '\r') {
        if (!pending.empty()) on_line(pending);
        pending.clear();
      } else {
        pending.push_back(buffer[i]);
      }
    }
  }
  if (!pending.empty()) on_line(pending);
}

int Wait(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(std::string("colmap: waitpid failed: ") + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

std::optional<std::string> ColmapVersion(const std::string& executable) {
  Child child;
  try {
    child = Spawn({executable, "help"});
  } catch (const Error&) {
    return std::nullopt;
  }
  std::string first;
  Pump(child.read_fd, [&first](const std::string& line) {
    if (first.empty() && line.find_first_not_of(' ') != std::string::npos) first = line;
  });
  close(child.read_fd);
  const int status = Wait(child.pid);
  if (status == 127 || first.empty()) return std::nullopt;  // posix_spawnp's exec failure
  return first;
}

void RequireColmap(const std::string& executable) {
  if (!ColmapVersion(executable))
    throw Error("'" + executable +
                "' cannot be started: install COLMAP (Debian: apt-get install colmap, which "
                "./setup.sh does) or pass its path with --colmap");
}

int RunColmap(const std::string& command, const std::vector<std::string>& args,
              const ColmapRunnerOptions& options,
              const std::function<void(const std::string&)>& on_line) {
  options.Check();
  std::ofstream log(options.log_file, std::ios::app);
  if (!log) throw Error(options.log_file.string() + ": cannot open the COLMAP log for writing");
  std::vector<std::string> argv = {options.executable, command};
  argv.insert(argv.end(), args.begin(), args.end());
  log << "$";
  for (const std::string& a : argv) log << " " << a;
  log << "\n";
  // COLMAP's output to a pipe is block-buffered, which would hold its progress lines back for
  // minutes: coreutils' stdbuf makes it line-buffered; without stdbuf, COLMAP runs as is.
  std::vector<std::string> line_buffered = {"stdbuf", "-oL", "-eL"};
  line_buffered.insert(line_buffered.end(), argv.begin(), argv.end());
  Child child;
  try {
    child = Spawn(line_buffered);
  } catch (const Error&) {
    child = Spawn(argv);
  }
  Pump(child.read_fd, [&](const std::string& line) {
    log << line << "\n";
    if (on_line) on_line(line);
  });
  close(child.read_fd);
  const int status = Wait(child.pid);
  log << "# exit status " << status << "\n";
  return status;
}

bool ParseColmapProgress(const std::string& line, long* done, long* total) {
  static const std::regex kBracket(R"((?:Processed file|Matching image|Matching block) \[(\d+)/(\d+)\])");
  static const std::regex kRegister(R"(Registering image #\d+ \((\d+)\))");
  std::smatch m;
  if (std::regex_search(line, m, kBracket)) {
    *done = std::stol(m[1]);
    *total = std::stol(m[2]);
    return true;
  }
  if (std::regex_search(line, m, kRegister)) {
    *done = std::stol(m[1]);
    *total = 0;
    return true;
  }
  return false;
}

}  // namespace slowmark
