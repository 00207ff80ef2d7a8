#include "io/run_folder.h"

#include <cctype>
#include <filesystem>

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

}  // namespace nf
