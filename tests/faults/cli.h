#pragma once
// Calling the netfall binary from a test: run a command and keep its exit code and output,
// start one in the background, wait for a file, quote for the shell, a scratch folder.
// NETFALL_BIN is the built command (tests/CMakeLists.txt).
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace nf::cli {

namespace fs = std::filesystem;

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A fresh folder under /tmp, removed with everything in it at the end of the scope.
struct TempDir {
  std::string path;
  explicit TempDir(const std::string& prefix = "nf_test") {
    std::string t = "/tmp/" + prefix + "_XXXXXX";
    if (!::mkdtemp(t.data())) throw std::runtime_error(t + ": mkdtemp failed");
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

inline std::string sh_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

struct CmdResult {
  int rc = -1;  // exit code, or 128 + the signal that ended it
  std::string out, err;
};

// Runs a shell command line, its output captured in files in dir.
inline CmdResult run_command(const std::string& dir, const std::string& command) {
  const std::string o = dir + "/stdout.txt", e = dir + "/stderr.txt";
  const std::string cmd = command + " >" + sh_quote(o) + " 2>" + sh_quote(e);
  const int st = std::system(cmd.c_str());
  CmdResult r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  r.out = read_file(o);
  r.err = read_file(e);
  std::error_code ec;
  fs::remove(o, ec);
  fs::remove(e, ec);
  return r;
}

// Runs `netfall args` (args already quoted for the shell), its output captured in files in dir.
inline CmdResult netfall(const std::string& dir, const std::string& args) {
  return run_command(dir, sh_quote(NETFALL_BIN) + " " + args);
}

// `netfall args` started in the background (fork + exec), its stdout and stderr into log;
// killed (SIGKILL) and reaped at the end of the scope when it was not waited for, so a test
// that fails half-way leaves no run behind.
class Background {
 public:
  Background(const std::string& log, const std::vector<std::string>& args) : pid_(::fork()) {
    if (pid_ != 0) return;
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, STDERR_FILENO);
    ::dup2(out, STDOUT_FILENO);
    std::vector<char*> argv{const_cast<char*>(NETFALL_BIN)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(NETFALL_BIN, argv.data());
    ::_exit(127);
  }
  ~Background() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  pid_t pid() const { return pid_; }
  // Sends sig; false when it cannot.
  bool signal(int sig) const { return pid_ > 0 && ::kill(pid_, sig) == 0; }
  // Waits for the end; the raw wait status (WIFEXITED...), -1 when there is nothing to wait for.
  int wait_status() {
    int st = -1;
    if (pid_ <= 0 || ::waitpid(pid_, &st, 0) != pid_) return -1;
    pid_ = -1;
    return st;
  }
  // The same when it has ended already; false while it runs.
  bool poll_status(int& st) {
    if (pid_ <= 0 || ::waitpid(pid_, &st, WNOHANG) != pid_) return false;
    pid_ = -1;
    return true;
  }
  // Waits for the end: the exit code, or 128 + the signal that ended it.
  int wait() { return exit_code(wait_status()); }
  static int exit_code(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0); }

 private:
  pid_t pid_;
};

// Waits (at most 60 s) until file exists and holds text.
inline bool wait_for(const std::string& file, const std::string& text) {
  for (int k = 0; k < 600; ++k) {
    if (read_file(file).find(text) != std::string::npos) return true;
    ::usleep(100000);
  }
  return false;
}

// name -> contents of every file below dir ("<dir>" for a folder).
inline std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    m[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? read_file(e.path()) : "<dir>";
  return m;
}

// What differs between two snapshots, one file a line ("" when nothing does).
inline std::string what_changed(const std::map<std::string, std::string>& before,
                                const std::map<std::string, std::string>& after) {
  std::string d;
  for (const auto& [name, text] : before) {
    const auto it = after.find(name);
    if (it == after.end())
      d += "removed " + name + "\n";
    else if (it->second != text)
      d += "changed " + name + " (" + std::to_string(text.size()) + " -> " + std::to_string(it->second.size()) +
           " bytes)\n";
  }
  for (const auto& [name, text] : after)
    if (!before.count(name)) d += "added " + name + "\n";
  return d;
}

// A grid whose 100 s of simulated time take longer than any test (0.2 s per second of wall
// time on an idle core): long enough to be stopped, killed or locked against; about 180 kB
// per frame in run.h5.
inline const std::string kLongGrid = R"([solver]
dt = 1e-5
[[cable_grid]]
name = "g"
origin = [0.0, 0.0, 0.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 4.0, 0.0]
cells_u = 60
cells_v = 60
diameter = 0.004
[[phase]]
name = "long"
duration = 100.0
)";

}  // namespace nf::cli
