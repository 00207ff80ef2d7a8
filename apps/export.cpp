#include "export.h"

#include <cstdio>
#include <filesystem>

#include "export_vtk.h"
#include "io/export_csv.h"
#include "io/run_folder.h"

namespace nf::app {

int cmd_export(const std::string& dir, bool csv, bool vtk, int every, const std::string& out) {
  namespace fs = std::filesystem;
  if (!csv && !vtk) {
    std::fprintf(stderr, "netfall export: say what to write: --csv, --vtk or both\n");
    return 2;
  }
  const fs::path h5 = fs::path(dir) / "run.h5";
  const std::string to = out.empty() ? (fs::path(dir) / "export").string() : out;
  try {
    if (!fs::exists(h5)) throw std::runtime_error(h5.string() + ": not a run folder (no run.h5)");
    // A run still writing the folder is refused; an export elsewhere only reads it.
    const FolderLock lock(dir, /*shared=*/!out.empty());
    if (csv)
      for (const std::string& f : export_csv(h5.string(), to)) std::printf("%s\n", f.c_str());
    if (vtk) {
      const int n = viz::export_vtk(h5.string(), to, every);
      std::printf("%s (%d frames in %s/vtk/)\n", (fs::path(to) / "run.pvd").c_str(), n, to.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netfall export: %s\n", e.what());
    return 4;
  }
}

}  // namespace nf::app
