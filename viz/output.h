#pragma once
// Files the renderer leaves: a frames folder that appears whole or not at all, PNGs written
// under a temporary name and renamed, and the movie made by ffmpeg.
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace nf::viz {

// A temporary folder beside DIR/<name>; commit() swaps it in for DIR/<name> (replacing an
// old one); destroyed before commit() it removes itself and leaves DIR/<name> untouched.
class StagedFolder {
 public:
  StagedFolder(const std::string& parent, const std::string& name);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::string& staging() const { return staging_; }
  const std::string& final_path() const { return final_; }
  // Path of file inside the folder as it will be after commit().
  std::string final_file(const std::string& file) const;
  void commit();

 private:
  std::string staging_, final_;
  bool committed_ = false;
};

// Writes frames as PNG on a worker thread, so that compressing one frame overlaps
// rendering the next. Each file is written under a temporary name in its folder and
// renamed when complete. At most two frames wait: memory stays bounded.
class PngWriterThread {
 public:
  PngWriterThread(int width, int height, int compression_level);
  // Joins the worker; frames still waiting are dropped.
  ~PngWriterThread();
  PngWriterThread(const PngWriterThread&) = delete;
  PngWriterThread& operator=(const PngWriterThread&) = delete;

  // Queues rgba (4 * width * height bytes, bottom row first; alpha dropped) for path.
  // Blocks while two frames wait; throws the worker's first error.
  void submit(const std::vector<unsigned char>& rgba, const std::string& path);
  // Waits until every queued frame is on disk; throws the worker's first error.
  void finish();

 private:
  struct Job {
    std::vector<unsigned char> rgb;
    std::string path;
  };
  void run();
  void rethrow();

  const int width_, height_, level_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> queue_;
  std::vector<std::vector<unsigned char>> spare_;  // buffers to reuse
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread worker_;
};

// The full path of program on PATH, or "".
std::string find_program(const std::string& program);

// Runs argv (argv[0] looked up on PATH) with stdout and stderr to log_path; returns the
// exit status (-1 if it could not start or was killed).
int run_program(const std::vector<std::string>& argv, const std::string& log_path);

// Encodes the PNGs (in order) into out_mp4 with ffmpeg (libx264, yuv420p, even size),
// writing a temporary file and renaming it. Throws std::runtime_error with ffmpeg's last
// messages on failure.
void encode_movie(const std::vector<std::string>& pngs, const std::string& out_mp4, int fps);

}  // namespace nf::viz
