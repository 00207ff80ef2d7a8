#include "procedures/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "io/json_file.h"
#include "measures/barrier.h"
#include "io/run_file.h"
#include "io/xdmf.h"
#include "components/dissipator.h"
#include "components/post.h"
#include "components/registry.h"
#include "components/sliding_cable.h"
#include "netfall/version.h"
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

void prepare_run_folder(const std::string& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      if (!force)
        throw std::runtime_error(dir + ": folder exists and is not empty; use --force to overwrite it");
      // Only what a run writes is removed: a user's other files stay.
      for (const char* f : {"run.h5", "run.xdmf", "summary.json", "dossier.html", "dossier.pdf", "movie.mp4"})
        fs::remove(fs::path(dir) / f, ec);
      fs::remove_all(fs::path(dir) / "frames", ec);
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create folder (" + ec.message() + ")");
}

namespace {

const char* type_name(PhaseType t) {
  return t == PhaseType::kEquilibrium ? "equilibrium" : t == PhaseType::kImpact ? "impact" : "dynamic";
}

nlohmann::json ledger_json(const Ledger& e, double e0, double err_rel) {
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
          {"initial_total_J", e0},
          {"balance_error_rel", err_rel}};
}

// Energy balance watch: the relative error is |E(t) - E(0)| over the largest energy that
// moved (kinetic + elastic + dissipated + change of gravitational).
struct Watch {
  double e0 = 0, grav0 = 0, scale = 0, max_err = 0;
  double rel() const { return scale > 0 ? max_err / scale : 0; }
};

// Nodes nothing holds any more (1): the contact points of torn rings that belong to no
// intact ring and to no other segment. They fly off with the boulder as debris.
void mark_loose(const Model& m, const State& s, std::vector<uint8_t>& loose) {
  const ContactSet& cs = m.contact_set;
  loose.assign(m.nodes.size(), 1);
  for (int p = 0; p < cs.segments(); ++p)
    if (cs.seg_ring[p] < 0 || !s.ring.broken[cs.seg_ring[p]]) loose[cs.seg0[p]] = loose[cs.seg1[p]] = 0;
  for (int n : cs.lone_node) loose[n] = 0;
  for (int n = 0; n < m.nodes.size(); ++n)
    if (s.inv_mass[n] == 0) loose[n] = 0;  // anchored
}

// [m] How far the barrier reaches along the impact direction: its most downstream node
// that something still holds. A boulder whose hull is beyond it has gone through the net.
double downstream_extent(const Model& m, const State& s, const Vec3& dir, const std::vector<uint8_t>& loose) {
  double far = -kInf;
  for (int n = 0; n < m.nodes.size(); ++n)
    if (!loose[n]) far = std::max(far, s.x[n].dot(dir));
  return far;
}

// Names the node that went wrong (non-finite, else fastest) and its stiffest element.
std::string culprit(const Model& m, const State& s) {
  int worst = -1;
  double vmax = -1;
  for (int i = 0; i < m.nodes.size(); ++i) {
    if (!s.x[i].allFinite() || !s.v[i].allFinite()) {
      worst = i;
      vmax = kInf;
      break;
    }
    const double v = s.v[i].norm();
    if (v > vmax) {
      vmax = v;
      worst = i;
    }
  }
  std::string out;
  char buf[256];
  if (worst >= 0) {
    if (vmax == kInf) {
      std::snprintf(buf, sizeof buf, "node '%s' has a non-finite position or velocity", m.nodes.name[worst].c_str());
    } else {
      std::snprintf(buf, sizeof buf, "fastest node '%s' at %.4g m/s", m.nodes.name[worst].c_str(), vmax);
    }
    out = buf;
    // Each kind names its stiffest element at the node; several kinds can meet there.
    std::vector<std::string> el;
    for (const ComponentKind& k : component_kinds())
      if (k.stiffest_at && k.count && k.count(m) > 0) {
        const std::string d = k.stiffest_at(m, worst);
        if (!d.empty()) el.push_back(d);
      }
    for (size_t i = 0; i < el.size(); ++i)
      out += (i == 0 ? (el.size() > 1 ? "; the stiffest elements there: " : "; its stiffest element is ") : ", and ") + el[i];
  }
  for (int b = 0; b < m.bodies.size(); ++b)
    if (!s.bx[b].allFinite() || !s.bv[b].allFinite())
      out += (out.empty() ? "" : "; ") + ("boulder '" + m.bodies.name[b] + "' has a non-finite state");
  return out;
}

}  // namespace

RunResult run(const Model& m, const RunOptions& opt) {
  const auto wall0 = Clock::now();
  RunResult r;
  State& s = r.state;
  s = make_state(m);
  s.damping = m.phases.empty() || !m.has(kDamping) ? 0 : m.phases[0].damping;
  compute_forces(m, s, opt.profile);
  sample_energy(m, s);
  Watch w;
  w.e0 = s.energy.total();
  w.grav0 = s.energy.gravitational;

  std::unique_ptr<RunWriter> out;
  const fs::path dir(opt.out_dir);
  if (!opt.out_dir.empty()) out = std::make_unique<RunWriter>((dir / "run.h5").string(), m, kVersion, kRevision);

  const double dt = m.dt;  // [s] the scene's step
  // Steps between samples, counted in double first (no int64 overflow for any rate).
  auto every = [&](double rate) {
    return static_cast<int64_t>(std::clamp(std::round(1.0 / (rate * s.dt)), 1.0, 1e12));
  };
  int64_t frame_every = every(m.output.frame_rate);
  int64_t sensor_every = every(m.output.force_rate);
  // Changes the step (a relaxation's own, or back to the scene's): the clock and the
  // sampling restart from here.
  auto set_dt = [&](double h) {
    if (h == s.dt) return;
    s.t_base = s.t;
    s.step_base = s.step;
    s.dt = h;
    frame_every = every(m.output.frame_rate);
    sensor_every = every(m.output.force_rate);
  };
  auto sample_due = [&](int64_t every_n) { return (s.step - s.step_base) % every_n == 0; };
  const int ns = m.sensors.size();
  std::vector<double> sensor_val(ns, 0.0), sensor_max(ns, 0.0);
  auto read_sensors = [&] {
    for (int k = 0; k < ns; ++k) {
      const int i = m.sensors.index[k];
      switch (m.sensors.kind[k]) {
        case SensorKind::kBarTension: sensor_val[k] = s.tension[i]; break;
        case SensorKind::kSlidingTension: sensor_val[k] = s.slide.tension[i]; break;
        case SensorKind::kAnchorReaction: sensor_val[k] = s.reaction[i].norm(); break;
        case SensorKind::kDissipatorForce: sensor_val[k] = s.dissipator.force[i]; break;
        case SensorKind::kClipForce: sensor_val[k] = s.clip.force[i]; break;
        case SensorKind::kBoulderForce:
          sensor_val[k] = s.active[i] ? (s.bf[i] - (m.has(kGravity) ? Vec3(m.bodies.mass[i] * m.gravity) : Vec3::Zero())).norm() : 0.0;
          break;
      }
      sensor_max[k] = std::max(sensor_max[k], sensor_val[k]);
    }
  };
  // Deflections and heights are measured along / normal to the impact direction.
  const Vec3 dir_imp = measures::impact_direction(m);

  if (out) {
    out->append_frame(s);
    read_sensors();
    out->append_sensors(s.t, sensor_val.data());
  }

  // Samples the ledger and watches for blow-up; false when the run must stop.
  auto watch = [&]() -> bool {
    sample_energy(m, s);
    const Ledger& e = s.energy;
    const double tot = e.total() - e.external;
    const double moved = e.kinetic + e.elastic + e.dissipated() + std::abs(e.gravitational - w.grav0);
    double vmax = 0;
    for (int i = 0; i < m.nodes.size(); ++i) vmax = std::max(vmax, s.v[i].squaredNorm());
    for (int b = 0; b < m.bodies.size(); ++b) vmax = std::max(vmax, s.bv[b].squaredNorm());
    vmax = std::sqrt(vmax);
    const bool finite = std::isfinite(tot) && std::isfinite(moved) && std::isfinite(vmax);
    if (finite) {
      w.scale = std::max(w.scale, moved);
      w.max_err = std::max(w.max_err, std::abs(tot - w.e0));
    }
    const double growth = tot - w.e0;
    const bool blowup = finite && growth > m.instability_energy_rel * w.scale && growth > 1e-3;
    const bool too_fast = finite && vmax > 2000;
    if (finite && !blowup && !too_fast) return true;
    char buf[384];
    std::snprintf(buf, sizeof buf,
                  "run unstable at t = %.6g s (step %lld, phase '%s'): %s; ",
                  s.t, static_cast<long long>(s.step), m.phases[s.phase].name.c_str(),
                  !finite ? "non-finite state" : blowup ? "the energy grew without a source" : "a speed above 2000 m/s");
    r.message = buf + culprit(m, s);
    std::snprintf(buf, sizeof buf, " (energy balance error %.3g %%, dt = %.4g s, estimated critical step %.4g s)",
                  100 * (finite ? growth / std::max(w.scale, 1e-300) : NAN), s.dt, m.dt_critical);
    r.message += buf;
    r.unstable = true;
    return false;
  };

  nlohmann::json phases = nlohmann::json::array();
  int64_t total_steps = 0;
  bool stop = false;
  // The pre-test configuration: the barrier as it stands before the first launch.
  std::vector<Vec3> x_pretest = s.x;
  double h_nominal = measures::barrier_height(m, s.x, dir_imp);
  bool launched = false;
  std::vector<std::string> run_warnings;         // said during the run, for summary.json
  std::vector<uint8_t> loose;                    // (n_node) 1: held by nothing (mark_loose)
  int loose_at = -1;                             // s.ring.n_broken when loose was marked
  // The loose nodes, marked again only when a ring has torn since (cold: at the frames).
  auto loose_now = [&]() -> const std::vector<uint8_t>& {
    if (s.ring.n_broken != loose_at) mark_loose(m, s, loose), loose_at = s.ring.n_broken;
    return loose;
  };
  double wmax = 0;  // [N] largest node weight, the residual's scale
  for (int i = 0; i < m.nodes.size(); ++i) wmax = std::max(wmax, m.nodes.mass[i] * m.gravity.norm());

  for (int k = 0; k < static_cast<int>(m.phases.size()) && !stop; ++k) {
    const Phase& p = m.phases[k];
    s.phase = k;
    s.damping = m.has(kDamping) ? p.damping : 0;
    const double t_start = s.t;
    if (p.type == PhaseType::kImpact && !launched) {
      launched = true;
      x_pretest = s.x;
      h_nominal = measures::barrier_height(m, s.x, dir_imp);
    }
    // Procedure actions: boulders taken out, a boulder launched. The energy they bring or
    // take is booked as external so the barrier's balance stays closed.
    const int nprim = m.contact_set.segments() + static_cast<int>(m.contact_set.lone_node.size());
    auto park = [&](int b, bool on) {
      s.active[b] = on;
      std::fill_n(s.contact_on.begin() + static_cast<size_t>(b) * nprim, nprim, 0);
      std::fill_n(s.contact_u.begin() + static_cast<size_t>(b) * nprim, nprim, Vec3::Zero());
    };
    auto take_out = [&](int b) {
      park(b, false);
      s.bx[b] = m.bodies.x0[b];
      s.bv[b].setZero();
      s.bL[b].setZero();
      s.bw[b].setZero();
    };
    if (!p.remove.empty() || p.boulder >= 0) {
      sample_energy(m, s);
      const double e_before = s.energy.total();
      for (int b : p.remove) take_out(b);
      if (p.boulder >= 0) {
        const int b = p.boulder;
        park(b, true);
        s.bx[b] = p.launch_position;
        s.bv[b] = p.launch_velocity;
        s.bq[b] = m.bodies.q0[b];
        const Mat3 R = s.bq[b].toRotationMatrix();
        s.bw[b] = m.bodies.w0[b];
        s.bL[b] = R * m.bodies.inertia[b].cwiseProduct(R.transpose() * s.bw[b]);
      }
      compute_forces(m, s, opt.profile);
      sample_energy(m, s);
      s.energy.external += s.energy.total() - e_before;
    }
    // A relaxation runs on its own step and fictitious inertias (procedures/relaxation.h).
    Relaxation relaxation(m, s, p);
    const bool relax = relaxation.active();
    set_dt(relaxation.step());
    double dt_min = s.dt, dt_max = s.dt;  // [s] the phase's steps
    const double t_end = t_start + p.duration;
    const int64_t n_steps = relax ? static_cast<int64_t>(1e12)  // ends on t_end below
                                  : static_cast<int64_t>(std::clamp(std::round(p.duration / dt), 1.0, 1e12));
    std::fill(sensor_max.begin(), sensor_max.end(), 0.0);
    const std::vector<Vec3> x_start = s.x;
    double max_defl = 0, max_defl_phase = 0, t_max_defl = t_start;
    double min_height = kInf;
    double residual = -1;  // [-] max out-of-balance force over the largest weight
    std::string residual_at;  // where that force is largest
    s.ring.peak_phase = 0;  // [N] largest ring tension of this phase, kept by the ring kernel
    // Impact tracking: first contact, the boulder's travel after it, braking time.
    const int ib = p.boulder;
    double t_contact = -1, t_braked = -1, travel = 0;
    Vec3 x_contact = Vec3::Zero();
    double ke_prev = 0;  // kinetic damping: the last step's kinetic energy [J]
    bool passed_out = false;  // a boulder went through the net and was taken out this phase
    double v_out = 0;         // [m/s] its speed then
    if (m.posts.size() > 0) post::begin_phase(s);
    // What the run's initial force evaluation broke counts for the first phase.
    const int clips_before = m.clips.size() > 0 && k > 0 ? s.clip.n_broken : 0;
    const int rings_before = m.rings.size() > 0 ? s.ring.n_broken : 0;
    const std::vector<double> plastic_start = s.dissipator.plastic;
    // [N] The residual's scale: the largest weight in the scene, a node's or, with a boulder
    // in the net, the boulder's (its load is what the barrier must balance).
    double wscale = wmax;
    for (int b = 0; b < m.bodies.size(); ++b)
      if (s.active[b]) wscale = std::max(wscale, m.bodies.mass[b] * m.gravity.norm());
    if (opt.progress) opt.progress->phase_start(p, k, static_cast<int>(m.phases.size()));
    const auto phase_wall0 = Clock::now();
    auto last_update = phase_wall0;
    int64_t last_steps = 0;
    s.driven = p.driven ? p.boulder : -1;
    int64_t i = 0;
    for (; i < n_steps; ++i) {
      step(m, s, opt.profile);
      ++total_steps;
      if (p.kinetic_damping) {
        // Dynamic relaxation: at a peak of the kinetic energy every velocity is zeroed:
        // free nodes, boulders, and the posts as rigid bodies (with their attached nodes).
        double ke = 0;
        for (int n = 0; n < m.nodes.size(); ++n)
          if (s.inv_mass[n] > 0) ke += m.nodes.mass[n] * s.v[n].squaredNorm();
        ke *= 0.5;
        if (m.posts.size() > 0) ke += post::kinetic(m, s);
        if (ke < ke_prev) {
          for (int n = 0; n < m.nodes.size(); ++n)
            if (s.inv_mass[n] > 0) s.v[n].setZero();
          if (m.posts.size() > 0) post::stop(m, s);
          s.energy.damping += ke;
          ke = 0;
        }
        ke_prev = ke;
        // A boulder is quenched on its own: its velocity is zeroed when it moves against its
        // force (its kinetic energy would fall), its spin when it turns against its torque.
        // Zeroed at the net's peaks instead, it stays frozen wherever the net's small
        // high-frequency motion makes peaks every few steps, out of balance (a block held
        // 0.8 kN off equilibrium for 2 s of barrier A's hold).
        for (int b = 0; b < m.bodies.size(); ++b) {
          if (!s.active[b]) continue;
          bool quenched = false;
          if (s.bf[b].dot(s.bv[b]) < 0) {
            s.energy.damping += 0.5 * s.inertia_scale[b] * m.bodies.mass[b] * s.bv[b].squaredNorm();
            s.bv[b].setZero();
            quenched = true;
          }
          if (s.bt[b].dot(s.bw[b]) < 0) {
            s.energy.damping += 0.5 * s.bL[b].dot(s.bw[b]);
            s.bL[b].setZero(), s.bw[b].setZero();
          }
          if (quenched) relaxation.boulder_quenched(b);
        }
      }
      if (ib >= 0) {
        if (t_contact < 0 && s.n_contacts > 0) t_contact = s.t, x_contact = s.bx[ib];
        if (t_contact >= 0) {
          travel = std::max(travel, (s.bx[ib] - x_contact).dot(dir_imp));
          if (t_braked < 0 && s.bv[ib].dot(dir_imp) <= 0) t_braked = s.t;
          if (p.stop_speed > 0 && s.bv[ib].norm() < p.stop_speed) {
            ++i;
            break;
          }
        }
      }
      if (sample_due(sensor_every)) {
        read_sensors();
        if (out) out->append_sensors(s.t, sensor_val.data());
      }
      if (sample_due(frame_every)) {
        loose_now();
        const double defl = measures::max_deflection(s.x, x_pretest, dir_imp, loose);
        if (defl > max_defl) max_defl = defl, t_max_defl = s.t;
        max_defl_phase = std::max(max_defl_phase, measures::max_deflection(s.x, x_start, dir_imp, loose));
        if (p.type == PhaseType::kImpact) min_height = std::min(min_height, measures::barrier_height(m, s.x, dir_imp));
        if (p.type == PhaseType::kEquilibrium && m.bodies.size() > 0) {
          // A block that went through the net falls on for the rest of the hold: nothing
          // to settle, and seconds of steps. It is taken out (its energy booked as
          // external, like a removal) and the run says so.
          const double far = downstream_extent(m, s, dir_imp, loose);  // marked above
          for (int b = 0; b < m.bodies.size(); ++b) {
            if (!s.active[b]) continue;
            if (s.bx[b].dot(dir_imp) - m.bodies.shape[b].bound_radius <= far + 1.0) continue;
            sample_energy(m, s);
            const double e_before = s.energy.total();
            passed_out = true;
            v_out = std::max(v_out, s.bv[b].norm());
            take_out(b);
            compute_forces(m, s, opt.profile);
            sample_energy(m, s);
            s.energy.external += s.energy.total() - e_before;
            char buf[200];
            std::snprintf(buf, sizeof buf, "boulder '%s' went through the net; taken out of the scene at t = %.4f s (%s)",
                          m.bodies.name[b].c_str(), s.t, p.name.c_str());
            run_warnings.push_back(buf);
          }
        }
        if (out) out->append_frame(s);
        if (!watch()) {
          stop = true;
          ++i;
          break;
        }
        if (p.type == PhaseType::kEquilibrium && p.residual_tol > 0 && wscale > 0) {
          // The static out-of-balance force: the damping force is taken back out, or a
          // heavily damped creep would pass for equilibrium.
          double fmax = 0;
          int at_node = -1, at_post = -1, at_body = -1;  // where it is largest
          for (int n = 0; n < m.nodes.size(); ++n)
            if (s.inv_mass[n] > 0) {
              const double r = (s.f[n] + s.damping * m.nodes.mass[n] * s.v[n]).norm();
              if (r > fmax) fmax = r, at_node = n;
            }
          // A post still turning is no equilibrium either (its nodes are not free nodes).
          if (m.posts.size() > 0) {
            int which = -1;
            const double r = post::residual_force(m, s, m.has(kDamping) ? s.damping : 0.0, &which);
            if (r > fmax) fmax = r, at_post = which, at_node = -1;
          }
          // Nor is a boulder still sinking into the net.
          for (int b = 0; b < m.bodies.size(); ++b)
            if (s.active[b]) {
              const double r = (s.bf[b] + s.damping * inertial_mass(m, s, b) * s.bv[b]).norm();
              if (r > fmax) fmax = r, at_body = b, at_node = at_post = -1;
            }
          residual = fmax / wscale;
          residual_at = at_body >= 0   ? "boulder '" + m.bodies.name[at_body] + "'"
                        : at_post >= 0 ? "post '" + m.posts.name[at_post] + "'"
                        : at_node >= 0 ? "node '" + m.nodes.name[at_node] + "'"
                                       : "";
          if (residual < p.residual_tol) {
            ++i;
            break;
          }
        }
        if (relax) {
          set_dt(relaxation.step());
          dt_min = std::min(dt_min, s.dt), dt_max = std::max(dt_max, s.dt);
          relaxation.frame();
        }
      }
      if ((s.step & 1023) == 0 && opt.progress) {
        const auto now = Clock::now();
        const double since = std::chrono::duration<double>(now - last_update).count();
        if (since > 0.2) {
          opt.progress->update(p, s.t - t_start, (i - last_steps) / since,
                               std::chrono::duration<double>(now - wall0).count());
          last_update = now;
          last_steps = i;
        }
      }
      if (opt.max_steps >= 0 && total_steps >= opt.max_steps) {
        stop = true;
        ++i;
        r.message = "stopped after max_steps = " + std::to_string(opt.max_steps);
        break;
      }
      if (relax && s.t >= t_end - 0.5 * s.dt) {
        ++i;
        break;
      }
    }
    const nlohmann::json relax_j = relaxation.end();  // at rest, on the real inertias
    const double phase_wall = std::chrono::duration<double>(Clock::now() - phase_wall0).count();
    s.driven = -1;  // the next phase lets it go
    if (opt.progress) opt.progress->phase_end(p, phase_wall);
    // The phase's last state (the residual state of a hold) is always a frame.
    loose_now();
    max_defl = std::max(max_defl, measures::max_deflection(s.x, x_pretest, dir_imp, loose));
    max_defl_phase = std::max(max_defl_phase, measures::max_deflection(s.x, x_start, dir_imp, loose));
    if (out) {
      if (!sample_due(frame_every)) out->append_frame(s);
      out->append_phase(p.name, type_name(p.type), t_start, s.t, i);
    }

    auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    nlohmann::json pj;
    pj["name"] = p.name;
    pj["type"] = type_name(p.type);
    pj["t_start"] = t_start;
    pj["t_end"] = s.t;
    pj["steps"] = i;
    pj["dt_s"] = dt_min;      // [s] the phase's step (a relaxation's smallest)
    pj["dt_max_s"] = dt_max;  // [s] a relaxation's largest
    // A relaxation's fictitious inertias at its end [-] (1: the body's own).
    if (relax) pj["relaxation"] = relax_j;
    pj["wall_s"] = phase_wall;
    pj["max_deflection_m"] = max_defl;              // from the pre-test configuration
    pj["max_deflection_t"] = t_max_defl;            // [s] when it occurred (a frame time)
    pj["phase_max_deflection_m"] = max_defl_phase;  // from this phase's start
    pj["residual_deflection_m"] = measures::max_deflection(s.x, x_pretest, dir_imp, loose);
    const double h_res = measures::barrier_height(m, s.x, dir_imp);
    pj["nominal_height_m"] = num(h_nominal);
    pj["residual_height_m"] = num(h_res);
    pj["residual_height_ratio"] = num(h_res / h_nominal);
    if (p.type == PhaseType::kImpact) {
      pj["min_height_m"] = num(min_height);
      pj["min_height_ratio"] = num(min_height / h_nominal);
      pj["first_contact_s"] = t_contact >= 0 ? nlohmann::json(t_contact) : nlohmann::json(nullptr);
      pj["braking_time_s"] = t_braked >= 0 ? nlohmann::json(t_braked - t_contact) : nlohmann::json(nullptr);
      pj["boulder_travel_m"] = travel;
    }
    // Boulders in the scene at the phase end: stopped (held by the net), or through it.
    double vb = 0;
    bool any = false, passed = false;
    const double far = downstream_extent(m, s, dir_imp, loose);  // loose marked at the phase end
    for (int b = 0; b < m.bodies.size(); ++b) {
      if (!s.active[b]) continue;
      any = true;
      vb = std::max(vb, s.bv[b].norm());
      passed = passed || s.bx[b].dot(dir_imp) - m.bodies.shape[b].bound_radius > far;
    }
    if (passed_out) any = true, passed = true, vb = std::max(vb, v_out);
    // Stopped: an impact phase's boulder was braked to rest along the impact (it may be
    // rebounding at the phase end) and did not go through; at the end of any other phase,
    // at rest (< 0.5 m/s) and not through.
    const bool stopped = p.type == PhaseType::kImpact ? t_braked >= 0 && !passed : vb < 0.5 && !passed;
    pj["boulder_stopped"] = any ? nlohmann::json(stopped) : nlohmann::json(nullptr);
    pj["boulder_speed_m_s"] = any ? nlohmann::json(vb) : nlohmann::json(nullptr);
    pj["boulder_passed"] = any ? nlohmann::json(passed) : nlohmann::json(nullptr);
    if (p.type == PhaseType::kImpact && any) {
      char buf[256];
      if (passed) {
        std::snprintf(buf, sizeof buf, "phase '%s': the boulder went through the barrier (%.3g m/s)",
                      p.name.c_str(), vb);
        run_warnings.push_back(buf);
      } else if (!stopped) {
        std::snprintf(buf, sizeof buf,
                      "phase '%s': the boulder was not braked to rest by the phase end (%.3g m/s): not stopped",
                      p.name.c_str(), vb);
        run_warnings.push_back(buf);
      }
    }
    if (residual >= 0) {
      pj["residual_rel"] = residual;
      pj["residual_at"] = residual_at;
      if (p.residual_tol > 0 && residual >= p.residual_tol && !stop) {
        char buf[384];
        std::snprintf(buf, sizeof buf,
                      "phase '%s': not in equilibrium after %.3g s: out-of-balance force %.3g of the largest "
                      "weight (residual_tol %.3g), largest at %s",
                      p.name.c_str(), s.t - t_start, residual, p.residual_tol, residual_at.c_str());
        run_warnings.push_back(buf);
      }
    }
    if (m.rings.size() > 0) {
      double ult = kInf;
      for (const RingType& rt : m.rings.types) ult = std::min(ult, rt.ultimate_tension);
      pj["ring_peak_tension_N"] = s.ring.peak_phase;
      pj["ring_ultimate_N"] = num(ult);
      pj["rings_broken"] = s.ring.n_broken;
      pj["rings_broken_phase"] = s.ring.n_broken - rings_before;
      // The rings this phase tore, in order of rupture (net, row, ring in the row, time):
      // where the net left its range.
      nlohmann::json br = nlohmann::json::array();
      if (s.ring.n_broken > rings_before) {
        std::vector<int> torn;
        for (int r = 0; r < m.rings.size(); ++r)
          if (s.ring.broken[r] && s.ring.broken_t[r] >= t_start) torn.push_back(r);
        std::sort(torn.begin(), torn.end(), [&](int a, int b) { return s.ring.broken_t[a] < s.ring.broken_t[b]; });
        for (int r : torn) {
          const RingNetInfo& net = m.rings.nets[m.rings.net[r]];
          const int local = r - net.first_ring;
          br.push_back({{"net", net.name},
                        {"row", local / net.rings_per_row},
                        {"ring", local % net.rings_per_row},
                        {"t_s", s.ring.broken_t[r]},
                        {"peak_N", s.ring.peak[r]}});
        }
        const nlohmann::json& f = br.front();
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "phase '%s': %d ring(s) torn, the first at t = %.4f s (net '%s', row %d, ring %d: "
                      "perimeter tension %.3g N over the ultimate %.3g N)",
                      p.name.c_str(), s.ring.n_broken - rings_before, f["t_s"].get<double>(),
                      f["net"].get<std::string>().c_str(), f["row"].get<int>(), f["ring"].get<int>(),
                      f["peak_N"].get<double>(), ult);
        run_warnings.push_back(buf);
      }
      pj["rings_broken_list"] = br;
    }
    if (m.clips.size() > 0) {
      // Clips: broken so far (cumulative, like rings), and the ones this phase broke.
      pj["clips_broken"] = s.clip.n_broken;
      pj["clips_broken_phase"] = s.clip.n_broken - clips_before;
      nlohmann::json br = nlohmann::json::array();
      for (int c = 0; c < m.clips.size(); ++c)
        if (s.clip.broken[c] && (s.clip.broken_t[c] > t_start || (k == 0 && s.clip.broken_t[c] >= t_start)))
          br.push_back({{"name", m.clips.name[c]}, {"t_s", s.clip.broken_t[c]}, {"peak_N", s.clip.peak[c]}});
      pj["clips_broken_list"] = br;
    }
    // Dissipators: elongation (plastic, cumulative) by name, and the details.
    nlohmann::json dev = nlohmann::json::object(), dev_detail = nlohmann::json::object();
    for (int d = 0; d < m.dissipators.size(); ++d) {
      const std::string& dn = m.dissipators.name[d];
      dev[dn] = s.dissipator.plastic[d];
      dev_detail[dn] = {{"elongation_m", s.dissipator.plastic[d]},
                        {"phase_elongation_m", s.dissipator.plastic[d] - plastic_start[d]},
                        {"stroke_m", num(m.dissipators.stroke[d])},
                        {"stroke_used", num(s.dissipator.plastic[d] / m.dissipators.stroke[d])},
                        {"peak_elongation_m", s.dissipator.peak[d]},
                        {"dissipated_J", s.dissipator.work[d]},
                        {"broken", s.dissipator.broken[d] != 0}};
    }
    pj["devices"] = dev;
    pj["device_details"] = dev_detail;
    nlohmann::json sj = nlohmann::json::object();
    for (int n = 0; n < ns; ++n) sj[m.sensors.name[n]] = {{"max_tension_N", sensor_max[n]}};
    pj["sensors"] = sj;
    pj["posts"] = m.posts.size() > 0 ? post::phase_measures(m, s) : nlohmann::json::object();
    pj["energy"] = ledger_json(s.energy, w.e0, w.rel());
    phases.push_back(pj);
  }
  if (!r.unstable) watch();
  r.completed = !stop;

  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  nlohmann::json& j = r.summary;
  j["program_version"] = kVersion;
  j["source_revision"] = kRevision;
  j["scene"] = m.scene_path;
  j["status"] = r.unstable ? "unstable" : (r.completed ? "completed" : "stopped");
  if (!r.message.empty()) j["message"] = r.message;
  j["wall_s"] = wall;
  j["simulated_s"] = s.t;
  j["time_factor"] = s.t > 0 ? wall / s.t : 0;
  j["steps"] = s.step;
  j["dt"] = dt;
  j["dt_critical"] = std::isfinite(m.dt_critical) ? nlohmann::json(m.dt_critical) : nlohmann::json(nullptr);
  if (m.mass_scaling.target_dt > 0)
    j["mass_scaling"] = {{"target_dt", m.mass_scaling.target_dt}, {"dt_critical", m.mass_scaling.dt_critical},
                         {"added_kg", m.mass_scaling.added_kg}, {"added_rel", m.mass_scaling.added_rel},
                         {"nodes", m.mass_scaling.nodes}};
  j["model"] = {{"nodes", m.nodes.size()}, {"bars", m.bars.size()}, {"cables", m.cables.size()},
                {"anchors", m.anchors.size()}, {"boulders", m.bodies.size()}, {"sensors", ns}};
  nlohmann::json eff = nlohmann::json::array();
  for (const EffectInfo& e : kEffectTable)
    if (m.has(e.bit)) eff.push_back(e.name);
  j["effects"] = eff;
  j["energy"] = ledger_json(s.energy, w.e0, w.rel());
  j["phases"] = phases;
  // Where the physics left the components' range, in words.
  nlohmann::json warnings = nlohmann::json::array();
  for (const std::string& w : run_warnings) warnings.push_back(w);
  if (m.posts.size() > 0) {
    j["posts"] = post::measures(m, s);
    for (auto it = j["posts"].begin(); it != j["posts"].end(); ++it)
      if (it.value().value("buckling", false))
        warnings.push_back("post '" + it.key() + "': compression " +
                           std::to_string(it.value()["max_compression_N"].get<double>()) + " N exceeds P_cr " +
                           std::to_string(it.value()["P_cr_N"].get<double>()) + " N (Euler buckling)");
  }
  for (int d = 0; d < m.dissipators.size(); ++d) {
    if (s.dissipator.broken[d])
      warnings.push_back("dissipator '" + m.dissipators.name[d] + "': stroke exhausted, the device broke");
    else if (s.dissipator.plastic[d] >= m.dissipators.stroke[d])
      warnings.push_back("dissipator '" + m.dissipators.name[d] + "': end of stroke reached (blockage)");
  }
  if (m.sliding.size() > 0) {
    // Solver cost of the sliding cables: Newton iterations per cable solve (one solve per
    // cable and force evaluation; the gravity stage opens every evaluation).
    const double solves = static_cast<double>(s.stats.calls[kStageGravity]) * m.sliding.size();
    j["sliding_newton_per_solve"] = solves > 0 ? static_cast<double>(s.slide.newton_iterations) / solves : 0.0;
    // Solves that moved material but left the capstan law violated (> 1e-3 of the peak
    // tension): the solver's known weakness, reported rather than hidden.
    j["sliding_solves"] = s.slide.solves;
    j["sliding_polish_updates"] = s.slide.polish_updates;
    // Segments that may not drain as far as min_segment_ratio allows: the step's bound.
    j["sliding_step_limited_segments"] = m.sliding.step_limited;
    j["sliding_unconverged"] = s.slide.unconverged;
    j["sliding_held_at_bound"] = s.slide.held_at_bound;
    j["sliding_worst_violation"] = s.slide.worst_violation;
    if (s.slide.solves > 0 && s.slide.unconverged > s.slide.solves / 100) {
      char buf[384];
      std::snprintf(buf, sizeof buf,
                    "sliding cables: %lld of %lld solves that moved material ended with the capstan law "
                    "violated by more than 0.1 %% of the cable's peak tension (worst %.3g times it; points "
                    "held at a segment's minimum length not counted)",
                    static_cast<long long>(s.slide.unconverged), static_cast<long long>(s.slide.solves),
                    s.slide.worst_violation);
      warnings.push_back(buf);
    }
  }
  j["warnings"] = warnings;
  nlohmann::json calls = nlohmann::json::object();
  for (int st = 0; st < kStageCount; ++st) calls[kStageName[st]] = s.stats.calls[st];
  j["stage_calls"] = calls;
  if (opt.profile) {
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
    j["profile"] = prof;
  }
  if (out) {
    out->flush();
    out->close();
    write_xdmf((dir / "run.xdmf").string(), "run.h5", RunReader((dir / "run.h5").string()));
    write_json_atomic((dir / "summary.json").string(), j);
  }
  return r;
}

}  // namespace nf
