#pragma once
// The dossier model: everything the writers show, read from the run folder alone
// (summary.json, run.h5 and its scene_text attribute, frames/*.png). Numbers only; the
// words are document.cpp's, the drawing figures.cpp's.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "etag27.h"
#include "report.h"
#include "studies/sensitivity.h"

namespace nf::report {

using Opt = std::optional<double>;
using V3 = std::array<double, 3>;

// One row of the kit's component table (from the scene text).
struct Component {
  std::string kind;  // "Post", "Ring net", ...
  std::string name;
  std::string quantity;  // "1", "192 rings", ...
  std::string spec;      // key properties with units
};

struct SensorInfo {
  std::string name, on, what;  // "guyA segment 0", "cable tension" / "anchor reaction"
};

struct Kit {
  bool parsed = false;
  std::string parse_error;
  std::vector<Component> components;
  std::vector<SensorInfo> sensors;
  std::string measures;            // how h_N / h_R are measured, or why they are not
  std::string contact;             // contact law
  std::string protocol;            // "[test] preset MEL" / "[[phase]] tables"
  std::vector<std::string> other;  // tables this dossier does not describe
  struct Variant {
    std::string name, value;
    std::vector<std::string> values;  // every value the scene offers
  };
  std::vector<Variant> variants;     // the scene's [variants] choices
  Opt ring_opening_m;                // ring diameter of the net (mesh opening) [m]
  std::vector<std::string> devices;  // the dissipators' names, in build order
};

// How a block is launched, as the scene states it.
struct LaunchSpec {
  std::string boulder;
  Opt speed, energy_J;      // [m/s], [J] (one of the two, or from velocity)
  Opt gap;                  // [m]
  bool has_target = false;  // target + direction, else position + velocity
  V3 target{}, direction{}, position{}, velocity{};
};

struct BlockInfo {
  std::string name, shape;  // "sphere" / "etag"
  Opt radius, edge, bevel;  // [m], [m], [-]
  double mass = 0;          // [kg]
  Opt volume_m3, density;   // from the shape stored in run.h5
  Opt min_size_m;           // smallest dimension: 2 r, or the edge L_ext
  int index = -1;           // body index in run.h5
};

struct DeviceResult {
  std::string name;
  double elongation_m = 0, phase_elongation_m = 0, peak_m = 0, dissipated_J = 0;
  Opt stroke_m, stroke_used;  // none: infinite stroke
  bool broken = false;
};

// One term of where a launch's energy went [J], over its impact and hold.
struct EnergyShare {
  std::string what;   // "net plasticity", "dissipator UL2", ...
  std::string group;  // "net", "dissipators", "friction", "damping", "rebound", "rest"
  double J = 0;
};

struct PostResult {
  std::string name;
  double max_compression_N = 0, P_cr_N = 0, utilisation = 0;
  bool buckling = false;
};

struct SensorPeak {
  std::string name;
  double peak_N = 0, t_peak_s = 0;  // filtered, over the launch window (series), else summary
  double peak_raw_N = 0;            // the raw series' peak over the same window
};

// An element's largest force in a launch (summary.json element_peaks: every cable's
// largest tension and every anchor's reaction, raw, at the sensor rate).
struct ElementPeak {
  std::string kind, quantity, name;  // "cable", "cable tension (largest over its bars)", "up2a"
  double peak_N = 0, t_s = 0;
};

struct KeyFrame {
  std::string what;  // "first contact", "maximum elongation", "residual state"
  int frame = -1;
  double t = 0;
  std::string image;  // the PNG rendered at this very frame (viz), or ""
};

// What became of the block in a launch, decided once (block_fate) and read by every place
// that shows it: the summary table, the checks, the residual height classification.
enum class BlockFate {
  kUnknown,        // no block in the scene at the end of the launch
  kHeld,           // in the net, slower than the stopped speed at the end of the hold
  kPassedThrough,  // went through the barrier
  kStillMoving,    // in the net but still moving at the end of the hold (no rest to measure h_R in)
};

struct Launch {
  int number = 1;
  std::string label;                         // "MEL launch", "SEL launch 1", "Launch 2"
  std::string level;                         // "MEL" / "SEL" / "" (custom protocol)
  int impact = -1, hold = -1, removal = -1;  // indices into the summary's phases
  std::string impact_name, hold_name, removal_name;
  double t_start = 0, t_end = 0, t_hold_end = 0;  // [s]
  double window_t0 = 0, window_t1 = 0;            // [s] charts
  // Conditions.
  BlockInfo block;
  LaunchSpec spec;
  double speed = 0, energy_J = 0;     // adopted [m/s], [J]
  Opt speed_scene, energy_scene_J;    // from the scene text
  Opt energy_ledger_J, speed_ledger;  // implied by the run's energy ledger
  std::string energy_note;            // when scene and ledger disagree
  bool contact_at_launch = false;     // first contact within 3 steps of the launch
  V3 impact_point{};                  // [m]
  // Results.
  Opt first_contact_s, braking_time_s, travel_m;
  double max_deflection_m = 0, phase_max_deflection_m = 0, residual_deflection_m = 0;
  Opt h_nominal_m, h_residual_m, h_ratio, h_removed_m, h_removed_ratio, h_min_m, h_min_ratio;
  std::string category;  // from h_ratio, "" when no heights
  Opt boulder_speed_end;
  std::optional<bool> stopped, passed;
  BlockFate fate = BlockFate::kUnknown;
  bool relaxed_hold = false;  // the hold is a dynamic relaxation (kinetic damping): the rest is its doing
  std::vector<SensorPeak> sensors;
  std::vector<ElementPeak> elements;  // over the impact and its hold, largest first
  std::vector<DeviceResult> devices;  // state at the end of the launch (hold)
  // Where the launch energy went, from the ledger before the impact to the end of the hold:
  // the net's plasticity, each dissipator, friction, damping during the impact, the
  // rebound the hold's relaxation removed, and the rest (stored energy, balance error).
  std::vector<EnergyShare> energy_split;
  double energy_in_J = 0;         // work brought in over the launch (the launch's external work)
  std::vector<PostResult> posts;  // max over impact and hold
  Opt ring_peak_N, ring_ultimate_N;
  std::optional<int> rings_broken, rings_broken_launch;
  std::optional<int> clips_broken;
  std::vector<KeyFrame> key_frames;
};

enum class Status { kPass, kFail, kNA };

struct Check {
  std::string name;    // "Block stopped"
  std::string launch;  // "SEL launch 1", "run"
  std::string value, threshold, margin;
  Status status = Status::kNA;
  std::string note;        // why N.A., or what the value means
  bool condition = false;  // a test condition (the ETAG set-up: block, speed, impact point),
                           //   not a performance of the kit: FAIL reads "does not conform"
};

// The dossier's verdict, decided once (verdict()) and shown on the cover, in the summary,
// in the checks section and by `netfall certify`.
struct Verdict {
  enum Level {
    kPass,
    kFail,
    kNotValid
  } level = kPass;                                        // kNotValid: every check passes but a
                                                          //   test condition does not conform
  int pass = 0, fail = 0, na = 0;                         // performance checks
  int conditions = 0, not_conforming = 0, unchecked = 0;  // test conditions
  std::string word;                                       // "PASS", "FAIL", "NOT A VALID TEST"
  std::string line;  // "PASS: 9 PASS, 0 FAIL, 0 N.A. among 9 checks; test conditions: 5 of 5 conform; category A"
};

struct PhaseRow {
  std::string name, type;
  double t_start = 0, t_end = 0;
  int64_t steps = 0;
  std::map<std::string, double> energy;  // ledger terms [J] at the phase end
  Opt balance_error_rel;
  Opt max_deflection_m, residual_height_m, residual_ratio;
  std::optional<bool> boulder_stopped;
  Opt dt_s, dt_max_s;  // [s] the phase's step (a relaxation's smallest, largest)
  Opt step_ratio;      // [-] a relaxation's share of the critical step
};

// Time histories from the frames (one value per frame) and the sensors.
struct Histories {
  std::vector<double> t;           // [s] frame times
  std::vector<int> phase;          // phase index per frame
  std::vector<double> elongation;  // [m] max node displacement along the impact from pre-test
  // Kinetic energy by finite differences between consecutive frames of one phase, at the
  // mid-times (translational for the blocks). NaN across a phase change.
  std::vector<double> t_mid, ke_blocks, ke_net;  // [s], [J], [J]
  int ref_frame = 0;                             // the pre-test frame
};

struct SensorSeries {
  std::string name;
  std::vector<double> t, v;  // [s], [N], full rate, raw
  std::vector<double> vf;    // [N] v through the force channel filter (= v when unfiltered)
};

// Geometry of selected frames for the schematic views.
struct FrameShape {
  int frame = -1;
  double t = 0;
  std::vector<V3> x;                          // node positions [m]
  std::vector<V3> body_x;                     // body positions [m]
  std::vector<std::array<double, 4>> body_q;  // orientations (w, x, y, z)
};

struct Geometry {
  std::vector<std::array<int, 2>> segments;
  std::vector<int> segment_kind;          // how it is drawn: 0 cable (any other kind), 1 sliding, 2 ring side, 3 device
  std::vector<std::array<int, 2>> posts;  // head, base nodes
  std::vector<int> anchors;               // anchored nodes
  std::vector<std::string> node_names;
  struct Body {
    std::string name, kind;
    double radius = 0;
    std::vector<V3> vertices;
  };
  std::vector<Body> bodies;
  FrameShape pretest;
  std::map<int, FrameShape> frames;                                 // key frames by index
  std::vector<std::pair<std::string, std::array<int, 2>>> devices;  // device -> its two nodes
};

struct Dossier {
  std::string run_dir, generated_at;
  std::string scene_name, scene_description, scene_path, scene_text;  // scene_text: as run (re-serialised)
  std::string scene_file_text;               // the scene file as written, comments and all ("" in older run files)
  std::vector<std::string> scene_overrides;  // what changed it before the run, in order: "--set k=v", "erase k"
  bool scene_overrides_known = false;        // run.h5 records them (older files do not)
  std::string program_version, source_revision, report_version;
  std::string status, message;
  std::string test;         // "MEL", "SEL" or "" (custom protocol)
  std::string test_label;   // "MEL (maximum energy level)", ...
  std::string test_source;  // where the test type came from
  double wall_s = 0, simulated_s = 0, time_factor = 0, dt = 0;
  Opt dt_critical;
  int64_t steps = 0;
  double frame_rate = 0, force_rate = 0;  // [Hz]
  double force_cfc = 0;                   // [Hz] class the sensor series were filtered at; 0: unfiltered (rate too low)
  std::vector<std::string> effects, warnings;
  std::vector<std::string> notes;        // remarks of the dossier writer (inconsistencies...)
  std::map<std::string, double> energy;  // global ledger [J]
  Opt balance_error_rel;
  nlohmann::json model_counts;
  std::vector<PhaseRow> phases;
  Kit kit;
  std::vector<BlockInfo> blocks;
  std::vector<Launch> launches;
  std::vector<Check> checks;
  Histories hist;
  std::vector<SensorSeries> sensors;
  Geometry geo;
  V3 direction{0, 0, -1}, gravity{0, 0, -9.81};
  std::string direction_source;
  std::vector<std::string> rendered;  // every rendered PNG found or given
  Etag27 etag;
  // The model sensitivity study given with --sensitivity (rows empty: none given), and how
  // many [[sensitivity]] entries the scene lists.
  struct Sensitivity {
    std::string file;                    // the study's sensitivity.json
    std::vector<std::string> overrides;  // the study's own --set overrides
    std::vector<study::SensitivityRow> rows;
  } sensitivity;
  int sensitivity_entries = 0;
  // Files read, with their size [bytes] and modification time.
  std::vector<std::array<std::string, 3>> inputs;
};

// Reads the run folder; throws std::runtime_error naming the file on a missing or corrupt
// run.h5 or summary.json.
Dossier build_dossier(const std::string& run_dir, const ReportOptions& o);

// Parses the scene text for the kit description, the blocks and the launches (kit.cpp).
void read_scene(const std::string& scene_text, Dossier& d, std::vector<LaunchSpec>& launches);

// Evaluates the checks table, the test conditions among them (checks.cpp).
void evaluate_checks(Dossier& d);
// The block's fate in a launch, from its speed at the end of the hold and whether it went
// through (checks.cpp).
BlockFate block_fate(const Launch& L, const Etag27& e);
// The verdict of the checks evaluate_checks made (checks.cpp).
Verdict verdict(const Dossier& d);

}  // namespace nf::report
