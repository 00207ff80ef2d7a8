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

}  // namespace nf
