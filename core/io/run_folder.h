#pragma once
// What netfall writes in a run folder, so that clearing or replacing it (run --force, a
// render replacing its frames) removes only those files and never a user's own.
#include <string>

namespace nf {

// The image folders: netfall render's series, certify's key frames, the movie's frames.
inline constexpr const char* kImageFolders[] = {"frames", "key_frames", "movie_frames"};
// The files netfall writes at the top of a run folder.
inline constexpr const char* kRunFiles[] = {"run.h5",       "run.xdmf",    "summary.json",
                                            "dossier.html", "dossier.pdf", "movie.mp4"};

// True for a file name netfall writes in an image folder: frame_NNNNN.png (5 digits or more).
bool is_frame_image(const std::string& file_name);

// Removes the image files netfall wrote in folder (is_frame_image), and the folder when
// nothing else is left in it; a user's files stay. Returns how many files were kept.
int remove_frame_images(const std::string& folder);

// An exclusive lock on a run folder for the life of a run, render or report (flock on the
// folder itself, so nothing is added to it): a second command on the same folder is
// refused, naming the holder's pid and command (from /proc/locks), instead of mixing two
// runs' files. The lock goes with the process, also when it is killed.
class FolderLock {
 public:
  // Throws std::runtime_error naming the folder and the holder when it is locked.
  // shared: a reader's lock (netfall compare): readers hold the folder together, and a
  // command's exclusive lock and theirs exclude each other.
  explicit FolderLock(const std::string& dir, bool shared = false);
  ~FolderLock();
  FolderLock(FolderLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock& operator=(FolderLock&&) = delete;

 private:
  int fd_ = -1;
};

// Creates dir when it is missing and takes its lock (FolderLock). Throws std::runtime_error.
FolderLock lock_run_folder(const std::string& dir);

}  // namespace nf
