#include "io/run_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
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

FolderLock::FolderLock(const std::string& dir, const std::string& command) {
  const std::string path = (fs::path(dir) / kLockFile).string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot create the lock file (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[256] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string holder = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "another netfall";
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    throw std::runtime_error(dir + ": in use by " + holder + " (lock " + path + "); wait for it or use another folder");
  }
  const std::string me = "pid " + std::to_string(::getpid()) + " (netfall " + command + ")\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // The lock holds without the note; only the refusal message of another command is vaguer.
  }
}

FolderLock lock_run_folder(const std::string& dir, const std::string& command) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create folder (" + ec.message() + ")");
  return FolderLock(dir, command);
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace nf
