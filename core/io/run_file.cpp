// run.h5 writer and reader on the HDF5 C API (1.10). Design notes:
// - SWMR: a file in SWMR-write mode cannot gain new objects or attributes, so the
//   constructor creates everything (attributes, topology, empty extendible datasets) before
//   H5Fstart_swmr_write; appends only extend datasets and write hyperslabs.
// - Zero-size kinds (no bars, bodies, sensors) keep their datasets; a zero dimension is
//   declared unlimited so its chunk dimension (which must be >= 1) stays legal.
// - Appends reuse memory dataspaces and conversion buffers sized once; the only per-call
//   allocations are the file dataspace handles HDF5 hands out.
// - Every HDF5 failure becomes std::runtime_error naming the file and the object, with
//   the innermost message of HDF5's error stack (automatic printing is switched off).
#include "io/run_file.h"

#include <unistd.h>

#include <chrono>

#include <random>
#include "base/hash.h"
#include "io/h5_util.h"
#include "io/run_schema.h"

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "components/registry.h"

namespace nf {
namespace {

using namespace h5util;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read and written raw");

constexpr int kFormatVersion = 1;
// The ledger's terms in /frames/energy's columns (State::energy, Ledger).
constexpr hsize_t kEnergyTerms = 10;
constexpr hsize_t kSensorBlock = 256;  // rows buffered before a sensor write
// Each flush rewrites the partly filled last chunk whole, so chunks stay small enough that
// flushing every frame costs little: sensor chunks match the block, frame chunks aim at
// ~8 KiB (a big net's row is a chunk on its own).
constexpr hsize_t kSensorChunkRows = 256;      // rows per sensor chunk
constexpr size_t kFrameChunkTarget = 8 << 10;  // [B] frame chunk aims at this size
constexpr hsize_t kFrameChunkRowsMax = 256;
constexpr size_t kChunkMax = 1 << 20;               // [B] no chunk larger than ~1 MiB
constexpr size_t kPhaseName = 64, kPhaseType = 16;  // fixed string sizes incl. NUL

// One row of the phase table as it sits in memory (and, packed the same, in the file).
struct PhaseRow {
  char name[kPhaseName];
  char type[kPhaseType];
  double t_start;  // [s]
  double t_end;    // [s]
  int64_t steps;
};

Id phase_type() {
  Id t(H5Tcreate(H5T_COMPOUND, sizeof(PhaseRow)), H5Tclose);
  Id name = fixed_string_type(kPhaseName), type = fixed_string_type(kPhaseType);
  H5Tinsert(t.get(), "name", HOFFSET(PhaseRow, name), name.get());
  H5Tinsert(t.get(), "type", HOFFSET(PhaseRow, type), type.get());
  H5Tinsert(t.get(), "t_start", HOFFSET(PhaseRow, t_start), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "t_end", HOFFSET(PhaseRow, t_end), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "steps", HOFFSET(PhaseRow, steps), H5T_NATIVE_INT64);
  return t;
}

// A dataset that grows along its first dimension, one block of rows at a time.
struct Extendible {
  std::string name;  // full path, for messages
  Id dset;
  Id mem;  // memory space (block_rows, row...); a prefix is selected
  hid_t mem_type = -1;
  std::vector<hsize_t> dims;  // current extent: (rows, row...)
  hsize_t row_elems = 1;      // elements per row
  bool dirty = false;         // written since the last flush
};

// Creates an empty extendible dataset; chunk_rows is capped so a chunk stays <= ~1 MiB.
Extendible make_extendible(hid_t loc, const std::string& file, const std::string& name, hid_t file_type, hid_t mem_type,
                           const std::vector<hsize_t>& row, hsize_t chunk_rows, hsize_t block_rows) {
  Extendible e;
  e.name = name;
  e.mem_type = mem_type;
  e.dims.assign(1, 0);
  e.dims.insert(e.dims.end(), row.begin(), row.end());
  std::vector<hsize_t> maxdims(e.dims.size()), chunk(e.dims.size());
  maxdims[0] = H5S_UNLIMITED;
  const size_t elem = H5Tget_size(file_type);
  size_t row_bytes = elem;
  for (size_t i = 0; i < row.size(); ++i) {
    // A zero dimension is declared unlimited so a chunk of 1 along it is legal.
    maxdims[i + 1] = row[i] == 0 ? H5S_UNLIMITED : row[i];
    chunk[i + 1] = std::max<hsize_t>(row[i], 1);
    row_bytes *= chunk[i + 1];
    e.row_elems *= row[i];
  }
  // Very wide rows (huge nets): split the second dimension to keep chunks near 1 MiB.
  if (row_bytes > kChunkMax && row.size() >= 1) {
    size_t per_entry = row_bytes / chunk[1];
    chunk[1] = std::max<hsize_t>(1, kChunkMax / per_entry);
    row_bytes = per_entry * chunk[1];
  }
  chunk[0] = std::clamp<hsize_t>(kChunkMax / row_bytes, 1, chunk_rows);

  Id space(H5Screate_simple(static_cast<int>(e.dims.size()), e.dims.data(), maxdims.data()), H5Sclose);
  Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), file,
               "cannot set chunks of " + name);
  e.dset = Id(check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), file,
                    "cannot create dataset " + name),
              H5Dclose);
  std::vector<hsize_t> mdims = e.dims;
  mdims[0] = block_rows;
  e.mem = Id(H5Screate_simple(static_cast<int>(mdims.size()), mdims.data(), nullptr), H5Sclose);
  return e;
}

// Appends rows (row-major, rows * row_elems values) to an extendible dataset.
void append_rows(Extendible& e, const std::string& file, const void* data, hsize_t rows) {
  if (rows == 0) return;
  e.dims[0] += rows;
  if (H5Dset_extent(e.dset.get(), e.dims.data()) < 0) {
    e.dims[0] -= rows;
    fail(file, "cannot extend dataset " + e.name);  // failure path only
  }
  e.dirty = true;
  if (e.row_elems == 0) return;  // zero-width rows: the extent is all there is
  Id fs(check(H5Dget_space(e.dset.get()), file, "cannot get dataspace of", e.name), H5Sclose);
  std::vector<hsize_t>& d = e.dims;
  // start/count on the stack: at most rank 3
  hsize_t start[3] = {d[0] - rows, 0, 0}, count[3] = {rows, 1, 1};
  for (size_t i = 1; i < d.size(); ++i) count[i] = d[i];
  check_status(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), file,
               "cannot select rows of", e.name);
  hsize_t mstart[3] = {0, 0, 0};
  check_status(H5Sselect_hyperslab(e.mem.get(), H5S_SELECT_SET, mstart, nullptr, count, nullptr), file,
               "cannot select memory rows of", e.name);
  check_status(H5Dwrite(e.dset.get(), e.mem_type, e.mem.get(), fs.get(), H5P_DEFAULT, data), file,
               "cannot write dataset", e.name);
}

void flush_dataset(Extendible& e, const std::string& file) {
  if (!e.dirty) return;
  check_status(H5Dflush(e.dset.get()), file, "cannot flush dataset", e.name);
  e.dirty = false;
}

}  // namespace

// ===================================================================== RunWriter

struct RunWriter::Impl {
  std::string path;
  Id file;
  Extendible time, phase, positions, tension, body_pos, body_q;  // /frames
  Extendible seg_force;                                          // /frames/segment_force
  Extendible dev_elong, anchor_reac, energy;                     // /frames: devices, anchors, ledger
  Extendible s_time, s_values;                                   // /sensors
  Extendible phases;
  Id phase_mem_type;
  int n_node = 0, n_bar = 0, n_body = 0, n_sensor = 0, n_seg = 0;
  std::vector<int> seg_kind, seg_group;  // (n_seg) what each drawn segment is, and its index
  // (n_seg_kind) each segment kind's force of an element [N] (ComponentKind::segment_force)
  std::vector<double (*)(const Model&, const State&, int)> seg_force_of;
  const Model* model = nullptr;
  std::vector<float> seg_buf;   // (n_seg) [N]
  std::vector<float> dev_buf;   // (n_dev) [m]
  std::vector<float> reac_buf;  // (n_anchor * 3) [N]
  // Reusable buffers, sized once.
  std::vector<float> tension_buf;  // (n_bar) [N]
  std::vector<double> quat_buf;    // (n_body * 4) w, x, y, z
  std::vector<double> sensor_t;    // (kSensorBlock) [s]
  std::vector<double> sensor_v;    // (kSensorBlock * n_sensor) [N]
  hsize_t sensor_rows = 0;         // buffered rows

  Extendible* frame_sets[10] = {&positions, &tension,  &seg_force, &dev_elong, &anchor_reac,
                                &energy,    &body_pos, &body_q,    &phase,     &time};

  void require_open() const {
    if (!file.valid()) throw std::runtime_error(path + ": run file is already closed");
  }

  void write_sensor_block() {
    if (sensor_rows == 0) return;
    append_rows(s_values, path, sensor_v.data(), sensor_rows);
    append_rows(s_time, path, sensor_t.data(), sensor_rows);
    sensor_rows = 0;
  }

  void flush_all() {
    write_sensor_block();
    for (Extendible* e : frame_sets) flush_dataset(*e, path);
    flush_dataset(s_values, path);
    flush_dataset(s_time, path);
    flush_dataset(phases, path);
  }
};

std::string scene_hash_of(const std::string& text) { return fnv1a_hex(text); }

// [s] every phase to its full duration
static double phases_duration(const Model& m) {
  double t = 0;
  for (const Phase& p : m.phases) t += p.duration;
  return t;
}

double estimate_run_bytes(const Model& m) {
  const double t = phases_duration(m);
  const double frames = std::floor(t * m.output.frame_rate) + 2, samples = std::floor(t * m.output.force_rate) + 2;
  // [B] time + phase, f64 xyz, f32 forces, body x + q, device elongations, anchor
  // reactions, the ledger's terms; and the XDMF views' blocks' vertices (a sphere: 114)
  const double frame = 12.0 + 24.0 * m.nodes.size() + 4.0 * m.bars.size() + 4.0 * m.contact_set.segments() +
                       56.0 * m.bodies.size() + 4.0 * m.dissipators.size() + 12.0 * m.anchors.size() +
                       8.0 * kEnergyTerms + 24.0 * 114 * m.bodies.size();
  return frames * frame + samples * 8.0 * (1 + m.sensors.size());
}

std::string run_size_error(const Model& m) {
  const double bytes = estimate_run_bytes(m);
  if (bytes <= m.output.max_bytes) return "";
  const double t = phases_duration(m);  // [s]
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: output.max_size_gb: the run would write about %.3g GB to run.h5 (%d nodes, %d segments, frames at "
                "%.4g Hz over %.4g s of phases), above the limit of %.3g GB: lower output.frame_rate, shorten the "
                "phases or raise output.max_size_gb",
                m.output.where.c_str(), bytes / 1e9, m.nodes.size(), m.contact_set.segments(), m.output.frame_rate, t,
                m.output.max_bytes / 1e9);
  return buf;
}

std::string new_run_id() {
  std::random_device rd;
  const uint64_t t = static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  const uint64_t id =
      ((static_cast<uint64_t>(rd()) << 32) ^ rd()) ^ (t * 0x9e3779b97f4a7c15ull) ^ static_cast<uint64_t>(::getpid());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(id));
  return buf;
}

namespace {

const char* const kEnergyTermNames[kEnergyTerms] = {
    "kinetic_J",  "gravitational_J", "elastic_J",     "damping_J", "contact_damping_J",
    "friction_J", "brakes_J",        "net_plastic_J", "sliding_J", "external_J"};

void write_pairs(hid_t root, const std::string& f, const char* name, const std::vector<int>& a,
                 const std::vector<int>& b) {
  std::vector<int> flat;
  for (size_t i = 0; i < a.size(); ++i) flat.insert(flat.end(), {a[i], b[i]});
  write_array(root, f, name, {a.size(), 2}, H5T_STD_I32LE, H5T_NATIVE_INT, flat.empty() ? nullptr : flat.data());
}

// Names of the elements the frames' columns belong to: devices, clips, sliding cables.
void write_element_names(hid_t root, const std::string& f, const Model& m) {
  const Dissipators& d = m.dissipators;
  std::vector<std::string> dn(d.name), cn(m.clips.name), sn(m.sliding.name);
  dn.resize(d.size());
  cn.resize(m.clips.size());
  write_strings(root, f, h5::kTopologyDissipatorNames, dn);
  write_pairs(root, f, h5::kTopologyDissipatorNodes, d.n0, d.n1);
  write_doubles(root, f, h5::kTopologyDissipatorRestLength, d.rest_len);
  write_strings(root, f, h5::kTopologyClipNames, cn);
  write_pairs(root, f, h5::kTopologyClipNodes, m.clips.n0, m.clips.n1);
  write_strings(root, f, h5::kTopologySlidingCableNames, sn);
  write_strings(root, f, h5::kTopologyEnergyTerms,
                std::vector<std::string>(kEnergyTermNames, kEnergyTermNames + kEnergyTerms));
}

// Every dataset's "units" attribute (run_schema.h's kUnits; the bodies' own datasets).
void write_every_units(hid_t root, const std::string& f, int n_body) {
  auto put = [&](const std::string& path, const char* units) {
    if (H5Lexists(root, path.c_str(), H5P_DEFAULT) > 0) h5util::write_units(root, f, path, units);
  };
  for (const h5::DatasetUnit& u : h5::kUnits) put(u.path, u.units);
  for (int i = 0; i < n_body; ++i) {
    const std::string b = std::string(h5::kBodies) + "/" + std::to_string(i);
    put(b + "/vertices", "m");
    put(b + "/faces", "-");
    put(b + "/face_offsets", "-");
  }
}

}  // namespace

RunWriter::RunWriter(const std::string& path, const Model& m, const std::string& version, const std::string& revision,
                     const std::string& run_id)
    : p_(std::make_unique<Impl>()) {
  silence_hdf5();
  Impl& w = *p_;
  w.path = path;
  w.n_node = m.nodes.size();
  w.n_bar = m.bars.size();
  w.n_body = m.bodies.size();
  w.n_sensor = m.sensors.size();
  w.model = &m;  // outlives the writer: the runner holds both
  const std::string& f = path;

  // Latest format: SWMR needs its checksummed metadata and new chunk indexes.
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), f, "cannot set format bounds");
  w.file =
      Id(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), f, "cannot create file"), H5Fclose);
  hid_t root = w.file.get();

  // Provenance.
  write_attr_string(root, f, "scene_text", m.scene_text);
  write_attr_string(root, f, "scene_file_text", m.scene_file_text);
  std::string changes;
  for (const std::string& c : m.scene_changes) changes += c + "\n";
  write_attr_string(root, f, "scene_overrides", changes);
  write_attr_string(root, f, "scene_path", m.scene_path);
  write_attr_string(root, f, "program_version", version);
  write_attr_string(root, f, "source_revision", revision);
  write_attr_string(root, f, "run_id", run_id);
  write_attr_string(root, f, "scene_hash", scene_hash_of(m.scene_text));
  write_attr_double(root, f, "dt", m.dt);
  write_attr_double(root, f, "frame_rate", m.output.frame_rate);
  write_attr_double(root, f, "force_rate", m.output.force_rate);
  write_attr_int(root, f, "format_version", kFormatVersion);

  // Topology.
  {
    Id g = make_group(root, f, h5::kTopology);
    const auto nn = static_cast<hsize_t>(w.n_node), nb = static_cast<hsize_t>(w.n_bar);
    if (m.nodes.name.size() == nn) {
      write_strings(root, f, h5::kTopologyNodeNames, m.nodes.name);
    } else {
      // Unnamed nodes: keep the dataset (n_node long) so readers can rely on it.
      std::vector<std::string> names(nn);
      for (hsize_t i = 0; i < nn; ++i) names[i] = "node[" + std::to_string(i) + "]";
      write_strings(root, f, h5::kTopologyNodeNames, names);
    }
    write_doubles(root, f, h5::kTopologyNodeMass, m.nodes.mass);
    {
      // Variable-length, so no name is cut: the /phases rows (fixed-size, as SWMR appends
      // them) point here by their order.
      std::vector<std::string> phase_names;
      for (const Phase& ph : m.phases) phase_names.push_back(ph.name);
      write_strings(root, f, h5::kTopologyPhaseNames, phase_names);
    }
    std::vector<int> bn(2 * nb);
    for (hsize_t i = 0; i < nb; ++i) {
      bn[2 * i] = m.bars.n0[i];
      bn[2 * i + 1] = m.bars.n1[i];
    }
    write_array(root, f, h5::kTopologyBarNodes, {nb, 2}, H5T_STD_I32LE, H5T_NATIVE_INT, bn.data());
    std::vector<double> rest(m.bars.rest_len);
    rest.resize(nb, 0.0);
    write_doubles(root, f, h5::kTopologyBarRestLength, rest);
    std::vector<int> cable(m.bars.cable);
    cable.resize(nb, -1);
    write_ints(root, f, h5::kTopologyBarCable, cable);
    std::vector<std::string> cable_names;
    for (const CableInfo& c : m.cables) cable_names.push_back(c.name);
    write_strings(root, f, h5::kTopologyCableNames, cable_names);
    // Every drawn segment of every kind (the contact segments): its kind, an index into
    // segment_kind_names (the component kind's name: "cable", "sliding_cable",
    // "ring_net", "dissipator", ...); group = its element in that kind (bar, segment,
    // ring, device).
    {
      const ContactSet& cs = m.contact_set;
      w.n_seg = cs.segments();
      std::vector<int> sn(2 * w.n_seg);
      for (int e = 0; e < w.n_seg; ++e) {
        sn[2 * e] = cs.seg0[e];
        sn[2 * e + 1] = cs.seg1[e];
      }
      w.seg_kind = cs.seg_kind;
      w.seg_group = cs.seg_group;
      for (int k : cs.kind_index) w.seg_force_of.push_back(component_kinds()[k].segment_force);
      write_array(root, f, h5::kTopologySegments, {static_cast<hsize_t>(w.n_seg), 2}, H5T_STD_I32LE, H5T_NATIVE_INT,
                  sn.data());
      write_ints(root, f, h5::kTopologySegmentKind, w.seg_kind);
      write_ints(root, f, h5::kTopologySegmentGroup, w.seg_group);
      write_strings(root, f, h5::kTopologySegmentKindNames, cs.kind_names);
      w.seg_buf.assign(w.n_seg, 0.0f);
      // Posts, for rendering as cylinders: head and base nodes, outer diameter [m].
      std::vector<int> pn;
      std::vector<double> pd;
      for (int q = 0; q < m.posts.size(); ++q) {
        const int a = m.posts.first_att[q], n = m.posts.n_att[q];
        pn.push_back(m.posts.att_node[a]);          // highest attachment: the head
        pn.push_back(m.posts.att_node[a + n - 1]);  // lowest: the base
        pd.push_back(m.posts.outer_diameter[q]);
      }
      write_array(root, f, h5::kTopologyPostNodes, {static_cast<hsize_t>(m.posts.size()), 2}, H5T_STD_I32LE,
                  H5T_NATIVE_INT, pn.empty() ? nullptr : pn.data());
      write_doubles(root, f, h5::kTopologyPostDiameter, pd);
      write_strings(root, f, h5::kTopologyPostNames, m.posts.name);
    }
    write_ints(root, f, h5::kTopologyAnchorNodes, m.anchors.node);
    std::vector<std::string> anchor_names(m.anchors.name);
    anchor_names.resize(m.anchors.node.size());
    write_strings(root, f, h5::kTopologyAnchorNames, anchor_names);
    write_element_names(root, f, m);
  }

  // Body shapes, for rendering.
  {
    Id g = make_group(root, f, h5::kBodies);
    for (int i = 0; i < w.n_body; ++i) {
      const std::string name = std::string(h5::kBodies) + "/" + std::to_string(i);
      Id b = make_group(root, f, name);
      const Shape empty;
      const Shape& s = i < static_cast<int>(m.bodies.shape.size()) ? m.bodies.shape[i] : empty;
      write_attr_string(b.get(), f, "name", i < static_cast<int>(m.bodies.name.size()) ? m.bodies.name[i] : "");
      write_attr_string(b.get(), f, "kind", s.kind == Shape::kSphere ? "sphere" : "polyhedron");
      write_attr_double(b.get(), f, "radius", s.radius);
      write_attr_double(b.get(), f, "mass", m.bodies.mass[i]);
      write_array(b.get(), f, "vertices", {s.vertex.size(), 3}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  s.vertex.empty() ? nullptr : s.vertex[0].data());
      std::vector<int> flat, offsets{0};
      for (const auto& loop : s.face) {
        flat.insert(flat.end(), loop.begin(), loop.end());
        offsets.push_back(static_cast<int>(flat.size()));
      }
      write_ints(b.get(), f, "faces", flat);
      write_ints(b.get(), f, "face_offsets", offsets);
    }
  }

  // Extendible per-frame datasets.
  {
    Id g = make_group(root, f, h5::kFrames);
    const auto nn = static_cast<hsize_t>(w.n_node), nb = static_cast<hsize_t>(w.n_bar),
               nbody = static_cast<hsize_t>(w.n_body);
    // Small rows (time, one boulder) batch several frames per chunk.
    auto rows_for = [](size_t row_bytes) {
      return std::clamp<hsize_t>(kFrameChunkTarget / std::max<size_t>(row_bytes, 1), 1, kFrameChunkRowsMax);
    };
    w.time = make_extendible(root, f, h5::kFramesTime, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, rows_for(8), 1);
    w.phase = make_extendible(root, f, h5::kFramesPhase, H5T_STD_I32LE, H5T_NATIVE_INT, {}, rows_for(4), 1);
    w.positions = make_extendible(root, f, h5::kFramesPositions, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nn, 3},
                                  rows_for(nn * 24), 1);
    w.tension =
        make_extendible(root, f, h5::kFramesBarTension, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {nb}, rows_for(nb * 4), 1);
    w.body_pos = make_extendible(root, f, h5::kFramesBodyPosition, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nbody, 3},
                                 rows_for(nbody * 24), 1);
    w.body_q = make_extendible(root, f, h5::kFramesBodyOrientation, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nbody, 4},
                               rows_for(nbody * 32), 1);
    const auto nsg = static_cast<hsize_t>(w.n_seg);
    w.seg_force = make_extendible(root, f, h5::kFramesSegmentForce, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {nsg},
                                  rows_for(nsg * 4), 1);
    const auto ndev = static_cast<hsize_t>(m.dissipators.size()), nanc = static_cast<hsize_t>(m.anchors.size());
    w.dev_elong = make_extendible(root, f, h5::kFramesDissipatorElongation, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {ndev},
                                  rows_for(ndev * 4), 1);
    w.anchor_reac = make_extendible(root, f, h5::kFramesAnchorReaction, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {nanc, 3},
                                    rows_for(nanc * 12), 1);
    w.energy = make_extendible(root, f, h5::kFramesEnergy, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {kEnergyTerms},
                               rows_for(kEnergyTerms * 8), 1);
    w.tension_buf.assign(nb, 0.0f);
    w.quat_buf.assign(4 * nbody, 0.0);
    w.dev_buf.assign(ndev, 0.0f);
    w.reac_buf.assign(3 * nanc, 0.0f);
  }

  // Sensors: names now, series buffered in blocks.
  {
    Id g = make_group(root, f, h5::kSensors);
    std::vector<std::string> names(m.sensors.name);
    names.resize(w.n_sensor);
    write_strings(root, f, h5::kSensorsNames, names);
    // What each sensor reads, for the reports: its component kind, the element and the
    // quantity in words.
    std::vector<std::string> kinds, targets(m.sensors.target), quantities;
    for (int k = 0; k < w.n_sensor; ++k) {
      const ComponentKind& kind = component_kinds()[m.sensors.kind[k]];
      kinds.push_back(kind.name);
      quantities.push_back(kind.sensor_quantity ? kind.sensor_quantity : "");
    }
    targets.resize(w.n_sensor);
    write_strings(root, f, h5::kSensorsKinds, kinds);
    write_strings(root, f, h5::kSensorsTargets, targets);
    write_strings(root, f, h5::kSensorsQuantities, quantities);
    const auto ns = static_cast<hsize_t>(w.n_sensor);
    w.s_time = make_extendible(root, f, h5::kSensorsTime, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, kSensorChunkRows,
                               kSensorBlock);
    w.s_values = make_extendible(root, f, h5::kSensorsValues, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {ns}, kSensorChunkRows,
                                 kSensorBlock);
    w.sensor_t.assign(kSensorBlock, 0.0);
    w.sensor_v.assign(kSensorBlock * ns, 0.0);
  }

  // Phase table.
  w.phase_mem_type = phase_type();
  w.phases = make_extendible(root, f, h5::kPhases, w.phase_mem_type.get(), w.phase_mem_type.get(), {}, 16, 1);

  write_every_units(root, f, w.n_body);
  check_status(H5Fstart_swmr_write(root), f, "cannot start SWMR writing");
}

RunWriter::~RunWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see the error.
  }
}

void RunWriter::append_frame(const State& s) {
  Impl& w = *p_;
  w.require_open();
  auto size_check = [&](size_t got, int want, const char* what) {
    if (got != static_cast<size_t>(want))
      throw std::runtime_error(w.path + ": append_frame: State." + what + " has " + std::to_string(got) +
                               " entries, the model " + std::to_string(want));
  };
  size_check(s.x.size(), w.n_node, "x");
  size_check(s.tension.size(), w.n_bar, "tension");
  size_check(s.bx.size(), w.n_body, "bx");
  size_check(s.bq.size(), w.n_body, "bq");

  // Sensor rows so far go out with the frame, so both survive a kill together.
  w.write_sensor_block();

  for (int i = 0; i < w.n_bar; ++i) w.tension_buf[i] = static_cast<float>(s.tension[i]);
  for (int e = 0; e < w.n_seg; ++e) {
    const auto force = w.seg_force_of[w.seg_kind[e]];
    w.seg_buf[e] = static_cast<float>(force ? force(*w.model, s, w.seg_group[e]) : 0.0);
  }
  for (int i = 0; i < w.n_body; ++i) {
    const Quat& q = s.bq[i];
    w.quat_buf[4 * i + 0] = q.w();
    w.quat_buf[4 * i + 1] = q.x();
    w.quat_buf[4 * i + 2] = q.y();
    w.quat_buf[4 * i + 3] = q.z();
  }
  const Model& m = *w.model;
  const Dissipators& dev = m.dissipators;
  for (int d = 0; d < dev.size(); ++d)
    w.dev_buf[d] = static_cast<float>((s.x[dev.n1[d]] - s.x[dev.n0[d]]).norm() - dev.rest_len[d]);
  for (int a = 0; a < m.anchors.size() && a < static_cast<int>(s.reaction.size()); ++a)
    for (int k = 0; k < 3; ++k) w.reac_buf[3 * a + k] = static_cast<float>(s.reaction[a][k]);
  const double ledger[kEnergyTerms] = {
      s.energy.kinetic,  s.energy.gravitational, s.energy.elastic,     s.energy.damping, s.energy.contact_damping,
      s.energy.friction, s.energy.brakes,        s.energy.net_plastic, s.energy.sliding, s.energy.external};
  const int phase = s.phase;
  append_rows(w.dev_elong, w.path, w.dev_buf.data(), 1);
  append_rows(w.anchor_reac, w.path, w.reac_buf.data(), 1);
  append_rows(w.energy, w.path, ledger, 1);
  append_rows(w.positions, w.path, w.n_node ? s.x[0].data() : nullptr, 1);
  append_rows(w.tension, w.path, w.tension_buf.data(), 1);
  append_rows(w.seg_force, w.path, w.seg_buf.data(), 1);
  append_rows(w.body_pos, w.path, w.n_body ? s.bx[0].data() : nullptr, 1);
  append_rows(w.body_q, w.path, w.quat_buf.data(), 1);
  append_rows(w.phase, w.path, &phase, 1);
  // Time last: a reader takes the shortest extent, so a frame counts once all of it is in.
  append_rows(w.time, w.path, &s.t, 1);
  w.flush_all();
}

void RunWriter::append_sensors(double t, const double* values) {
  Impl& w = *p_;
  w.require_open();
  w.sensor_t[w.sensor_rows] = t;
  if (w.n_sensor > 0) std::copy(values, values + w.n_sensor, w.sensor_v.begin() + w.sensor_rows * w.n_sensor);
  if (++w.sensor_rows == kSensorBlock) w.write_sensor_block();
}

void RunWriter::append_phase(const std::string& name, const std::string& type, double t_start, double t_end,
                             int64_t steps) {
  Impl& w = *p_;
  w.require_open();
  PhaseRow row{};
  // Longer names are cut to fit the fixed-size field (NUL included), at a character
  // boundary of the UTF-8; the full name is in /topology/phase_names.
  size_t n = std::min(name.size(), kPhaseName - 1);
  while (n > 0 && n < name.size() && (static_cast<unsigned char>(name[n]) & 0xC0) == 0x80) --n;
  std::memcpy(row.name, name.data(), n);
  std::strncpy(row.type, type.c_str(), kPhaseType - 1);
  row.t_start = t_start;
  row.t_end = t_end;
  row.steps = steps;
  append_rows(w.phases, w.path, &row, 1);
  flush_dataset(w.phases, w.path);
}

void RunWriter::flush() {
  p_->require_open();
  p_->flush_all();
}

void RunWriter::close() {
  Impl& w = *p_;
  if (!w.file.valid()) return;
  // Release every handle even when the last write fails, then report the failure.
  std::string error;
  try {
    w.flush_all();
  } catch (const std::exception& e) {
    error = e.what();
  }
  for (Extendible* e : w.frame_sets) e->dset.reset();
  w.s_time.dset.reset();
  w.s_values.dset.reset();
  w.phases.dset.reset();
  herr_t st = H5Fclose(w.file.release());
  if (st < 0 && error.empty()) {
    std::string detail = hdf5_detail();
    error = w.path + ": cannot close file" + (detail.empty() ? "" : " (HDF5: " + detail + ")");
  }
  if (!error.empty()) throw std::runtime_error(error);
}

int RunWriter::n_frames() const { return static_cast<int>(p_->time.dims[0]); }
const std::string& RunWriter::path() const { return p_->path; }

// ===================================================================== RunReader

namespace {

std::vector<hsize_t> extent(hid_t dset) {
  Id s(H5Dget_space(dset), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(s.get());
  std::vector<hsize_t> d(std::max(rank, 0));
  if (rank > 0) H5Sget_simple_extent_dims(s.get(), d.data(), nullptr);
  return d;
}

// True when every component of an absolute path exists (H5Lexists needs the parents).
bool path_exists(hid_t file, const std::string& path) {
  size_t pos = 1;
  while (pos <= path.size()) {
    size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    std::string prefix = path.substr(0, next);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    pos = next + 1;
  }
  return true;
}

// Reads a string dataset or attribute, variable-length or fixed-size.
template <class ReadFn>
std::vector<std::string> read_string_data(hid_t type, hid_t space, size_t n, ReadFn read, const std::string& file,
                                          const std::string& what) {
  std::vector<std::string> out(n);
  if (n == 0) return out;
  if (H5Tget_class(type) != H5T_STRING) fail(file, what + " is not a string");
  if (H5Tis_variable_str(type) > 0) {
    Id mt = vl_string_type();
    std::vector<char*> p(n, nullptr);
    check_status(read(mt.get(), p.data()), file, "cannot read " + what);
    for (size_t i = 0; i < n; ++i) out[i] = p[i] ? p[i] : "";
    H5Dvlen_reclaim(mt.get(), space, H5P_DEFAULT, p.data());
  } else {
    size_t len = H5Tget_size(type);
    Id mt = fixed_string_type(len);
    std::vector<char> buf(n * len + 1, 0);
    check_status(read(mt.get(), buf.data()), file, "cannot read " + what);
    for (size_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * len;
      out[i] = std::string(s, strnlen(s, len));
    }
  }
  return out;
}

}  // namespace

struct RunReader::Impl {
  std::string path;
  Id file;
  bool swmr = false;
  Id time, phase, positions, tension, body_pos, body_q, s_time, s_values, phases, seg_force;
  int n_frames = 0, n_node = 0, n_bar = 0, n_body = 0, n_sensor = 0, n_samples = 0, n_seg = 0;

  Id open(const std::string& name, bool required) {
    if (!path_exists(file.get(), name)) {
      if (required) throw std::runtime_error(path + ": missing dataset " + name);
      return Id();
    }
    return Id(check(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), path, "cannot open dataset " + name), H5Dclose);
  }

  // Frame and sample counts from the current extents.
  void update_counts() {
    auto rows = [](const Id& d) -> hsize_t { return d.valid() ? extent(d.get())[0] : 0; };
    auto dim = [](const Id& d, size_t i) -> int {
      if (!d.valid()) return 0;
      auto e = extent(d.get());
      return i < e.size() ? static_cast<int>(e[i]) : 0;
    };
    hsize_t nf = std::min({rows(time), rows(phase), rows(positions), rows(tension)});
    if (body_pos.valid()) nf = std::min(nf, rows(body_pos));
    if (seg_force.valid()) nf = std::min(nf, rows(seg_force));
    n_seg = dim(seg_force, 1);
    if (body_q.valid()) nf = std::min(nf, rows(body_q));
    n_frames = static_cast<int>(nf);
    n_node = dim(positions, 1);
    n_bar = dim(tension, 1);
    n_body = dim(body_pos, 1);
    n_sensor = dim(s_values, 1);
    n_samples = s_time.valid() && s_values.valid() ? static_cast<int>(std::min(rows(s_time), rows(s_values))) : 0;
  }

  void check_frame(int k) const {
    if (k < 0 || k >= n_frames)
      throw std::out_of_range(path + ": frame " + std::to_string(k) + " out of range (" + std::to_string(n_frames) +
                              " frames)");
  }

  // Reads row k of a dataset (all its trailing dimensions) into out.
  void read_row(const Id& d, const std::string& name, int k, hid_t mem_type, void* out) const {
    auto dims = extent(d.get());
    hsize_t start[3] = {static_cast<hsize_t>(k), 0, 0}, count[3] = {1, 1, 1};
    hsize_t n = 1;
    for (size_t i = 1; i < dims.size(); ++i) {
      count[i] = dims[i];
      n *= dims[i];
    }
    if (n == 0) return;
    Id fs(check(H5Dget_space(d.get()), path, "cannot get dataspace of", name), H5Sclose);
    check_status(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), path,
                 "cannot select frame of", name);
    Id ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
    check_status(H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out), path, "cannot read", name);
  }

  // Reads the first `rows` rows of a dataset whole.
  template <class T>
  std::vector<T> read_rows(const Id& d, const std::string& name, hid_t mem_type, hsize_t rows) const {
    if (!d.valid()) return {};
    auto dims = extent(d.get());
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    if (!count.empty()) count[0] = std::min(count[0], rows);
    hsize_t n = 1;
    for (hsize_t c : count) n *= c;
    std::vector<T> out(n);
    if (n == 0) return out;
    Id fs(H5Dget_space(d.get()), H5Sclose);
    if (!dims.empty())
      check_status(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), path,
                   "cannot select " + name);
    Id ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
    check_status(H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out.data()), path, "cannot read " + name);
    return out;
  }

  template <class T>
  std::vector<T> read_all(const std::string& name, hid_t mem_type) {
    if (!path_exists(file.get(), name)) return {};
    Id d = open(name, true);
    return read_rows<T>(d, name, mem_type, ~hsize_t(0));
  }

  std::vector<std::string> read_strings(hid_t loc, const std::string& name) const {
    if (!path_exists(loc, name)) return {};
    Id d(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), path, "cannot open dataset " + name), H5Dclose);
    Id type(H5Dget_type(d.get()), H5Tclose);
    Id space(H5Dget_space(d.get()), H5Sclose);
    auto n = static_cast<size_t>(H5Sget_simple_extent_npoints(space.get()));
    return read_string_data(
        type.get(), space.get(), n,
        [&](hid_t mt, void* buf) { return H5Dread(d.get(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); }, path,
        "dataset " + name);
  }

  std::string read_attr_string(hid_t obj, const std::string& name) const {
    if (H5Aexists(obj, name.c_str()) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw std::runtime_error(path + ": missing attribute " + name);
    }
    Id a(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), path, "cannot open attribute " + name), H5Aclose);
    Id type(H5Aget_type(a.get()), H5Tclose);
    Id space(H5Aget_space(a.get()), H5Sclose);
    auto v = read_string_data(
        type.get(), space.get(), 1, [&](hid_t mt, void* buf) { return H5Aread(a.get(), mt, buf); }, path,
        "attribute " + name);
    return v[0];
  }

  double read_attr_double(hid_t obj, const std::string& name) const {
    if (H5Aexists(obj, name.c_str()) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw std::runtime_error(path + ": missing attribute " + name);
    }
    Id a(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), path, "cannot open attribute " + name), H5Aclose);
    double v = 0;
    check_status(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v), path, "attribute " + name + " is not a number");
    return v;
  }
};

RunReader::RunReader(const std::string& path) : p_(std::make_unique<Impl>()) {
  silence_hdf5();
  Impl& r = *p_;
  r.path = path;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": run file not found");
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error(path + ": is a directory, not a run file");
  htri_t is = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  if (is <= 0) throw std::runtime_error(path + ": not an HDF5 file");
  // SWMR read first: it opens a file whose writer is still running or was killed.
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
  r.swmr = f >= 0;
  if (f < 0) {
    H5Eclear2(H5E_DEFAULT);
    f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  r.file = Id(check(f, path, "cannot open run file (corrupt or truncated?)"), H5Fclose);

  r.time = r.open(h5::kFramesTime, true);
  r.phase = r.open(h5::kFramesPhase, true);
  r.positions = r.open(h5::kFramesPositions, true);
  r.tension = r.open(h5::kFramesBarTension, true);
  r.body_pos = r.open(h5::kFramesBodyPosition, false);
  r.seg_force = r.open(h5::kFramesSegmentForce, false);
  r.body_q = r.open(h5::kFramesBodyOrientation, false);
  r.s_time = r.open(h5::kSensorsTime, false);
  r.s_values = r.open(h5::kSensorsValues, false);
  r.phases = r.open(h5::kPhases, false);
  if (!path_exists(r.file.get(), h5::kTopologyBarNodes))
    throw std::runtime_error(path + ": missing dataset /topology/bar_nodes");
  if (extent(r.positions.get()).size() != 3)
    throw std::runtime_error(path + ": dataset /frames/positions is not (n_f, n_node, 3)");
  r.update_counts();
}

RunReader::~RunReader() = default;

const std::string& RunReader::path() const { return p_->path; }

void RunReader::refresh() {
  Impl& r = *p_;
  if (r.swmr) {
    for (Id* d : {&r.time, &r.phase, &r.positions, &r.tension, &r.seg_force, &r.body_pos, &r.body_q, &r.s_time,
                  &r.s_values, &r.phases})
      if (d->valid()) check_status(H5Drefresh(d->get()), r.path, "cannot refresh datasets");
  }
  r.update_counts();
}

int RunReader::n_frames() const { return p_->n_frames; }
int RunReader::n_nodes() const { return p_->n_node; }
int RunReader::n_bars() const { return p_->n_bar; }
int RunReader::n_bodies() const { return p_->n_body; }
int RunReader::n_sensors() const { return p_->n_sensor; }

double RunReader::frame_time(int k) const {
  p_->check_frame(k);
  double t = 0;
  p_->read_row(p_->time, h5::kFramesTime, k, H5T_NATIVE_DOUBLE, &t);
  return t;
}

std::vector<double> RunReader::frame_times() const {
  return p_->read_rows<double>(p_->time, h5::kFramesTime, H5T_NATIVE_DOUBLE, p_->n_frames);
}

int RunReader::frame_phase(int k) const {
  p_->check_frame(k);
  int ph = 0;
  p_->read_row(p_->phase, h5::kFramesPhase, k, H5T_NATIVE_INT, &ph);
  return ph;
}

void RunReader::positions(int k, std::vector<Vec3>& out) const {
  p_->check_frame(k);
  out.resize(p_->n_node);
  p_->read_row(p_->positions, h5::kFramesPositions, k, H5T_NATIVE_DOUBLE, out.empty() ? nullptr : out[0].data());
}

std::vector<Vec3> RunReader::positions(int k) const {
  std::vector<Vec3> out;
  positions(k, out);
  return out;
}

void RunReader::bar_tension(int k, std::vector<float>& out) const {
  p_->check_frame(k);
  out.resize(p_->n_bar);
  p_->read_row(p_->tension, h5::kFramesBarTension, k, H5T_NATIVE_FLOAT, out.data());
}

std::vector<float> RunReader::bar_tension(int k) const {
  std::vector<float> out;
  bar_tension(k, out);
  return out;
}

std::vector<Vec3> RunReader::body_position(int k) const {
  p_->check_frame(k);
  std::vector<Vec3> out(p_->n_body);
  if (p_->n_body > 0) p_->read_row(p_->body_pos, h5::kFramesBodyPosition, k, H5T_NATIVE_DOUBLE, out[0].data());
  return out;
}

std::vector<Quat> RunReader::body_orientation(int k) const {
  p_->check_frame(k);
  const int nb = p_->body_q.valid() ? static_cast<int>(extent(p_->body_q.get())[1]) : 0;
  std::vector<double> wxyz(4 * nb);
  std::vector<Quat> out;
  out.reserve(nb);
  if (nb > 0) p_->read_row(p_->body_q, h5::kFramesBodyOrientation, k, H5T_NATIVE_DOUBLE, wxyz.data());
  for (int i = 0; i < nb; ++i) out.emplace_back(wxyz[4 * i], wxyz[4 * i + 1], wxyz[4 * i + 2], wxyz[4 * i + 3]);
  return out;
}

std::vector<std::string> RunReader::node_names() const {
  return p_->read_strings(p_->file.get(), h5::kTopologyNodeNames);
}

std::vector<double> RunReader::node_mass() const {
  return p_->read_all<double>(h5::kTopologyNodeMass, H5T_NATIVE_DOUBLE);
}

std::vector<std::array<int, 2>> RunReader::bar_nodes() const {
  auto flat = p_->read_all<int>(h5::kTopologyBarNodes, H5T_NATIVE_INT);
  std::vector<std::array<int, 2>> out(flat.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {flat[2 * i], flat[2 * i + 1]};
  return out;
}

std::vector<double> RunReader::bar_rest_length() const {
  return p_->read_all<double>(h5::kTopologyBarRestLength, H5T_NATIVE_DOUBLE);
}

std::vector<int> RunReader::bar_cable() const { return p_->read_all<int>(h5::kTopologyBarCable, H5T_NATIVE_INT); }

std::vector<std::string> RunReader::cable_names() const {
  return p_->read_strings(p_->file.get(), h5::kTopologyCableNames);
}

std::vector<int> RunReader::anchor_nodes() const { return p_->read_all<int>(h5::kTopologyAnchorNodes, H5T_NATIVE_INT); }

std::vector<std::string> RunReader::anchor_names() const {
  return p_->read_strings(p_->file.get(), h5::kTopologyAnchorNames);
}

std::vector<BodyShapeRecord> RunReader::body_shapes() const {
  Impl& r = *p_;
  std::vector<BodyShapeRecord> out;
  if (!path_exists(r.file.get(), h5::kBodies)) return out;
  Id g(check(H5Gopen2(r.file.get(), h5::kBodies, H5P_DEFAULT), r.path, "cannot open /bodies"), H5Gclose);
  H5G_info_t info;
  check_status(H5Gget_info(g.get(), &info), r.path, "cannot list /bodies");
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const std::string name = std::string(h5::kBodies) + "/" + std::to_string(i);
    if (!path_exists(r.file.get(), name)) throw std::runtime_error(r.path + ": missing group " + name);
    Id b(check(H5Gopen2(r.file.get(), name.c_str(), H5P_DEFAULT), r.path, "cannot open group " + name), H5Gclose);
    BodyShapeRecord s;
    s.name = r.read_attr_string(b.get(), "name");
    s.kind = r.read_attr_string(b.get(), "kind");
    s.radius = r.read_attr_double(b.get(), "radius");
    s.mass = r.read_attr_double(b.get(), "mass");
    auto v = r.read_all<double>(name + "/vertices", H5T_NATIVE_DOUBLE);
    s.vertices.resize(v.size() / 3);
    for (size_t j = 0; j < s.vertices.size(); ++j) s.vertices[j] = Vec3(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
    auto flat = r.read_all<int>(name + "/faces", H5T_NATIVE_INT);
    auto off = r.read_all<int>(name + "/face_offsets", H5T_NATIVE_INT);
    for (size_t j = 0; j + 1 < off.size(); ++j) {
      if (off[j] < 0 || off[j + 1] < off[j] || off[j + 1] > static_cast<int>(flat.size()))
        throw std::runtime_error(r.path + ": " + name + "/face_offsets out of range");
      s.faces.emplace_back(flat.begin() + off[j], flat.begin() + off[j + 1]);
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> RunReader::sensor_names() const { return p_->read_strings(p_->file.get(), h5::kSensorsNames); }

// Files written before the sensors described themselves read as empty strings.
std::vector<std::string> RunReader::sensor_strings(const char* what) const {
  const std::string path = std::string(h5::kSensors) + "/" + what;
  if (!path_exists(p_->file.get(), path.c_str())) return std::vector<std::string>(p_->n_sensor);
  return p_->read_strings(p_->file.get(), path.c_str());
}

int RunReader::n_sensor_samples() const { return p_->n_samples; }

std::vector<double> RunReader::sensor_times() const {
  return p_->read_rows<double>(p_->s_time, h5::kSensorsTime, H5T_NATIVE_DOUBLE, p_->n_samples);
}

std::vector<double> RunReader::sensor_series(int sensor) const {
  Impl& r = *p_;
  if (sensor < 0 || sensor >= r.n_sensor)
    throw std::out_of_range(r.path + ": sensor " + std::to_string(sensor) + " out of range (" +
                            std::to_string(r.n_sensor) + " sensors)");
  auto n = static_cast<hsize_t>(r.n_samples);
  std::vector<double> out(n);
  if (n == 0) return out;
  // One column of /sensors/values.
  Id fs(H5Dget_space(r.s_values.get()), H5Sclose);
  hsize_t start[2] = {0, static_cast<hsize_t>(sensor)}, count[2] = {n, 1};
  check_status(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), r.path,
               "cannot select column of /sensors/values");
  Id ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
  check_status(H5Dread(r.s_values.get(), H5T_NATIVE_DOUBLE, ms.get(), fs.get(), H5P_DEFAULT, out.data()), r.path,
               "cannot read /sensors/values");
  return out;
}

std::vector<PhaseRecord> RunReader::phases() const {
  Impl& r = *p_;
  if (!r.phases.valid()) return {};
  Id mt = phase_type();
  auto rows = r.read_rows<PhaseRow>(r.phases, h5::kPhases, mt.get(), ~hsize_t(0));
  // Full names (files written before they were stored keep the rows' cut ones).
  const std::vector<std::string> full = path_exists(r.file.get(), h5::kTopologyPhaseNames)
                                            ? r.read_strings(r.file.get(), h5::kTopologyPhaseNames)
                                            : std::vector<std::string>{};
  std::vector<PhaseRecord> out;
  for (const PhaseRow& row : rows) {
    const size_t k = out.size();
    out.push_back({k < full.size() ? full[k] : std::string(row.name, strnlen(row.name, kPhaseName)),
                   std::string(row.type, strnlen(row.type, kPhaseType)), row.t_start, row.t_end, row.steps});
  }
  return out;
}

std::vector<double> RunReader::doubles(const std::string& dataset) const {
  Impl& r = *p_;
  if (!path_exists(r.file.get(), dataset)) return {};
  Id d = r.open(dataset, true);
  const bool frames = dataset.rfind(std::string(h5::kFrames) + "/", 0) == 0;
  return r.read_rows<double>(d, dataset, H5T_NATIVE_DOUBLE, frames ? static_cast<hsize_t>(r.n_frames) : ~hsize_t(0));
}

std::vector<std::string> RunReader::strings(const std::string& dataset) const {
  return p_->read_strings(p_->file.get(), dataset);
}

std::string RunReader::units(const std::string& dataset) const {
  Impl& r = *p_;
  if (!path_exists(r.file.get(), dataset)) return "";
  Id o(check(H5Oopen(r.file.get(), dataset.c_str(), H5P_DEFAULT), r.path, "cannot open " + dataset), H5Oclose);
  if (H5Aexists(o.get(), "units") <= 0) return "";
  return r.read_attr_string(o.get(), "units");
}

bool RunReader::has_attr(const std::string& name) const {
  htri_t e = H5Aexists(p_->file.get(), name.c_str());
  H5Eclear2(H5E_DEFAULT);
  return e > 0;
}

std::string RunReader::attr(const std::string& name) const { return p_->read_attr_string(p_->file.get(), name); }

double RunReader::attr_double(const std::string& name) const { return p_->read_attr_double(p_->file.get(), name); }

std::vector<int64_t> RunReader::dataset_shape(const std::string& dataset) const {
  Impl& r = *p_;
  Id d = r.open(dataset, true);
  auto e = extent(d.get());
  return std::vector<int64_t>(e.begin(), e.end());
}

}  // namespace nf

namespace nf {

int RunReader::n_segments() const { return p_->n_seg; }

bool RunReader::has_dataset(const std::string& dataset) const { return path_exists(p_->file.get(), dataset); }

std::vector<std::array<int, 2>> RunReader::segments() const {
  if (!path_exists(p_->file.get(), h5::kTopologySegments)) return bar_nodes();
  auto flat = p_->read_all<int>(h5::kTopologySegments, H5T_NATIVE_INT);
  std::vector<std::array<int, 2>> out(flat.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {flat[2 * i], flat[2 * i + 1]};
  return out;
}

std::vector<int> RunReader::segment_group() const {
  if (!path_exists(p_->file.get(), h5::kTopologySegmentGroup)) return {};
  return p_->read_all<int>(h5::kTopologySegmentGroup, H5T_NATIVE_INT);
}

std::vector<std::string> RunReader::segment_kind_names() const {
  if (!path_exists(p_->file.get(), h5::kTopologySegmentKindNames))
    return {"cable", "sliding_cable", "ring_net", "dissipator"};
  return p_->read_strings(p_->file.get(), h5::kTopologySegmentKindNames);
}

std::vector<std::string> RunReader::segment_kind_name() const {
  const std::vector<std::string> names = segment_kind_names();
  std::vector<std::string> out;
  for (int k : segment_kind()) out.push_back(k >= 0 && k < static_cast<int>(names.size()) ? names[k] : "");
  return out;
}

std::vector<int> RunReader::segment_kind() const {
  if (!path_exists(p_->file.get(), h5::kTopologySegmentKind)) return std::vector<int>(p_->n_bar, 0);
  return p_->read_all<int>(h5::kTopologySegmentKind, H5T_NATIVE_INT);
}

void RunReader::segment_force(int k, std::vector<float>& out) const {
  if (!p_->seg_force.valid()) {  // older files: the cable bars only
    bar_tension(k, out);
    return;
  }
  p_->check_frame(k);
  out.resize(p_->n_seg);
  p_->read_row(p_->seg_force, h5::kFramesSegmentForce, k, H5T_NATIVE_FLOAT, out.data());
}

std::vector<std::array<int, 2>> RunReader::post_nodes() const {
  if (!path_exists(p_->file.get(), h5::kTopologyPostNodes)) return {};
  auto flat = p_->read_all<int>(h5::kTopologyPostNodes, H5T_NATIVE_INT);
  std::vector<std::array<int, 2>> out(flat.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {flat[2 * i], flat[2 * i + 1]};
  return out;
}

std::vector<double> RunReader::post_diameter() const {
  if (!path_exists(p_->file.get(), h5::kTopologyPostDiameter)) return {};
  return p_->read_all<double>(h5::kTopologyPostDiameter, H5T_NATIVE_DOUBLE);
}

}  // namespace nf
