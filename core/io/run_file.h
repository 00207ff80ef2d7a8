#pragma once
// run.h5: the one file a run leaves behind (provenance, topology, frames, sensor series,
// phase table). RunWriter creates every dataset up front, then switches the file to SWMR
// (single writer, multiple readers): each frame append is flushed, so a run that is killed
// or crashes still leaves a file whose frames so far are readable. RunReader reads one
// frame at a time (hyperslabs), so its memory does not grow with the length of a run.
//
// Layout: core/io/run_schema.h (every path with its shape, type and unit).
// Empty kinds keep their datasets with a zero dimension (e.g. bar_tension (n_f, 0)).
// Strings are variable-length UTF-8. /frames/* and /sensors/{time,values} are chunked with an
// unlimited first dimension. A run killed mid-write opens with SWMR read (h5dump needs
// `h5clear -s run.h5` first).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "model/model.h"
#include "model/state.h"

namespace nf {

// FNV-1a hash of the scene text as run, 16 hex digits: what summary.json and run.h5 both
// carry as "scene_hash".
std::string scene_hash_of(const std::string& scene_text);
// [B] what run.h5 will hold at most: every phase run to its full duration, a frame at
// output.frame_rate (positions, bar tensions, segment forces, bodies) and a sensor row at
// output.force_rate. The guard of check and run against a run that fills the disk.
double estimate_run_bytes(const Model& m);
// "" when the estimate is within output.max_bytes, else the message (file:line:col: key:
// the estimate, the limit and what to change).
std::string run_size_error(const Model& m);

// A new run's id: 16 hex digits, different for every run (time, pid, random device).
std::string new_run_id();

class RunWriter {
 public:
  // Creates (truncates) path, writes provenance and topology, creates the extendible
  // datasets and starts SWMR writing. Throws std::runtime_error naming file and dataset.
  // m must outlive the writer (the frames ask its kinds for the segments' forces).
  // run_id (root attribute, with the scene's hash scene_hash_of) ties the file to its
  // summary.json: the reports refuse a pair from two runs.
  RunWriter(const std::string& path, const Model& m, const std::string& version, const std::string& revision,
            const std::string& run_id = "");
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  // One frame: s.t, s.phase, s.x, s.tension (stored as float), s.bx, s.bq. Flushes the
  // frame (and any buffered sensor rows) so a killed run keeps it.
  void append_frame(const State& s);
  // One sensor sample: t [s] and n_sensor values (in Model sensor order). Buffered in
  // blocks; written when a block fills, on the next frame, on flush() and on close().
  void append_sensors(double t, const double* values);
  // One row of the phase table, written and flushed at once.
  void append_phase(const std::string& name, const std::string& type, double t_start, double t_end, int64_t steps);
  void flush();
  // Writes what is buffered and closes the file; safe to call twice.
  void close();

  int n_frames() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

// Shape of a rigid body, for rendering.
struct BodyShapeRecord {
  std::string name;
  std::string kind;                     // "sphere" or "polyhedron"
  double radius = 0;                    // [m]
  double mass = 0;                      // [kg]
  std::vector<Vec3> vertices;           // [m] body frame
  std::vector<std::vector<int>> faces;  // vertex loops
};

struct PhaseRecord {
  std::string name, type;
  double t_start = 0, t_end = 0;  // [s]
  int64_t steps = 0;
};

// Reads a run.h5, finished or not. Methods are const but not thread-safe (HDF5 serial).
class RunReader {
 public:
  // Throws std::runtime_error naming the path and what is wrong ("file not found",
  // "not an HDF5 file", "missing dataset /frames/positions").
  explicit RunReader(const std::string& path);
  ~RunReader();
  RunReader(const RunReader&) = delete;
  RunReader& operator=(const RunReader&) = delete;

  const std::string& path() const;
  // Picks up frames a live SWMR writer appended since the file was opened.
  void refresh();

  // Frames complete in every per-frame dataset (a killed writer may leave one partial).
  int n_frames() const;
  int n_nodes() const;
  int n_bars() const;
  int n_bodies() const;
  int n_sensors() const;

  double frame_time(int k) const;           // [s]
  std::vector<double> frame_times() const;  // (n_frames) [s]
  int frame_phase(int k) const;
  std::vector<Vec3> positions(int k) const;             // (n_node) [m]
  void positions(int k, std::vector<Vec3>& out) const;  // resizes out only if needed
  std::vector<float> bar_tension(int k) const;          // (n_bar) [N]
  void bar_tension(int k, std::vector<float>& out) const;
  std::vector<Vec3> body_position(int k) const;     // (n_body) [m]
  std::vector<Quat> body_orientation(int k) const;  // (n_body) body -> world

  std::vector<std::string> node_names() const;
  std::vector<double> node_mass() const;  // [kg]
  std::vector<std::array<int, 2>> bar_nodes() const;
  // Every drawn segment (cable bars, sliding cable segments, ring sides, dissipators), its
  // kind (0, 1, 2, 3 in that order) and its force per frame [N] (a ring side carries the
  // ring's wire tension); files without them give the cable bars.
  int n_segments() const;
  std::vector<std::array<int, 2>> segments() const;
  std::vector<int> segment_kind() const;
  // The names segment_kind indexes (component kinds: "cable", "sliding_cable", "ring_net",
  // "dissipator"); a file written before the names were stored gets these four.
  std::vector<std::string> segment_kind_names() const;
  // Each segment's kind by name (segment_kind through segment_kind_names).
  std::vector<std::string> segment_kind_name() const;
  // Each segment's element within its kind (bar, segment, ring, device); empty in files
  // written before it was stored.
  std::vector<int> segment_group() const;
  void segment_force(int k, std::vector<float>& out) const;
  // Posts: (head node, base node) and outer diameter [m].
  std::vector<std::array<int, 2>> post_nodes() const;
  std::vector<double> post_diameter() const;
  std::vector<double> bar_rest_length() const;  // [m]
  std::vector<int> bar_cable() const;
  std::vector<std::string> cable_names() const;
  std::vector<int> anchor_nodes() const;
  std::vector<std::string> anchor_names() const;
  std::vector<BodyShapeRecord> body_shapes() const;

  std::vector<std::string> sensor_names() const;
  // What each sensor reads: "kinds" (its component kind), "targets" (the element in
  // words) or "quantities" (the quantity in words).
  std::vector<std::string> sensor_strings(const char* what) const;
  int n_sensor_samples() const;
  std::vector<double> sensor_times() const;             // (n_s) [s]
  std::vector<double> sensor_series(int sensor) const;  // (n_s) [N]

  std::vector<PhaseRecord> phases() const;

  // Any dataset, whole, as doubles (a numeric one; /frames/* up to n_frames() rows) or as
  // strings; empty when absent. For the datasets without an accessor of their own
  // (/frames/dissipator_elongation, /frames/anchor_reaction, /frames/energy, names).
  std::vector<double> doubles(const std::string& dataset) const;
  std::vector<std::string> strings(const std::string& dataset) const;
  // A dataset's "units" attribute ("" when it has none).
  std::string units(const std::string& dataset) const;

  bool has_attr(const std::string& name) const;
  std::string attr(const std::string& name) const;    // root string attribute
  double attr_double(const std::string& name) const;  // root numeric attribute
  // Current extent of any dataset, e.g. {n_f, n_node, 3} for "/frames/positions".
  std::vector<int64_t> dataset_shape(const std::string& dataset) const;
  bool has_dataset(const std::string& dataset) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

}  // namespace nf
