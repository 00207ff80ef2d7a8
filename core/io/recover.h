#pragma once
// A run killed with SIGKILL (or a machine that lost power) leaves run.h5 marked as open by
// its SWMR writer: h5py, h5dump and ParaView refuse it, and no summary.json was written.
// recover_run_file makes the file readable by every HDF5 tool, keeping its whole frames.
#include <string>

namespace nf {

struct Recovered {
  bool was_open = false;  // the file was still marked open by its writer (killed)
  int frames = 0;         // whole frames kept
  int samples = 0;        // whole sensor rows kept
  double t_last = 0;      // [s] time of the last frame kept
};

// Copies the file's objects (read through SWMR, which opens a killed writer's file) into a
// fresh file, cuts the frame and sensor datasets to their whole rows, checks that the copy
// opens without SWMR, and renames it over path. A file that opens already is left as it
// is. Throws std::runtime_error naming the file.
Recovered recover_run_file(const std::string& path);

}  // namespace nf
