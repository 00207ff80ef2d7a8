// Dossier writers (reports/): a small barrier (posts, ring net, upper and lower cables, brakes,
// an SEL preset) and the cable_net template are run in-process once (cached under the build
// folder, keyed by this binary's time stamp), then each test writes the dossiers into its own
// copy of a run folder and checks them: headless Chromium renders the HTML (non-blank
// screenshot, no console message, every image loaded, A4 print), every image is an embedded
// data: URI that decodes, the PDF has the pages write_reports counted and its text holds
// the checks table, and a missing or corrupt run.h5 / summary.json fails with a clear
// message and writes nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <qpdf/QPDF.hh>
#include <qpdf/QPDFAnnotationObjectHelper.hh>
#include <qpdf/QPDFOutlineDocumentHelper.hh>
#include <qpdf/QPDFPageDocumentHelper.hh>

#include <QByteArray>
#include <QImage>
#include <QSet>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "document.h"
#include "dossier.h"
#include "etag27.h"
#include "figures.h"
#include "histories.h"
#include "io/run_file.h"
#include "measures/channel_filter.h"
#include "model/builder.h"
#include "procedures/runner.h"
#include "qt_app.h"
#include "report.h"
#include "writers.h"

namespace fs = std::filesystem;

namespace {

nf::ReportOptions options_for(const std::string& test) {
  nf::ReportOptions o;
  o.test = test;
  return o;
}

// A small barrier with every component a check needs; the block is launched twice (SEL).
const char* kMiniScene = R"TOML([meta]
name = "mini_barrier"
description = "two posts, upper and lower cables, a 3 m x 2 m cable net, four brakes"

[solver]
dt = 2e-5

[output]
frame_rate = 200
force_rate = 2000

[[post]]
name = "PA"
base = [0.0, 0.0, 0.0]
direction = [0.0, 0.0, 1.0]
length = 1.9
outer_diameter = 0.089
wall = 0.008
base_condition = "hinged"

[[post]]
name = "PB"
base = [4.0, 0.0, 0.0]
direction = [0.0, 0.0, 1.0]
length = 1.9
outer_diameter = 0.089
wall = 0.008
base_condition = "hinged"

[[point]]
name = "GA"
position = [0.0, -3.0, 0.0]
[[point]]
name = "GAd"
position = [0.0, -2.4, 0.45]
mass = 3.0
[[point]]
name = "GB"
position = [4.0, -3.0, 0.0]
[[point]]
name = "GBd"
position = [4.0, -2.4, 0.45]
mass = 3.0
[[point]]
name = "TL"
position = [-2.0, 0.0, 0.0]
[[point]]
name = "TLd"
position = [-1.5, 0.0, 0.475]
mass = 3.0
[[point]]
name = "TR"
position = [6.0, 0.0, 0.0]
[[point]]
name = "TRd"
position = [5.5, 0.0, 0.475]
mass = 3.0
[[point]]
name = "BL"
position = [-0.5, 0.0, 0.35]
[[point]]
name = "BR"
position = [4.5, 0.0, 0.35]

[[anchor]]
point = "GA"
[[anchor]]
point = "GB"
[[anchor]]
point = "TL"
[[anchor]]
point = "TR"
[[anchor]]
point = "BL"
[[anchor]]
point = "BR"
[[anchor]]
point = "PA.base"
[[anchor]]
point = "PB.base"

[[ring_net]]
name = "net"
type = "R275"
rows = 8
rings_per_row = 9
origin = [0.25, 0.0, 0.35]
u = [1.0, 0.0, 0.0]
v = [0.0, 0.0, 1.0]

[[cable]]
name = "upper"
points = ["TLd", "PA.head", "net.top", "PB.head", "TRd"]
diameter = 0.016
pretension = 5000.0

[[cable]]
name = "lower"
points = ["BL", "net.bottom", "BR"]
diameter = 0.016
pretension = 5000.0

[[cable]]
name = "guyA"
points = ["PA.head", "GAd"]
diameter = 0.016
pretension = 5000.0

[[cable]]
name = "guyB"
points = ["PB.head", "GBd"]
diameter = 0.016
pretension = 5000.0

[[dissipator]]
name = "brake_guyA"
points = ["GAd", "GA"]
k1 = 2.5e5
fy = 15e3
k2 = 7e3
stroke = 1.0

[[dissipator]]
name = "brake_guyB"
points = ["GBd", "GB"]
k1 = 2.5e5
fy = 15e3
k2 = 7e3
stroke = 1.0

[[dissipator]]
name = "brake_TL"
points = ["TLd", "TL"]
k1 = 2.5e5
fy = 15e3
k2 = 7e3
stroke = 1.0

[[dissipator]]
name = "brake_TR"
points = ["TRd", "TR"]
k1 = 2.5e5
fy = 15e3
k2 = 7e3
stroke = 1.0

[[boulder]]
name = "block"
shape = "etag"
edge = 0.3
mass = 60.0
position = [2.0, -6.0, 1.3]

[[sensor]]
name = "guy_A"
cable = "guyA"
segment = 0
[[sensor]]
name = "upper_left"
anchor = "TL"
[[sensor]]
name = "upper_right"
anchor = "TR"

[measures]
upper = ["upper"]
lower = ["lower"]
span = ["PA.head", "PB.head"]

[test]
protocol = "SEL"
boulder = "block"
target = [2.0, 0.0, 1.1]
direction = [0.0, 1.0, 0.0]
speed = 20.0
gap = 0.6
equilibrium_time = 0.4
impact_time = 0.2
hold_time = 0.4
removal_time = 0.2
kinetic_damping = false
damping = 8.0
)TOML";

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

// Output of a shell command (stdout and stderr), and its exit status.
int shell(const std::string& cmd, std::string* out = nullptr) {
  const fs::path log = fs::temp_directory_path() / ("nf_report_test_" + std::to_string(getpid()) + ".log");
  const int rc = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  if (out) *out = slurp(log);
  fs::remove(log);
  return rc;
}

bool have(const char* tool) { return shell(std::string("command -v ") + tool) == 0; }

struct Runs {
  fs::path mini, net;
};

void run_scene(const fs::path& scene, const std::vector<std::string>& sets, const fs::path& out) {
  const nf::Model m = nf::load_model(scene.string(), sets);
  nf::prepare_run_folder(out.string(), true);
  nf::RunOptions o;
  o.out_dir = out.string();
  const nf::RunResult r = nf::run(m, o);
  ASSERT_TRUE(r.completed) << scene << ": " << r.message;
}

// The two run folders, made once for every test process of this binary (flock: ctest -j).
const Runs& runs() {
  static Runs r = [] {
    Runs x;
    const fs::path base = NETFALL_REPORT_TEST_DATA;
    fs::create_directories(base);
    x.mini = base / "mini_barrier";
    x.net = base / "cable_net";
    const int fd = ::open((base / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    ::flock(fd, LOCK_EX);
    std::error_code ec;
    const auto exe_time = fs::last_write_time("/proc/self/exe", ec).time_since_epoch().count();
    const std::string stamp = std::to_string(exe_time) + "\n" + kMiniScene;
    if (slurp(base / "stamp") != stamp || !fs::exists(x.mini / "run.h5") || !fs::exists(x.net / "run.h5")) {
      fs::remove(base / "stamp");
      spit(base / "mini_barrier.toml", kMiniScene);
      run_scene(base / "mini_barrier.toml", {}, x.mini);
      run_scene(fs::path(NETFALL_SOURCE_DIR) / "templates/scenes/cable_net_launch.toml",
                {"phase.2.duration=0.3", "output.frame_rate=250"}, x.net);
      spit(base / "stamp", stamp);
    }
    ::flock(fd, LOCK_UN);
    ::close(fd);
    return x;
  }();
  return r;
}

// A private copy of a run folder (the dossiers are written into it).
class Folder {
 public:
  explicit Folder(const fs::path& from, bool h5 = true, bool summary = true) {
    char tmpl[] = "/tmp/nf_report_XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    if (h5) fs::copy_file(from / "run.h5", dir_ / "run.h5");
    if (summary) fs::copy_file(from / "summary.json", dir_ / "summary.json");
  }
  ~Folder() {
    if (!std::getenv("NETFALL_KEEP_TEST_FILES")) fs::remove_all(dir_);
  }
  const fs::path& path() const { return dir_; }
  std::vector<std::string> files() const {
    std::vector<std::string> v;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }

 private:
  fs::path dir_;
};

// The src of every <img> (std::regex overflows its stack on megabyte-long data URIs).
std::vector<std::string> img_sources(const std::string& html) {
  std::vector<std::string> out;
  for (size_t p = html.find("<img"); p != std::string::npos; p = html.find("<img", p + 4)) {
    const size_t end = html.find('>', p);
    const size_t s = html.find("src=\"", p);
    if (s == std::string::npos || s > end) continue;
    const size_t e = html.find('"', s + 5);
    out.push_back(html.substr(s + 5, e - s - 5));
  }
  return out;
}

std::string chromium_flags(const fs::path& profile) {
  return "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
         "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
         "--user-data-dir='" +
         profile.string() + "'";
}

}  // namespace

TEST(Etag27, EnergyClassesAndCategories) {
  const nf::report::Etag27& e = nf::report::etag27();
  using nf::report::energy_class;
  EXPECT_FALSE(energy_class(e, 99.9, "MEL"));
  EXPECT_EQ(energy_class(e, 100, "MEL")->name, "0");
  EXPECT_EQ(energy_class(e, 250, "MEL")->name, "1");
  EXPECT_EQ(energy_class(e, 4500, "MEL")->name, "7");
  EXPECT_EQ(energy_class(e, 4500.1, "MEL")->name, "8");
  EXPECT_FALSE(energy_class(e, 84, "SEL"));
  EXPECT_EQ(energy_class(e, 85, "SEL")->name, "1");
  EXPECT_EQ(energy_class(e, 1600, "SEL")->name, "8");
  EXPECT_EQ(nf::report::height_category(e, 0.50), "A");
  EXPECT_EQ(nf::report::height_category(e, 0.49), "B");
  EXPECT_EQ(nf::report::height_category(e, 0.31), "B");
  EXPECT_EQ(nf::report::height_category(e, 0.30), "C");
  EXPECT_EQ(nf::report::energy_class_text(e, 13.3, "MEL"), "below class 0 (MEL < 100 kJ)");
}

TEST(Dossier, ModelFollowsTheRun) {
  const Runs& r = runs();
  const nf::report::Dossier d = nf::report::build_dossier(r.mini.string(), {});
  EXPECT_EQ(d.test, "SEL");
  ASSERT_EQ(d.launches.size(), 2u);
  const auto& L1 = d.launches[0];
  EXPECT_EQ(L1.label, "SEL launch 1");
  EXPECT_NEAR(L1.speed, 20.0, 1e-9);
  ASSERT_TRUE(L1.energy_ledger_J);
  EXPECT_NEAR(*L1.energy_ledger_J, 0.5 * 60 * 20 * 20, 0.005 * 12000);  // the ledger confirms the scene
  EXPECT_EQ(L1.devices.size(), 4u);
  EXPECT_EQ(L1.posts.size(), 2u);
  ASSERT_EQ(L1.key_frames.size(), 3u);
  // The time history reproduces the solver's maximum deflection (both at the frames).
  double emax = 0;
  for (size_t k = 0; k < d.hist.t.size(); ++k)
    if (d.hist.phase[k] >= L1.impact && d.hist.phase[k] <= L1.hold) emax = std::max(emax, d.hist.elongation[k]);
  EXPECT_NEAR(emax, L1.max_deflection_m, 1e-9);
  auto find = [&](const std::string& name, const std::string& launch) -> const nf::report::Check* {
    for (const auto& c : d.checks)
      if (c.name.rfind(name, 0) == 0 && c.launch == launch) return &c;
    return nullptr;
  };
  for (const char* n : {"Block stopped", "Residual height category", "SEL h_R", "No rupture of connecting components",
                        "Brakes within stroke", "Post buckling margin", "Ring perimeter tension against ultimate"})
    EXPECT_TRUE(find(n, "SEL launch 1")) << n;
  EXPECT_EQ(find("Post buckling margin", "SEL launch 1")->status, nf::report::Status::kPass);
  // Every cable's and anchor's largest force, largest first, whether or not a sensor is on it.
  const nf::RunReader rr((r.mini / "run.h5").string());
  std::vector<std::string> expected = rr.cable_names();
  for (const std::string& a : rr.anchor_names()) expected.push_back(a);
  ASSERT_EQ(L1.elements.size(), expected.size());
  for (const std::string& e : expected) {
    int found = 0;
    for (const auto& pk : L1.elements) found += pk.name == e;
    EXPECT_EQ(found, 1) << e;
  }
  for (size_t k = 1; k < L1.elements.size(); ++k) EXPECT_GE(L1.elements[k - 1].peak_N, L1.elements[k].peak_N);
  EXPECT_GT(L1.elements[0].peak_N, 0);
  EXPECT_GE(L1.elements[0].t_s, L1.t_start);
  EXPECT_EQ(find("Energy balance", "run")->status, nf::report::Status::kPass);
  EXPECT_FALSE(find("SEL h_R", "SEL launch 2"));  // launch 1 only

  // A scene without heights, posts, brakes or rings: those checks are N.A., with a reason.
  const nf::report::Dossier n = nf::report::build_dossier(r.net.string(), {});
  EXPECT_EQ(n.test, "");
  ASSERT_EQ(n.launches.size(), 1u);
  for (const auto& c : n.checks) {
    if (c.name == "Residual height category" || c.name == "Post buckling margin" || c.name == "Brakes within stroke" ||
        c.name == "Ring perimeter tension against ultimate" || c.name == "No rupture of connecting components") {
      EXPECT_EQ(c.status, nf::report::Status::kNA) << c.name;
      EXPECT_FALSE(c.note.empty()) << c.name;
    }
  }
}

// The test conditions are checks: each one is marked, and one that does not conform makes
// the verdict NOT A VALID TEST (or FAIL when a check of the kit fails too).
TEST(Dossier, TestConditionsAreChecks) {
  const nf::report::Dossier d = nf::report::build_dossier(runs().mini.string(), {});
  auto find = [&](const std::string& name, const std::string& of) -> const nf::report::Check* {
    for (const auto& c : d.checks)
      if (c.name == name && c.launch == of) return &c;
    return nullptr;
  };
  // Two posts: one module, not the three of ETAG 27.
  const nf::report::Check* mod = find("Functional modules", "kit");
  ASSERT_TRUE(mod);
  EXPECT_TRUE(mod->condition);
  EXPECT_EQ(mod->value.rfind("1 module", 0), 0u) << mod->value;
  EXPECT_EQ(mod->status, nf::report::Status::kFail);
  // 20 m/s, under the 25 m/s of the guideline.
  const nf::report::Check* v = find("Impact speed", "SEL launch 1");
  ASSERT_TRUE(v);
  EXPECT_TRUE(v->condition);
  EXPECT_EQ(v->value, "20.00 m/s");
  EXPECT_EQ(v->status, nf::report::Status::kFail);
  // The target is the module's centre along the barrier.
  const nf::report::Check* p = find("Impact point", "SEL launch 1");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, nf::report::Status::kPass) << p->value;
  // A 0.3 m block on R275 rings: 1.09 times the mesh opening.
  const nf::report::Check* m = find("Smallest block size / mesh opening", "block");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->value.rfind("1.09 (", 0), 0u) << m->value;
  EXPECT_EQ(m->status, nf::report::Status::kFail);
  // A cable net on no posts: neither modules nor a mesh opening, and the notes say why.
  const nf::report::Dossier n = nf::report::build_dossier(runs().net.string(), {});
  for (const auto& c : n.checks)
    if (c.name == "Functional modules" || c.name == "Smallest block size / mesh opening" || c.name == "Impact point") {
      EXPECT_EQ(c.status, nf::report::Status::kNA) << c.name;
      EXPECT_FALSE(c.note.empty()) << c.name;
    }
  const nf::report::Verdict vd = nf::report::verdict(d);
  int conditions = 0, not_conforming = 0;
  for (const auto& c : d.checks)
    conditions += c.condition, not_conforming += c.condition && c.status == nf::report::Status::kFail;
  EXPECT_EQ(vd.conditions, conditions);
  EXPECT_EQ(vd.not_conforming, not_conforming);
  EXPECT_NE(vd.level, nf::report::Verdict::kPass);
  EXPECT_EQ(vd.line.rfind(vd.word + ": ", 0), 0u) << vd.line;
  // The cover, the summary and Section 5 show that one line.
  const nf::report::Document doc = nf::report::make_document(d);
  EXPECT_EQ(doc.verdict, vd.line + " (Section 5)");
}

// One decision for the block: a block still moving at the end of its last phase is neither
// "stopped and held" in the summary table nor given a residual height category.
TEST(Dossier, OneVerdictForTheBlock) {
  nf::report::Dossier d = nf::report::build_dossier(runs().mini.string(), {});
  ASSERT_FALSE(d.launches.empty());
  nf::report::Launch& L = d.launches.back();
  L.boulder_speed_end = 2.36;
  L.stopped = true;
  L.passed = false;
  L.fate = nf::report::block_fate(L, d.etag);
  L.category.clear();
  EXPECT_EQ(L.fate, nf::report::BlockFate::kStillMoving);
  nf::report::evaluate_checks(d);
  for (const auto& c : d.checks) {
    if (c.launch != L.label) continue;
    if (c.name == "Block stopped") {
      EXPECT_EQ(c.status, nf::report::Status::kFail);
    }
    if (c.name == "Residual height category") {
      EXPECT_EQ(c.status, nf::report::Status::kNA);
    }
  }
  const nf::report::Verdict vd = nf::report::verdict(d);
  EXPECT_EQ(vd.level, nf::report::Verdict::kFail);
  nf::report::ensure_qt();
  const std::string html = nf::report::render_html(nf::report::make_document(d));
  EXPECT_NE(html.find("no: 2.36 m/s at the end of " + L.hold_name), std::string::npos);
  EXPECT_NE(html.find("not classified: block still moving"), std::string::npos);
  // Stopped: the same launch is held and classified.
  L.boulder_speed_end = 0.01;
  L.fate = nf::report::block_fate(L, d.etag);
  EXPECT_EQ(L.fate, nf::report::BlockFate::kHeld);
  L.passed = true;
  EXPECT_EQ(nf::report::block_fate(L, d.etag), nf::report::BlockFate::kPassedThrough);
}

// `netfall certify` prints the verdict line and exits 5 when a check fails.
TEST(Reports, CertifyPrintsTheVerdictAndExitsOnFail) {
  const Folder tmp(runs().mini, false, false);
  const fs::path scene = tmp.path() / "mini.toml";
  spit(scene, kMiniScene);
  const fs::path out = tmp.path() / "run";
  // Brakes with a 1 mm stroke reach it: "Brakes within stroke" fails.
  std::string sets;
  for (int k = 0; k < 4; ++k) sets += " --set dissipator." + std::to_string(k) + ".stroke=0.001";
  const std::string cmd = std::string(NETFALL_BIN) + " certify " + scene.string() + " --test SEL --quiet --out " +
                          out.string() + sets + " > " + (tmp.path() / "out.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  const std::string text = slurp(tmp.path() / "out.txt");
  EXPECT_EQ(WEXITSTATUS(rc), 5) << text;
  std::smatch mt;
  ASSERT_TRUE(std::regex_search(
      text, mt,
      std::regex(
          R"(verdict: FAIL: \d+ PASS, [1-9]\d* FAIL, \d+ N\.A\. among \d+ checks; test conditions: \d+ of \d+ conform)")))
      << text;
  EXPECT_TRUE(fs::exists(out / "dossier.pdf"));
}

// The forces are reported through the CFC 60 channel (templates/dossier/etag27.json): the
// curves and the peaks from the filtered series, the raw peak beside it, both over the
// launch window.
TEST(Dossier, ForcesThroughTheChannelFilter) {
  const nf::report::Dossier d = nf::report::build_dossier(runs().mini.string(), {});
  ASSERT_EQ(d.force_cfc, 60);
  ASSERT_FALSE(d.sensors.empty());
  const nf::report::Launch& L = d.launches[0];
  ASSERT_EQ(L.sensors.size(), d.sensors.size());
  for (size_t i = 0; i < d.sensors.size(); ++i) {
    const nf::report::SensorSeries& ss = d.sensors[i];
    EXPECT_EQ(ss.vf, nf::measures::cfc_filter(ss.v, 1 / d.force_rate, 60)) << ss.name;
    double peak = 0, raw = 0;
    for (size_t k = 0; k < ss.t.size(); ++k)
      if (ss.t[k] >= L.t_start && ss.t[k] <= L.t_hold_end)
        peak = std::max(peak, ss.vf[k]), raw = std::max(raw, ss.v[k]);
    EXPECT_EQ(L.sensors[i].peak_N, peak) << ss.name;
    EXPECT_EQ(L.sensors[i].peak_raw_N, raw) << ss.name;
    EXPECT_GT(raw, 0) << ss.name;
  }
}

// Where each launch's energy went closes on what it brought in, and each dissipator's
// share is what it dissipated during that launch.
TEST(Dossier, EnergySplitPerLaunch) {
  const nf::report::Dossier d = nf::report::build_dossier(runs().mini.string(), {});
  ASSERT_EQ(d.launches.size(), 2u);
  for (const nf::report::Launch& L : d.launches) {
    EXPECT_NEAR(L.energy_in_J, L.energy_J, 0.1 * L.energy_J) << L.label;  // the launch, plus a little fall
    double sum = 0, devices = 0;
    for (const nf::report::EnergyShare& e : L.energy_split) {
      sum += e.J;
      if (e.group == "dissipators") devices += e.J;
    }
    EXPECT_NEAR(sum, L.energy_in_J, 1e-6 * L.energy_in_J) << L.label;
    EXPECT_GT(devices, 0) << L.label;
    const nf::report::EnergyShare& rest = L.energy_split.back();
    EXPECT_EQ(rest.group, "rest");
    EXPECT_LT(std::fabs(rest.J), 0.05 * L.energy_in_J) << L.label;  // little left stored after the hold
  }
  // Launch 2's devices: only what they took during launch 2.
  double d1 = 0, d2 = 0;
  for (const auto& e : d.launches[0].energy_split) d1 += e.group == "dissipators" ? e.J : 0;
  for (const auto& e : d.launches[1].energy_split) d2 += e.group == "dissipators" ? e.J : 0;
  double total = 0;
  for (const auto& dv : d.launches[1].devices) total += dv.dissipated_J;
  EXPECT_NEAR(d1 + d2, total, 1e-6 * total);
}

TEST(Reports, PdfPagesAndChecksTable) {
  if (!have("pdftoppm") || !have("pdftotext")) GTEST_SKIP() << "poppler-utils not installed";
  Folder f(runs().mini);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  ASSERT_TRUE(fs::exists(res.pdf));
  EXPECT_GE(res.pages, 12);
  const fs::path png = f.path() / "pages";
  fs::create_directories(png);
  ASSERT_EQ(shell("pdftoppm -png -r 20 '" + res.pdf + "' '" + (png / "p").string() + "'"), 0);
  int n = 0;
  for (const auto& e : fs::directory_iterator(png)) n += e.path().extension() == ".png";
  EXPECT_EQ(n, res.pages);
  std::string text;
  ASSERT_EQ(shell("pdftotext -layout '" + res.pdf + "' -", &text), 0);
  for (const char* s : {"SIMULATION DOSSIER",
                        "NOT A CERTIFICATE",
                        "Contents",
                        "Kit description",
                        "Test conditions",
                        "Results per launch",
                        "Checks",
                        "Key frames",
                        "Assumptions and limitations",
                        "Run completed",
                        "Energy balance",
                        "Impact speed",
                        "Functional modules",
                        "Block density",
                        "Impact point",
                        "does not conform",
                        "Block stopped",
                        "Residual height category",
                        "No rupture of connecting",
                        "Brakes within stroke",
                        "Post buckling margin",
                        "Ring perimeter tension",
                        "PASS",
                        "FAIL",
                        "SEL launch 1",
                        "SEL launch 2",
                        "Page 1 of ",
                        "time t [s]",
                        "elongation [m]",
                        "force [kN]",
                        "CFC 60 (SAE J211-1 / ISO 6487)",
                        "Raw peak",
                        "where the energy went",
                        "share of the energy brought in"})
    EXPECT_NE(text.find(s), std::string::npos) << s;
  // The table of contents names the page of the checks section, which starts that page.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(5\s+Checks[ .]*\s(\d+)\n)"))) << text.substr(0, 3000);
  const int checks_page = std::stoi(m[1].str());
  std::string page_text;
  ASSERT_EQ(shell("pdftotext -f " + std::to_string(checks_page) + " -l " + std::to_string(checks_page) + " '" +
                      res.pdf + "' -",
                  &page_text),
            0);
  EXPECT_NE(page_text.find("then each check of the kit with its value"), std::string::npos) << page_text.substr(0, 400);
  EXPECT_NE(page_text.find("Block stopped"), std::string::npos);
}

TEST(Reports, HtmlIsSelfContainedAndItsImagesDecode) {
  Folder f(runs().net);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const std::string html = slurp(res.html);
  EXPECT_NE(html.find("NOT A CERTIFICATE"), std::string::npos);
  EXPECT_NE(html.find("N.A."), std::string::npos);
  EXPECT_NE(html.find("@page"), std::string::npos);
  for (const char* bad : {"http://", "https://", "<script", "<link rel=\"stylesheet", "src=\"file:", "url("})
    EXPECT_EQ(html.find(bad), std::string::npos) << bad;
  const std::vector<std::string> src = img_sources(html);
  EXPECT_GE(src.size(), 6u);  // kit, elongation x2, tension, ledger, kinetic, key frames
  for (const std::string& s : src) {
    const std::string prefix = "data:image/png;base64,";
    ASSERT_EQ(s.rfind(prefix, 0), 0u) << s.substr(0, 60);
    QImage img;
    ASSERT_TRUE(img.loadFromData(QByteArray::fromBase64(QByteArray::fromStdString(s.substr(prefix.size()))), "PNG"));
    EXPECT_GT(img.width(), 100);
  }
  // Nothing else left in the folder: no temporary file.
  EXPECT_EQ(f.files(), (std::vector<std::string>{"dossier.html", "dossier.pdf", "run.h5", "summary.json"}));
}

// The settings table says when the equilibria ran on their own step (cable_net_launch:
// kinetic damping, so a relaxation) and says nothing of it when they did not (the mini
// barrier's equilibria are viscous: the scene's dt throughout).
TEST(Reports, SimulationSettingsSayHowTheEquilibriaWereRelaxed) {
  Folder f(runs().net);
  const std::string relaxed = slurp(nf::write_reports(f.path().string(), {}).html);
  EXPECT_NE(relaxed.find("Equilibria (dynamic relaxation)"), std::string::npos);
  EXPECT_NE(relaxed.find("of the critical step estimated in their state"), std::string::npos);
  EXPECT_NE(relaxed.find("; impact and dynamic phases"), std::string::npos);
  Folder g(runs().mini);
  const std::string viscous = slurp(nf::write_reports(g.path().string(), {}).html);
  EXPECT_EQ(viscous.find("Equilibria (dynamic relaxation)"), std::string::npos);
  EXPECT_EQ(viscous.find("; impact and dynamic phases"), std::string::npos);
}

TEST(Reports, ChromiumRendersTheHtml) {
  if (!have("chromium")) GTEST_SKIP() << "chromium not installed";
  Folder f(runs().mini);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const fs::path shot = f.path() / "shot.png", log_dir = f.path() / "profile";
  std::string log;
  const int rc = shell("timeout 120 " + chromium_flags(log_dir) +
                           " --window-size=1280,2400 --enable-logging=stderr --v=0 "
                           "--screenshot='" +
                           shot.string() + "' 'file://" + res.html + "'",
                       &log);
  ASSERT_EQ(rc, 0) << log;
  // No console message at all (the page has no script; a failed load would log one).
  for (const char* bad : {"CONSOLE", "Failed to load resource", "net::ERR_", "Uncaught"})
    EXPECT_EQ(log.find(bad), std::string::npos) << bad << "\n" << log;
  QImage img(QString::fromStdString(shot.string()));
  ASSERT_FALSE(img.isNull());
  EXPECT_EQ(img.width(), 1280);
  const QRgb bg = img.pixel(2, 2);
  long other = 0;
  QSet<QRgb> colours;
  for (int y = 0; y < img.height(); y += 3)
    for (int x = 0; x < img.width(); x += 3) {
      const QRgb c = img.pixel(x, y);
      other += c != bg;
      if (colours.size() < 1000) colours.insert(c);
    }
  const double share = double(other) / ((img.height() / 3) * (img.width() / 3));
  EXPECT_GT(share, 0.3) << "screenshot looks blank";
  EXPECT_GT(colours.size(), 50) << "screenshot looks blank";

  // Every image loaded: a copy of the page reports its images into the DOM once loaded.
  std::string html = slurp(res.html);
  const std::string probe =
      "<script>window.addEventListener('load', function () {"
      " var bad = 0, n = document.images.length;"
      " for (var i = 0; i < n; ++i) { var im = document.images[i]; if (!(im.complete && im.naturalWidth > 0)) ++bad; }"
      " document.documentElement.setAttribute('data-images', bad ? 'broken ' + bad : 'ok ' + n); });</script>";
  html.replace(html.rfind("</body>"), 7, probe + "</body>");
  const fs::path probe_html = f.path() / "probe.html";
  spit(probe_html, html);
  std::string dom;
  ASSERT_EQ(shell("timeout 120 " + chromium_flags(f.path() / "profile2") +
                      " --virtual-time-budget=10000 --dump-dom 'file://" + probe_html.string() + "'",
                  &dom),
            0)
      << dom;
  const size_t n_img = img_sources(html).size();
  EXPECT_NE(dom.find("data-images=\"ok " + std::to_string(n_img) + "\""), std::string::npos)
      << "expected all " << n_img << " images loaded; " << dom.substr(0, 300);
}

TEST(Reports, HtmlPrintsOnA4) {
  if (!have("chromium") || !have("pdfinfo")) GTEST_SKIP() << "chromium or pdfinfo not installed";
  Folder f(runs().net);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const fs::path out = f.path() / "printed.pdf";
  std::string log;
  ASSERT_EQ(shell("timeout 120 " + chromium_flags(f.path() / "profile") + " --no-pdf-header-footer --print-to-pdf='" +
                      out.string() + "' 'file://" + res.html + "'",
                  &log),
            0)
      << log;
  std::string info;
  ASSERT_EQ(shell("pdfinfo '" + out.string() + "'", &info), 0);
  EXPECT_NE(info.find("(A4)"), std::string::npos) << info;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(info, m, std::regex(R"(Pages:\s+(\d+))")));
  EXPECT_GE(std::stoi(m[1].str()), 8);  // one page per section at least
}

// A series rendered at another stride (netfall render --every N) gives no key frame a
// neighbour's image; the key frames certify renders into key_frames/ are used, whatever
// frames/ holds.
TEST(Reports, KeyFramesShowTheirOwnFrameOnly) {
  Folder f(runs().mini);
  const nf::report::Dossier d0 = nf::report::build_dossier(f.path().string(), {});
  ASSERT_FALSE(d0.launches.empty());
  const auto& keys = d0.launches[0].key_frames;
  ASSERT_FALSE(keys.empty());
  auto png = [&](const std::string& sub, int frame) {
    fs::create_directories(f.path() / sub);
    QImage img(64, 36, QImage::Format_RGB32);
    img.fill(QColor(90, 90, 140));
    char name[64];
    std::snprintf(name, sizeof name, "frame_%05d.png", frame);
    EXPECT_TRUE(img.save(QString::fromStdString((f.path() / sub / name).string())));
    return (f.path() / sub / name).string();
  };
  // A series every 500 frames that misses every key frame.
  for (int k = 0; k < 3; ++k)
    if (std::none_of(keys.begin(), keys.end(), [&](const auto& kf) { return kf.frame == 500 * k; }))
      png("frames", 500 * k);
  const nf::report::Dossier d1 = nf::report::build_dossier(f.path().string(), {});
  for (const auto& kf : d1.launches[0].key_frames) EXPECT_TRUE(kf.image.empty()) << kf.what << ": " << kf.image;
  // The key frames' own images, in key_frames/.
  std::vector<std::string> own;
  for (const auto& kf : keys) own.push_back(png("key_frames", kf.frame));
  const nf::report::Dossier d2 = nf::report::build_dossier(f.path().string(), {});
  for (size_t k = 0; k < keys.size(); ++k) EXPECT_EQ(d2.launches[0].key_frames[k].image, own[k]);
}

TEST(Reports, RenderedKeyFramesAreEmbedded) {
  Folder f(runs().mini);
  // Frames as the viz layer names them, at the key frames of the first launch.
  const nf::report::Dossier d = nf::report::build_dossier(f.path().string(), {});
  fs::create_directories(f.path() / "frames");
  int made = 0;
  for (const auto& kf : d.launches[0].key_frames) {
    QImage img(320, 180, QImage::Format_RGB32);
    img.fill(QColor(40 + 60 * made, 90, 140));
    char name[64];
    std::snprintf(name, sizeof name, "frame_%05d.png", kf.frame);
    ASSERT_TRUE(img.save(QString::fromStdString((f.path() / "frames" / name).string())));
    ++made;
  }
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const std::string html = slurp(res.html);
  char first[64];
  std::snprintf(first, sizeof first, "frame_%05d.png", d.launches[0].key_frames[0].frame);
  EXPECT_NE(html.find(first), std::string::npos);
  EXPECT_EQ(html.find("No rendered frames"), std::string::npos);
  // Without frames the section says none were rendered.
  Folder g(runs().mini);
  const std::string plain = slurp(nf::write_reports(g.path().string(), {}).html);
  EXPECT_NE(plain.find("No rendered frames: none were rendered"), std::string::npos);
  EXPECT_GE(img_sources(html).size(), img_sources(plain).size() + 3);
  // Explicit paths that do not exist are an error, and nothing is written.
  Folder h(runs().mini);
  nf::ReportOptions o;
  o.key_frames = {(h.path() / "frames" / "frame_00001.png").string()};
  EXPECT_THROW(nf::write_reports(h.path().string(), o), std::runtime_error);
  EXPECT_EQ(h.files(), (std::vector<std::string>{"run.h5", "summary.json"}));
}

namespace {

// write_reports must throw a runtime_error whose message holds every needle, and leave the
// folder as it was.
void expect_failure(const Folder& f, const std::vector<std::string>& needles, const nf::ReportOptions& o = {}) {
  const std::vector<std::string> before = f.files();
  try {
    nf::write_reports(f.path().string(), o);
    ADD_FAILURE() << "write_reports did not fail";
  } catch (const std::runtime_error& e) {
    for (const std::string& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
  EXPECT_EQ(f.files(), before);
}

}  // namespace

TEST(Reports, MissingRunFileFailsClearlyAndWritesNothing) {
  Folder f(runs().mini, /*h5=*/false);
  expect_failure(f, {"run.h5", "not found"});
  Folder g(runs().mini, true, /*summary=*/false);
  expect_failure(g, {"summary.json", "not found"});
  expect_failure(Folder(runs().mini), {"unknown test 'XYZ'"}, options_for("XYZ"));
}

TEST(Reports, CorruptRunFileFailsClearlyAndWritesNothing) {
  Folder f(runs().mini, false);
  spit(f.path() / "run.h5", "this is not an HDF5 file\n");
  expect_failure(f, {"run.h5", "not an HDF5 file"});
  // A truncated copy of a real run file.
  Folder g(runs().mini, false);
  const std::string real = slurp(runs().mini / "run.h5");
  spit(g.path() / "run.h5", real.substr(0, real.size() / 3));
  expect_failure(g, {"run.h5"});
}

TEST(Reports, CorruptSummaryFailsClearlyAndWritesNothing) {
  Folder f(runs().mini, true, false);
  spit(f.path() / "summary.json", "{ \"phases\": [ {\"name\": ");
  expect_failure(f, {"summary.json"});
  Folder g(runs().mini, true, false);
  spit(g.path() / "summary.json", "{\"wall_s\": 1}");
  expect_failure(g, {"summary.json", "not a netfall run summary"});
}

// summary.json of one run and run.h5 of another are refused (run id and scene hash), and
// nothing is written.
TEST(Reports, FilesFromTwoRunsAreRefused) {
  Folder f(runs().mini, true, false);
  fs::copy_file(runs().net / "summary.json", f.path() / "summary.json");
  try {
    nf::write_reports(f.path().string(), {});
    ADD_FAILURE() << "a mixed pair was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("come from different runs"), std::string::npos) << e.what();
  }
  EXPECT_EQ(f.files(), (std::vector<std::string>{"run.h5", "summary.json"}));
  // Both carry the run's id.
  const nf::RunReader r((runs().mini / "run.h5").string());
  EXPECT_EQ(r.attr("run_id").size(), 16u);
  EXPECT_NE(slurp(runs().mini / "summary.json").find("\"run_id\": \"" + r.attr("run_id") + "\""), std::string::npos);
}

TEST(Reports, RewritesInPlace) {
  Folder f(runs().net);
  spit(f.path() / "dossier.html", "old");
  spit(f.path() / "dossier.pdf", "old");
  const nf::ReportResult res = nf::write_reports(f.path().string(), options_for("MEL"));
  EXPECT_GT(fs::file_size(res.html), 10000u);
  EXPECT_GT(fs::file_size(res.pdf), 10000u);
  EXPECT_NE(slurp(res.html).find("MEL (maximum energy level)"), std::string::npos);
  EXPECT_EQ(f.files(), (std::vector<std::string>{"dossier.html", "dossier.pdf", "run.h5", "summary.json"}));
  // A later failure leaves the previous dossiers untouched.
  fs::remove(f.path() / "run.h5");
  const std::string before = slurp(res.html);
  EXPECT_THROW(nf::write_reports(f.path().string(), {}), std::runtime_error);
  EXPECT_EQ(slurp(res.html), before);
}

// ---- navigation, legends, key frames, Annex B ----

namespace {

// The entries of the contents page, in order: number, title (as the PDF prints it) and id.
struct TocEntry {
  std::string number, title, id;
};
std::vector<TocEntry> toc_of(const nf::report::Document& doc) {
  std::vector<TocEntry> out;
  for (const auto& s : doc.sections) {
    out.push_back({s.number, s.title, s.id});
    for (const auto& b : s.blocks)
      if (b.kind == nf::report::Block::Kind::kHeading) out.push_back({b.number, b.text, b.id});
  }
  return out;
}

// "h_R" as the PDF prints it in the contents: "hR".
std::string plain(std::string t) {
  t = std::regex_replace(t, std::regex(R"(([A-Za-z])_([A-Za-z]))"), "$1$2");
  return std::regex_replace(t, std::regex(R"(\*\*)"), "");
}

int page_index(QPDF& pdf, QPDFObjectHandle page) {
  const auto pages = QPDFPageDocumentHelper(pdf).getAllPages();
  for (size_t i = 0; i < pages.size(); ++i)
    if (pages[i].getObjectHandle().getObjGen() == page.getObjGen()) return static_cast<int>(i) + 1;
  return 0;
}

// Text of a page, or of a rectangle of it in points from its top-left corner (poppler).
std::string pdf_text(const std::string& pdf, int page, double x = -1, double y = 0, double w = 0, double h = 0) {
  std::string crop;
  if (x >= 0) {
    char buf[128];
    std::snprintf(buf, sizeof buf, " -r 72 -x %d -y %d -W %d -H %d", int(x), int(y), int(std::ceil(w)),
                  int(std::ceil(h)));
    crop = buf;
  }
  std::string out;
  EXPECT_EQ(
      shell("pdftotext -f " + std::to_string(page) + " -l " + std::to_string(page) + crop + " '" + pdf + "' -", &out),
      0);
  // Ligatures as plain letters ("scene \ufb01le" -> "scene file").
  for (const auto& [lig, letters] :
       std::vector<std::pair<std::string, std::string>>{{"\ufb01", "fi"}, {"\ufb02", "fl"}})
    for (size_t q = out.find(lig); q != std::string::npos; q = out.find(lig, q)) out.replace(q, lig.size(), letters);
  return out;
}

}  // namespace

// The outline has the contents and every section in order, each with its subsections, and
// each points at the page where that heading is; every entry of the contents page is a link
// to the page it prints.
TEST(Reports, PdfBookmarksAndContentsLinks) {
  if (!have("pdftotext")) GTEST_SKIP() << "poppler-utils not installed";
  Folder f(runs().mini);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const nf::report::Document doc = nf::report::make_document(nf::report::build_dossier(f.path().string(), {}));
  const std::vector<TocEntry> toc = toc_of(doc);
  ASSERT_GE(toc.size(), 10u);
  QPDF pdf;
  pdf.processFile(res.pdf.c_str());
  EXPECT_EQ(pdf.getRoot().getKey("/PageMode").getName(), "/UseOutlines");

  // Bookmarks.
  QPDFOutlineDocumentHelper outline(pdf);
  std::vector<QPDFOutlineObjectHelper> top = outline.getTopLevelOutlines();
  ASSERT_EQ(top.size(), doc.sections.size() + 1);
  EXPECT_EQ(top[0].getTitle(), "Contents");
  EXPECT_EQ(page_index(pdf, top[0].getDestPage()), 2);
  size_t k = 0;
  std::map<std::string, int> page_of;  // id -> the page its bookmark opens
  for (size_t i = 0; i < doc.sections.size(); ++i) {
    QPDFOutlineObjectHelper& item = top[i + 1];
    std::vector<QPDFOutlineObjectHelper> kids = item.getKids();
    std::vector<QPDFOutlineObjectHelper> all = {item};
    all.insert(all.end(), kids.begin(), kids.end());
    size_t n_heading = 0;
    for (const auto& b : doc.sections[i].blocks) n_heading += b.kind == nf::report::Block::Kind::kHeading;
    ASSERT_EQ(kids.size(), n_heading) << doc.sections[i].title;
    for (QPDFOutlineObjectHelper& o : all) {
      const TocEntry& e = toc.at(k++);
      EXPECT_EQ(o.getTitle(), e.number + "  " + plain(e.title));
      const int page = page_index(pdf, o.getDestPage());
      page_of[e.id] = page;
      // The heading is on that page.
      EXPECT_NE(pdf_text(res.pdf, page).find(plain(e.title)), std::string::npos) << e.title << " on page " << page;
    }
  }
  EXPECT_EQ(k, toc.size());

  // Links on the contents page, top to bottom: one per entry, over its line, to its page.
  auto pages = QPDFPageDocumentHelper(pdf).getAllPages();
  const double page_h = pages[1].getMediaBox().getArrayAsRectangle().ury;
  std::vector<QPDFAnnotationObjectHelper> links = pages[1].getAnnotations("/Link");
  ASSERT_EQ(links.size(), toc.size());
  std::sort(links.begin(), links.end(), [](auto& a, auto& b) { return a.getRect().ury > b.getRect().ury; });
  for (size_t i = 0; i < links.size(); ++i) {
    const auto r = links[i].getRect();
    QPDFObjectHandle dest = links[i].getObjectHandle().getKey("/Dest");
    ASSERT_TRUE(dest.isArray());
    const int target = page_index(pdf, dest.getArrayItem(0));
    EXPECT_EQ(target, page_of[toc[i].id]) << toc[i].title;
    const std::string under = pdf_text(res.pdf, 2, r.llx, page_h - r.ury, r.urx - r.llx, r.ury - r.lly);
    EXPECT_NE(under.find(plain(toc[i].title)), std::string::npos) << under;
    EXPECT_NE(under.find(std::to_string(target)), std::string::npos) << under;
  }
}

// Every chart's legend lists every series it draws, once, in the order drawn.
TEST(Figures, EveryLegendListsEverySeriesInOrder) {
  for (const fs::path& run : {runs().mini, runs().net}) {
    nf::report::ensure_qt();
    const nf::report::Dossier d = nf::report::build_dossier(run.string(), {});
    const nf::report::Document doc = nf::report::make_document(d);
    int charts = 0;
    for (const auto& s : doc.sections)
      for (const auto& b : s.blocks)
        for (const auto& fig : b.figures) {
          if (!fig.draw) continue;
          for (const nf::report::ChartLegend& l : nf::report::legends_of(fig.draw)) {
            ++charts;
            for (const std::string& name : l.drawn) EXPECT_FALSE(name.empty()) << fig.id << ": a series with no name";
            EXPECT_EQ(l.listed, l.drawn) << run << ", " << fig.id;
          }
        }
    EXPECT_GE(charts, 6) << run;  // elongation x2, forces, energy split, ledger, kinetic (and more)
  }
}

// Rendered key frames are shown at the full text width (so the colour bar's numbers read at
// 100 %): a 1280-pixel image over the 174 mm text width is about 187 pixels per inch.
TEST(Reports, KeyFramesAreShownFullWidth) {
  if (!have("pdfimages")) GTEST_SKIP() << "poppler-utils not installed";
  Folder f(runs().mini);
  const nf::report::Dossier d = nf::report::build_dossier(f.path().string(), {});
  fs::create_directories(f.path() / "key_frames");
  for (const auto& kf : d.launches.at(0).key_frames) {
    QImage img(1280, 720, QImage::Format_RGB32);
    img.fill(QColor(60, 90, 140));
    char name[64];
    std::snprintf(name, sizeof name, "frame_%05d.png", kf.frame);
    ASSERT_TRUE(img.save(QString::fromStdString((f.path() / "key_frames" / name).string())));
  }
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  std::string list;
  ASSERT_EQ(shell("pdfimages -list '" + res.pdf + "'", &list), 0);
  int frames = 0;
  std::istringstream in(list);
  for (std::string line; std::getline(in, line);) {
    std::istringstream row(line);
    std::vector<std::string> c;
    for (std::string w; row >> w;) c.push_back(w);
    if (c.size() < 14 || c[3] != "1280" || c[4] != "720") continue;
    ++frames;
    EXPECT_LT(std::stod(c[12]), 200) << line;  // x-ppi
  }
  EXPECT_EQ(frames, static_cast<int>(d.launches.at(0).key_frames.size())) << list;
  const std::string html = slurp(res.html);
  EXPECT_NE(html.find("class=\"gallery gallery-1\""), std::string::npos);
}

namespace {
// The lines of Annex B's numbered block in the HTML, unescaped.
std::string annex_code(const std::string& html) {
  const size_t at = html.find("<pre class=\"code numbered\">");
  if (at == std::string::npos) return "";
  const std::string pre = html.substr(at, html.find("</pre>", at) - at);
  std::string out;
  for (size_t p = pre.find("<span class=\"line\">"); p != std::string::npos;
       p = pre.find("<span class=\"line\">", p + 1)) {
    const size_t b = p + std::string("<span class=\"line\">").size();
    std::string line = pre.substr(b, pre.find("</span>", b) - b);
    for (const auto& [esc, c] : std::vector<std::pair<std::string, std::string>>{
             {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}, {"&amp;", "&"}})
      for (size_t q = line.find(esc); q != std::string::npos; q = line.find(esc, q + c.size()))
        line.replace(q, esc.size(), c);
    out += line;
  }
  return out;
}
}  // namespace

// Annex B is the scene file as written (comments, the author's numbers), then the --set
// changes in the order given; a run file without the file's text falls back to the scene
// as run, and says so.
TEST(Reports, AnnexBIsTheSceneFileAsWritten) {
  const fs::path scene = fs::path(NETFALL_SOURCE_DIR) / "templates/scenes/cable_net_launch.toml";
  std::string file = slurp(scene);
  while (!file.empty() && (file.back() == '\n' || file.back() == ' ')) file.pop_back();
  Folder f(runs().net);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const std::string html = slurp(res.html);
  EXPECT_EQ(annex_code(html), file + "\n");
  EXPECT_EQ(html.find("1.0000000000000001e-05"), std::string::npos);
  const size_t changes = html.find("Changes made with --set, in the order applied");
  ASSERT_NE(changes, std::string::npos);
  const size_t a = html.find("--set phase.2.duration=0.3", changes),
               b = html.find("--set output.frame_rate=250", changes);
  EXPECT_NE(a, std::string::npos);
  EXPECT_NE(b, std::string::npos);
  EXPECT_LT(a, b);
  std::string text;
  ASSERT_EQ(shell("pdftotext -layout '" + res.pdf + "' -", &text), 0);
  EXPECT_NE(text.find("dt = 1e-5                    # [s]"), std::string::npos);
  EXPECT_NE(text.find("# The cable_net scene as a procedure"), std::string::npos);
  EXPECT_EQ(text.find("1.0000000000000001e-05"), std::string::npos);
  EXPECT_NE(text.find("--set output.frame_rate=250"), std::string::npos);

  // No --set: none.
  Folder g(runs().mini);
  const std::string plain_html = slurp(nf::write_reports(g.path().string(), {}).html);
  EXPECT_EQ(annex_code(plain_html),
            std::string(kMiniScene).substr(0, std::string(kMiniScene).find_last_not_of("\n ") + 1) + "\n");
  EXPECT_NE(plain_html.find("Changes made with --set: none."), std::string::npos);

  // A run file from before run.h5 kept the file's text: the scene as run, said to be so.
  if (shell("/usr/bin/python3 -c 'import h5py'") != 0) GTEST_SKIP() << "python3-h5py not installed";
  Folder h(runs().net);
  ASSERT_EQ(shell("/usr/bin/python3 -c \"import h5py; f = h5py.File('" + (h.path() / "run.h5").string() +
                  "', 'r+'); del f.attrs['scene_file_text']; del f.attrs['scene_overrides']\""),
            0);
  const std::string old_html = slurp(nf::write_reports(h.path().string(), {}).html);
  EXPECT_NE(old_html.find("re-serialised from the parsed file"), std::string::npos);
  EXPECT_NE(old_html.find("1.0000000000000001e-05"), std::string::npos);  // what the note warns of
  EXPECT_EQ(old_html.find("Changes made with --set"), std::string::npos);
}

// The HTML contents: one link per section and subsection, each to exactly one element.
TEST(Reports, HtmlContentsLinksResolve) {
  Folder f(runs().mini);
  const nf::ReportResult res = nf::write_reports(f.path().string(), {});
  const std::string html = slurp(res.html);
  const nf::report::Document doc = nf::report::make_document(nf::report::build_dossier(f.path().string(), {}));
  const std::string nav = html.substr(html.find("<nav"), html.find("</nav>") - html.find("<nav"));
  std::vector<std::string> hrefs;
  for (size_t p = nav.find("href=\"#"); p != std::string::npos; p = nav.find("href=\"#", p + 1))
    hrefs.push_back(nav.substr(p + 7, nav.find('"', p + 7) - p - 7));
  std::vector<std::string> ids;
  for (const TocEntry& e : toc_of(doc)) ids.push_back(e.id);
  EXPECT_EQ(hrefs, ids);
  for (const std::string& id : ids) {
    size_t n = 0;
    for (size_t p = html.find("id=\"" + id + "\""); p != std::string::npos; p = html.find("id=\"" + id + "\"", p + 1))
      ++n;
    EXPECT_EQ(n, 1u) << id;
  }
}
