// Staged frames folder, program lookup and the ffmpeg movie. See output.h.
#include "output.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>

#include "io/run_folder.h"
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

extern char** environ;

namespace nf::viz {
namespace fs = std::filesystem;

namespace {

std::string unique_suffix() {
  static int counter = 0;
  return std::to_string(getpid()) + "-" + std::to_string(++counter);
}

// The last lines of a log file, for an error message.
std::string tail(const std::string& path, size_t max_lines = 6) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  std::string out;
  for (size_t i = lines.size() > max_lines ? lines.size() - max_lines : 0; i < lines.size(); ++i)
    out += (out.empty() ? "" : "\n") + lines[i];
  return out;
}

}  // namespace

StagedFolder::StagedFolder(const std::string& parent, const std::string& name) {
  final_ = (fs::path(parent) / name).string();
  staging_ = (fs::path(parent) / ("." + name + ".tmp-" + unique_suffix())).string();
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec) || ec)
    throw std::runtime_error("cannot create " + staging_ + ": " + ec.message());
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string StagedFolder::final_file(const std::string& file) const { return (fs::path(final_) / file).string(); }

void StagedFolder::commit() {
  std::error_code ec;
  // Move the old folder aside first, so the new one lands in one rename.
  std::string old;
  if (fs::exists(final_, ec)) {
    // A user's own files in the folder come along (only netfall's frame_NNNNN.png are
    // replaced, io/run_folder.h).
    for (const auto& e : fs::directory_iterator(final_, ec)) {
      const fs::path to = fs::path(staging_) / e.path().filename();
      if (is_frame_image(e.path().filename().string()) || fs::exists(to)) continue;
      std::error_code mv;
      fs::rename(e.path(), to, mv);
      if (mv) throw std::runtime_error("cannot keep " + e.path().string() + " in " + final_ + ": " + mv.message());
    }
    old = final_ + ".old-" + unique_suffix();
    fs::rename(final_, old, ec);
    if (ec) throw std::runtime_error("cannot replace " + final_ + ": " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    std::error_code ec2;
    if (!old.empty()) fs::rename(old, final_, ec2);
    throw std::runtime_error("cannot move " + staging_ + " to " + final_ + ": " + ec.message());
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

PngWriterThread::PngWriterThread(int width, int height, int compression_level)
    : width_(width), height_(height), level_(compression_level) {
  worker_ = std::thread([this] { run(); });
}

PngWriterThread::~PngWriterThread() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    queue_.clear();
  }
  cv_.notify_all();
  worker_.join();
}

void PngWriterThread::rethrow() {
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void PngWriterThread::submit(const std::vector<unsigned char>& rgba, const std::string& path) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return queue_.size() < 2 || error_; });
  rethrow();
  Job job;
  if (!spare_.empty()) {
    job.rgb = std::move(spare_.back());
    spare_.pop_back();
  }
  lock.unlock();
  const size_t n = rgba.size() / 4;
  job.rgb.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    job.rgb[3 * i] = rgba[4 * i];
    job.rgb[3 * i + 1] = rgba[4 * i + 1];
    job.rgb[3 * i + 2] = rgba[4 * i + 2];
  }
  job.path = path;
  lock.lock();
  queue_.push_back(std::move(job));
  lock.unlock();
  cv_.notify_all();
}

void PngWriterThread::finish() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  rethrow();
}

void PngWriterThread::run() {
  // The worker's own VTK objects: nothing here is shared with the rendering thread.
  vtkNew<vtkImageData> image;
  image->SetDimensions(width_, height_, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* rgb = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  vtkNew<vtkPNGWriter> png;
  png->SetInputData(image);
  png->SetCompressionLevel(level_);
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    try {
      std::copy(job.rgb.begin(), job.rgb.end(), rgb->GetPointer(0));
      rgb->Modified();
      const fs::path final_path(job.path);
      const fs::path tmp = final_path.parent_path() / ("." + final_path.filename().string() + ".tmp");
      png->SetFileName(tmp.c_str());
      png->Write();
      std::error_code ec;
      if (png->GetErrorCode() != 0 || !fs::exists(tmp, ec) || fs::file_size(tmp, ec) == 0)
        throw std::runtime_error("cannot write " + tmp.string() + " (disk full or not writable?)");
      fs::rename(tmp, final_path, ec);
      if (ec) throw std::runtime_error("cannot rename " + tmp.string() + ": " + ec.message());
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      if (!error_) error_ = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      busy_ = false;
      spare_.push_back(std::move(job.rgb));
    }
    cv_.notify_all();
  }
}

std::string find_program(const std::string& program) {
  if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');) {
    const std::string p = (fs::path(d.empty() ? "." : d) / program).string();
    if (access(p.c_str(), X_OK) == 0 && !fs::is_directory(p)) return p;
  }
  return "";
}

int run_program(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void encode_movie(const std::vector<std::string>& pngs, const std::string& out_mp4, int fps) {
  if (pngs.empty()) throw std::runtime_error("no frames to make " + out_mp4 + " from");
  if (find_program("ffmpeg").empty())
    throw std::runtime_error(
        "ffmpeg not found on PATH (needed for the movie): install ffmpeg "
        "(apt-get install ffmpeg)");
  // ffmpeg's image sequence wants consecutive numbers: link the frames as 0, 1, 2, ...
  const fs::path dir = fs::path(out_mp4).parent_path() / (".movie.tmp-" + unique_suffix());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(d, e);
    }
  } cleanup{dir};
  for (size_t i = 0; i < pngs.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "seq_%06zu.png", i);
    fs::create_symlink(fs::absolute(pngs[i]), dir / name, ec);
    if (ec) throw std::runtime_error("cannot link " + pngs[i] + ": " + ec.message());
  }
  const std::string tmp = (dir / "movie.mp4").string(), log = (dir / "ffmpeg.log").string();
  // ffmpeg reads its input as a pattern: a '%' of the folder's path is written "%%".
  std::string pattern;
  for (char ch : dir.string()) pattern += ch == '%' ? std::string("%%") : std::string(1, ch);
  pattern += "/seq_%06d.png";
  const std::vector<std::string> argv = {"ffmpeg", "-hide_banner", "-nostdin", "-loglevel", "error", "-y", "-framerate",
                                         std::to_string(fps > 0 ? fps : 25), "-i", pattern,
                                         // libx264 with yuv420p needs even sizes: pad odd ones by a pixel.
                                         "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt",
                                         "yuv420p", "-preset", "medium", "-crf", "20", "-movflags", "+faststart", tmp};
  const int rc = run_program(argv, log);
  if (rc != 0 || !fs::exists(tmp))
    throw std::runtime_error("ffmpeg failed making " + out_mp4 + " (exit " + std::to_string(rc) + "): " + tail(log));
  fs::rename(tmp, out_mp4, ec);
  if (ec) throw std::runtime_error("cannot move the movie to " + out_mp4 + ": " + ec.message());
}

}  // namespace nf::viz
