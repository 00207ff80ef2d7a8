#include "io/run_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace nf {

namespace fs = std::filesystem;

bool is_frame_image(const std::string& n) {
  const std::string head = "frame_", tail = ".png";
  if (n.size() < head.size() + 5 + tail.size() || n.compare(0, head.size(), head) != 0 ||
      n.compare(n.size() - tail.size(), tail.size(), tail) != 0)
    return false;
  for (size_t i = head.size(); i < n.size() - tail.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(n[i]))) return false;
  return true;
}

int remove_frame_images(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  int kept = 0;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (e.is_regular_file(ec) && is_frame_image(e.path().filename().string()))
      fs::remove(e.path(), ec);
    else
      ++kept;
  }
  if (kept == 0) fs::remove(folder, ec);
  return kept;
}

namespace {

// The pid holding a flock on the file (dev, ino), from /proc/locks; 0 when not found.
long lock_holder(dev_t dev, ino_t ino) {
  std::ifstream in("/proc/locks");
  char want[64];
  std::snprintf(want, sizeof want, "%02x:%02x:%lu", major(dev), minor(dev), static_cast<unsigned long>(ino));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string id, type, mode, rw, where;
    long pid = 0;
    if (ls >> id >> type >> mode >> rw >> pid >> where && type == "FLOCK" && where == want) return pid;
  }
  return 0;
}

std::string command_of(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::replace(c.begin(), c.end(), '\0', ' ');
  while (!c.empty() && c.back() == ' ') c.pop_back();
  return c;
}

}  // namespace

FolderLock::FolderLock(const std::string& dir, bool shared) {
  // The lock is on the folder itself: no file is added to it.
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(dir + ": cannot open the folder (" + std::strerror(errno) + ")");
  if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) == 0) return;
  struct stat st {};
  const bool known = ::fstat(fd_, &st) == 0;
  ::close(fd_);
  fd_ = -1;
  const long pid = known ? lock_holder(st.st_dev, st.st_ino) : 0;
  std::string holder = "another netfall";
  if (pid > 0) {
    holder = "pid " + std::to_string(pid);
    const std::string cmd = command_of(pid);
    if (!cmd.empty()) holder += " (" + cmd + ")";
  }
  throw std::runtime_error(dir + ": in use by " + holder + "; wait for it or use another folder");
}

FolderLock lock_run_folder(const std::string& dir) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(dir, ec)) && !fs::exists(dir, ec))
    throw std::runtime_error(dir + ": is a symbolic link to " + fs::read_symlink(dir, ec).string() +
                             ", which does not exist");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create folder (" + ec.message() + ")");
  return FolderLock(dir);
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace nf
