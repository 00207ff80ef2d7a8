#include "components/load.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "base/format.h"

namespace nf::load {

double factor(const Loads& L, int l, double t) {
  switch (L.fn[l]) {
    case TimeFunction::kConstant:
      return 1.0;
    case TimeFunction::kRamp:
      return std::clamp((t - L.start[l]) / L.duration[l], 0.0, 1.0);
    case TimeFunction::kTable:
      break;
  }
  const double* tt = L.table_t.data() + L.first_row[l];
  const double* ff = L.table_f.data() + L.first_row[l];
  const int n = L.rows[l];
  if (t <= tt[0]) return ff[0];
  if (t >= tt[n - 1]) return ff[n - 1];
  const int k = static_cast<int>(std::upper_bound(tt, tt + n, t) - tt);  // tt[k-1] <= t < tt[k]
  const double a = (t - tt[k - 1]) / (tt[k] - tt[k - 1]);
  return ff[k - 1] + a * (ff[k] - ff[k - 1]);
}

namespace {

// One load's time function as read from its table.
struct TimeSpec {
  TimeFunction fn = TimeFunction::kConstant;
  double start = 0, duration = 1;      // [s] ramp
  std::vector<double> times, factors;  // [s], [-] table
};

// The time function's keys: `time` = "constant" | "ramp" (start, duration) | "table"
// (times, factors). Returns false after an error.
bool read_time_function(Table& t, TimeSpec& f) {
  const std::string fn = t.choice("time", "constant", {"constant", "ramp", "table"});
  const bool ramp = fn == "ramp", table = fn == "table";
  for (const char* k : {"start", "duration"})
    if (!ramp && t.has(k)) t.error(k, std::string("'") + k + "' belongs to time = \"ramp\"");
  for (const char* k : {"times", "factors"})
    if (!table && t.has(k)) t.error(k, std::string("'") + k + "' belongs to time = \"table\"");
  f.fn = ramp ? TimeFunction::kRamp : table ? TimeFunction::kTable : TimeFunction::kConstant;
  if (ramp) {
    f.start = t.number("start", 0, Range::non_negative());     // [s]
    f.duration = t.req_number("duration", Range::positive());  // [s]
  }
  if (!table) return true;
  f.times = t.req_number_list("times", 1, Range::non_negative());  // [s]
  f.factors = t.req_number_list("factors", 1);                     // [-]
  if (f.times.empty() || f.factors.empty()) return false;
  if (f.times.size() != f.factors.size()) {
    t.error("factors", "expected as many factors as times (" + std::to_string(f.times.size()) + "), got " +
                           std::to_string(f.factors.size()));
    return false;
  }
  for (size_t i = 1; i < f.times.size(); ++i)
    if (!(f.times[i] > f.times[i - 1])) {
      t.error("times", "expected increasing times, got " + std::to_string(f.times[i - 1]) + " then " +
                           std::to_string(f.times[i]));
      return false;
    }
  return true;
}

}  // namespace

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("load")) {
    const std::string name = t.req_string("name");
    const std::vector<std::string> names = t.req_string_list("nodes");
    const Vec3 force = t.req_vec3("force");  // [N] per node
    TimeSpec f;
    const bool fn_ok = read_time_function(t, f);
    t.finish();
    const std::vector<int> nodes = b.route_ref(t, "nodes", names);
    if (!fn_ok || nodes.empty() || t.failed() || !b.claim_name(t, "name", "load", name)) continue;  // nothing kept
    Loads& L = b.m.slots.make<Loads>();
    L.name.push_back(name);
    L.force.push_back(force);
    L.fn.push_back(f.fn);
    L.start.push_back(f.start);
    L.duration.push_back(f.duration);
    L.first_row.push_back(static_cast<int>(L.table_t.size()));
    L.rows.push_back(static_cast<int>(f.times.size()));
    L.table_t.insert(L.table_t.end(), f.times.begin(), f.times.end());
    L.table_f.insert(L.table_f.end(), f.factors.begin(), f.factors.end());
    L.first_point.push_back(static_cast<int>(L.node.size()));
    L.points.push_back(static_cast<int>(nodes.size()));
    L.node.insert(L.node.end(), nodes.begin(), nodes.end());
  }
}

int count(const Model& m) {
  const Loads* L = m.slots.get<Loads>();
  return L ? L->size() : 0;
}

void init_state(const Model& m, State& s) {
  const Loads& L = *m.slots.get<Loads>();
  LoadState& ls = s.slots.make<LoadState>();
  ls.factor.resize(L.size());
  for (int l = 0; l < L.size(); ++l) ls.factor[l] = factor(L, l, s.t_x);
  ls.x_prev.resize(L.node.size());
  for (size_t p = 0; p < L.node.size(); ++p) ls.x_prev[p] = s.x[L.node[p]];
  ls.work.assign(L.size(), 0.0);
  ls.peak.assign(L.size(), 0.0);
  ls.work_at_phase.assign(L.size(), 0.0);
}

void forces(const Model& m, State& s) {
  const Loads& L = *m.slots.get<Loads>();
  LoadState& ls = *s.slots.get<LoadState>();
  assert(ls.x_prev.size() == L.node.size() && ls.factor.size() == L.name.size());
  double work = 0;  // [J] of this evaluation
  for (int l = 0; l < L.size(); ++l) {
    const double f = factor(L, l, s.t_x);
    const Vec3 F = f * L.force[l], F_mid = 0.5 * (f + ls.factor[l]) * L.force[l];
    double w = 0;
    const int p0 = L.first_point[l], p1 = p0 + L.points[l];
    for (int p = p0; p < p1; ++p) {
      const int n = L.node[p];
      s.f[n] += F;
      // The trapezoidal work over the nodes' last move, as the step's own kick sees it.
      w += F_mid.dot(s.x[n] - ls.x_prev[p]);
      ls.x_prev[p] = s.x[n];
    }
    ls.factor[l] = f;
    ls.work[l] += w;
    ls.peak[l] = std::max(ls.peak[l], F.norm() * L.points[l]);
    work += w;
  }
  s.energy.external += work;
}

void begin_phase(const Model& m, State& s, const PhaseSpan& /*p*/) {
  if (count(m) > 0) s.slots.get<LoadState>()->work_at_phase = s.slots.get<LoadState>()->work;
}

void phase_summary(const Model& m, const State& s, const PhaseSpan& /*p*/, nlohmann::json& pj,
                   std::vector<std::string>& /*warnings*/) {
  if (count(m) == 0) return;
  const Loads& L = *m.slots.get<Loads>();
  const LoadState& ls = *s.slots.get<LoadState>();
  nlohmann::json j = nlohmann::json::object();
  for (int l = 0; l < L.size(); ++l)
    j[L.name[l]] = {{"work_J", ls.work[l]},
                    {"phase_work_J", ls.work[l] - ls.work_at_phase[l]},
                    {"factor", ls.factor[l]},
                    {"force_N", ls.factor[l] * L.force[l].norm() * L.points[l]},
                    {"peak_force_N", ls.peak[l]}};
  pj["loads"] = j;
}

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Loads* L = m.slots.get<Loads>();
  for (int l = 0; L && l < L->size(); ++l) {
    const Vec3& F = L->force[l];
    const Vec3 u = F.norm() > 0 ? Vec3(F.normalized()) : Vec3::Zero();
    std::string spec = "F = " + fmt::force(F.norm()) + " along " + fmt::vec(u.x(), u.y(), u.z()) + " on each node";
    if (L->fn[l] == TimeFunction::kRamp) {
      spec += ", ramped from 0 at " + fmt::s(L->start[l], 3) + " to full at " + fmt::s(L->start[l] + L->duration[l], 3);
    } else if (L->fn[l] == TimeFunction::kTable) {
      const int r0 = L->first_row[l], n = L->rows[l];
      spec += ", factor from a table of " + std::to_string(n) + " (time, factor) rows, " +
              fmt::fixed(L->table_t[r0], 3) + "\u2013" + fmt::s(L->table_t[r0 + n - 1], 3);
    } else {
      spec += ", constant";
    }
    rows.push_back({"Load", L->name[l], std::to_string(L->points[l]) + (L->points[l] == 1 ? " node" : " nodes"), spec});
  }
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("load");
  target = "load '" + name + "'";
  if (const Loads* L = m.slots.get<Loads>())
    for (int l = 0; l < L->size(); ++l)
      if (L->name[l] == name) return l;
  return -1;
}

double sensor_read(const Model& m, const State& s, int l) {
  const Loads& L = *m.slots.get<Loads>();
  return std::abs(s.slots.get<LoadState>()->factor[l]) * L.force[l].norm() * L.points[l];
}

}  // namespace nf::load
