#include "procedures/runner.h"

#include "contact/contact.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>

#include "io/export_csv.h"
#include "io/json_file.h"
#include "measures/barrier.h"
#include "io/run_file.h"
#include "io/run_folder.h"
#include "io/xdmf.h"
#include "base/json_number.h"
#include "components/registry.h"
#include "netfall/version.h"
#include "procedures/observers.h"
#include "procedures/relaxation.h"
#include "step/energy.h"
#include "step/step.h"

namespace nf {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

uint64_t state_hash(const State& s) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  mix(s.x.data(), s.x.size() * sizeof(Vec3));
  mix(s.v.data(), s.v.size() * sizeof(Vec3));
  mix(s.f.data(), s.f.size() * sizeof(Vec3));
  mix(s.bx.data(), s.bx.size() * sizeof(Vec3));
  mix(s.bv.data(), s.bv.size() * sizeof(Vec3));
  mix(s.bq.data(), s.bq.size() * sizeof(Quat));
  mix(s.bL.data(), s.bL.size() * sizeof(Vec3));
  mix(&s.t, sizeof s.t);
  return h;
}

namespace {

// Throws when the file system holding dir has less room than need_bytes, counting the
// files a run --force there would replace as room.
void check_room(const std::string& dir, double need_bytes) {
  struct statvfs fs_info {};
  if (need_bytes <= 0 || ::statvfs(dir.c_str(), &fs_info) != 0) return;
  double room = static_cast<double>(fs_info.f_bavail) * static_cast<double>(fs_info.f_frsize);
  std::error_code ec;
  for (const char* f : kRunFiles) {
    const auto size = fs::file_size(fs::path(dir) / f, ec);
    if (!ec) room += static_cast<double>(size);
  }
  if (need_bytes <= room) return;
  char buf[256];
  std::snprintf(buf, sizeof buf, "the run needs up to %.3g GB and the disk has %.3g GB free", need_bytes / 1e9,
                room / 1e9);
  throw std::runtime_error(dir + ": " + buf);
}

}  // namespace

void prepare_run_folder(const std::string& dir, bool force, double need_bytes) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      if (!force) throw std::runtime_error(dir + ": folder exists and is not empty; use --force to overwrite it");
      // A run refused for want of room or of write access leaves the older run as it was:
      // removing what can be removed and rewriting the rest in place would mix two runs.
      if (::access(dir.c_str(), W_OK) != 0)
        throw std::runtime_error(dir + ": cannot write in the folder (" + std::strerror(errno) + ")");
      check_room(dir, need_bytes);
      // Only what a run writes is removed: a user's other files stay (io/run_folder.h).
      for (const char* f : kRunFiles) {
        const fs::path p = fs::path(dir) / f;
        if (!fs::remove(p, ec) && ec)
          throw std::runtime_error(p.string() + ": cannot remove it (" + ec.message() + ")");
      }
      for (const char* sub : kImageFolders) remove_frame_images((fs::path(dir) / sub).string());
      remove_export_files(dir);
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create folder (" + ec.message() + ")");
}

namespace {

const char* type_name(PhaseType t) {
  return t == PhaseType::kEquilibrium ? "equilibrium" : t == PhaseType::kImpact ? "impact" : "dynamic";
}

nlohmann::json ledger_json(const Ledger& e, const EnergyWatch& w) {
  return {{"kinetic_J", e.kinetic},
          {"gravitational_J", e.gravitational},
          {"elastic_J", e.elastic},
          {"damping_J", e.damping},
          {"contact_damping_J", e.contact_damping},
          {"friction_J", e.friction},
          {"brakes_J", e.brakes},
          {"net_plastic_J", e.net_plastic},
          {"sliding_friction_J", e.sliding},
          {"dissipated_J", e.dissipated()},
          {"total_J", e.total()},
          {"external_J", e.external},
          {"initial_total_J", w.e0},
          {"balance_error_rel", w.rel()}};
}

// The run's clock and output: the step of the running phase and the samples it takes.
struct Sampling {
  const Model& m;
  State& s;
  int64_t frame_every = 1, sensor_every = 1;  // steps between samples
  // Steps between samples at `rate` [Hz], counted in double first (no int64 overflow).
  int64_t every(double rate) const {
    return static_cast<int64_t>(std::clamp(std::round(1.0 / (rate * s.dt)), 1.0, 1e12));
  }
  void restart() {
    frame_every = every(m.output.frame_rate);
    sensor_every = every(m.output.force_rate);
  }
  // Changes the step (a relaxation's own, or back to the scene's): the clock and the
  // sampling restart from here.
  void set_dt(double h) {
    if (h == s.dt) return;
    s.t_base = s.t;
    s.step_base = s.step;
    s.dt = h;
    restart();
  }
  bool due(int64_t every_n) const { return (s.step - s.step_base) % every_n == 0; }
};

// What the runner keeps across phases.
struct RunContext {
  RunContext(const Model& model, State& state, const RunOptions& options, RunResult& result)
      : m(model),
        s(state),
        opt(options),
        clock{model, state},
        sensors(model),
        peaks(model),
        actions{model, state, options.profile},
        wall0(Clock::now()),
        r(result) {}
  const Model& m;
  State& s;
  const RunOptions& opt;
  RunWriter* out = nullptr;
  Sampling clock;
  std::string run_id;  // new_run_id(), in run.h5 and summary.json
  SensorSampler sensors;
  UniformSampler uniform;      // a relaxation's samples for run.h5
  std::vector<double> sensed;  // (n_sensor) [N] the values now, in a relaxation
  ElementPeaks peaks;
  EnergyWatch watch;
  LooseNodes loose;
  BoulderActions actions;
  Vec3 dir = Vec3::Zero();      // [-] deflections and heights along / normal to the impact
  std::vector<Vec3> x_pretest;  // [m] the barrier as it stands before the first launch
  double h_nominal = 0;         // [m] its height then
  bool launched = false;
  double wmax = 0;  // [N] largest node weight, the residual's scale
  int64_t total_steps = 0;
  bool stop = false;
  std::vector<std::string> warnings;  // said during the run, for summary.json
  std::chrono::time_point<Clock> wall0;
  RunResult& r;
};

// What one phase measured, for its summary.
struct PhaseRecord {
  double t_start = 0;  // [s]
  int64_t steps = 0;
  double dt_min = 0, dt_max = 0;  // [s] the phase's steps
  nlohmann::json relaxation;
  bool relax = false;
  double wall = 0;  // [s]
  DeflectionTracker defl;
  ImpactTracker impact;
  Residual residual;
  bool passed_out = false;         // a boulder went through the net and was taken out this phase
  double v_out = 0;                // [m/s] its speed then
  std::vector<double> sensor_cfc;  // (n_sensor) [N] the sensors' filtered peaks (empty: none)
};

// [Hz] The channel class the summary's filtered sensor peaks use: CFC 60 (SAE J211-1), as
// the dossier reports the forces.
constexpr double kSensorCfc = 60;

// The boulders at the phase end: stopped (held by the net), or through it.
void boulder_outcome(RunContext& c, const Phase& p, const PhaseRecord& rec, nlohmann::json& pj) {
  const Model& m = c.m;
  const State& s = c.s;
  double vb = 0;
  bool any = false, passed = false;
  const double far = downstream_extent(m, s, c.dir, c.loose.get(m, s));  // marked at the phase end
  for (int b = 0; b < m.bodies.size(); ++b) {
    if (!s.active[b]) continue;
    any = true;
    vb = std::max(vb, s.bv[b].norm());
    passed = passed || s.bx[b].dot(c.dir) - m.bodies.shape[b].bound_radius > far;
  }
  if (rec.passed_out) any = true, passed = true, vb = std::max(vb, rec.v_out);
  // Stopped: an impact phase's boulder was braked to rest along the impact (it may be
  // rebounding at the phase end) and did not go through; at the end of any other phase,
  // at rest (< 0.5 m/s) and not through.
  const bool stopped = p.type == PhaseType::kImpact ? rec.impact.t_braked >= 0 && !passed : vb < 0.5 && !passed;
  pj["boulder_stopped"] = any ? nlohmann::json(stopped) : nlohmann::json(nullptr);
  pj["boulder_speed_m_s"] = any ? nlohmann::json(vb) : nlohmann::json(nullptr);
  pj["boulder_passed"] = any ? nlohmann::json(passed) : nlohmann::json(nullptr);
  if (p.type != PhaseType::kImpact || !any) return;
  char buf[256];
  if (passed) {
    std::snprintf(buf, sizeof buf, "phase '%s': the boulder went through the barrier (%.3g m/s)", p.name.c_str(), vb);
    c.warnings.push_back(buf);
  } else if (!stopped) {
    std::snprintf(buf, sizeof buf,
                  "phase '%s': the boulder was not braked to rest by the phase end (%.3g m/s): not stopped",
                  p.name.c_str(), vb);
    c.warnings.push_back(buf);
  }
}

// The phase's object of summary.json.
nlohmann::json phase_json(RunContext& c, int k, const PhaseRecord& rec) {
  const Model& m = c.m;
  const State& s = c.s;
  const Phase& p = m.phases[k];
  nlohmann::json pj;
  pj["name"] = p.name;
  pj["type"] = type_name(p.type);
  pj["t_start"] = rec.t_start;
  pj["t_end"] = s.t;
  pj["steps"] = rec.steps;
  pj["dt_s"] = rec.dt_min;      // [s] the phase's step (a relaxation's smallest)
  pj["dt_max_s"] = rec.dt_max;  // [s] a relaxation's largest
  // A relaxation's fictitious inertias at its end [-] (1: the body's own).
  if (rec.relax) pj["relaxation"] = rec.relaxation;
  pj["wall_s"] = rec.wall;
  pj["max_deflection_m"] = rec.defl.max;              // from the pre-test configuration
  pj["max_deflection_t"] = rec.defl.t_max;            // [s] when it occurred (a frame time)
  pj["phase_max_deflection_m"] = rec.defl.max_phase;  // from this phase's start
  pj["residual_deflection_m"] = measures::max_deflection(s.x, c.x_pretest, c.dir, c.loose.get(m, s));
  const double h_res = measures::barrier_height(m, s.x, c.dir);
  pj["nominal_height_m"] = json_number(c.h_nominal);
  pj["residual_height_m"] = json_number(h_res);
  pj["residual_height_ratio"] = json_number(h_res / c.h_nominal);
  if (p.type == PhaseType::kImpact) {
    const ImpactTracker& it = rec.impact;
    pj["min_height_m"] = json_number(rec.defl.min_height);
    pj["min_height_ratio"] = json_number(rec.defl.min_height / c.h_nominal);
    pj["first_contact_s"] = it.t_contact >= 0 ? nlohmann::json(it.t_contact) : nlohmann::json(nullptr);
    pj["braking_time_s"] = it.t_braked >= 0 ? nlohmann::json(it.t_braked - it.t_contact) : nlohmann::json(nullptr);
    pj["boulder_travel_m"] = it.travel;
  }
  boulder_outcome(c, p, rec, pj);
  if (rec.residual.value >= 0) {
    pj["residual_rel"] = rec.residual.value;
    pj["residual_at"] = rec.residual.at;
    if (p.residual_tol > 0 && rec.residual.value >= p.residual_tol && !c.stop) {
      char buf[384];
      std::snprintf(buf, sizeof buf,
                    "phase '%s': not in equilibrium after %.3g s: out-of-balance force %.3g of the largest "
                    "weight (residual_tol %.3g), largest at %s",
                    p.name.c_str(), s.t - rec.t_start, rec.residual.value, p.residual_tol, rec.residual.at.c_str());
      c.warnings.push_back(buf);
    }
  }
  const PhaseSpan span{k, rec.t_start};
  for (const ComponentKind& kind : component_kinds())
    if (kind.phase_summary) kind.phase_summary(m, s, span, pj, c.warnings);
  nlohmann::json sj = nlohmann::json::object();
  for (int n = 0; n < m.sensors.size(); ++n) {
    sj[m.sensors.name[n]] = {{"max_tension_N", c.sensors.max[n]}};
    if (!rec.sensor_cfc.empty()) sj[m.sensors.name[n]]["max_filtered_N"] = rec.sensor_cfc[n];
  }
  pj["sensors"] = sj;
  if (!rec.sensor_cfc.empty()) pj["sensor_filter"] = "CFC " + std::to_string(static_cast<int>(kSensorCfc));
  if (!c.peaks.name.empty()) {
    // Every reported element's peak in the phase, at the sensor rate, raw (unfiltered).
    nlohmann::json ej = nlohmann::json::array();
    for (size_t e = 0; e < c.peaks.name.size(); ++e)
      ej.push_back({{"kind", component_kinds()[c.peaks.kind[e]].name},
                    {"quantity", component_kinds()[c.peaks.kind[e]].peak_quantity},
                    {"name", c.peaks.name[e]},
                    {"peak_N", c.peaks.peak[e]},
                    {"t_s", c.peaks.t_peak[e]}});
    pj["element_peaks"] = ej;
  }
  pj["energy"] = ledger_json(s.energy, c.watch);
  return pj;
}

// What a frame does: deflections, a boulder through the net in a hold, the frame written,
// the energy watch, an equilibrium's residual, a relaxation's next step. Returns false
// when the phase ends here (unstable, or in equilibrium).
bool frame(RunContext& c, const Phase& p, PhaseRecord& rec, const std::vector<Vec3>& x_start, double wscale,
           Relaxation& relaxation) {
  const Model& m = c.m;
  State& s = c.s;
  const std::vector<uint8_t>& loose = c.loose.get(m, s);
  rec.defl.frame(m, s, p, c.x_pretest, x_start, c.dir, loose);
  if (p.type == PhaseType::kEquilibrium && m.bodies.size() > 0)
    rec.passed_out = c.actions.take_out_passed(p, c.dir, loose, c.warnings, rec.v_out) || rec.passed_out;
  if (c.out) {
    sample_energy(m, s);  // the frame's ledger row (derived terms only: the run is unchanged)
    c.out->append_frame(s);
  }
  if (!c.watch.check(m, s, c.r.message)) {
    c.r.unstable = true;
    c.stop = true;
    return false;
  }
  if (p.type == PhaseType::kEquilibrium && p.residual_tol > 0 && wscale > 0) {
    rec.residual = out_of_balance(m, s, wscale);
    if (rec.residual.value < p.residual_tol) return false;
  }
  if (rec.relax) {
    relaxation.keep_step();
    c.clock.set_dt(relaxation.step());
    rec.dt_min = std::min(rec.dt_min, s.dt), rec.dt_max = std::max(rec.dt_max, s.dt);
    relaxation.frame();
  }
  return true;
}

// Tells the progress sink how the phase goes, a few times per second at most.
struct ProgressClock {
  std::chrono::time_point<Clock> last;
  int64_t last_steps = 0;
  void tick(RunContext& c, const Phase& p, double t_start, int64_t i) {
    if ((c.s.step & 1023) != 0 || !c.opt.progress) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last).count();
    if (since <= 0.2) return;
    c.opt.progress->update(p, c.s.t - t_start, (i - last_steps) / since,
                           std::chrono::duration<double>(now - c.wall0).count());
    last = now;
    last_steps = i;
  }
};

// [N] The residual's scale: the largest weight in the scene, a node's or, with a boulder
// in the net, the boulder's (its load is what the barrier must balance).
double residual_scale(const RunContext& c) {
  double w = c.wmax;
  for (int b = 0; b < c.m.bodies.size(); ++b)
    if (c.s.active[b]) w = std::max(w, c.m.bodies.mass[b] * c.m.gravity.norm());
  return w;
}

// The steps of one phase; returns how many ran.
int64_t phase_steps(RunContext& c, const Phase& p, PhaseRecord& rec, const std::vector<Vec3>& x_start,
                    Relaxation& relaxation) {
  const Model& m = c.m;
  State& s = c.s;
  const int64_t n_steps = rec.relax ? static_cast<int64_t>(1e12)  // ends on t_end below
                                    : static_cast<int64_t>(std::clamp(std::round(p.duration / m.dt), 1.0, 1e12));
  const double t_end = rec.t_start + p.duration;
  const double wscale = residual_scale(c);
  ProgressClock progress{Clock::now()};
  int64_t i = 0;
  for (; i < n_steps; ++i) {
    step(m, s, c.opt.profile);
    ++c.total_steps;
    if (p.kinetic_damping) relaxation.quench_kinetic_peaks();
    if (p.boulder >= 0 && rec.impact.step(s, p, c.dir)) return i + 1;
    if (c.clock.due(c.clock.sensor_every)) {
      c.sensors.read(m, s);
      c.peaks.read(m, s);
      if (c.out && !rec.relax) c.out->append_sensors(s.t, c.sensors.value.data());
    }
    if (c.out && rec.relax) {  // the file's samples on the phase's grid (observers.h)
      c.sensors.sample(m, s, c.sensed);
      c.uniform.step(s.t, c.sensed,
                     [&](double t, const std::vector<double>& v) { c.out->append_sensors(t, v.data()); });
    }
    if (c.clock.due(c.clock.frame_every) && !frame(c, p, rec, x_start, wscale, relaxation)) return i + 1;
    progress.tick(c, p, rec.t_start, i);
    if (c.opt.max_steps >= 0 && c.total_steps >= c.opt.max_steps) {
      c.stop = true;
      c.r.message = "stopped after max_steps = " + std::to_string(c.opt.max_steps);
      return i + 1;
    }
    if (c.opt.stop_signal && c.opt.stop_signal->load(std::memory_order_relaxed) != 0) {
      c.stop = true;
      const int sig = c.opt.stop_signal->load();
      char buf[160];
      std::snprintf(buf, sizeof buf, "stopped by signal %d (%s) at t = %.6g s in phase '%s'", sig, strsignal(sig), s.t,
                    p.name.c_str());
      c.r.message = buf;
      return i + 1;
    }
    if (rec.relax && s.t >= t_end - 0.5 * s.dt) return i + 1;
  }
  return i;
}

// Runs phase k and returns its summary object.
nlohmann::json run_phase(RunContext& c, int k) {
  const Model& m = c.m;
  State& s = c.s;
  const Phase& p = m.phases[k];
  s.phase = k;
  s.damping = m.has(kDamping) ? p.damping : 0;
  s.stiffness_damping = m.has(kStiffnessDamping) ? p.stiffness_damping : 0;
  PhaseRecord rec;
  rec.t_start = s.t;
  if (p.type == PhaseType::kImpact && !c.launched) {
    c.launched = true;
    c.x_pretest = s.x;
    c.h_nominal = measures::barrier_height(m, s.x, c.dir);
  }
  c.actions.begin_phase(p);
  if (p.boulder >= 0) {
    // A boulder launched into the barrier would be thrown out by its penalty: refused.
    const std::string into = contact::deepest_contact(m, s, p.boulder);
    if (!into.empty()) {
      c.stop = true;
      c.r.message = "phase '" + p.name + "': boulder '" + m.bodies.name[p.boulder] +
                    "' is launched into the barrier, " + into +
                    ": launch it clear of every element (target, gap or position)";
    }
  }
  // A relaxation runs on its own step and fictitious inertias (procedures/relaxation.h).
  Relaxation relaxation(m, s, p);
  rec.relax = relaxation.active();
  c.clock.set_dt(relaxation.step());
  rec.dt_min = rec.dt_max = s.dt;
  // A phase on a fixed step keeps its sensors' series for their filtered peaks (a
  // relaxation's samples are no time history).
  const double t_sample = static_cast<double>(c.clock.sensor_every) * s.dt;  // [s]
  c.sensors.reset_max(!rec.relax && m.sensors.size() > 0, static_cast<size_t>(p.duration / t_sample) + 2);
  c.peaks.reset();
  if (rec.relax && c.out) {
    c.sensed.assign(m.sensors.size(), 0.0);
    c.sensors.sample(m, s, c.sensed);
    c.uniform.start(rec.t_start, 1.0 / m.output.force_rate, c.sensed);
  }
  rec.defl.t_max = rec.t_start;
  const PhaseSpan span{k, rec.t_start};
  for (const ComponentKind& kind : component_kinds())
    if (kind.begin_phase) kind.begin_phase(m, s, span);
  if (c.opt.progress) c.opt.progress->phase_start(p, k, static_cast<int>(m.phases.size()));
  const auto phase_wall0 = Clock::now();
  s.driven = p.driven ? p.boulder : -1;
  const std::vector<Vec3> x_start = s.x;
  rec.steps = c.stop ? 0 : phase_steps(c, p, rec, x_start, relaxation);
  rec.sensor_cfc = c.sensors.filtered_max(t_sample, kSensorCfc);
  rec.relaxation = relaxation.end();  // at rest, on the real inertias
  rec.wall = std::chrono::duration<double>(Clock::now() - phase_wall0).count();
  s.driven = -1;  // the next phase lets it go
  if (c.opt.progress) c.opt.progress->phase_end(p, rec.wall);
  // The phase's last state (the residual state of a hold) is always a frame.
  rec.defl.last(s, c.x_pretest, x_start, c.dir, c.loose.get(m, s));
  if (c.out) {
    if (!c.clock.due(c.clock.frame_every)) {
      // The frame's ledger row is this state's; the phase's summary keeps the ledger of
      // its last regular frame, as it always has.
      const Ledger kept = s.energy;
      sample_energy(m, s);
      c.out->append_frame(s);
      s.energy = kept;
    }
    c.out->append_phase(p.name, type_name(p.type), rec.t_start, s.t, rec.steps);
  }
  return phase_json(c, k, rec);
}

// The stages' and kinds' wall time (RunOptions::profile).
nlohmann::json profile_json(const State& s) {
  double sum = 0;
  for (double x : s.stats.seconds) sum += x;
  nlohmann::json prof = nlohmann::json::object();
  for (int st = 0; st < kStageCount; ++st)
    prof[kStageName[st]] = {{"seconds", s.stats.seconds[st]}, {"share", sum > 0 ? s.stats.seconds[st] / sum : 0}};
  // The components stage split by kind (force and gather kernels).
  const auto& kinds = component_kinds();
  for (size_t k = 0; k < kinds.size() && k < s.stats.kind_seconds.size(); ++k)
    if (s.stats.kind_seconds[k] > 0)
      prof[std::string("  ") + kinds[k].name] = {{"seconds", s.stats.kind_seconds[k]},
                                                 {"share", sum > 0 ? s.stats.kind_seconds[k] / sum : 0}};
  return prof;
}

// The run's summary.json, without its phases.
void run_json(RunContext& c, nlohmann::json& j) {
  const Model& m = c.m;
  const State& s = c.s;
  const double wall = std::chrono::duration<double>(Clock::now() - c.wall0).count();
  j["program_version"] = kVersion;
  j["source_revision"] = kRevision;
  j["run_id"] = c.run_id;  // also run.h5's: the reports refuse a pair from two runs
  j["scene_hash"] = scene_hash_of(m.scene_text);
  j["scene"] = m.scene_path;
  j["status"] = c.r.unstable ? "unstable" : (c.r.completed ? "completed" : "stopped");
  if (!c.r.message.empty()) j["message"] = c.r.message;
  j["wall_s"] = wall;
  j["simulated_s"] = s.t;
  j["time_factor"] = s.t > 0 ? wall / s.t : 0;
  j["steps"] = s.step;
  j["dt"] = m.dt;
  j["dt_critical"] = json_number(m.dt_critical);
  if (m.mass_scaling.target_dt > 0)
    j["mass_scaling"] = {{"target_dt", m.mass_scaling.target_dt},
                         {"dt_critical", m.mass_scaling.dt_critical},
                         {"added_kg", m.mass_scaling.added_kg},
                         {"added_rel", m.mass_scaling.added_rel},
                         {"nodes", m.mass_scaling.nodes}};
  j["model"] = {{"nodes", m.nodes.size()},     {"bars", m.bars.size()},       {"cables", m.cables.size()},
                {"anchors", m.anchors.size()}, {"boulders", m.bodies.size()}, {"sensors", m.sensors.size()}};
  nlohmann::json eff = nlohmann::json::array();
  for (const EffectInfo& e : kEffectTable)
    if (m.has(e.bit)) eff.push_back(e.name);
  j["effects"] = eff;
  j["energy"] = ledger_json(s.energy, c.watch);
  // Where the physics left the components' range, in words.
  std::vector<std::string> w = c.warnings;
  for (const ComponentKind& kind : component_kinds())
    if (kind.run_summary) kind.run_summary(m, s, j, w);
  j["warnings"] = w;
  nlohmann::json kit = nlohmann::json::array();
  for (const ComponentKind& kind : component_kinds()) {
    if (!kind.describe) continue;  // a kind decides itself whether it has rows
    std::vector<KitRow> rows;
    kind.describe(m, rows);
    for (const KitRow& row : rows) {
      nlohmann::json v = nlohmann::json::object();
      for (const auto& [key, x] : row.values) v[key] = x;
      kit.push_back({{"table", kind.name},
                     {"kind", row.kind},
                     {"name", row.name},
                     {"count", row.count},
                     {"spec", row.spec},
                     {"values", v}});
    }
  }
  if (!kit.empty()) j["kit"] = kit;
  nlohmann::json calls = nlohmann::json::object();
  for (int st = 0; st < kStageCount; ++st) calls[kStageName[st]] = s.stats.calls[st];
  j["stage_calls"] = calls;
  if (c.opt.profile) j["profile"] = profile_json(s);
}

}  // namespace

RunResult run(const Model& m, const RunOptions& opt) {
  RunResult r;
  State& s = r.state;
  RunContext c(m, s, opt, r);
  s = make_state(m);
  s.damping = m.phases.empty() || !m.has(kDamping) ? 0 : m.phases[0].damping;
  s.stiffness_damping = m.phases.empty() || !m.has(kStiffnessDamping) ? 0 : m.phases[0].stiffness_damping;
  compute_forces(m, s, opt.profile);
  sample_energy(m, s);
  c.watch.start(s);
  std::unique_ptr<RunWriter> out;
  const fs::path dir(opt.out_dir);
  c.run_id = new_run_id();
  if (!opt.out_dir.empty()) {
    // Refuse a run the disk cannot hold, before writing anything.
    check_room(opt.out_dir, estimate_run_bytes(m));
  }
  if (!opt.out_dir.empty())
    out = std::make_unique<RunWriter>((dir / "run.h5").string(), m, kVersion, kRevision, c.run_id);
  c.out = out.get();
  c.clock.restart();
  c.dir = measures::impact_direction(m);
  if (out) {
    out->append_frame(s);
    c.sensors.read(m, s);
    out->append_sensors(s.t, c.sensors.value.data());
  }
  c.x_pretest = s.x;
  c.h_nominal = measures::barrier_height(m, s.x, c.dir);
  for (int i = 0; i < m.nodes.size(); ++i) c.wmax = std::max(c.wmax, m.nodes.mass[i] * m.gravity.norm());

  nlohmann::json phases = nlohmann::json::array();
  for (int k = 0; k < static_cast<int>(m.phases.size()) && !c.stop; ++k) phases.push_back(run_phase(c, k));
  if (!r.unstable && !c.watch.check(m, s, r.message)) r.unstable = true;
  r.completed = !c.stop;
  run_json(c, r.summary);
  r.summary["phases"] = phases;
  if (out) {
    out->flush();
    out->close();
    write_xdmf((dir / "run.xdmf").string(), (dir / "run.h5").string());
    write_json_atomic((dir / "summary.json").string(), r.summary);
  }
  return r;
}

}  // namespace nf
