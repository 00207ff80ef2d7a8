#include "io/recover.h"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "io/run_file.h"
#include "io/run_schema.h"

namespace nf {

namespace {

struct H5 {  // closes an HDF5 handle
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~H5() {
    if (id >= 0) close(id);
  }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": cannot recover the run file (" + what + ")");
}

// Copies every attribute of the source's root onto the destination's root.
herr_t copy_attr(hid_t src, const char* name, const H5A_info_t*, void* dst_root) {
  H5 a(H5Aopen(src, name, H5P_DEFAULT), H5Aclose);
  H5 type(H5Aget_type(a.id), H5Tclose), space(H5Aget_space(a.id), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.id);
  std::vector<char> buf(static_cast<size_t>(std::max<hssize_t>(n, 1)) * H5Tget_size(type.id));
  if (H5Aread(a.id, type.id, buf.data()) < 0) return -1;
  H5 b(H5Acreate2(*static_cast<hid_t*>(dst_root), name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const herr_t st = H5Awrite(b.id, type.id, buf.data());
  if (H5Tdetect_class(type.id, H5T_VLEN) > 0 || H5Tis_variable_str(type.id) > 0)
    H5Dvlen_reclaim(type.id, space.id, H5P_DEFAULT, buf.data());  // variable-length strings
  return st;
}

herr_t copy_link(hid_t src, const char* name, const H5L_info_t*, void* dst_root) {
  return H5Ocopy(src, name, *static_cast<hid_t*>(dst_root), name, H5P_DEFAULT, H5P_DEFAULT);
}

hsize_t rows(hid_t file, const char* name) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return ~hsize_t(0);
  H5 d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  H5 s(H5Dget_space(d.id), H5Sclose);
  hsize_t dims[3] = {0, 0, 0};
  H5Sget_simple_extent_dims(s.id, dims, nullptr);
  return dims[0];
}

// Every per-frame dataset of run.h5 (io/run_schema.h).
const std::vector<const char*> kFrameSets = {
    h5::kFramesTime,           h5::kFramesPhase,        h5::kFramesPositions,       h5::kFramesBarTension,
    h5::kFramesSegmentForce,   h5::kFramesBodyPosition, h5::kFramesBodyOrientation, h5::kFramesDissipatorElongation,
    h5::kFramesAnchorReaction, h5::kFramesEnergy};

// Cuts the datasets to n rows (those missing are skipped).
void cut(hid_t file, const std::vector<const char*>& names, hsize_t n, const std::string& path) {
  for (const char* name : names) {
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0) continue;
    H5 d(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
    H5 s(H5Dget_space(d.id), H5Sclose);
    hsize_t dims[3] = {0, 0, 0};
    H5Sget_simple_extent_dims(s.id, dims, nullptr);
    dims[0] = n;
    if (H5Dset_extent(d.id, dims) < 0) fail(path, std::string("cannot cut ") + name);
  }
}

}  // namespace

Recovered recover_run_file(const std::string& path) {
  Recovered out;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the failed plain open below is expected
  {
    const hid_t plain = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (plain >= 0) {  // closed properly: nothing to do
      H5Fclose(plain);
      const RunReader r(path);
      out.frames = r.n_frames();
      out.samples = r.n_sensor_samples();
      if (out.frames > 0) out.t_last = r.frame_times().back();
      return out;
    }
  }
  out.was_open = true;
  const std::string tmp = path + ".recover-" + std::to_string(::getpid());
  {
    H5 src(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT), H5Fclose);
    if (src.id < 0) fail(path, "not even a SWMR reader opens it");
    H5 fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.id, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);  // the copied chunk indexes need it
    H5 dst(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), H5Fclose);
    if (dst.id < 0) fail(path, "cannot create " + tmp);
    hid_t dst_root = dst.id;
    hsize_t idx = 0;
    if (H5Aiterate2(src.id, H5_INDEX_NAME, H5_ITER_INC, &idx, copy_attr, &dst_root) < 0)
      fail(path, "cannot copy its attributes");
    if (H5Literate(src.id, H5_INDEX_NAME, H5_ITER_INC, nullptr, copy_link, &dst_root) < 0)
      fail(path, "cannot copy its groups");
    // Whole frames: the rows every frame dataset has (a kill between two appends leaves
    // some one row longer); whole sensor rows alike.
    hsize_t nf = ~hsize_t(0);
    for (const char* name : kFrameSets) nf = std::min(nf, rows(dst.id, name));
    if (nf == ~hsize_t(0)) fail(path, "it has no frames");
    cut(dst.id, kFrameSets, nf, path);
    const hsize_t ns = std::min(rows(dst.id, h5::kSensorsTime), rows(dst.id, h5::kSensorsValues));
    if (ns != ~hsize_t(0)) cut(dst.id, {h5::kSensorsTime, h5::kSensorsValues}, ns, path);
  }
  // The copy must open as a plain file before it replaces the original.
  {
    const hid_t check = H5Fopen(tmp.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (check < 0) {
      std::filesystem::remove(tmp);
      fail(path, "the copy does not open");
    }
    H5Fclose(check);
  }
  const RunReader r(tmp);
  out.frames = r.n_frames();
  out.samples = r.n_sensor_samples();
  if (out.frames > 0) out.t_last = r.frame_times().back();
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(path, "cannot replace it with the copy: " + ec.message());
  return out;
}

}  // namespace nf
