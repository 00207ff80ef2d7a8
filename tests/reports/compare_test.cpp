// netfall compare (reports/compare.h, apps/compare.cpp): barrier_small run twice (10 m/s and
// 12 m/s) and the pendulum once, in-process (cached under the build folder, keyed by this
// binary's time stamp). The table's values are summary.json's, the differences are to the
// first run, the page holds every run's series in every chart and renders in headless
// Chromium, and a folder that cannot be compared fails with exit 4 naming it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QImage>
#include <QSet>
#include <QString>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "compare.h"
#include "io/json_file.h"
#include "io/run_folder.h"
#include "model/builder.h"
#include "procedures/runner.h"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

// Runs a shell command; its stdout and stderr go to *out and *err; returns the exit code.
int shell(const std::string& cmd, std::string* out = nullptr, std::string* err = nullptr) {
  const std::string tag = std::to_string(getpid());
  const fs::path o = fs::temp_directory_path() / ("nf_compare_test_" + tag + ".out"),
                 e = fs::temp_directory_path() / ("nf_compare_test_" + tag + ".err");
  const int rc = std::system((cmd + " > '" + o.string() + "' 2> '" + e.string() + "'").c_str());
  if (out) *out = slurp(o);
  if (err) *err = slurp(e);
  fs::remove(o);
  fs::remove(e);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool have(const char* tool) { return shell(std::string("command -v ") + tool) == 0; }

// `netfall compare ARGS` from dir (the working folder of the default compare.html).
int compare(const std::string& args, std::string* out = nullptr, std::string* err = nullptr,
            const fs::path& dir = fs::temp_directory_path()) {
  return shell("cd '" + dir.string() + "' && '" NETFALL_BIN "' compare " + args, out, err);
}

struct Runs {
  fs::path a, b, p;  // barrier_small at 10 m/s, at 12 m/s, the pendulum
};

void run_scene(const fs::path& scene, const std::vector<std::string>& sets, const fs::path& out) {
  const nf::Model m = nf::load_model(scene.string(), sets);
  nf::prepare_run_folder(out.string(), true);
  nf::RunOptions o;
  o.out_dir = out.string();
  const nf::RunResult r = nf::run(m, o);
  ASSERT_TRUE(r.completed) << scene << ": " << r.message;
}

// The three run folders, made once for every test process of this binary (flock: ctest -j).
const Runs& runs() {
  static Runs r = [] {
    Runs x;
    const fs::path base = NETFALL_COMPARE_TEST_DATA, scenes = fs::path(NETFALL_SOURCE_DIR) / "templates/scenes";
    fs::create_directories(base);
    x.a = base / "small_10";
    x.b = base / "small_12";
    x.p = base / "pendulum";
    const int fd = ::open((base / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    ::flock(fd, LOCK_EX);
    std::error_code ec;
    const std::string stamp = std::to_string(fs::last_write_time("/proc/self/exe", ec).time_since_epoch().count());
    if (slurp(base / "stamp") != stamp || !fs::exists(x.a / "summary.json") || !fs::exists(x.b / "summary.json") ||
        !fs::exists(x.p / "summary.json")) {
      fs::remove(base / "stamp");
      run_scene(scenes / "barrier_small.toml", {"phase.1.duration=0.2"}, x.a);
      run_scene(scenes / "barrier_small.toml", {"phase.1.duration=0.2", "phase.1.speed=12"}, x.b);
      run_scene(scenes / "pendulum.toml", {"phase.0.duration=0.3"}, x.p);
      spit(base / "stamp", stamp);
    }
    ::flock(fd, LOCK_UN);
    ::close(fd);
    return x;
  }();
  return r;
}

// A private empty folder, removed at the end.
class Scratch {
 public:
  Scratch() {
    char tmpl[] = "/tmp/nf_compare_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
  }
  ~Scratch() {
    if (!std::getenv("NETFALL_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  const fs::path& path() const { return dir_; }
  // A copy of a run folder's run.h5 and / or summary.json under name.
  fs::path copy(const fs::path& from, const std::string& name, bool h5 = true, bool summary = true) const {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    if (h5) fs::copy_file(from / "run.h5", d / "run.h5");
    if (summary) fs::copy_file(from / "summary.json", d / "summary.json");
    return d;
  }

 private:
  fs::path dir_;
};

const nf::report::CompareRow& row(const nf::report::Comparison& c, const std::string& group, const std::string& label) {
  for (const auto& r : c.rows)
    if (r.group == group && r.label == label) return r;
  static nf::report::CompareRow none;
  ADD_FAILURE() << "no row '" << label << "' in " << group;
  none.values.assign(c.runs.size(), std::nullopt);
  none.text.assign(c.runs.size(), "");
  return none;
}

double num(const nlohmann::json& j) { return j.get<double>(); }

// The ledger difference of a term between two phases.
double ledger(const nlohmann::json& s, int from, int to, const char* key) {
  return num(s["phases"][to]["energy"][key]) - num(s["phases"][from]["energy"][key]);
}

// The line of the printed table that starts with the label.
std::string line_of(const std::string& text, const std::string& label) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.rfind("  " + label, 0) == 0) return l;
  return "";
}

// Every <svg ...>...</svg> of the page with its id.
std::vector<std::pair<std::string, std::string>> charts(const std::string& html) {
  std::vector<std::pair<std::string, std::string>> out;
  for (size_t p = html.find("<svg id=\""); p != std::string::npos; p = html.find("<svg id=\"", p + 1)) {
    const size_t q = html.find('"', p + 9), e = html.find("</svg>", p);
    out.push_back({html.substr(p + 9, q - p - 9), html.substr(p, e - p)});
  }
  return out;
}

}  // namespace

// Every value of the table is what the runs' summary.json say (barrier_small has no hold:
// the launch is its impact phase, index 1, after the equilibrium, index 0).
TEST(Compare, TableHoldsTheSummaryValues) {
  const nf::report::Comparison c = nf::report::load_comparison({runs().a.string(), runs().b.string()});
  ASSERT_EQ(c.runs.size(), 2u);
  EXPECT_EQ(c.runs[0].letter, "A");
  EXPECT_EQ(c.runs[1].letter, "B");
  EXPECT_EQ(c.launches, 1);
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(c.runs[i].dir);
    const nlohmann::json s = nf::read_json((fs::path(c.runs[i].dir) / "summary.json").string());
    const nlohmann::json& imp = s["phases"][1];
    ASSERT_EQ(imp["type"], "impact");
    EXPECT_EQ(row(c, "run", "scene").text[i], "barrier_small");
    EXPECT_EQ(row(c, "run", "status").text[i], s["status"]);
    EXPECT_EQ(row(c, "run", "wall time").values[i], num(s["wall_s"]));
    EXPECT_EQ(row(c, "run", "time factor (wall / simulated)").values[i], num(s["time_factor"]));
    EXPECT_EQ(row(c, "run", "energy balance error").values[i], num(s["energy"]["balance_error_rel"]));
    EXPECT_EQ(row(c, "run", "steps").values[i], num(s["steps"]));
    const std::string L = "Launch 1";
    EXPECT_EQ(row(c, L, "max deflection (elongation along the impact)").values[i], num(imp["max_deflection_m"]));
    EXPECT_EQ(row(c, L, "residual height h_R").values[i], num(imp["residual_height_m"]));
    EXPECT_EQ(row(c, L, "h_R / h_N").values[i], num(imp["residual_height_ratio"]));
    EXPECT_EQ(row(c, L, "block stopped (summary.json boulder_stopped)").text[i],
              imp["boulder_stopped"].get<bool>() ? "yes" : "no");
    EXPECT_EQ(row(c, L, "block speed at the end").values[i], num(imp["boulder_speed_m_s"]));
    for (const char* sensor : {"S1", "S2"})
      EXPECT_EQ(row(c, L, std::string("sensor ") + sensor + " peak (raw)").values[i],
                num(imp["sensors"][sensor]["max_tension_N"]));
    // Element forces: the largest cable (plain or sliding) and anchor force, with its name.
    for (const bool anchors : {false, true}) {
      double best = -1;
      std::string name;
      for (const auto& e : imp["element_peaks"])
        if ((e["kind"] == "anchor") == anchors && num(e["peak_N"]) > best) best = num(e["peak_N"]), name = e["name"];
      const auto& r = row(c, L, anchors ? "largest anchor force" : "largest cable force");
      EXPECT_EQ(r.values[i], best);
      EXPECT_EQ(r.text[i], name);
    }
    for (const auto& e : imp["element_peaks"]) {
      const std::string label = e["kind"].get<std::string>() + " " + e["name"].get<std::string>() + " peak";
      for (const auto& r : c.rows)
        if (r.label == label) {
          EXPECT_EQ(r.values[i], num(e["peak_N"])) << label;
        }
    }
    double devices = 0;
    for (const char* dv : {"UL", "UR", "LL", "LR"}) {
      EXPECT_EQ(row(c, L, std::string("dissipator ") + dv + " elongation").values[i], num(imp["devices"][dv]));
      devices +=
          num(imp["device_details"][dv]["dissipated_J"]) - num(s["phases"][0]["device_details"][dv]["dissipated_J"]);
    }
    // The energy split: ledger differences from the equilibrium's end to the impact's end.
    const double in = ledger(s, 0, 1, "external_J") - ledger(s, 0, 1, "gravitational_J");
    EXPECT_NEAR(*row(c, L, "energy brought in (launch, fall)").values[i], in, 1e-9 * in);
    const double net = ledger(s, 0, 1, "net_plastic_J");
    const double friction =
        ledger(s, 0, 1, "sliding_friction_J") + ledger(s, 0, 1, "friction_J") + ledger(s, 0, 1, "contact_damping_J");
    const double damping = ledger(s, 0, 1, "damping_J");
    const std::pair<const char*, double> split[] = {{"energy to the dissipators", devices},
                                                    {"energy net plasticity (rings, clips)", net},
                                                    {"energy friction (cable sliding, contact)", friction},
                                                    {"energy damping during the impact", damping}};
    for (const auto& [label, J] : split) {
      EXPECT_NEAR(*row(c, L, label).values[i], J, 1e-9 * in) << label;
      EXPECT_NEAR(*row(c, L, std::string(label) + ", share").values[i], J / in, 1e-12) << label;
    }
    EXPECT_GT(devices, 0.2 * in);  // the devices worked
  }
  // What each run changed in the scene file.
  EXPECT_EQ(row(c, "run", "scene changes (--set, erase)").text[0], "--set phase.1.duration=0.2");
  EXPECT_EQ(row(c, "run", "scene changes (--set, erase)").text[1],
            "--set phase.1.duration=0.2; --set phase.1.speed=12");
  // The launch energies: 5 kJ and 7.2 kJ (100 kg at 10 and 12 m/s).
  EXPECT_NEAR(*row(c, "Launch 1", "launch energy").values[0], 5000, 50);
  EXPECT_NEAR(*row(c, "Launch 1", "launch energy").values[1], 7200, 72);
  EXPECT_TRUE(c.notes.empty()) << c.notes.front();
}

// The differences are to the first run, in shown units and in % of the first run's value,
// and the printed table shows them.
TEST(Compare, DifferencesToTheFirstRun) {
  const nf::report::Comparison c = nf::report::load_comparison({runs().a.string(), runs().b.string()});
  int numeric = 0;
  for (const auto& r : c.rows) {
    if (!r.numeric() || !r.values[0] || !r.values[1]) continue;
    ++numeric;
    const double a = *r.values[0], b = *r.values[1];
    EXPECT_DOUBLE_EQ(*nf::report::compare_delta(r, 1), (b - a) * r.scale) << r.label;
    EXPECT_DOUBLE_EQ(*nf::report::compare_delta(r, 0), 0.0) << r.label;
    if (a != 0) {
      EXPECT_DOUBLE_EQ(*nf::report::compare_delta_pct(r, 1), 100 * (b - a) / std::fabs(a)) << r.label;
    } else {
      EXPECT_FALSE(nf::report::compare_delta_pct(r, 1).has_value()) << r.label;
    }
  }
  EXPECT_GT(numeric, 30);
  // The printed line of the max deflection: A, B, B-A and B-A %.
  const auto& r = row(c, "Launch 1", "max deflection (elongation along the impact)");
  const double a = *r.values[0], b = *r.values[1];
  EXPECT_GT(b, a);  // the faster block goes further
  const std::string text = nf::report::comparison_text(c);
  const std::string label = "max deflection (elongation along the impact) [m]";
  const std::string line = line_of(text, label);
  ASSERT_FALSE(line.empty()) << text;
  std::vector<std::string> cells;
  std::istringstream in(line.substr(2 + label.size()));
  for (std::string w; in >> w;) cells.push_back(w);
  char da[32], db[32], dd[32], dp[32];
  std::snprintf(da, sizeof da, "%.3f", a);
  std::snprintf(db, sizeof db, "%.3f", b);
  std::snprintf(dd, sizeof dd, "+%.3f", b - a);
  std::snprintf(dp, sizeof dp, "+%.1f", 100 * (b - a) / a);
  EXPECT_EQ(cells, (std::vector<std::string>{da, db, dd, dp, "%"})) << line;
  // The numbers as shown.
  EXPECT_EQ(nf::report::compare_number(-0.0004, 3), "0.000");
  EXPECT_EQ(nf::report::compare_number(-1.25, 1), "-1.2");
  EXPECT_EQ(nf::report::compare_number(5.058e-4, -3), "0.000506");
}

// The command prints the table and writes a self-contained page whose charts hold every
// run's series: the elongation, each sensor, the block's kinetic energy, the energy split.
TEST(Compare, CommandPrintsTheTableAndWritesThePage) {
  Scratch s;
  std::string out, err;
  ASSERT_EQ(compare("'" + runs().a.string() + "' '" + runs().b.string() + "'", &out, &err, s.path()), 0) << err;
  const fs::path page = s.path() / "compare.html";
  ASSERT_TRUE(fs::exists(page)) << out;  // default: ./compare.html
  EXPECT_NE(out.find("page: compare.html"), std::string::npos) << out;
  EXPECT_NE(out.find("  A  " + runs().a.string()), std::string::npos) << out;
  EXPECT_NE(out.find("  B  " + runs().b.string()), std::string::npos) << out;
  for (const char* label : {"max deflection (elongation along the impact) [m]", "residual height h_R [m]",
                            "sensor S1 peak (raw) [kN]", "largest anchor force [kN]", "dissipator UL elongation [m]",
                            "energy to the dissipators [kJ]", "energy to the dissipators, share [%]",
                            "energy balance error [%]", "wall time [s]", "time factor (wall / simulated) [-]"})
    EXPECT_FALSE(line_of(out, label).empty()) << label << "\n" << out;
  // --out FOLDER/ writes FOLDER/compare.html (the folder made), --out FILE that file.
  ASSERT_EQ(
      compare("'" + runs().a.string() + "' '" + runs().b.string() + "' --out '" + (s.path() / "sub/").string() + "'",
              &out, &err),
      0)
      << err;
  EXPECT_TRUE(fs::exists(s.path() / "sub/compare.html"));
  ASSERT_EQ(
      compare("'" + runs().a.string() + "' '" + runs().b.string() + "' --out '" + (s.path() / "x.html").string() + "'",
              &out, &err),
      0)
      << err;
  const std::string html = slurp(s.path() / "x.html");
  EXPECT_EQ(html, slurp(page));
  // Self-contained: no script, no link to another file.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  for (size_t p = html.find("href=\""); p != std::string::npos; p = html.find("href=\"", p + 1))
    EXPECT_EQ(html[p + 6], '#') << html.substr(p, 60);
  // The table's values, as the command printed them.
  const nf::report::Comparison c = nf::report::load_comparison({runs().a.string(), runs().b.string()});
  const auto& r = row(c, "Launch 1", "max deflection (elongation along the impact)");
  EXPECT_NE(html.find("<td class=\"num\">" + nf::report::compare_number(*r.values[1], 3) + "</td>"), std::string::npos);
  // Every chart of the launch holds both runs' series, each with points.
  const auto svgs = charts(html);
  std::vector<std::string> ids;
  for (const auto& [id, svg] : svgs) {
    ids.push_back(id);
    for (const char* run : {"A", "B"}) {
      const std::string tag = std::string("data-run=\"") + run + "\"";
      const size_t at = svg.find(tag);
      ASSERT_NE(at, std::string::npos) << id << ": no series of " << run;
      if (id.find("energy") == std::string::npos) {
        const size_t d = svg.find(" d=\"M", at);
        ASSERT_NE(d, std::string::npos) << id << ": the series of " << run << " has no point";
        EXPECT_GT(svg.find('"', d + 4) - d, 200u) << id << ": the series of " << run << " has few points";
      }
    }
  }
  EXPECT_EQ(ids,
            (std::vector<std::string>{"l1-elongation", "l1-sensor-S1", "l1-sensor-S2", "l1-kinetic", "l1-energy"}));
}

// Runs whose phases differ are compared as far as they can be: the pendulum has no launch
// and other sensors, and the table and the page say so.
TEST(Compare, DifferentPhaseStructuresAreSaid) {
  Scratch s;
  std::string out, err;
  ASSERT_EQ(compare("'" + runs().a.string() + "' '" + runs().b.string() + "' '" + runs().p.string() + "' --out '" +
                        s.path().string() + "'",
                    &out, &err),
            0)
      << err;
  for (const char* note :
       {"C has no impact phase", "C's phases differ from A's", "Launch 1 is not in C.", "Sensor S1 is not in C.",
        "Sensor string_tension is not in A, B.", "Dissipator UL is not in C.", "C is a run of another scene"})
    EXPECT_NE(out.find(note), std::string::npos) << note << "\n" << out;
  EXPECT_NE(line_of(out, "max deflection (elongation along the impact) [m]").find("no such launch"), std::string::npos)
      << out;
  // The run rows compare all three.
  const nf::report::Comparison c =
      nf::report::load_comparison({runs().a.string(), runs().b.string(), runs().p.string()});
  EXPECT_TRUE(row(c, "run", "wall time").values[2].has_value());
  EXPECT_FALSE(row(c, "Launch 1", "max deflection (elongation along the impact)").values[2].has_value());
  const std::string html = slurp(s.path() / "compare.html");
  EXPECT_NE(html.find("Not in C: no launch 1."), std::string::npos);
  EXPECT_NE(html.find("Sensor <b>string_tension</b>"), std::string::npos);
  EXPECT_NE(html.find("C has no impact phase"), std::string::npos);
  for (const auto& [id, svg] : charts(html)) EXPECT_EQ(svg.find("data-run=\"C\""), std::string::npos) << id;

  // The pendulum first: no launch in A, the launch rows have no difference to show.
  ASSERT_EQ(
      compare("'" + runs().p.string() + "' '" + runs().a.string() + "' --out '" + s.path().string() + "'", &out, &err),
      0)
      << err;
  EXPECT_NE(out.find("A has no impact phase"), std::string::npos) << out;
  const std::string l = line_of(out, "max deflection (elongation along the impact) [m]");
  EXPECT_NE(l.find("no such launch"), std::string::npos) << l;
  EXPECT_EQ(l.find('%'), std::string::npos) << l;
}

// Fewer than two folders is a usage error (2); a folder that cannot be compared is a file
// error (4) naming the folder and what is wrong.
TEST(Compare, ErrorsNameTheFolder) {
  Scratch s;
  std::string out, err;
  EXPECT_EQ(compare("", &out, &err), 2) << err;
  EXPECT_EQ(compare("'" + runs().a.string() + "'", &out, &err), 2);
  EXPECT_NE(err.find("at least two run folders"), std::string::npos) << err;
  EXPECT_THROW(nf::report::load_comparison({runs().a.string()}), std::invalid_argument);

  const std::string a = "'" + runs().a.string() + "' ";
  auto expect_4 = [&](const fs::path& dir, const std::vector<std::string>& needles) {
    SCOPED_TRACE(dir.string());
    EXPECT_EQ(compare(a + "'" + dir.string() + "' --out '" + s.path().string() + "'", &out, &err), 4) << out;
    EXPECT_NE(err.find("netfall compare: " + dir.string()), std::string::npos) << err;
    for (const std::string& n : needles) EXPECT_NE(err.find(n), std::string::npos) << n << "\n" << err;
    EXPECT_FALSE(fs::exists(s.path() / "compare.html"));  // nothing written
    EXPECT_TRUE(out.empty()) << out;
  };
  expect_4(s.path() / "nowhere", {"no such folder"});
  spit(s.path() / "file.txt", "x");
  expect_4(s.path() / "file.txt", {"not a folder"});
  fs::create_directories(s.path() / "empty");
  expect_4(s.path() / "empty", {"not a run folder", "no run.h5 and no summary.json"});
  expect_4(s.copy(runs().a, "killed", true, false), {"summary.json: missing", "netfall recover"});
  expect_4(s.copy(runs().a, "no_h5", false, true), {"run.h5: missing"});
  {
    const fs::path d = s.copy(runs().a, "corrupt_summary", true, false);
    spit(d / "summary.json", "{ \"phases\": [ {\"name\": ");
    expect_4(d, {"summary.json"});
  }
  {
    const fs::path d = s.copy(runs().a, "corrupt_h5", false, true);
    spit(d / "run.h5", "this is not an HDF5 file\n");
    expect_4(d, {"run.h5", "not an HDF5 file"});
  }
  {
    const fs::path d = s.copy(runs().a, "mixed", true, false);
    fs::copy_file(runs().b / "summary.json", d / "summary.json");
    expect_4(d, {"come from different runs"});
  }
  {
    // A run still being written: its writer holds the folder's lock.
    const fs::path d = s.copy(runs().b, "locked");
    const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    expect_4(d, {"in use by pid " + std::to_string(getpid())});
    ::close(fd);
    EXPECT_EQ(compare(a + "'" + d.string() + "' --out '" + s.path().string() + "'", &out, &err), 0) << err;
    fs::remove(s.path() / "compare.html");
  }
  // A page that cannot be written.
  EXPECT_EQ(compare(a + a + "--out '" + (s.path() / "no/such/folder/x.html").string() + "'", &out, &err), 4);
  EXPECT_NE(err.find("x.html"), std::string::npos) << err;
}

// A compare reads under a shared lock: other readers are welcome, a writer (run, certify,
// render, report: an exclusive lock) is refused while it reads and refuses it.
TEST(Compare, ReadersShareTheFolder) {
  Scratch s;
  const fs::path d = s.copy(runs().b, "shared");
  {
    const nf::FolderLock reader(d.string(), /*shared=*/true), other(d.string(), true);
    EXPECT_THROW(nf::FolderLock writer(d.string()), std::runtime_error);
    std::string out, err;
    EXPECT_EQ(compare("'" + runs().a.string() + "' '" + d.string() + "' --out '" + s.path().string() + "'", &out, &err),
              0)
        << err;
  }
  const nf::FolderLock writer(d.string());
  EXPECT_THROW(nf::FolderLock reader(d.string(), true), std::runtime_error);
}

// Headless Chromium renders the page: a screenshot that is not blank, no console message.
TEST(Compare, ChromiumRendersThePage) {
  if (!have("chromium")) GTEST_SKIP() << "chromium not installed";
  Scratch s;
  std::string out, err;
  ASSERT_EQ(
      compare("'" + runs().a.string() + "' '" + runs().b.string() + "' --out '" + s.path().string() + "'", &out, &err),
      0)
      << err;
  const fs::path shot = s.path() / "shot.png";
  std::string log;
  ASSERT_EQ(shell("timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run "
                  "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
                  "--user-data-dir='" +
                      (s.path() / "profile").string() +
                      "' --window-size=1400,2000 --enable-logging=stderr --v=0 --screenshot='" + shot.string() +
                      "' 'file://" + (s.path() / "compare.html").string() + "'",
                  &log, &log),
            0)
      << log;
  for (const char* bad : {"CONSOLE", "Failed to load resource", "net::ERR_", "Uncaught"})
    EXPECT_EQ(log.find(bad), std::string::npos) << bad << "\n" << log;
  QImage img(QString::fromStdString(shot.string()));
  ASSERT_FALSE(img.isNull());
  EXPECT_EQ(img.width(), 1400);
  const QRgb bg = img.pixel(img.width() - 2, 2);
  long other = 0;
  QSet<QRgb> colours;
  for (int y = 0; y < img.height(); y += 3)
    for (int x = 0; x < img.width(); x += 3) {
      const QRgb c = img.pixel(x, y);
      other += c != bg;
      if (colours.size() < 1000) colours.insert(c);
    }
  EXPECT_GT(double(other) / ((img.height() / 3) * (img.width() / 3)), 0.05) << "screenshot looks blank";
  EXPECT_GT(colours.size(), 50) << "screenshot looks blank";
}
