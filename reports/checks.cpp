// The checks table: the test conditions (does the run test what ETAG 27 tests?), then each
// check of the kit with its value, threshold, margin and PASS / FAIL / N.A.; and the one
// verdict they give. Thresholds come from the ETAG 27 table (etag27.json) only.
#include <algorithm>
#include <cmath>

#include "dossier.h"
#include "base/format.h"

namespace nf::report {

namespace {

std::string pts(double ratio_diff) { return fmt::signed_fixed(ratio_diff * 100, 1) + " pts"; }

// "impact_1 and hold_1", or "impact" when the launch has no hold phase.
std::string launch_phases(const Launch& L) {
  return L.hold == L.impact ? L.impact_name : L.impact_name + " and " + L.hold_name;
}

// The functional modules along the barrier: the posts' bases (pre-test) projected on the
// line through the two farthest apart, sorted; module k lies between stations k and k + 1.
struct Modules {
  V3 origin{}, axis{};
  std::vector<double> station;  // [m] along axis
  int count() const { return station.size() < 2 ? 0 : static_cast<int>(station.size()) - 1; }
  double along(const V3& p) const {
    return (p[0] - origin[0]) * axis[0] + (p[1] - origin[1]) * axis[1] + (p[2] - origin[2]) * axis[2];
  }
};

Modules modules_of(const Dossier& d) {
  Modules M;
  std::vector<V3> base;
  for (const auto& p : d.geo.posts)
    if (p[1] >= 0 && static_cast<size_t>(p[1]) < d.geo.pretest.x.size()) base.push_back(d.geo.pretest.x[p[1]]);
  double far = 0;
  for (size_t i = 0; i < base.size(); ++i)
    for (size_t j = i + 1; j < base.size(); ++j) {
      const double l = std::hypot(base[j][0] - base[i][0], base[j][1] - base[i][1], base[j][2] - base[i][2]);
      if (l > far) {
        far = l;
        M.origin = base[i];
        M.axis = {(base[j][0] - base[i][0]) / l, (base[j][1] - base[i][1]) / l, (base[j][2] - base[i][2]) / l};
      }
    }
  if (far <= 0) return M;
  for (const V3& b : base) M.station.push_back(M.along(b));
  std::sort(M.station.begin(), M.station.end());
  return M;
}

Check condition(const std::string& name, const std::string& launch, const std::string& threshold,
                const std::string& note) {
  Check c{name, launch, "\u2014", threshold, "\u2014", Status::kNA, note};
  c.condition = true;
  return c;
}

// The ETAG test set-up: modules, blocks (shape, density, size against the mesh), the
// launches' speed and impact point. A condition that does not conform makes the run no
// valid test of the kit, whatever its checks say.
void test_conditions(const Dossier& d, std::vector<Check>& out) {
  const Etag27& e = d.etag;
  const Modules M = modules_of(d);
  {
    Check c = condition("Functional modules", "kit", std::to_string(e.modules) + " modules", "");
    if (M.count() > 0) {
      c.value = std::to_string(M.count()) + (M.count() == 1 ? " module (" : " modules (") +
                std::to_string(M.station.size()) + " posts in a row)";
      c.status = M.count() == e.modules ? Status::kPass : Status::kFail;
      c.note = "posts counted along the barrier in the pre-test state";
    } else {
      c.note = "the scene has fewer than two posts: its modules are not defined";
    }
    out.push_back(c);
  }
  for (const BlockInfo& b : d.blocks) {
    {
      Check c = condition("Block shape", b.name, "polyhedron close to a cube (bevelled edges, cut corners)", "");
      c.value = b.shape == "etag" ? "ETAG polyhedron, bevel ratio " + fmt::fixed(b.bevel.value_or(0), 2) : "sphere";
      c.status = b.shape == "etag" ? Status::kPass : Status::kFail;
      if (b.shape == "etag")
        c.note = "the bevel ratio is the scene's assumption; it sets the volume, hence the density";
      out.push_back(c);
    }
    {
      Check c = condition("Block density", b.name,
                          fmt::fixed(e.density_min, 0) + "\u2013" + fmt::fixed(e.density_max, 0) + " kg/m\u00b3", "");
      if (b.density) {
        c.value = fmt::fixed(*b.density, 0) + " kg/m\u00b3 (" + fmt::kg(b.mass) + " in " + fmt::sig(*b.volume_m3, 3) +
                  " m\u00b3)";
        const double lo = *b.density - e.density_min, hi = e.density_max - *b.density;
        c.margin = fmt::signed_fixed(std::min(lo, hi), 0) + " kg/m\u00b3";
        c.status = lo >= 0 && hi >= 0 ? Status::kPass : Status::kFail;
        c.note = "mass over the volume of the block's shape as run";
      } else {
        c.note = "the block's volume is not known";
      }
      out.push_back(c);
    }
    {
      Check c =
          condition("Smallest block size / mesh opening", b.name, "\u2265 " + fmt::fixed(e.block_over_mesh, 0), "");
      if (b.min_size_m && d.kit.ring_opening_m) {
        const double q = *b.min_size_m / *d.kit.ring_opening_m;
        c.value = fmt::fixed(q, 2) + " (" + fmt::m(*b.min_size_m, 3) + " / " + fmt::m(*d.kit.ring_opening_m, 3) + ")";
        c.margin = fmt::signed_fixed(q - e.block_over_mesh, 2);
        c.status = q >= e.block_over_mesh ? Status::kPass : Status::kFail;
        c.note = "the mesh opening is the ring diameter of the net";
      } else {
        c.note = d.kit.ring_opening_m ? "the block's size is not known" : "the scene has no ring net (no mesh opening)";
      }
      out.push_back(c);
    }
  }
  for (const Launch& L : d.launches) {
    {
      Check c = condition("Impact speed", L.label, "\u2265 " + fmt::mps(e.min_speed, 0), "");
      if (L.speed > 0) {
        c.value = fmt::mps(L.speed);
        c.margin = fmt::signed_fixed(L.speed - e.min_speed, 2) + " m/s";
        c.status = L.speed >= e.min_speed - 1e-9 ? Status::kPass : Status::kFail;
      } else {
        c.note = "the launch speed is not known (scene text not readable)";
      }
      out.push_back(c);
    }
    {
      Check c =
          condition("Impact point", L.label,
                    "centre of the middle module, within " + fmt::pct(e.impact_offset_max, 0) + " of its width", "");
      if (M.count() % 2 == 1) {
        const int mid = M.count() / 2;
        const double a = M.station[mid], b = M.station[mid + 1], w = b - a;
        const double off = std::fabs(M.along(L.impact_point) - 0.5 * (a + b)) / w;
        c.value = fmt::m(std::fabs(M.along(L.impact_point) - 0.5 * (a + b)), 2) + " from the centre of module " +
                  std::to_string(mid + 1) + " of " + std::to_string(M.count()) + " (" + fmt::pct(off) + " of " +
                  fmt::m(w, 2) + ")";
        c.margin = pts(e.impact_offset_max - off);
        c.status = off <= e.impact_offset_max ? Status::kPass : Status::kFail;
        c.note = std::string(L.spec.has_target ? "the launch target" : "the launch position") +
                 " projected on the line of the posts";
      } else {
        c.note = M.count() == 0 ? "the scene has fewer than two posts: no module to aim at"
                                : "an even number of modules has no middle one";
      }
      out.push_back(c);
    }
  }
}

// A hold relaxed by kinetic damping brings the block to rest by construction: say how much
// energy the relaxation took out and that the rebound was not simulated.
std::string hold_relaxation_note(const Launch& L) {
  if (!L.relaxed_hold) return "";
  double removed = 0;  // [J]
  for (const EnergyShare& s : L.energy_split)
    if (s.group == "rebound") removed += s.J;
  std::string n =
      "; " + L.hold_name + " is a dynamic relaxation (kinetic damping), which removed " + fmt::kJ(removed, 1);
  if (L.energy_in_J > 0) n += " (" + fmt::pct(removed / L.energy_in_J) + " of the energy brought in)";
  return n + ": the block's rebound was not simulated, and its rest is the relaxation's, not a physical decay";
}

}  // namespace

BlockFate block_fate(const Launch& L, const Etag27& e) {
  if (!L.stopped.has_value() || !L.boulder_speed_end) return BlockFate::kUnknown;
  if (L.passed.value_or(false)) return BlockFate::kPassedThrough;
  return *L.boulder_speed_end < e.stopped_speed ? BlockFate::kHeld : BlockFate::kStillMoving;
}

Verdict verdict(const Dossier& d) {
  Verdict v;
  for (const Check& c : d.checks) {
    if (c.condition) {
      ++v.conditions;
      v.not_conforming += c.status == Status::kFail;
      v.unchecked += c.status == Status::kNA;
    } else {
      (c.status == Status::kPass ? v.pass : c.status == Status::kFail ? v.fail : v.na)++;
    }
  }
  v.level = v.fail > 0 ? Verdict::kFail : v.not_conforming > 0 ? Verdict::kNotValid : Verdict::kPass;
  v.word = v.level == Verdict::kFail ? "FAIL" : v.level == Verdict::kNotValid ? "NOT A VALID TEST" : "PASS";
  const int n = v.pass + v.fail + v.na;
  v.line = v.word + ": " + std::to_string(v.pass) + " PASS, " + std::to_string(v.fail) + " FAIL, " +
           std::to_string(v.na) + " N.A. among " + std::to_string(n) +
           " checks; test conditions: " + std::to_string(v.conditions - v.not_conforming - v.unchecked) + " of " +
           std::to_string(v.conditions) + " conform";
  if (v.not_conforming) v.line += ", " + std::to_string(v.not_conforming) + " do not";
  if (v.unchecked) v.line += ", " + std::to_string(v.unchecked) + " not checked";
  std::vector<std::string> cats;
  for (const Launch& L : d.launches)
    if (L.fate == BlockFate::kHeld && !L.category.empty()) cats.push_back(L.label + " category " + L.category);
  if (d.launches.size() == 1 && cats.size() == 1) cats[0] = "residual height category " + d.launches[0].category;
  for (const std::string& c : cats) v.line += "; " + c;
  return v;
}

void evaluate_checks(Dossier& d) {
  const Etag27& e = d.etag;
  std::vector<Check>& out = d.checks;
  out.clear();
  test_conditions(d, out);

  {
    Check c{"Run completed", "run", d.status, "completed", "\u2014", Status::kPass, ""};
    if (d.status != "completed") {
      c.status = Status::kFail;
      c.note = d.message.empty() ? "the run did not complete all its phases" : d.message;
    }
    out.push_back(c);
  }
  {
    Check c{"Energy balance", "run", "", "\u2264 " + fmt::pct(e.balance_max_rel, 1) + " of the energy in play", "",
            Status::kNA,      ""};
    if (d.balance_error_rel) {
      const double b = std::fabs(*d.balance_error_rel);
      c.value = fmt::pct(b, b < 1e-3 ? 4 : 2);
      c.margin = pts(e.balance_max_rel - b);
      c.status = b <= e.balance_max_rel ? Status::kPass : Status::kFail;
      c.note = "largest |E(t) \u2212 E(0)| over the run, relative to the largest energy in play (the solver's ledger)";
    } else {
      c.value = "\u2014";
      c.note = "summary.json has no energy.balance_error_rel";
    }
    out.push_back(c);
  }
  if (d.launches.empty())
    out.push_back(
        {"Block stopped", "\u2014", "\u2014", "\u2014", "\u2014", Status::kNA, "the run has no impact phase"});

  bool any_anchor_release = false;
  for (const Component& c : d.kit.components)
    if (c.kind == "Anchors" && c.spec.find("release forces:") != std::string::npos) any_anchor_release = true;

  for (const Launch& L : d.launches) {
    // Block stopped.
    {
      Check c{"Block stopped", L.label, "", "< " + fmt::mps(e.stopped_speed, 1) + ", held by the net", "",
              Status::kNA,     ""};
      c.margin = "\u2014";
      c.note = "block speed at the end of the phase that holds it (" + L.hold_name + ")";
      switch (L.fate) {
        case BlockFate::kUnknown:
          c.value = "\u2014";
          c.note = "no block in the scene at the end of the launch";
          break;
        case BlockFate::kPassedThrough:
          c.value = "passed through the net";
          c.status = Status::kFail;
          break;
        case BlockFate::kHeld:
        case BlockFate::kStillMoving:
          c.value = fmt::mps(*L.boulder_speed_end) + " at the end of " + L.hold_name;
          c.margin = fmt::signed_fixed(e.stopped_speed - *L.boulder_speed_end, 2) + " m/s";
          c.status = L.fate == BlockFate::kHeld ? Status::kPass : Status::kFail;
          c.note += hold_relaxation_note(L);
          break;
      }
      out.push_back(c);
    }
    // Residual height category.
    {
      Check c{"Residual height category",
              L.label,
              "",
              "A \u2265 " + fmt::pct(e.cat_A_min, 0) + ", B " + fmt::pct(e.cat_C_max, 0) + "\u2013" +
                  fmt::pct(e.cat_A_min, 0) + ", C \u2264 " + fmt::pct(e.cat_C_max, 0) + " of h_N",
              "",
              Status::kNA,
              ""};
      if (L.fate == BlockFate::kPassedThrough || L.fate == BlockFate::kStillMoving) {
        // ETAG 27 classifies the height of a kit that holds the block at rest; one it went
        // through has failed the test, and a moving block gives no residual state to measure.
        c.value = "\u2014";
        c.margin = "\u2014";
        c.note = L.fate == BlockFate::kPassedThrough
                     ? "not classified: the block passed through the net"
                     : "not classified: the block still moves at the end of " + L.hold_name + " (no residual state)";
      } else if (L.h_ratio && L.h_nominal_m && L.h_residual_m) {
        const double q = *L.h_ratio;
        c.value = "h_R/h_N = " + fmt::pct(q) + " (" + fmt::m(*L.h_residual_m, 2) + " / " + fmt::m(*L.h_nominal_m, 2) +
                  "): category " + L.category;
        if (L.category == "A")
          c.margin = pts(q - e.cat_A_min) + " to B";
        else if (L.category == "B")
          c.margin = pts(q - e.cat_C_max) + " to C";
        else
          c.margin = pts(q - e.cat_C_max) + " to B";
        c.status = Status::kPass;
        c.note = "a classification (A is best), not a rejection criterion; h_R with the block in the net";
      } else {
        c.value = "\u2014";
        c.margin = "\u2014";
        c.note = "h_N and h_R are not defined: the scene has no [measures] upper and lower cables";
      }
      out.push_back(c);
    }
    // SEL launch 1: h_R >= 70 % h_N.
    if (d.test == "SEL" && L.number == 1) {
      Check c{"SEL h_R \u2265 " + fmt::pct(e.sel1_min, 0) + " h_N",
              L.label,
              "",
              "h_R/h_N \u2265 " + fmt::pct(e.sel1_min, 0),
              "",
              Status::kNA,
              ""};
      if (L.h_ratio) {
        c.value = fmt::pct(*L.h_ratio);
        c.margin = pts(*L.h_ratio - e.sel1_min);
        c.status = *L.h_ratio >= e.sel1_min ? Status::kPass : Status::kFail;
        c.note = "after SEL launch 1, block in the net";
      } else {
        c.value = "\u2014";
        c.margin = "\u2014";
        c.note = "h_N and h_R are not defined: the scene has no [measures] upper and lower cables";
      }
      out.push_back(c);
    }
    // No rupture of connecting components.
    {
      Check c{"No rupture of connecting components",
              L.label,
              "",
              "no device, clip or anchor broken",
              "\u2014",
              Status::kNA,
              ""};
      const int n_dev = static_cast<int>(L.devices.size());
      int broken = 0;
      for (const DeviceResult& dv : L.devices) broken += dv.broken;
      std::vector<std::string> parts;
      if (n_dev > 0) parts.push_back(std::to_string(broken) + " of " + std::to_string(n_dev) + " devices broken");
      if (L.clips_broken) parts.push_back(std::to_string(*L.clips_broken) + " clips broken");
      if (parts.empty()) {
        c.value = "\u2014";
        c.note =
            "the scene has no connecting component with a rupture model (dissipators, clips); cables and "
            "shackles have none in the solver";
      } else {
        for (size_t i = 0; i < parts.size(); ++i) c.value += (i ? ", " : "") + parts[i];
        const bool fail = broken > 0 || L.clips_broken.value_or(0) > 0;
        c.status = fail ? Status::kFail : Status::kPass;
        c.note = "state at the end of " + L.hold_name + "; cables and shackles have no rupture model";
        if (any_anchor_release) c.note += "; anchor releases are not reported by summary.json";
      }
      if (d.test == "SEL" && L.number == 1) c.note = "SEL launch 1 criterion; " + c.note;
      out.push_back(c);
    }
    // Brakes within stroke.
    {
      Check c{"Brakes within stroke", L.label, "", "stroke used < 100 %", "\u2014", Status::kNA, ""};
      const DeviceResult* worst = nullptr;
      for (const DeviceResult& dv : L.devices)
        if (dv.stroke_used && (!worst || *dv.stroke_used > *worst->stroke_used)) worst = &dv;
      if (worst) {
        bool broken = false;
        for (const DeviceResult& dv : L.devices) broken = broken || dv.broken;
        c.value = "largest " + fmt::pct(*worst->stroke_used) + " (" + worst->name + ": " +
                  fmt::m(worst->elongation_m, 3) + " of " + fmt::m(worst->stroke_m.value_or(0), 2) + ")";
        c.margin = pts(1 - *worst->stroke_used) + " (" + fmt::m(worst->stroke_m.value_or(0) - worst->elongation_m, 3) +
                   " left)";
        c.status = *worst->stroke_used < 1 && !broken ? Status::kPass : Status::kFail;
        c.note = "cumulative plastic elongation at the end of " + L.hold_name;
      } else {
        c.value = "\u2014";
        c.note =
            L.devices.empty() ? "the scene has no energy dissipating device" : "every device has an unlimited stroke";
      }
      out.push_back(c);
    }
    // Post buckling margin.
    {
      Check c{"Post buckling margin", L.label, "", "P < P_cr (Euler)", "\u2014", Status::kNA, ""};
      const PostResult* worst = nullptr;
      for (const PostResult& p : L.posts)
        if (p.P_cr_N > 0 && (!worst || p.utilisation > worst->utilisation)) worst = &p;
      if (worst) {
        c.value = "P/P_cr = " + fmt::pct(worst->utilisation) + " (" + worst->name + ": " +
                  fmt::kN(worst->max_compression_N) + " of " + fmt::kN(worst->P_cr_N) + ")";
        c.margin = pts(1 - worst->utilisation);
        c.status = worst->utilisation < 1 ? Status::kPass : Status::kFail;
        c.note = "largest axial compression during " + launch_phases(L);
      } else {
        c.value = "\u2014";
        c.note = "the scene has no post";
      }
      out.push_back(c);
    }
    // Ring tension against the ultimate.
    {
      Check c{"Ring perimeter tension against ultimate",
              L.label,
              "",
              "peak perimeter tension < ultimate, no ring torn",
              "\u2014",
              Status::kNA,
              ""};
      if (L.ring_peak_N && L.ring_ultimate_N && *L.ring_ultimate_N > 0) {
        const double q = *L.ring_peak_N / *L.ring_ultimate_N;
        const int torn = L.rings_broken_launch.value_or(0);
        c.value = fmt::kN(*L.ring_peak_N, 2) + " = " + fmt::pct(q) + " of " + fmt::kN(*L.ring_ultimate_N, 1) + "; " +
                  std::to_string(torn) + (torn == 1 ? " ring" : " rings") + " torn";
        c.margin = pts(1 - q);
        c.status = q < 1 && torn == 0 ? Status::kPass : Status::kFail;
        c.note = "peak ring perimeter (wire) tension over every step of " + launch_phases(L);
      } else if (L.ring_peak_N) {
        c.value = fmt::kN(*L.ring_peak_N, 2);
        c.note = "the ring type has no finite ultimate tension";
      } else {
        c.value = "\u2014";
        c.note = "the scene has no ring net";
      }
      out.push_back(c);
    }
  }
}

}  // namespace nf::report
