// Every word of the dossier: the sections, their tables and figure captions, from the
// Dossier model. The writers only lay this out.
#include "document.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "figures.h"
#include "base/format.h"

namespace nf::report {

std::string escape_html(const std::string& t) {
  std::string o;
  o.reserve(t.size());
  for (char c : t) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string markup_html(const std::string& m) {
  std::string s = escape_html(m);
  static const std::regex bold(R"(\*\*(.+?)\*\*)");
  s = std::regex_replace(s, bold, "<b>$1</b>");
  static const std::regex sub(R"((^|[^A-Za-z0-9_])([A-Za-z])_([A-Za-z]{1,3})(?![A-Za-z0-9_]))");
  s = std::regex_replace(s, sub, "$1$2<sub>$3</sub>");
  return s;
}

int gallery_columns(const std::vector<FigureBlock>& figs) {
  if (figs.empty() || !(figs.front().width > 0)) return 1;
  return std::max(1, static_cast<int>(std::floor(1.0 / figs.front().width + 1e-9)));
}

namespace {

namespace fs = std::filesystem;

const char* kDash = "\u2014";

Cell c(const std::string& t, const std::string& cls = "") { return {t, cls, false}; }
Cell r(const std::string& t, const std::string& cls = "") { return {t, cls, true}; }
Cell n(const std::string& t) { return {t, "num", false}; }

const char* status_text(Status s) { return s == Status::kPass ? "PASS" : s == Status::kFail ? "FAIL" : "N.A."; }
const char* conforms_text(Status s) { return s == Status::kPass ? "yes" : s == Status::kFail ? "no" : "not checked"; }
const char* status_cls(Status s) { return s == Status::kPass ? "pass" : s == Status::kFail ? "fail" : "na"; }

struct Builder {
  Document doc;
  int n_fig = 0, n_tab = 0;
  Section* cur = nullptr;

  void section(const std::string& id, const std::string& number, const std::string& title) {
    doc.sections.push_back({id, number, title, {}});
    cur = &doc.sections.back();
  }
  void heading(const std::string& id, const std::string& number, const std::string& title) {
    Block b;
    b.kind = Block::Kind::kHeading;
    b.id = id;
    b.number = number;
    b.text = title;
    cur->blocks.push_back(b);
  }
  void para(const std::string& t) {
    Block b;
    b.kind = Block::Kind::kPara;
    b.text = t;
    cur->blocks.push_back(b);
  }
  void note(const std::string& t, const std::string& cls = "info") {
    Block b;
    b.kind = Block::Kind::kNote;
    b.text = t;
    b.cls = cls;
    cur->blocks.push_back(b);
  }
  void list(const std::vector<std::string>& items) {
    if (items.empty()) return;
    Block b;
    b.kind = Block::Kind::kList;
    b.items = items;
    cur->blocks.push_back(b);
  }
  void code(const std::string& t, const std::string& cls = "") {
    Block b;
    b.kind = Block::Kind::kCode;
    b.text = t;
    b.cls = cls;
    cur->blocks.push_back(b);
  }
  TableBlock& table(const std::string& caption, std::vector<std::string> head, std::vector<double> widths,
                    const std::string& cls = "data") {
    Block b;
    b.kind = Block::Kind::kTable;
    b.table.caption = caption;
    b.table.number = ++n_tab;
    b.table.head = std::move(head);
    b.table.widths = std::move(widths);
    b.table.cls = cls;
    cur->blocks.push_back(b);
    return cur->blocks.back().table;
  }
  void figure(const std::string& id, const std::string& caption, DrawFn f, double aspect, double width = 1.0) {
    Block b;
    b.kind = Block::Kind::kFigure;
    FigureBlock fb;
    fb.id = id;
    fb.caption = caption;
    fb.number = ++n_fig;
    fb.aspect = aspect;
    fb.width = width;
    fb.draw = std::move(f);
    b.figures.push_back(std::move(fb));
    cur->blocks.push_back(std::move(b));
  }
  void gallery(std::vector<FigureBlock> figs) {
    Block b;
    b.kind = Block::Kind::kGallery;
    for (FigureBlock& f : figs) f.number = ++n_fig;
    b.figures = std::move(figs);
    cur->blocks.push_back(std::move(b));
  }
};

std::string yes_no(std::optional<bool> b) { return !b ? kDash : *b ? "yes" : "no"; }

// How the reported forces were filtered: "CFC 60 (SAE J211-1)", or why they were not.
std::string force_channel(const Dossier& d) {
  char cfc[32];
  std::snprintf(cfc, sizeof cfc, "CFC %g", d.force_cfc > 0 ? d.force_cfc : d.etag.force_cfc);
  if (d.force_cfc > 0) return std::string(cfc) + " (SAE J211-1 / ISO 6487)";
  return "unfiltered (" + fmt::sig(d.force_rate, 3) + " Hz is too slow a rate for " + cfc + ")";
}

std::string launch_energy_line(const Dossier& d, const Launch& L) {
  const std::string level = L.level.empty() ? "MEL" : L.level;
  return fmt::kJ(L.energy_J, 1) + " at " + fmt::mps(L.speed) + ": " +
         energy_class_text(d.etag, L.energy_J / 1e3, level);
}

// The model sensitivity table (the study given with --sensitivity), or how to make one.
void sensitivity_table(Builder& B, const Dossier& d) {
  const auto& S = d.sensitivity;
  if (S.rows.empty()) {
    B.para(d.sensitivity_entries > 0
               ? "Model sensitivity: not given. The scene lists " + std::to_string(d.sensitivity_entries) +
                     " of its assumptions with an alternative ([[sensitivity]]); `netfall study sensitivity` runs them "
                     "and `netfall report --sensitivity FILE` puts here how much each moves the results."
               : "Model sensitivity: not given (the scene lists no [[sensitivity]] entry, so how much its assumptions "
                 "move the results is not shown).");
    return;
  }
  const study::SensitivityRow& base = S.rows.front();
  auto val = [](const study::SensitivityRow& r, const char* k) -> std::optional<double> {
    const auto it = r.values.find(k);
    if (it == r.values.end() || !std::isfinite(it->second)) return std::nullopt;
    return it->second;
  };
  // "3.40 m" for the base, "3.55 m (+0.15)" for the others.
  auto metres = [&](const study::SensitivityRow& r, const char* k) {
    const auto v = val(r, k);
    if (!v) return std::string(kDash);
    const auto b = val(base, k);
    if (&r == &base || !b) return fmt::m(*v, 2);
    char buf[32];
    std::snprintf(buf, sizeof buf, " (%+.2f)", *v - *b);
    return fmt::m(*v, 2) + buf;
  };
  auto share = [&](const study::SensitivityRow& r, const char* k) {
    const auto v = val(r, k), in = val(r, "energy_in_J");
    return v && in && *in > 0 ? fmt::kJ(*v, 0) + " (" + fmt::pct(*v / *in, 0) + ")" : std::string(kDash);
  };
  std::string over;
  for (const std::string& o : S.overrides) over += (over.empty() ? "" : ", ") + o;
  TableBlock& t = B.table(
      "Model sensitivity: the scene's assumptions run the other way, one at a time (the scene's own "
      "phases" +
          (over.empty() ? std::string() : ", with " + over) + "; first launch)",
      {"Case", "The scene assumes", "Max. elong.", "h_R", "Held", "Net plastic", "Devices", "Device elong.",
       "Post comp."},
      {1.8, 2.3, 1.3, 1.2, 0.8, 1.25, 1.25, 1.25, 1.2});
  for (const study::SensitivityRow& r : S.rows) {
    if (r.status != "completed") {
      t.rows.push_back({c(r.name, "strong"), c(r.basis),
                        c(r.status + (r.message.empty() ? "" : ": " + r.message), "fail"), c(kDash), c(kDash), c(kDash),
                        c(kDash), c(kDash), c(kDash)});
      continue;
    }
    const auto held = val(r, "held");
    const auto post = val(r, "post_compression_N");
    t.rows.push_back({c(r.name, "strong"), c(&r == &base ? "" : r.basis), n(metres(r, "elongation_m")),
                      n(metres(r, "residual_height_m")),
                      c(!held       ? kDash
                        : *held > 0 ? "yes"
                                    : "no",
                        held && *held > 0 ? "" : "fail"),
                      n(share(r, "net_plastic_J")), n(share(r, "brakes_J")), n(metres(r, "devices_m")),
                      n(post ? fmt::kN(*post) : kDash)});
  }
  B.para(
      "Each case is one run; a change of the order of the round-off spread (docs/accuracy.md: runs whose inputs "
      "differ in the last bits move the elongation by a few centimetres and the dissipators' elongations by up to "
      "0.3 m) says the result does not depend on that assumption. Study: " +
      fs::path(S.file).filename().string() + ".");
}

// Every cable's and every anchor's largest force in the launch, largest first: the forces a
// test reports in cables and anchors, whether or not a sensor is on them.
void element_tables(Builder& B, const Dossier& d, const Launch& L) {
  for (const char* group : {"cables", "anchors"}) {
    const bool anchors = std::string(group) == "anchors";
    std::vector<const ElementPeak*> rows;
    for (const ElementPeak& e : L.elements)
      if ((e.kind == "anchor") == anchors) rows.push_back(&e);
    if (rows.empty()) continue;
    const size_t shown = std::min<size_t>(rows.size(), 20);
    TableBlock& t = B.table(L.label + ": largest force in every " + (anchors ? "anchor" : "cable") + " (raw, at " +
                                fmt::sig(d.force_rate, 3) + " Hz, from the element forces)",
                            {anchors ? "Anchor" : "Cable", "Kind", "Peak force", "At t"}, {1.8, 1.6, 1.3, 1.3});
    for (size_t k = 0; k < shown; ++k) {
      const ElementPeak& e = *rows[k];
      std::string kind = e.kind;
      std::replace(kind.begin(), kind.end(), '_', ' ');
      t.rows.push_back({c(e.name, "strong"), c(kind), n(fmt::kN(e.peak_N, 2)), n(fmt::s(e.t_s))});
    }
    if (shown < rows.size())
      B.para("The " + std::to_string(rows.size() - shown) + " other " + group + " carry less than " +
             fmt::kN(rows[shown - 1]->peak_N, 2) + " (summary.json, element_peaks, has them all).");
  }
}

}  // namespace

Document make_document(const Dossier& d) {
  Builder B;
  Document& doc = B.doc;
  const Etag27& e = d.etag;
  const Verdict v = verdict(d);

  // Cover.
  doc.banner = "SIMULATION DOSSIER \u2014 NOT A CERTIFICATE";
  doc.title = "Rockfall protection kit: ETAG 27-style simulation dossier";
  doc.subtitle = d.scene_name + (d.scene_description.empty() ? "" : " \u2014 " + d.scene_description);
  doc.short_title = "netfall simulation dossier \u2014 " + d.scene_name;
  doc.disclaimer =
      "This document reports a **numerical simulation** made with netfall. It is **not a certificate**, not a European "
      "Technical Assessment and not the test report of an approved body: no kit was built or tested. It follows the "
      "structure of " +
      e.basis +
      " so that the computed behaviour can be compared with what a test would report. Every "
      "value is a result of the model described in Section 2 under the assumptions of Section 7.";
  doc.cover.push_back({"Scene", d.scene_name + (d.scene_path.empty() ? "" : " (" + d.scene_path + ")")});
  doc.cover.push_back({"Test", d.test_label});
  for (const Launch& L : d.launches) doc.cover.push_back({L.label, launch_energy_line(d, L)});
  doc.cover.push_back({"Run", d.status + ", " + fmt::s(d.simulated_s, 3) + " simulated in " + std::to_string(d.steps) +
                                  " steps; folder " + d.run_dir});
  doc.cover.push_back({"Program", "netfall " + d.program_version + " (source " + d.source_revision + ")"});
  doc.cover.push_back({"Basis document", e.basis + " (structure only; the simulation adds checks of its own)"});
  doc.cover.push_back({"Generated", d.generated_at});
  doc.verdict = v.line + " (Section 5)";
  doc.verdict_cls = v.level == Verdict::kPass ? "pass" : "fail";
  doc.footer = "netfall " + d.program_version + " (" + d.source_revision + "), dossier generated " + d.generated_at;

  // 1 Summary.
  B.section("summary", "1", "Summary");
  B.para("Simulated " + d.test_label + " of the kit '" + d.scene_name + "'. The run " +
         (d.status == "completed" ? std::string("completed all its phases") : "stopped early (" + d.status + ")") +
         "; " + doc.verdict + ".");
  if (d.status != "completed")
    B.note("**The run did not complete.** " + (d.message.empty() ? std::string("") : d.message + ". ") +
               "The dossier reports the frames and phases written up to the stop.",
           "fail");
  auto failed = [&](bool conditions) {
    std::vector<std::string> out;
    for (const Check& ch : d.checks)
      if (ch.status == Status::kFail && ch.condition == conditions)
        out.push_back("**" + ch.name + "** (" + ch.launch + "): " + ch.value + ", required " + ch.threshold);
    return out;
  };
  if (v.not_conforming > 0) {
    B.note("**Not a valid test of the kit:** these test conditions do not conform to " + e.basis +
               ", so the results below describe the simulated set-up, not an ETAG 27 test:",
           "fail");
    B.list(failed(true));
  }
  if (v.fail > 0) {
    B.note("Checks that fail:", "fail");
    B.list(failed(false));
  }
  if (!d.launches.empty()) {
    std::vector<std::string> head = {"Quantity"};
    std::vector<double> w = {2.2};
    for (const Launch& L : d.launches) head.push_back(L.label), w.push_back(1.4);
    TableBlock& t = B.table("Performance of the kit, per launch (ETAG 27 performance table, simulated)", head, w);
    auto row = [&](const std::string& q, auto f) {
      std::vector<Cell> cells = {r(q)};
      for (const Launch& L : d.launches) cells.push_back(f(L));
      t.rows.push_back(cells);
    };
    row("Launch energy, class", [&](const Launch& L) {
      return c(fmt::kJ(L.energy_J, 1) + ", " +
               energy_class_text(e, L.energy_J / 1e3, L.level.empty() ? "MEL" : L.level));
    });
    row("Impact speed", [&](const Launch& L) { return n(fmt::mps(L.speed)); });
    row("Maximum elongation (from the pre-test state)", [&](const Launch& L) { return n(fmt::m(L.max_deflection_m)); });
    row("Elongation during the launch", [&](const Launch& L) { return n(fmt::m(L.phase_max_deflection_m)); });
    row("Braking time", [&](const Launch& L) { return n(L.braking_time_s ? fmt::s(*L.braking_time_s) : kDash); });
    row("Nominal height h_N", [&](const Launch& L) { return n(L.h_nominal_m ? fmt::m(*L.h_nominal_m, 2) : kDash); });
    // A block that went through leaves no residual height to classify (ETAG 27).
    row("Residual height h_R (block in the net)", [&](const Launch& L) {
      if (L.fate == BlockFate::kPassedThrough) return n("not applicable: block passed through");
      if (L.fate == BlockFate::kStillMoving && L.h_residual_m)
        return n(fmt::m(*L.h_residual_m, 2) + " at the end of " + L.hold_name +
                 ", block still moving (not a residual state)");
      return n(L.h_residual_m ? fmt::m(*L.h_residual_m, 2) + " (" + fmt::pct(*L.h_ratio) + ")" : kDash);
    });
    row("Residual height category", [&](const Launch& L) {
      if (L.fate == BlockFate::kStillMoving) return c("not classified: block still moving");
      return c(L.category.empty() ? kDash : L.category, "strong");
    });
    row("Residual height after removal", [&](const Launch& L) {
      return n(L.h_removed_m ? fmt::m(*L.h_removed_m, 2) + " (" + fmt::pct(L.h_removed_ratio.value_or(0)) + ")"
                             : kDash);
    });
    row("Block stopped and held", [&](const Launch& L) {
      switch (L.fate) {
        case BlockFate::kHeld:
          return c(L.relaxed_hold ? "yes, after a relaxed hold (rebound not simulated: Section 5)" : "yes", "pass");
        case BlockFate::kPassedThrough:
          return c("no: passed through", "fail");
        case BlockFate::kStillMoving:
          return c("no: " + fmt::mps(*L.boulder_speed_end) + " at the end of " + L.hold_name, "fail");
        case BlockFate::kUnknown:
          break;
      }
      return c(kDash);
    });
    row("Largest force at a measuring point", [&](const Launch& L) {
      const SensorPeak* best = nullptr;
      for (const SensorPeak& p : L.sensors)
        if (!best || p.peak_N > best->peak_N) best = &p;
      return c(best ? fmt::kN(best->peak_N) + " (" + best->name + ")" : kDash);
    });
    for (const bool anchors : {false, true})
      row(anchors ? "Largest anchor force (element forces)" : "Largest cable force (element forces)",
          [&](const Launch& L) {
            for (const ElementPeak& e : L.elements)  // largest first
              if ((e.kind == "anchor") == anchors) return c(fmt::kN(e.peak_N) + " (" + e.name + ")");
            return c(kDash);
          });
    row("Brake stroke used (largest)", [&](const Launch& L) {
      double u = -1;
      for (const DeviceResult& dv : L.devices)
        if (dv.stroke_used) u = std::max(u, *dv.stroke_used);
      return n(u >= 0 ? fmt::pct(u) : kDash);
    });
    row("Post compression P/P_cr (largest)", [&](const Launch& L) {
      double u = -1;
      for (const PostResult& p : L.posts) u = std::max(u, p.utilisation);
      return n(u >= 0 ? fmt::pct(u) : kDash);
    });
    row("Peak ring perimeter tension / ultimate", [&](const Launch& L) {
      if (!L.ring_peak_N) return n(kDash);
      return n(L.ring_ultimate_N ? fmt::pct(*L.ring_peak_N / *L.ring_ultimate_N) + ", " +
                                       std::to_string(L.rings_broken_launch.value_or(0)) + " torn"
                                 : fmt::kN(*L.ring_peak_N));
    });
  }
  if (!d.warnings.empty()) {
    B.note("The solver reported these warnings:", "warn");
    B.list(d.warnings);
  }
  if (!d.notes.empty()) {
    B.note("Remarks of the dossier writer:", "warn");
    B.list(d.notes);
  }

  // 2 Kit description.
  B.section("kit", "2", "Kit description");
  B.para("The kit as simulated: its components as the run built them, its set-up from the scene stored in run.h5" +
         (d.scene_path.empty() ? std::string(".") : " (" + d.scene_path + ").") +
         (d.scene_description.empty() ? "" : " Scene description: \"" + d.scene_description + "\"."));
  if (d.model_counts.is_object() && !d.model_counts.empty()) {
    std::string s = "Model size:";
    bool first = true;
    for (auto it = d.model_counts.begin(); it != d.model_counts.end(); ++it)
      if (it->is_number())
        s += std::string(first ? " " : ", ") + std::to_string(it->get<long long>()) + " " + it.key(), first = false;
    B.para(s + ".");
  }
  if (d.kit.components.empty()) {
    B.note(
        "summary.json lists no components (its \"kit\" rows are missing: the run was written by an older "
        "netfall): the components are not listed.",
        "warn");
  } else {
    TableBlock& t = B.table("Components of the kit (as built from the scene)",
                            {"Component", "Name", "Quantity", "Specification"}, {1.5, 1.2, 0.9, 5.0});
    for (const Component& k : d.kit.components)
      t.rows.push_back({r(k.kind, "strong"), c(k.name), c(k.quantity), r(k.spec)});
  }
  if (!d.kit.sensors.empty()) {
    TableBlock& s = B.table("Measuring points (force sensors)", {"Sensor", "On", "Measures"}, {1.5, 2.5, 2.5});
    for (const SensorInfo& si : d.kit.sensors) s.rows.push_back({c(si.name, "strong"), c(si.on), c(si.what)});
  }
  if (!d.kit.parsed) {
    B.note("The scene text could not be read (" + d.kit.parse_error + "): the test set-up is not described.", "warn");
  } else {
    if (!d.kit.other.empty())
      B.para("Scene tables this dossier does not describe: " + fmt::names(d.kit.other, d.kit.other.size()) + ".");
    B.para("**Heights.** " + d.kit.measures);
    B.para("**Contact.** " + d.kit.contact + ".");
  }
  B.figure("fig-kit",
           "The kit as simulated, in its pre-test configuration (frame " + std::to_string(d.hist.ref_frame) +
               "): front view along the impact direction and side view. Cables dark blue, ring nets teal, energy "
               "dissipating devices orange, posts black, anchors as triangles.",
           drawing_kit(d), kit_aspect(d));

  // 3 Test conditions.
  B.section("conditions", "3", "Test conditions");
  B.para("Test: " + d.test_label + " (" + d.test_source + "). Procedure: " + d.kit.protocol + ".");
  if (!d.blocks.empty()) {
    TableBlock& t = B.table("Blocks", {"Block", "Shape", "Size", "Mass", "Volume", "Density", "Smallest size / mesh"},
                            {1.0, 1.6, 1.4, 1.0, 1.0, 1.3, 1.6});
    for (const BlockInfo& b : d.blocks) {
      std::string shape = b.shape == "etag" ? "ETAG polyhedron" : "sphere";
      std::string size = b.shape == "etag" ? "L_ext = " + fmt::m(b.edge.value_or(0), 2) + ", bevel " +
                                                 fmt::fixed(b.bevel.value_or(0), 2)
                                           : "r = " + fmt::m(b.radius.value_or(0), 2);
      std::string dens = kDash, dcls;
      if (b.density) {
        const bool ok = *b.density >= e.density_min && *b.density <= e.density_max;
        dens = fmt::fixed(*b.density, 0) + " kg/m\u00b3" +
               (ok ? "" : " (ETAG: " + fmt::fixed(e.density_min, 0) + "\u2013" + fmt::fixed(e.density_max, 0) + ")");
        dcls = ok ? "" : "warn";
      }
      std::string ratio = kDash, rcls;
      if (b.min_size_m && d.kit.ring_opening_m) {
        const double q = *b.min_size_m / *d.kit.ring_opening_m;
        const bool ok = q >= e.block_over_mesh;
        ratio = fmt::fixed(q, 2) + " (ETAG \u2265 " + fmt::fixed(e.block_over_mesh, 0) + ")";
        rcls = ok ? "" : "warn";
      }
      t.rows.push_back({c(b.name, "strong"), c(shape), r(size), n(fmt::kg(b.mass)),
                        n(b.volume_m3 ? fmt::sig(*b.volume_m3, 3) + " m\u00b3" : kDash), c(dens, dcls),
                        c(ratio, rcls)});
    }
    if (!d.kit.ring_opening_m)
      B.para(
          "The mesh opening is the ring diameter of a ring net; this scene has none, so the block size is not compared "
          "with it.");
  }
  if (!d.launches.empty()) {
    TableBlock& t =
        B.table("Launches (translational energy E = m v\u00b2/2)",
                {"Launch", "Phase", "Block", "Speed", "Energy", "Energy class", "Impact point", "Direction"},
                {1.2, 0.9, 0.8, 0.9, 0.9, 1.9, 1.5, 1.4});
    for (const Launch& L : d.launches) {
      const V3& p = L.impact_point;
      const V3& dv = L.spec.direction;
      t.rows.push_back({c(L.label, "strong"), c(L.impact_name), c(L.block.name), n(fmt::mps(L.speed)),
                        n(fmt::kJ(L.energy_J, 2)),
                        c(energy_class_text(e, L.energy_J / 1e3, L.level.empty() ? "MEL" : L.level)),
                        c(fmt::vec(p[0], p[1], p[2]) + " m" + (L.spec.has_target ? " (target)" : " (launch position)")),
                        c(fmt::vec(dv[0], dv[1], dv[2], 3))});
    }
    for (const Launch& L : d.launches) {
      std::string s = L.label + ": ";
      if (L.energy_ledger_J)
        s += "the run's energy ledger gives " + fmt::kJ(*L.energy_ledger_J, 2) + " (" +
             fmt::mps(L.speed_ledger.value_or(0)) + ") for the block's kinetic energy at launch";
      else
        s += "the run's ledger gives no launch energy";
      s += L.energy_scene_J ? ", the scene text " + fmt::kJ(*L.energy_scene_J, 2) + "." : ".";
      if (!L.energy_note.empty()) s += " " + L.energy_note;
      B.para(s);
    }
  }
  {
    // The test conditions are checks (Section 5): a non-conforming one makes the run no
    // valid test.
    TableBlock& tc = B.table("Test conditions against " + e.basis, {"Condition", "Of", e.basis, "This run", "Conforms"},
                             {1.7, 1.0, 2.0, 2.6, 0.9});
    for (const Check& ch : d.checks)
      if (ch.condition)
        tc.rows.push_back({c(ch.name), c(ch.launch), r(ch.threshold), r(ch.value),
                           c(conforms_text(ch.status), status_cls(ch.status))});
  }
  {
    TableBlock& t = B.table("Simulation settings", {"Setting", "Value"}, {2.0, 5.0}, "kv");
    // Equilibria relaxed on their own step: a static state does not depend on it.
    double lo = 0, hi = 0, ratio = 0;
    for (const PhaseRow& p : d.phases)
      if (p.step_ratio && p.dt_s && p.dt_max_s) {
        lo = lo > 0 ? std::min(lo, *p.dt_s) : *p.dt_s;
        hi = std::max(hi, *p.dt_max_s);
        ratio = *p.step_ratio;
      }
    t.rows.push_back({c("Time step dt"),
                      n(fmt::sig(d.dt, 3) + " s" +
                        (d.dt_critical ? " (estimated critical step " + fmt::sig(*d.dt_critical, 3) + " s)" : "") +
                        (lo > 0 ? "; impact and dynamic phases" : ""))});
    if (lo > 0)
      t.rows.push_back(
          {c("Equilibria (dynamic relaxation)"),
           c("On their own step, " + fmt::sig(lo, 3) + "–" + fmt::sig(hi, 3) + " s (" + fmt::sig(ratio, 2) +
             " of the critical step estimated in their state), with fictitious inertia for the posts and a "
             "block at rest in the net; the static state they reach does not depend on either")});
    t.rows.push_back({c("Output rates"),
                      n("frames " + fmt::sig(d.frame_rate, 3) + " Hz, sensors " + fmt::sig(d.force_rate, 3) + " Hz")});
    std::string eff;
    for (size_t i = 0; i < d.effects.size(); ++i) eff += (i ? ", " : "") + d.effects[i];
    t.rows.push_back({c("Effects simulated"), c(eff.empty() ? kDash : eff)});
    t.rows.push_back({c("Gravity"), n(fmt::vec(d.gravity[0], d.gravity[1], d.gravity[2]) + " m/s\u00b2")});
    t.rows.push_back(
        {c("Impact direction of the measures"),
         n(fmt::vec(d.direction[0], d.direction[1], d.direction[2], 3) + " (" + d.direction_source + ")")});
    t.rows.push_back({c("Steps, simulated time"), n(std::to_string(d.steps) + " steps, " + fmt::s(d.simulated_s, 3))});
    t.rows.push_back({c("Wall time"), n(fmt::s(d.wall_s, 1) + " (time factor " + fmt::sig(d.time_factor, 3) + ")")});
  }

  // 4 Results per launch.
  B.section("results", "4", "Results per launch");
  if (d.launches.empty()) B.note("The run has no impact phase: there is no launch to report.", "warn");
  int li = 0;
  for (const Launch& L : d.launches) {
    ++li;
    const std::string num = "4." + std::to_string(li);
    B.heading("launch-" + std::to_string(L.number), num, L.label);
    B.para(L.label + ": " + launch_energy_line(d, L) + ". Phases: " + L.impact_name +
           (L.hold != L.impact ? " (impact), " + L.hold_name + " (hold, block in the net)" : " (impact)") +
           (L.removal >= 0 ? ", " + L.removal_name + " (block removed)" : "") + "; launch at t = " + fmt::s(L.t_start) +
           ".");
    TableBlock& t = B.table(L.label + ": results", {"Quantity", "Value", "Remark"}, {2.4, 1.6, 3.2});
    auto opt_s = [&](const Opt& v) { return v ? fmt::s(*v) : std::string(kDash); };
    t.rows.push_back({c("First contact"), n(opt_s(L.first_contact_s)), c("run time")});
    t.rows.push_back(
        {c("Braking time"), n(opt_s(L.braking_time_s)), c("first contact to the block's first stop along the impact")});
    t.rows.push_back({c("Maximum elongation"), n(fmt::m(L.max_deflection_m)),
                      c("largest node displacement along the impact, from the pre-test state")});
    t.rows.push_back({c("Elongation during the launch"), n(fmt::m(L.phase_max_deflection_m)),
                      c("from the state before this launch")});
    t.rows.push_back(
        {c("Block travel after first contact"), n(L.travel_m ? fmt::m(*L.travel_m) : kDash), c("along the impact")});
    t.rows.push_back({c("Residual deflection"), n(fmt::m(L.residual_deflection_m)), c("at the end of " + L.hold_name)});
    t.rows.push_back(
        {r("Nominal height h_N"), n(L.h_nominal_m ? fmt::m(*L.h_nominal_m) : kDash), c("before the first launch")});
    t.rows.push_back({r("Smallest height during the impact"),
                      n(L.h_min_m ? fmt::m(*L.h_min_m) + " (" + fmt::pct(L.h_min_ratio.value_or(0)) + ")" : kDash),
                      c(L.impact_name)});
    t.rows.push_back(
        {r("Residual height h_R, block in the net"),
         n(L.h_residual_m ? fmt::m(*L.h_residual_m) + " (" + fmt::pct(L.h_ratio.value_or(0)) + ")" : kDash),
         c(L.category.empty() ? "end of " + L.hold_name : "category " + L.category + ", end of " + L.hold_name)});
    t.rows.push_back(
        {r("Residual height h_R, block removed"),
         n(L.h_removed_m ? fmt::m(*L.h_removed_m) + " (" + fmt::pct(L.h_removed_ratio.value_or(0)) + ")" : kDash),
         c(L.removal >= 0 ? "end of " + L.removal_name : "no removal phase")});
    t.rows.push_back({c("Block speed at the end"), n(L.boulder_speed_end ? fmt::mps(*L.boulder_speed_end) : kDash),
                      c("stopped: " + yes_no(L.stopped) + ", through the net: " + yes_no(L.passed))});
    if (!L.sensors.empty()) {
      const std::string channel = force_channel(d);
      TableBlock& s = B.table(L.label + ": peak forces at the measuring points (" + channel + "; raw: the " +
                                  fmt::sig(d.force_rate, 3) + " Hz series in run.h5)",
                              {"Sensor", "Peak force", "At t", "Raw peak"}, {2.0, 1.4, 1.4, 1.4});
      for (const SensorPeak& p : L.sensors)
        s.rows.push_back({c(p.name, "strong"), n(fmt::kN(p.peak_N, 2)),
                          n(std::isfinite(p.t_peak_s) ? fmt::s(p.t_peak_s) : kDash), n(fmt::kN(p.peak_raw_N, 2))});
    }
    element_tables(B, d, L);
    if (!L.devices.empty()) {
      TableBlock& s =
          B.table(L.label + ": energy dissipating devices (state at the end of " + L.hold_name + ")",
                  {"Device", "Elongation this launch", "Cumulative", "Stroke", "Stroke used", "Dissipated", "State"},
                  {1.5, 1.3, 1.1, 1.0, 1.0, 1.1, 1.0});
      for (const DeviceResult& dv : L.devices) {
        const bool end = dv.stroke_used && *dv.stroke_used >= 1;
        s.rows.push_back({c(dv.name, "strong"), n(fmt::m(dv.phase_elongation_m)), n(fmt::m(dv.elongation_m)),
                          n(dv.stroke_m ? fmt::m(*dv.stroke_m, 2) : "unlimited"),
                          n(dv.stroke_used ? fmt::pct(*dv.stroke_used) : kDash), n(fmt::kJ(dv.dissipated_J, 2)),
                          c(dv.broken ? "broken"
                            : end     ? "end of stroke"
                                      : "working",
                            dv.broken || end ? "fail" : "")});
      }
    }
    if (L.energy_in_J > 0) {
      TableBlock& s = B.table(L.label + ": where the energy went, from before the impact to the end of " +
                                  (L.hold >= 0 ? L.hold_name : L.impact_name) + " (" + fmt::kJ(L.energy_in_J, 1) +
                                  " brought in: the launch and the fall under gravity)",
                              {"Where", "Energy", "Share"}, {4.0, 1.4, 1.2});
      for (const EnergyShare& e : L.energy_split) {
        if (e.group == "dissipators" && std::fabs(e.J) < 0.5) continue;  // devices that did not work
        s.rows.push_back({c(e.what, e.group == "dissipators" ? "" : "strong"), n(fmt::kJ(e.J, 1)),
                          n(fmt::pct(e.J / L.energy_in_J))});
      }
      double devices = 0;
      for (const EnergyShare& e : L.energy_split)
        if (e.group == "dissipators") devices += e.J;
      s.rows.push_back({c("all dissipators", "strong"), n(fmt::kJ(devices, 1)), n(fmt::pct(devices / L.energy_in_J))});
    }
    if (!L.posts.empty()) {
      TableBlock& s =
          B.table(L.label + ": posts", {"Post", "Largest compression", "P_cr (Euler)", "P/P_cr", "Buckling"},
                  {1.4, 1.5, 1.5, 1.1, 1.0});
      for (const PostResult& p : L.posts)
        s.rows.push_back({c(p.name, "strong"), n(fmt::kN(p.max_compression_N)), n(fmt::kN(p.P_cr_N)),
                          n(fmt::pct(p.utilisation)), c(p.buckling ? "yes" : "no", p.buckling ? "fail" : "")});
    }
    if (L.ring_peak_N)
      B.para("Ring net: peak ring perimeter tension " + fmt::kN(*L.ring_peak_N, 2) +
             (L.ring_ultimate_N ? " against an ultimate ring tension of " + fmt::kN(*L.ring_ultimate_N, 1) + " (" +
                                      fmt::pct(*L.ring_peak_N / *L.ring_ultimate_N) + ")"
                                : std::string(" (no finite ultimate tension)")) +
             "; " + std::to_string(L.rings_broken_launch.value_or(0)) + " rings torn during this launch, " +
             std::to_string(L.rings_broken.value_or(0)) + " in all.");
    std::string off;
    for (const KeyFrame& kf : L.key_frames)
      if (kf.t > L.window_t1 + 1e-12 || kf.t < L.window_t0 - 1e-12)
        off += (off.empty() ? "" : "; ") + kf.what + " at t = " + fmt::s(kf.t) + ", elongation " +
               fmt::m(d.hist.elongation[kf.frame]);
    B.figure("fig-elong-" + std::to_string(L.number),
             L.label +
                 ": elongation (largest node displacement along the impact, from the pre-test state) against time, "
                 "key frames marked" +
                 (off.empty() ? std::string(".") : " (beyond the time window: " + off + ")."),
             chart_elongation(d, &L), 0.45);
    const int ns = static_cast<int>(d.sensors.size());
    for (int first = 0; first < ns; first += 6) {
      const int count = std::min(6, ns - first);
      B.figure("fig-tension-" + std::to_string(L.number) + "-" + std::to_string(first),
               L.label + ": force against time at the measuring points" +
                   (ns > 6 ? " (" + std::to_string(first + 1) + "\u2013" + std::to_string(first + count) + " of " +
                                 std::to_string(ns) + ")"
                           : "") +
                   ", sampled at " + fmt::sig(d.force_rate, 3) + " Hz, " + force_channel(d) + ".",
               chart_sensors(d, L, first, count), 0.45);
    }
    if (ns == 0) B.para("The scene defines no force sensor: no force-time curve.");
  }
  if (!d.launches.empty()) {
    const std::string num = "4." + std::to_string(li + 1);
    B.heading("all-launches", num, "All launches");
    B.figure("fig-elong-run", "Elongation against time over the whole run; dashed lines mark the phase boundaries.",
             chart_elongation(d, nullptr), 0.45);
    bool heights = false;
    for (const Launch& L : d.launches) heights = heights || L.h_ratio.has_value();
    if (heights)
      B.figure(
          "fig-heights",
          "Residual height h_R / h_N per launch (block in the net, and after its removal) against the category limits" +
              std::string(d.test == "SEL" ? " and the SEL launch 1 limit." : "."),
          chart_residual_heights(d), 0.5);
    else
      B.para("Residual height against the category limits: not drawn, the scene defines no heights ([measures]).");
    if (!d.geo.devices.empty() || (!d.launches.empty() && !d.launches.back().devices.empty()))
      B.figure(
          "fig-devices",
          "Energy dissipating devices where they are on the barrier (front view), with their elongation at the end of "
          "the run and the share of the stroke used (green < 50 %, amber < 90 %, red from 90 % or broken).",
          drawing_devices(d), devices_aspect(d));
    else
      B.para("Dissipator elongations: the scene has no energy dissipating device.");
    bool posts = false;
    for (const Launch& L : d.launches) posts = posts || !L.posts.empty();
    if (posts)
      B.figure("fig-posts", "Largest axial compression of each post per launch, as a share of its Euler load P_cr.",
               chart_posts(d), 0.5);
    else
      B.para("Post compression against P_cr: the scene has no post.");
    bool split = false;
    for (const Launch& L : d.launches) split = split || L.energy_in_J > 0;
    if (split)
      B.figure(
          "fig-energy-split",
          "Where the energy of each launch went, as shares of what it brought in (the launch and the fall under "
          "gravity), from before the impact to the end of the hold: the net's plasticity, the dissipators, friction, "
          "damping during the impact, the rebound and vibration the hold's relaxation removed, and what is still "
          "stored "
          "(with the balance error). The tables of Section 4 give each dissipator.",
          chart_energy_split(d), 0.35);
    B.figure("fig-ledger",
             "Energy ledger at the end of each phase (summary.json): the run file does not store the ledger per frame, "
             "so this chart joins the per-phase end values.",
             chart_energy_phases(d), 0.5);
    B.figure(
        "fig-kinetic",
        "Kinetic energy over time computed from the frames (finite differences of the positions between consecutive "
        "frames; translational for the blocks).",
        chart_kinetic(d), 0.45);
  }

  // 5 Checks.
  B.section("checks", "5", "Checks");
  B.para(
      "First the test conditions (Section 3: does the run test what " + e.basis +
      " tests?), then each check of the kit with its value, threshold and margin (positive: on the safe side). "
      "PASS and FAIL compare the simulated value with the threshold; N.A. means the scene lacks what the check needs "
      "(the note says what). The verdict is FAIL when a check fails, NOT A VALID TEST when every check passes but a "
      "test condition does not conform, PASS otherwise. Thresholds come from the ETAG 27 table in "
      "templates/dossier/etag27.json; the energy balance limit, the stopped speed and the impact point's tolerance are "
      "the project's own. " +
      doc.verdict + ".");
  {
    TableBlock& t = B.table("Checks", {"#", "Check", "Launch", "Value", "Threshold", "Margin", "Result"},
                            {0.35, 1.9, 1.15, 2.6, 1.9, 1.25, 0.8}, "checks");
    int k = 0;
    for (const Check& ch : d.checks)
      t.rows.push_back({n(std::to_string(++k)), r(ch.name, "strong"), c(ch.launch), r(ch.value), r(ch.threshold),
                        n(ch.margin),
                        c(ch.condition ? conforms_text(ch.status) : status_text(ch.status), status_cls(ch.status))});
    std::vector<std::string> notes;
    k = 0;
    for (const Check& ch : d.checks) {
      ++k;
      if (!ch.note.empty())
        notes.push_back(std::to_string(k) + ". " + ch.name + " (" + ch.launch + "): " + ch.note + ".");
    }
    B.para("Notes to the checks:");
    B.list(notes);
  }

  // 6 Key frames.
  B.section("keyframes", "6", "Key frames");
  B.para(
      "For each launch: the first contact of the block with the kit, the maximum elongation and the residual state "
      "(end of the hold, block in the net). The schematic side views are drawn by the dossier writer from the node "
      "positions in run.h5; rendered frames come from the viz layer (netfall render).");
  if (d.rendered.empty())
    B.note(
        "No rendered frames: none were rendered for this run (netfall certify renders the key frames into "
        "DIR/key_frames/, netfall render DIR a series into DIR/frames/; the dossier embeds a key frame's own image "
        "only).",
        "info");
  int kli = 0;
  for (const Launch& L : d.launches) {
    ++kli;
    B.heading("keyframes-" + std::to_string(L.number), "6." + std::to_string(kli), L.label);
    TableBlock& t = B.table(L.label + ": key frames", {"Key frame", "Frame", "Time", "Elongation", "Rendered image"},
                            {1.6, 0.8, 1.0, 1.1, 2.4});
    for (const KeyFrame& kf : L.key_frames)
      t.rows.push_back({c(kf.what, "strong"), n(std::to_string(kf.frame)), n(fmt::s(kf.t)),
                        n(fmt::m(d.hist.elongation[kf.frame])),
                        c(kf.image.empty() ? "not rendered at this frame"
                                           : std::filesystem::path(kf.image).parent_path().filename().string() + "/" +
                                                 std::filesystem::path(kf.image).filename().string())});
    if (L.key_frames.empty()) B.para("No frame of this launch was written.");
    std::vector<FigureBlock> imgs;
    for (const KeyFrame& kf : L.key_frames) {
      if (kf.image.empty()) continue;
      FigureBlock f;
      f.caption = L.label + ", " + kf.what + " (t = " + fmt::s(kf.t) + ")";
      f.image_path = kf.image;
      f.aspect = 0.5625;
      f.width = 1.0;  // full width: the colour bar's numbers are read at 100 %
      imgs.push_back(f);
    }
    if (!imgs.empty()) B.gallery(imgs);
    if (!L.key_frames.empty())
      B.figure("fig-kf-" + std::to_string(L.number),
               L.label + ": side views at the key frames (grey: pre-test state; block outline in brown).",
               drawing_key_frames(d, L), key_frames_aspect(d, L));
  }
  // Rendered frames not tied to any key frame.
  {
    std::vector<FigureBlock> rest;
    for (const std::string& p : d.rendered) {
      bool used = false;
      for (const Launch& L : d.launches)
        for (const KeyFrame& kf : L.key_frames) used = used || kf.image == p;
      if (used || rest.size() >= 6) continue;
      FigureBlock f;
      f.caption = "Rendered frame " + std::filesystem::path(p).filename().string();
      f.image_path = p;
      f.width = 1.0 / 3.0;
      rest.push_back(f);
    }
    if (!rest.empty() && d.launches.empty()) B.gallery(rest);
  }

  // 7 Assumptions.
  B.section("assumptions", "7", "Assumptions and limitations");
  std::vector<std::string> a;
  a.push_back(
      "This is a simulation dossier, not a certificate: the kit's behaviour is computed by netfall's explicit "
      "solver from the scene data; no physical test was made. Component laws and their parameters are the scene's "
      "(built-in ring types are calibrated assumptions: docs/models/ring_net.md).");
  a.push_back(
      "The components are described as the run built them (summary.json); the test set-up and the launch data "
      "come from the scene text as run (with its --set overrides), stored in run.h5. The launch energy is "
      "cross-checked against the run's energy ledger (energy brought by the launch less the potential energy of "
      "placing the block), and the ledger value is used when they differ by more than 2 %.");
  if (!d.kit.variants.empty()) {
    std::string v;
    for (const Kit::Variant& k : d.kit.variants) {
      std::string others;
      for (const std::string& o : k.values)
        if (o != k.value) others += (others.empty() ? "" : ", ") + o;
      v += (v.empty() ? "" : "; ") + k.name + " = " + k.value +
           (others.empty() ? "" : " (the scene also offers " + others + ")");
    }
    a.push_back(
        "Model choices the scene leaves open and this run made ([variants], a different choice is run with --set "
        "variants.NAME=VALUE): " +
        v + ". The project's docs/validation.md compares them on the reference barriers.");
  }
  a.push_back(
      "Launch energy is translational, E = m v\u00b2/2, as in ETAG 27; a block's rotation at launch is not counted. "
      "Energy classes are looked up in the table of templates/dossier/etag27.json (" +
      d.etag.table_source + ").");
  a.push_back(
      "Maximum elongation is the largest displacement of any node along the impact direction (" + d.direction_source +
      ") from the pre-test configuration (the barrier before its first launch), sampled at the frames (" +
      fmt::sig(d.frame_rate, 3) +
      " Hz); ETAG 27 measures it parallel to the slope, which is the same when the impact "
      "direction is parallel to the slope. The elongation during a launch is measured from the state before it.");
  a.push_back("Heights: " + d.kit.measures +
              " h_R is taken at the end of the hold phase with the block in the net, "
              "and after its removal where the protocol removes it.");
  a.push_back(
      "The braking time runs from the first contact to the block's first stop along the impact direction. A block "
      "counts as stopped when its speed at the end of the hold is below " +
      fmt::mps(d.etag.stopped_speed, 1) + " and it is not through the net.");
  a.push_back(
      "On an inclined site ETAG 27 requires that the block does not touch the ground before the maximum elongation; "
      "the dossier does not check this.");
  a.push_back(
      "The energy ledger over time: run.h5 does not store the ledger per frame, so the ledger chart joins the "
      "per-phase end values of summary.json; the kinetic energies over time are computed from the frame positions "
      "by finite differences (averaged over 1/frame rate, translational for the blocks).");
  a.push_back(
      "Force-time curves are the sensor series at " + fmt::sig(d.force_rate, 3) + " Hz, " + force_channel(d) +
      ", as test laboratories report forces (the raw series stay in run.h5 and their peaks are given beside the "
      "filtered ones: a gap between the two is force the channel does not pass, such as a slack cable snapping taut), "
      "drawn with at most a few hundred points per curve (each interval's minimum and maximum kept, so peaks "
      "survive); the peaks in the tables come from the full series.");
  a.push_back(
      "Cables and shackles have no rupture model in the solver; the rupture check covers the components that have "
      "one (energy dissipating devices, clips). Forces on the foundations are those of the sensors the scene defines.");
  a.push_back("The energy balance criterion (" + fmt::pct(d.etag.balance_max_rel, 1) +
              ") and the extra checks (brake stroke, "
              "post buckling, ring tension) are the simulation's own additions to the guideline.");
  B.list(a);
  sensitivity_table(B, d);

  // Annex A: provenance and phase ledger.
  B.section("annex-run", "A", "Annex A: run provenance and phase ledger");
  {
    TableBlock& t = B.table("Provenance", {"Item", "Value"}, {1.6, 5.4}, "kv");
    t.rows.push_back({c("Run folder"), c(d.run_dir)});
    for (const auto& in : d.inputs)
      t.rows.push_back({c("File read"), c(in[0] + ", " + in[1] + " bytes, modified " + in[2])});
    t.rows.push_back({c("Scene file"), c(d.scene_path.empty() ? kDash : d.scene_path)});
    t.rows.push_back({c("Program"), c("netfall " + d.program_version + ", source revision " + d.source_revision)});
    t.rows.push_back({c("Run status"), c(d.status + (d.message.empty() ? "" : ": " + d.message))});
    t.rows.push_back({c("Dossier generated"), c(d.generated_at)});
  }
  {
    TableBlock& t =
        B.table("Phases", {"Phase", "Type", "Start", "End", "Steps", "Max deflection", "h_R / h_N", "Balance error"},
                {1.3, 1.0, 0.8, 0.8, 0.9, 1.1, 0.9, 1.0});
    for (const PhaseRow& p : d.phases)
      t.rows.push_back({c(p.name, "strong"), c(p.type), n(fmt::s(p.t_start)), n(fmt::s(p.t_end)),
                        n(std::to_string(p.steps)), n(p.max_deflection_m ? fmt::m(*p.max_deflection_m) : kDash),
                        n(p.residual_ratio ? fmt::pct(*p.residual_ratio) : kDash),
                        n(p.balance_error_rel ? fmt::pct(std::fabs(*p.balance_error_rel), 4) : kDash)});
  }
  {
    static const std::vector<std::pair<std::string, std::string>> terms = {
        {"kinetic_J", "Kinetic"}, {"elastic_J", "Elastic"},         {"gravitational_J", "Gravit."},
        {"brakes_J", "Brakes"},   {"net_plastic_J", "Net plastic"}, {"friction_J", "Friction"},
        {"damping_J", "Damping"}, {"external_J", "External"}};
    std::vector<std::string> head = {"Phase"};
    std::vector<double> w = {1.3};
    for (const auto& [k, v] : terms) head.push_back(v), w.push_back(0.9);
    TableBlock& t = B.table(
        "Energy ledger at the phase ends [kJ] (friction includes sliding friction and contact damping)", head, w);
    auto val = [](const std::map<std::string, double>& m, const std::string& k) {
      auto it = m.find(k);
      double v = it == m.end() ? 0 : it->second;
      if (k == "friction_J") {
        for (const char* x : {"sliding_friction_J", "contact_damping_J"})
          if (auto j = m.find(x); j != m.end()) v += j->second;
      }
      return v;
    };
    for (const PhaseRow& p : d.phases) {
      std::vector<Cell> row = {c(p.name, "strong")};
      for (const auto& [k, v] : terms) row.push_back(n(fmt::fixed(val(p.energy, k) / 1e3, 3)));
      t.rows.push_back(row);
    }
    B.para(
        "External is the energy the procedure brought in (launches) or took out (removals); the barrier's balance "
        "excludes it. Gravitational is the potential energy relative to the start of the run.");
  }

  // Annex B: the scene file as its author wrote it, then what changed it for this run.
  B.section("annex-scene", "B", "Annex B: scene file");
  if (!d.scene_file_text.empty()) {
    B.para("The scene file " + (d.scene_path.empty() ? std::string() : d.scene_path + " ") +
           "as written, read when the run started (line numbers as in the messages of netfall check):");
    B.code(d.scene_file_text, "numbered");
    if (!d.scene_overrides_known) {
      B.para(
          "Changes made with --set: not recorded in this run file (made by an older netfall); the scene as run, "
          "with them, is run.h5's scene_text attribute.");
    } else if (d.scene_overrides.empty()) {
      B.para("Changes made with --set: none.");
    } else {
      B.para(
          "Changes made with --set, in the order applied (netfall certify adds its own: it sets test.protocol and "
          "removes the file's [[phase]] list):");
      std::string lines;
      for (const std::string& o : d.scene_overrides) lines += o + "\n";
      B.code(lines);
    }
  } else {
    B.note(
        "run.h5 holds no copy of the scene file as written (it was made by an older netfall): below is the scene as "
        "run, re-serialised from the parsed file with any --set overrides applied, so the file's comments and layout "
        "are lost and numbers may show round-off digits.",
        "info");
    B.code(d.scene_text.empty() ? "(run.h5 holds no scene text)" : d.scene_text, "numbered");
  }
  return doc;
}

}  // namespace nf::report
