// `netfall compare`: run folders side by side. The numbers are the dossier's (build_dossier:
// launches, heights, fates, element peaks, devices, energy split), except the sensors' peaks,
// which are summary.json's raw maxima per phase; the charts are inline SVG drawn here (the
// dossier's Qt charts draw one run each).
#include "compare.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "document.h"
#include "histories.h"
#include "io/json_file.h"
#include "io/run_folder.h"

namespace nf::report {

namespace fs = std::filesystem;

namespace {

const char* kColours[] = {"#1f4e79", "#d9822b", "#2a9d8f", "#c0392b", "#7b5ea7",
                          "#8c9a3c", "#8c564b", "#d16ba5", "#5f6b73", "#b8a200"};
std::string colour(size_t i) { return kColours[i % 10]; }

std::string letter_of(size_t i) {
  return i < 26 ? std::string(1, static_cast<char>('A' + i)) : "R" + std::to_string(i + 1);
}

// ---------------------------------------------------------------- loading

// One folder, read under a shared lock (a run, certify, render or report still at work on
// it is refused, naming the holder; other compares are not), the way the dossier reads it.
CompareRun load_run(const std::string& dir, size_t index) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw std::runtime_error(dir + ": no such folder");
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": not a folder (compare reads run folders)");
  const fs::path h5 = fs::path(dir) / "run.h5", sj = fs::path(dir) / "summary.json";
  const bool has_h5 = fs::exists(h5, ec), has_sj = fs::exists(sj, ec);
  if (!has_h5 && !has_sj)
    throw std::runtime_error(dir + ": not a run folder (no run.h5 and no summary.json: `netfall run SCENE --out " +
                             dir + "` makes one)");
  const FolderLock lock(dir, /*shared=*/true);  // other readers welcome
  if (!has_sj)
    throw std::runtime_error(sj.string() + ": missing: the run did not finish (killed?); `netfall recover " + dir +
                             "` writes it");
  if (!has_h5) throw std::runtime_error(h5.string() + ": missing (compare needs the run's run.h5 and summary.json)");
  CompareRun r;
  r.dir = dir;
  r.letter = letter_of(index);
  r.summary = read_json(sj.string());
  r.d = build_dossier(dir, {});
  return r;
}

// ---------------------------------------------------------------- rows

Opt json_num(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  const double v = j[key].get<double>();
  return std::isfinite(v) ? Opt(v) : std::nullopt;
}

// A launch's raw peak of one sensor: the largest summary.json max_tension_N of its impact
// and hold phases; none when the run has no such sensor.
Opt sensor_peak(const CompareRun& r, const Launch& L, const std::string& name) {
  Opt best;
  const nlohmann::json& sp = r.summary["phases"];
  for (int p = L.impact; p <= L.hold && p < static_cast<int>(sp.size()); ++p) {
    const nlohmann::json& s = sp[p].contains("sensors") ? sp[p]["sensors"] : nlohmann::json::object();
    if (s.is_object() && s.contains(name))
      if (const Opt v = json_num(s[name], "max_tension_N")) best = std::max(best.value_or(*v), *v);
  }
  return best;
}

std::vector<std::string> sensor_names(const CompareRun& r) {
  std::vector<std::string> out;
  for (const SensorInfo& s : r.d.kit.sensors) out.push_back(s.name);
  return out;
}

const Launch* launch_of(const CompareRun& r, int k) {
  return k < static_cast<int>(r.d.launches.size()) ? &r.d.launches[k] : nullptr;
}

// Names in the order they first appear across the runs.
template <class F>
std::vector<std::string> union_of(const std::vector<CompareRun>& runs, F names_of) {
  std::vector<std::string> out;
  for (const CompareRun& r : runs)
    for (const std::string& n : names_of(r))
      if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  return out;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string phases_text(const Dossier& d) {
  std::vector<std::string> v;
  for (const PhaseRow& p : d.phases) v.push_back(p.name + " (" + p.type + ")");
  return join(v, ", ");
}

// The block's fate as the dossier decides it (block_fate: at rest means slower than ETAG's
// stopped speed at the end of the hold).
std::string fate_text(const Launch& L) {
  switch (L.fate) {
    case BlockFate::kHeld:
      return "held at rest";
    case BlockFate::kPassedThrough:
      return "passed through";
    case BlockFate::kStillMoving:
      return "still moving";
    case BlockFate::kUnknown:
      break;
  }
  return "-";
}

// A launch's cell in a run that has not that launch.
const char* kNoLaunch = "no such launch";

const char* kGroups[][2] = {{"dissipators", "to the dissipators"},
                            {"net", "net plasticity (rings, clips)"},
                            {"friction", "friction (cable sliding, contact)"},
                            {"damping", "damping during the impact"},
                            {"rebound", "removed by the hold's relaxation"},
                            {"rest", "stored at the end, and balance error"}};

Opt energy_group(const Launch& L, const std::string& group) {
  if (group == "rebound" && L.hold == L.impact) return std::nullopt;  // no hold: nothing to relax
  Opt sum;
  for (const EnergyShare& e : L.energy_split)
    if (e.group == group) sum = sum.value_or(0) + e.J;
  return sum;
}

class Table {
 public:
  explicit Table(Comparison& c) : c_(c), n_(c.runs.size()) {}

  CompareRow& row(const std::string& group, const std::string& label, const std::string& unit, double scale,
                  int decimals) {
    CompareRow r;
    r.group = group, r.label = label, r.unit = unit, r.scale = scale, r.decimals = decimals;
    r.values.resize(n_);
    r.text.resize(n_);
    c_.rows.push_back(std::move(r));
    return c_.rows.back();
  }
  // A numeric row: f(run) gives its value (none: text(run) says why).
  template <class F>
  void num(const std::string& group, const std::string& label, const std::string& unit, double scale, int decimals,
           F f) {
    CompareRow& r = row(group, label, unit, scale, decimals);
    for (size_t i = 0; i < n_; ++i) f(c_.runs[i], r.values[i], r.text[i]);
  }
  template <class F>
  void text(const std::string& group, const std::string& label, F f) {
    CompareRow& r = row(group, label, "", 1, 0);
    for (size_t i = 0; i < n_; ++i) r.text[i] = f(c_.runs[i]);
  }

 private:
  Comparison& c_;
  size_t n_;
};

void run_rows(Table& t) {
  const std::string g = "run";
  t.text(g, "scene", [](const CompareRun& r) { return r.d.scene_name; });
  t.text(g, "status", [](const CompareRun& r) { return r.d.status; });
  // What the runs changed in their scene files (--set): usually what a comparison is about.
  t.text(g, "scene changes (--set, erase)", [](const CompareRun& r) -> std::string {
    if (!r.d.scene_overrides_known) return "not recorded (older run file)";
    return r.d.scene_overrides.empty() ? "none" : join(r.d.scene_overrides, "; ");
  });
  t.num(g, "phases", "-", 1, 0,
        [](const CompareRun& r, Opt& v, std::string&) { v = static_cast<double>(r.d.phases.size()); });
  t.num(g, "launches (impact phases)", "-", 1, 0,
        [](const CompareRun& r, Opt& v, std::string&) { v = static_cast<double>(r.d.launches.size()); });
  t.num(g, "time step dt", "s", 1, -4, [](const CompareRun& r, Opt& v, std::string&) { v = r.d.dt; });
  t.num(g, "steps", "-", 1, 0, [](const CompareRun& r, Opt& v, std::string&) { v = static_cast<double>(r.d.steps); });
  t.num(g, "simulated time", "s", 1, 3, [](const CompareRun& r, Opt& v, std::string&) { v = r.d.simulated_s; });
  t.num(g, "wall time", "s", 1, 2, [](const CompareRun& r, Opt& v, std::string&) { v = r.d.wall_s; });
  t.num(g, "time factor (wall / simulated)", "-", 1, -3,
        [](const CompareRun& r, Opt& v, std::string&) { v = r.d.time_factor; });
  t.num(g, "energy balance error", "%", 100, -3, [](const CompareRun& r, Opt& v, std::string& why) {
    v = r.d.balance_error_rel;
    if (!v) why = "not in summary.json";
  });
}

void launch_rows(Comparison& c, Table& t, int k) {
  const std::string g = "Launch " + std::to_string(k + 1);
  // f(run, launch, value, why), called for the runs that have launch k.
  auto num = [&](const std::string& label, const std::string& unit, double scale, int decimals, auto f) {
    t.num(g, label, unit, scale, decimals, [&](const CompareRun& r, Opt& v, std::string& why) {
      if (const Launch* L = launch_of(r, k))
        f(r, *L, v, why);
      else
        why = kNoLaunch;
    });
  };
  auto text = [&](const std::string& label, auto f) {
    t.text(g, label, [&](const CompareRun& r) {
      const Launch* L = launch_of(r, k);
      return L ? f(r, *L) : std::string(kNoLaunch);
    });
  };
  text("phases (impact + hold)", [](const CompareRun&, const Launch& L) {
    return L.impact_name + (L.hold != L.impact ? " + " + L.hold_name : "");
  });
  num("launch energy", "kJ", 1e-3, 3, [](const CompareRun&, const Launch& L, Opt& v, std::string&) { v = L.energy_J; });
  num("impact speed", "m/s", 1, 2, [](const CompareRun&, const Launch& L, Opt& v, std::string&) { v = L.speed; });
  num("max deflection (elongation along the impact)", "m", 1, 3,
      [](const CompareRun&, const Launch& L, Opt& v, std::string&) { v = L.max_deflection_m; });
  if (k > 0)
    num("elongation during the launch", "m", 1, 3,
        [](const CompareRun&, const Launch& L, Opt& v, std::string&) { v = L.phase_max_deflection_m; });
  num("residual height h_R", "m", 1, 3, [](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
    if (L.fate == BlockFate::kPassedThrough)
      why = "n/a: block passed through";
    else if (!(v = L.h_residual_m))
      why = "no barrier heights";
    else if (L.fate == BlockFate::kStillMoving)
      why = "block moving";
  });
  num("h_R / h_N", "%", 100, 1, [](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
    if (L.fate != BlockFate::kPassedThrough) v = L.h_ratio;
    if (!v) why = L.fate == BlockFate::kPassedThrough ? "n/a" : "no barrier heights";
  });
  text("residual height category", [](const CompareRun&, const Launch& L) -> std::string {
    if (L.fate == BlockFate::kStillMoving) return "none: block moving";
    if (L.fate == BlockFate::kPassedThrough) return "n/a: block passed through";
    return L.category.empty() ? "-" : L.category;
  });
  text("block stopped (summary.json boulder_stopped)",
       [](const CompareRun&, const Launch& L) -> std::string { return L.stopped ? (*L.stopped ? "yes" : "no") : "-"; });
  text("block at the end (the dossier's fate)", [](const CompareRun&, const Launch& L) { return fate_text(L); });
  num("block speed at the end", "m/s", 1, 2, [](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
    if (!(v = L.boulder_speed_end)) why = "-";
  });

  // Sensors, matched by name: summary.json's raw peaks over the impact and its hold.
  const std::vector<std::string> sensors = union_of(c.runs, sensor_names);
  for (const std::string& s : sensors)
    num("sensor " + s + " peak (raw)", "kN", 1e-3, 2,
        [&s](const CompareRun& r, const Launch& L, Opt& v, std::string& why) {
          const std::vector<std::string> names = sensor_names(r);
          if (std::find(names.begin(), names.end(), s) == names.end())
            why = "no such sensor";
          else if (!(v = sensor_peak(r, L, s)))
            why = "not in summary.json";
        });
  // Element forces: the largest cable and anchor force, then each run's five largest.
  for (const bool anchors : {false, true})
    num(anchors ? "largest anchor force" : "largest cable force", "kN", 1e-3, 2,
        [anchors](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
          for (const ElementPeak& e : L.elements)  // largest first
            if ((e.kind == "anchor") == anchors) {
              v = e.peak_N, why = e.name;
              return;
            }
          why = "-";
        });
  const std::vector<std::string> elements = union_of(c.runs, [k](const CompareRun& r) {
    std::vector<std::string> v;
    if (const Launch* L = launch_of(r, k))
      for (size_t i = 0; i < L->elements.size() && i < 5; ++i)
        v.push_back(L->elements[i].kind + " " + L->elements[i].name);
    return v;
  });
  for (const std::string& e : elements)
    num(e + " peak", "kN", 1e-3, 2, [&e](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
      for (const ElementPeak& p : L.elements)
        if (p.kind + " " + p.name == e) {
          v = p.peak_N;
          return;
        }
      why = "no such element";
    });
  // Dissipators, matched by name: elongation at the end of the launch.
  const std::vector<std::string> devices = union_of(c.runs, [](const CompareRun& r) { return r.d.kit.devices; });
  for (const std::string& dv : devices)
    num("dissipator " + dv + " elongation", "m", 1, 3,
        [&dv](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
          for (const DeviceResult& d : L.devices)
            if (d.name == dv) {
              v = d.elongation_m;
              if (d.broken) why = "broken";
              return;
            }
          why = "no such device";
        });
  // Where the launch's energy went (the dossier's split of the ledger), in kJ and in % of
  // what the launch brought in.
  num("energy brought in (launch, fall)", "kJ", 1e-3, 3,
      [](const CompareRun&, const Launch& L, Opt& v, std::string&) { v = L.energy_in_J; });
  for (const auto& [group, label] : kGroups) {
    bool any = false;
    for (const CompareRun& r : c.runs)
      if (const Launch* L = launch_of(r, k)) any = any || energy_group(*L, group).has_value();
    if (!any) continue;
    const std::string grp = group;
    num(std::string("energy ") + label, "kJ", 1e-3, 3,
        [grp](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
          if (!(v = energy_group(L, grp))) why = grp == "rebound" ? "no hold" : "-";
        });
    num(std::string("energy ") + label + ", share", "%", 100, 1,
        [grp](const CompareRun&, const Launch& L, Opt& v, std::string& why) {
          const Opt e = energy_group(L, grp);
          if (e && L.energy_in_J > 0) v = *e / L.energy_in_J;
          if (!v) why = grp == "rebound" ? "no hold" : "-";
        });
  }
}

// What differs in kind between the runs, said once.
void compare_notes(Comparison& c) {
  const CompareRun& a = c.runs[0];
  for (const CompareRun& r : c.runs) {
    if (r.d.status != "completed")
      c.notes.push_back(r.letter + " did not complete (status " + r.d.status +
                        (r.d.message.empty() ? "" : ": " + r.d.message) + "): its results are those it reached.");
    for (const std::string& n : r.d.notes) c.notes.push_back(r.letter + ": " + n);
    if (r.d.launches.empty())
      c.notes.push_back(r.letter + " has no impact phase: only its run rows are compared (no launch, no histories).");
  }
  for (size_t i = 1; i < c.runs.size(); ++i) {
    const CompareRun& r = c.runs[i];
    if (r.d.scene_name != a.d.scene_name)
      c.notes.push_back(r.letter + " is a run of another scene (" + r.d.scene_name + ") than A (" + a.d.scene_name +
                        ").");
    if (phases_text(r.d) != phases_text(a.d))
      c.notes.push_back(r.letter + "'s phases differ from A's (A: " + phases_text(a.d) + "; " + r.letter + ": " +
                        phases_text(r.d) +
                        "): launches are compared by their number, runs without a launch show \"no such launch\".");
  }
  for (int k = 0; k < c.launches; ++k) {
    std::vector<std::string> without;
    for (const CompareRun& r : c.runs)
      if (!launch_of(r, k)) without.push_back(r.letter);
    if (!without.empty())
      c.notes.push_back("Launch " + std::to_string(k + 1) + " is not in " + join(without, ", ") + ".");
  }
  for (const std::string& s : union_of(c.runs, sensor_names)) {
    std::vector<std::string> without;
    for (const CompareRun& r : c.runs) {
      const std::vector<std::string> names = sensor_names(r);
      if (std::find(names.begin(), names.end(), s) == names.end()) without.push_back(r.letter);
    }
    if (!without.empty()) c.notes.push_back("Sensor " + s + " is not in " + join(without, ", ") + ".");
  }
  for (const std::string& dv : union_of(c.runs, [](const CompareRun& r) { return r.d.kit.devices; })) {
    std::vector<std::string> without;
    for (const CompareRun& r : c.runs)
      if (std::find(r.d.kit.devices.begin(), r.d.kit.devices.end(), dv) == r.d.kit.devices.end())
        without.push_back(r.letter);
    if (!without.empty()) c.notes.push_back("Dissipator " + dv + " is not in " + join(without, ", ") + ".");
  }
}

// ---------------------------------------------------------------- text

// Shown width of UTF-8 text (code points).
size_t width(const std::string& s) {
  size_t n = 0;
  for (unsigned char ch : s) n += (ch & 0xC0) != 0x80;
  return n;
}

std::string pad_left(const std::string& s, size_t w) { return std::string(w > width(s) ? w - width(s) : 0, ' ') + s; }
std::string pad_right(const std::string& s, size_t w) { return s + std::string(w > width(s) ? w - width(s) : 0, ' '); }

std::string signed_number(double x, int decimals) {
  const std::string s = compare_number(x, decimals);
  return s[0] == '-' || s == "0" || s.find_first_not_of("0.") == std::string::npos ? s : "+" + s;
}

std::string row_label(const CompareRow& r) { return r.label + (r.numeric() ? " [" + r.unit + "]" : ""); }

// The cell of run i: its shown value (and its note), or why there is none.
std::string cell(const CompareRow& r, size_t i) {
  if (!r.numeric() || !r.values[i]) return r.text[i].empty() ? "-" : r.text[i];
  const std::string v = compare_number(*r.values[i] * r.scale, r.decimals);
  return r.text[i].empty() ? v : v + " (" + r.text[i] + ")";
}

std::string delta_cell(const CompareRow& r, size_t i) {
  if (!r.numeric()) return r.text[i] == r.text[0] || r.text[i] == kNoLaunch || r.text[0] == kNoLaunch ? "" : "differs";
  const Opt d = compare_delta(r, i);
  return d ? signed_number(*d, r.decimals) : "";
}

std::string pct_cell(const CompareRow& r, size_t i) {
  const Opt p = compare_delta_pct(r, i);
  return p ? signed_number(*p, 1) + " %" : "";
}

}  // namespace

std::string compare_number(double x, int decimals) {
  if (!std::isfinite(x)) return std::isnan(x) ? "n/a" : x > 0 ? "inf" : "-inf";
  char buf[64];
  if (decimals >= 0) {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  } else {
    std::snprintf(buf, sizeof buf, "%.*g", -decimals, x);
  }
  std::string s = buf;
  if (s[0] == '-' && s.find_first_of("123456789") == std::string::npos) s = s.substr(1);  // "-0.00"
  return s;
}

Opt compare_delta(const CompareRow& r, size_t i) {
  if (!r.numeric() || i >= r.values.size() || !r.values[i] || !r.values[0]) return std::nullopt;
  return (*r.values[i] - *r.values[0]) * r.scale;
}

Opt compare_delta_pct(const CompareRow& r, size_t i) {
  const Opt d = compare_delta(r, i);
  if (!d || *r.values[0] == 0) return std::nullopt;
  return 100 * (*r.values[i] - *r.values[0]) / std::fabs(*r.values[0]);
}

Comparison load_comparison(const std::vector<std::string>& dirs) {
  if (dirs.size() < 2) throw std::invalid_argument("compare needs at least two run folders");
  Comparison c;
  for (size_t i = 0; i < dirs.size(); ++i) c.runs.push_back(load_run(dirs[i], i));
  for (const CompareRun& r : c.runs) c.launches = std::max(c.launches, static_cast<int>(r.d.launches.size()));
  Table t(c);
  run_rows(t);
  for (int k = 0; k < c.launches; ++k) launch_rows(c, t, k);
  compare_notes(c);
  return c;
}

std::string comparison_text(const Comparison& c) {
  std::ostringstream o;
  const size_t n = c.runs.size();
  o << "netfall compare: " << n << " runs, differences to A\n";
  for (const CompareRun& r : c.runs)
    o << "  " << r.letter << "  " << r.dir << "  (" << r.d.scene_name << ", " << r.d.status << ", run "
      << (r.summary.contains("run_id") && r.summary["run_id"].is_string() ? r.summary["run_id"].get<std::string>()
                                                                          : "?")
      << ")\n";
  // Columns: the quantity, A, then per later run its value, difference and difference in %.
  std::vector<std::string> head = {"quantity"};
  for (size_t i = 0; i < n; ++i) {
    head.push_back(c.runs[i].letter);
    if (i > 0) head.push_back(c.runs[i].letter + "-A"), head.push_back(c.runs[i].letter + "-A %");
  }
  std::vector<std::vector<std::string>> body;
  std::vector<std::string> groups;
  for (const CompareRow& r : c.rows) {
    std::vector<std::string> line = {"  " + row_label(r)};
    for (size_t i = 0; i < n; ++i) {
      line.push_back(cell(r, i));
      if (i > 0) line.push_back(delta_cell(r, i)), line.push_back(pct_cell(r, i));
    }
    body.push_back(line);
    groups.push_back(r.group);
  }
  std::vector<size_t> w(head.size());
  for (size_t j = 0; j < head.size(); ++j) w[j] = width(head[j]);
  for (const auto& line : body)
    for (size_t j = 0; j < line.size(); ++j) w[j] = std::max(w[j], width(line[j]));
  auto print = [&](const std::vector<std::string>& line) {
    std::string s = pad_right(line[0], w[0]);
    for (size_t j = 1; j < line.size(); ++j) s += "  " + pad_left(line[j], w[j]);
    while (!s.empty() && s.back() == ' ') s.pop_back();
    o << s << "\n";
  };
  o << "\n";
  print(head);
  for (size_t k = 0; k < body.size(); ++k) {
    if (k == 0 || groups[k] != groups[k - 1]) o << groups[k] << "\n";
    print(body[k]);
  }
  if (!c.notes.empty()) {
    o << "\nnotes:\n";
    for (const std::string& s : c.notes) o << "  - " << s << "\n";
  }
  return o.str();
}

// ---------------------------------------------------------------- HTML and SVG

namespace {

std::string esc(const std::string& s) { return escape_html(s); }
// A shown number with a true minus sign.
std::string html_num(const std::string& s) { return !s.empty() && s[0] == '-' ? "\u2212" + s.substr(1) : s; }

// Round ticks covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int n) {
  std::vector<double> out;
  if (!(hi > lo)) hi = lo + 1;
  const double raw = (hi - lo) / n, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5 ? mag : raw / mag < 3 ? 2 * mag : raw / mag < 7 ? 5 * mag : 10 * mag;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    out.push_back(std::fabs(v) < 1e-12 * step ? 0 : v);
  return out;
}

std::string tick_text(double v, double step) {
  const int dec = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return html_num(compare_number(v, dec));
}

struct Series {
  size_t run = 0;            // index: colour and data-run
  std::string letter, name;  // "A", the run's folder
  std::vector<double> t, v;  // shown units; NaN breaks the line
};

struct Svg {
  std::ostringstream o;
  static constexpr double W = 920, H = 360, L = 78, R = 24, T = 46, B = 52;
};

// An id for an element: letters, digits and '-' only (sensor names may hold anything).
std::string safe_id(const std::string& s) {
  std::string o;
  for (unsigned char ch : s) o += std::isalnum(ch) ? static_cast<char>(ch) : '-';
  return o;
}

std::string fx(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

// The legend row along the top of a chart: one swatch per run.
void legend(std::ostringstream& o, const std::vector<Series>& s) {
  double x = Svg::L;
  for (const Series& e : s) {
    const std::string label = e.letter + "  " + e.name;
    o << "<line x1=\"" << fx(x) << "\" y1=\"18\" x2=\"" << fx(x + 22) << "\" y2=\"18\" stroke=\"" << colour(e.run)
      << "\" stroke-width=\"3\"/><text x=\"" << fx(x + 28) << "\" y=\"22\" class=\"lg\">" << esc(label) << "</text>";
    x += 40 + 7.0 * static_cast<double>(std::min<size_t>(width(label), 60));
  }
}

// Lines of y against x, one per series; x0..x1 the shown x range.
std::string svg_lines(const std::string& raw_id, const std::string& xlabel, const std::string& ylabel,
                      const std::vector<Series>& s, double x0, double x1) {
  const std::string id = safe_id(raw_id);
  double y0 = 0, y1 = 0;
  for (const Series& e : s)
    for (size_t k = 0; k < e.t.size(); ++k)
      if (std::isfinite(e.v[k]) && e.t[k] >= x0 && e.t[k] <= x1) y0 = std::min(y0, e.v[k]), y1 = std::max(y1, e.v[k]);
  if (!(y1 > y0)) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  if (!(x1 > x0)) x1 = x0 + 1;
  const double pw = Svg::W - Svg::L - Svg::R, ph = Svg::H - Svg::T - Svg::B;
  auto X = [&](double x) { return Svg::L + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return Svg::T + ph - (y - y0) / (y1 - y0) * ph; };
  std::ostringstream o;
  o << "<svg id=\"" << esc(id) << "\" class=\"chart\" viewBox=\"0 0 " << Svg::W << " " << Svg::H
    << "\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">";
  const std::vector<double> xt = ticks(x0, x1, 8), yt = ticks(y0, y1, 6);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, ys = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double v : xt)
    o << "<line class=\"grid\" x1=\"" << fx(X(v)) << "\" y1=\"" << fx(Svg::T) << "\" x2=\"" << fx(X(v)) << "\" y2=\""
      << fx(Svg::T + ph) << "\"/><text class=\"tk\" x=\"" << fx(X(v)) << "\" y=\"" << fx(Svg::T + ph + 17)
      << "\" text-anchor=\"middle\">" << tick_text(v, xs) << "</text>";
  for (double v : yt)
    o << "<line class=\"grid\" x1=\"" << fx(Svg::L) << "\" y1=\"" << fx(Y(v)) << "\" x2=\"" << fx(Svg::L + pw)
      << "\" y2=\"" << fx(Y(v)) << "\"/><text class=\"tk\" x=\"" << fx(Svg::L - 6) << "\" y=\"" << fx(Y(v) + 4)
      << "\" text-anchor=\"end\">" << tick_text(v, ys) << "</text>";
  o << "<rect class=\"frame\" x=\"" << fx(Svg::L) << "\" y=\"" << fx(Svg::T) << "\" width=\"" << fx(pw)
    << "\" height=\"" << fx(ph) << "\"/>";
  o << "<text class=\"ax\" x=\"" << fx(Svg::L + pw / 2) << "\" y=\"" << fx(Svg::H - 10) << "\" text-anchor=\"middle\">"
    << esc(xlabel) << "</text>";
  o << "<text class=\"ax\" transform=\"translate(18," << fx(Svg::T + ph / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << esc(ylabel) << "</text>";
  o << "<clipPath id=\"" << esc(id) << "-clip\"><rect x=\"" << fx(Svg::L) << "\" y=\"" << fx(Svg::T) << "\" width=\""
    << fx(pw) << "\" height=\"" << fx(ph) << "\"/></clipPath>";
  for (const Series& e : s) {
    std::string d;
    bool pen = false;
    for (size_t k = 0; k < e.t.size(); ++k) {
      if (!std::isfinite(e.v[k]) || e.t[k] < x0 || e.t[k] > x1) {
        pen = false;
        continue;
      }
      d += (pen ? "L" : "M") + fx(X(e.t[k])) + " " + fx(Y(e.v[k]));
      pen = true;
    }
    o << "<path class=\"series\" data-run=\"" << esc(e.letter) << "\" clip-path=\"url(#" << esc(id)
      << "-clip)\" stroke=\"" << colour(e.run) << "\" d=\"" << d << "\"><title>" << esc(e.letter + ": " + e.name)
      << "</title></path>";
  }
  legend(o, s);
  o << "</svg>";
  return o.str();
}

// Where each run's launch energy went: one stacked bar per run (kJ; negative terms to the
// left of zero).
std::string svg_energy(const std::string& id, const Comparison& c, int k) {
  static const char* group_colour[] = {"#2a9d8f", "#1f4e79", "#d9822b", "#7b5ea7", "#b8a200", "#9aa5ad"};
  std::vector<size_t> runs;
  for (size_t i = 0; i < c.runs.size(); ++i)
    if (launch_of(c.runs[i], k)) runs.push_back(i);
  double lo = 0, hi = 0;
  for (size_t i : runs) {
    double pos = 0, neg = 0;
    for (const auto& g : kGroups) {
      const double v = energy_group(*launch_of(c.runs[i], k), g[0]).value_or(0) / 1e3;
      (v >= 0 ? pos : neg) += v;
    }
    hi = std::max(hi, pos), lo = std::min(lo, neg);
  }
  if (!(hi > lo)) hi = lo + 1;
  hi += 0.04 * (hi - lo);
  const double bar = 30, gap = 14, top = 44, H = top + runs.size() * (bar + gap) + 56, pw = Svg::W - Svg::L - Svg::R;
  auto X = [&](double v) { return Svg::L + (v - lo) / (hi - lo) * pw; };
  std::ostringstream o;
  o << "<svg id=\"" << esc(id) << "\" class=\"chart\" viewBox=\"0 0 " << Svg::W << " " << fx(H)
    << "\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">";
  const std::vector<double> xt = ticks(lo, hi, 8);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1, bottom = top + runs.size() * (bar + gap);
  for (double v : xt)
    o << "<line class=\"grid\" x1=\"" << fx(X(v)) << "\" y1=\"" << fx(top - 6) << "\" x2=\"" << fx(X(v)) << "\" y2=\""
      << fx(bottom) << "\"/><text class=\"tk\" x=\"" << fx(X(v)) << "\" y=\"" << fx(bottom + 16)
      << "\" text-anchor=\"middle\">" << tick_text(v, xs) << "</text>";
  o << "<text class=\"ax\" x=\"" << fx(Svg::L + pw / 2) << "\" y=\"" << fx(bottom + 40)
    << "\" text-anchor=\"middle\">energy [kJ], from before the impact to the end of the launch</text>";
  double y = top;
  for (size_t i : runs) {
    const Launch& L = *launch_of(c.runs[i], k);
    o << "<g class=\"bar\" data-run=\"" << esc(c.runs[i].letter) << "\"><text class=\"lg\" x=\"" << fx(Svg::L - 8)
      << "\" y=\"" << fx(y + bar / 2 + 5) << "\" text-anchor=\"end\">" << esc(c.runs[i].letter) << "</text>";
    double pos = 0, neg = 0;
    for (size_t g = 0; g < std::size(kGroups); ++g) {
      const Opt e = energy_group(L, kGroups[g][0]);
      if (!e || *e == 0) continue;
      const double v = *e / 1e3, a = v >= 0 ? pos : neg + v, b = v >= 0 ? pos + v : neg;
      (v >= 0 ? pos : neg) += v;
      const std::string share =
          L.energy_in_J > 0 ? ", " + html_num(compare_number(100 * *e / L.energy_in_J, 1)) + " %" : "";
      o << "<rect x=\"" << fx(X(a)) << "\" y=\"" << fx(y) << "\" width=\"" << fx(std::max(0.0, X(b) - X(a)))
        << "\" height=\"" << fx(bar) << "\" fill=\"" << group_colour[g] << "\"><title>" << esc(c.runs[i].letter) << ": "
        << kGroups[g][1] << ": " << html_num(compare_number(v, 3)) << " kJ" << share << "</title></rect>";
      if (X(b) - X(a) > 46)
        o << "<text class=\"in\" x=\"" << fx((X(a) + X(b)) / 2) << "\" y=\"" << fx(y + bar / 2 + 4)
          << "\" text-anchor=\"middle\">" << html_num(compare_number(v, 2)) << "</text>";
    }
    o << "</g>";
    y += bar + gap;
  }
  o << "<line class=\"zero\" x1=\"" << fx(X(0)) << "\" y1=\"" << fx(top - 6) << "\" x2=\"" << fx(X(0)) << "\" y2=\""
    << fx(bottom) << "\"/>";
  double x = Svg::L;  // the legend of the groups some run has, along the top
  for (size_t g = 0; g < std::size(kGroups); ++g) {
    bool any = false;
    for (size_t i : runs) any = any || energy_group(*launch_of(c.runs[i], k), kGroups[g][0]).value_or(0) != 0;
    if (!any) continue;
    o << "<rect x=\"" << fx(x) << "\" y=\"10\" width=\"14\" height=\"14\" fill=\"" << group_colour[g]
      << "\"/><text class=\"lg\" x=\"" << fx(x + 19) << "\" y=\"22\">" << esc(kGroups[g][0]) << "</text>";
    x += 30 + 7.2 * std::string(kGroups[g][0]).size();
  }
  o << "</svg>";
  return o.str();
}

const char* kCss = R"CSS(
body { font-family: "DejaVu Sans", Arial, sans-serif; color: #1b1b1b; margin: 24px 32px; }
div.wide { overflow-x: auto; }
h1 { font-size: 22px; margin: 0 0 4px 0; } h2 { font-size: 17px; margin: 28px 0 8px 0; border-bottom: 1px solid #ccd; }
p.sub { color: #555; margin: 0 0 14px 0; font-size: 13px; }
table { border-collapse: collapse; font-size: 13px; }
th, td { padding: 3px 8px; border-bottom: 1px solid #e3e3e8; vertical-align: top; }
thead th { background: #eef1f5; text-align: right; } thead th:first-child { text-align: left; }
td.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
td.d { color: #555; } td.miss { color: #8a8a8a; font-style: italic; text-align: right; }
td.txt { text-align: right; } td.differs { color: #a4460f; }
table.cmp td:first-child { min-width: 330px; }
tr.group th { text-align: left; background: #f7f7fa; font-size: 13px; padding-top: 8px; }
table.runs td { border: none; } .sw { display: inline-block; width: 22px; height: 4px; vertical-align: middle; }
figure { margin: 12px 0 22px 0; } figcaption { font-size: 13px; color: #333; margin-top: 2px; }
figcaption .missing, p.missing { color: #a4460f; } p.missing { font-size: 13px; }
svg.chart { width: 100%; max-width: 1000px; height: auto; background: #fff; }
svg .grid { stroke: #e6e6ea; stroke-width: 1; } svg .frame { fill: none; stroke: #555; stroke-width: 1; }
svg .series { fill: none; stroke-width: 1.6; stroke-linejoin: round; }
svg .zero { stroke: #333; stroke-width: 1; }
svg text { font-family: "DejaVu Sans", Arial, sans-serif; fill: #222; }
svg .tk { font-size: 12px; } svg .ax { font-size: 13px; } svg .lg { font-size: 12.5px; } svg .in { font-size: 11px; fill: #fff; }
ul.notes li { margin-bottom: 4px; font-size: 13.5px; }
)CSS";

// The cell of run i in HTML: value, or the reason it has none.
std::string html_cell(const CompareRow& r, size_t i) {
  if (!r.numeric() && r.text[i] == kNoLaunch) return "<td class=\"miss\">" + esc(r.text[i]) + "</td>";
  if (!r.numeric()) {
    const bool differs = i > 0 && !delta_cell(r, i).empty();
    return "<td class=\"txt" + std::string(differs ? " differs" : "") + "\">" +
           esc(r.text[i].empty() ? "-" : r.text[i]) + "</td>";
  }
  if (!r.values[i]) return "<td class=\"miss\">" + esc(r.text[i].empty() ? "-" : r.text[i]) + "</td>";
  std::string s = html_num(compare_number(*r.values[i] * r.scale, r.decimals));
  if (!r.text[i].empty()) s += " (" + esc(r.text[i]) + ")";
  return "<td class=\"num\">" + s + "</td>";
}

// A row's label: literal (it may hold a sensor's or an element's name), the heights' symbols
// with their subscripts.
std::string label_html(const std::string& label) {
  std::string s = esc(label);
  for (const char* h : {"h_R", "h_N"})
    for (size_t p = s.find(h); p != std::string::npos; p = s.find(h, p + 1))
      if (p == 0 || s[p - 1] == ' ') s.replace(p, 3, std::string("h<sub>") + h[2] + "</sub>");
  return s;
}

// The launch window of run r, relative to its launch [s].
void window(const Launch& L, double& t0, double& t1) { t0 = L.window_t0 - L.t_start, t1 = L.window_t1 - L.t_start; }

std::string launch_section(const Comparison& c, int k) {
  std::ostringstream o;
  const std::string n = std::to_string(k + 1);
  o << "<h2 id=\"launch-" << n << "\">Launch " << n << ": time histories</h2>";
  std::vector<size_t> with;
  double x0 = 1e300, x1 = -1e300;
  for (size_t i = 0; i < c.runs.size(); ++i)
    if (const Launch* L = launch_of(c.runs[i], k)) {
      with.push_back(i);
      double a, b;
      window(*L, a, b);
      x0 = std::min(x0, a), x1 = std::max(x1, b);
    }
  std::vector<std::string> without;
  for (size_t i = 0; i < c.runs.size(); ++i)
    if (!launch_of(c.runs[i], k)) without.push_back(c.runs[i].letter);
  o << "<p class=\"sub\">Time from each run's launch (the start of its impact phase: ";
  for (size_t j = 0; j < with.size(); ++j)
    o << (j ? ", " : "") << esc(c.runs[with[j]].letter) << " at "
      << compare_number(launch_of(c.runs[with[j]], k)->t_start, 3) << " s";
  o << ")." << (without.empty() ? "" : " Not in " + esc(join(without, ", ")) + ": no launch " + n + ".") << "</p>";
  const std::string xl = "time since the launch [s]";
  auto figure = [&](const std::string& svg, const std::string& caption) {
    o << "<figure>" << svg << "<figcaption>" << caption << "</figcaption></figure>";
  };
  // The net's elongation along the impact (the maximum deflection's history).
  {
    std::vector<Series> s;
    for (size_t i : with) {
      const CompareRun& r = c.runs[i];
      const Launch& L = *launch_of(r, k);
      Series e{i, r.letter, r.dir, {}, {}};
      for (size_t f = 0; f < r.d.hist.t.size() && f < r.d.hist.elongation.size(); ++f)
        e.t.push_back(r.d.hist.t[f] - L.t_start), e.v.push_back(r.d.hist.elongation[f]);
      s.push_back(std::move(e));
    }
    figure(svg_lines("l" + n + "-elongation", xl, "elongation [m]", s, x0, x1),
           "Elongation of the barrier along the impact: the largest node displacement from the pre-test state "
           "(its peak is the max deflection of the table).");
  }
  // Sensors, matched by name.
  for (const std::string& name : union_of(c.runs, sensor_names)) {
    std::vector<Series> s;
    std::vector<std::string> missing;
    for (size_t i : with) {
      const CompareRun& r = c.runs[i];
      const Launch& L = *launch_of(r, k);
      const SensorSeries* ss = nullptr;
      for (const SensorSeries& x : r.d.sensors)
        if (x.name == name) ss = &x;
      if (!ss) {
        missing.push_back(r.letter);
        continue;
      }
      Series e{i, r.letter, r.dir, {}, {}};
      std::vector<double> tt, vv;
      decimate(ss->t, ss->v, L.t_start + x0, L.t_start + x1, 1400, tt, vv);
      for (size_t q = 0; q < tt.size(); ++q) e.t.push_back(tt[q] - L.t_start), e.v.push_back(vv[q] / 1e3);
      s.push_back(std::move(e));
    }
    const std::string what = "Sensor <b>" + esc(name) + "</b>";
    const std::string lack =
        esc(join(missing, ", ")) + (missing.size() == 1 ? " has" : " have") + " no sensor " + esc(name);
    if (s.empty()) {  // only in runs without this launch
      o << "<p class=\"missing\">" << what << ": no chart, " << lack << ".</p>";
      continue;
    }
    std::string cap = what + ": force, raw series (its peak is the table's) [kN].";
    if (!missing.empty()) cap += " <span class=\"missing\">" + lack + ": not drawn.</span>";
    figure(svg_lines("l" + n + "-sensor-" + name, xl, "force [kN]", s, x0, x1), cap);
  }
  // The blocks' kinetic energy from the frames.
  {
    std::vector<Series> s;
    for (size_t i : with) {
      const CompareRun& r = c.runs[i];
      const Launch& L = *launch_of(r, k);
      Series e{i, r.letter, r.dir, {}, {}};
      const Histories& h = r.d.hist;
      for (size_t f = 0; f < h.t_mid.size() && f < h.ke_blocks.size(); ++f)
        e.t.push_back(h.t_mid[f] - L.t_start), e.v.push_back(h.ke_blocks[f] / 1e3);
      s.push_back(std::move(e));
    }
    figure(svg_lines("l" + n + "-kinetic", xl, "kinetic energy [kJ]", s, x0, x1),
           "Kinetic energy of the block (translational, from the frames).");
  }
  figure(svg_energy("l" + n + "-energy", c, k),
         "Where each run's launch energy went (the energy split of the table, in kJ): dissipators, net "
         "plasticity, friction, damping during the impact, what the hold's relaxation removed, and the rest "
         "(stored at the end, balance error).");
  return o.str();
}

}  // namespace

std::string comparison_html(const Comparison& c) {
  std::ostringstream o;
  std::vector<std::string> letters;
  for (const CompareRun& r : c.runs) letters.push_back(r.letter);
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>netfall compare: "
    << esc(join(letters, ", ")) << "</title><style>" << kCss << "</style></head><body>\n";
  o << "<h1>Comparison of " << c.runs.size() << " runs</h1><p class=\"sub\">netfall compare: the headline results "
    << "side by side, with each run's difference to A; the time histories overlaid per launch.</p>\n";
  o << "<table class=\"runs\">";
  for (size_t i = 0; i < c.runs.size(); ++i) {
    const CompareRun& r = c.runs[i];
    o << "<tr><td><span class=\"sw\" style=\"background:" << colour(i) << "\"></span></td><td><b>" << esc(r.letter)
      << "</b></td><td>" << esc(r.dir) << "</td><td>" << esc(r.d.scene_name) << "</td><td>" << esc(r.d.status)
      << "</td><td>run " << esc(r.summary.value("run_id", std::string("?"))) << "</td><td>netfall "
      << esc(r.d.program_version) << " (" << esc(r.d.source_revision) << ")</td></tr>";
  }
  o << "</table>\n<h2>Headline results</h2>\n<div class=\"wide\"><table class=\"cmp\"><thead><tr><th>Quantity</th>";
  for (size_t i = 0; i < c.runs.size(); ++i) {
    o << "<th>" << esc(c.runs[i].letter) << "</th>";
    if (i > 0) o << "<th>" << esc(c.runs[i].letter) << "\u2212A</th><th>" << esc(c.runs[i].letter) << "\u2212A %</th>";
  }
  o << "</tr></thead><tbody>\n";
  const size_t cols = 1 + c.runs.size() + 2 * (c.runs.size() - 1);
  for (size_t k = 0; k < c.rows.size(); ++k) {
    const CompareRow& r = c.rows[k];
    if (k == 0 || r.group != c.rows[k - 1].group) {
      o << "<tr class=\"group\"><th colspan=\"" << cols << "\">" << esc(r.group);
      if (r.group.rfind("Launch ", 0) == 0) o << " (<a href=\"#launch-" << esc(r.group.substr(7)) << "\">charts</a>)";
      o << "</th></tr>\n";
    }
    o << "<tr><td>" << label_html(row_label(r)) << "</td>";
    for (size_t i = 0; i < c.runs.size(); ++i) {
      o << html_cell(r, i);
      if (i == 0) continue;
      if (!r.numeric()) {
        o << "<td class=\"num d differs\">" << esc(delta_cell(r, i)) << "</td><td></td>";
      } else {
        o << "<td class=\"num d\">" << html_num(delta_cell(r, i)) << "</td><td class=\"num d\">"
          << html_num(pct_cell(r, i)) << "</td>";
      }
    }
    o << "</tr>\n";
  }
  o << "</tbody></table></div>\n";
  if (!c.notes.empty()) {
    o << "<h2>Notes: what differs in kind</h2><ul class=\"notes\">";
    for (const std::string& s : c.notes) o << "<li>" << esc(s) << "</li>";
    o << "</ul>\n";
  }
  for (int k = 0; k < c.launches; ++k) o << launch_section(c, k) << "\n";
  o << "</body></html>\n";
  return o.str();
}

std::string compare_html_path(const std::string& out) {
  if (out.empty()) return "compare.html";
  std::error_code ec;
  if (out.back() == '/' || fs::is_directory(out, ec)) return (fs::path(out) / "compare.html").string();
  return out;
}

std::string write_comparison_html(const Comparison& c, const std::string& out) {
  const std::string path = compare_html_path(out);
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!out.empty() && out.back() == '/') fs::create_directories(out, ec);
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw std::runtime_error(path + ": cannot write the page: folder " + parent.string() + " does not exist");
  write_text_atomic(path, comparison_html(c));
  return path;
}

}  // namespace nf::report
