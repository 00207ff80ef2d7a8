// The checks table: each check with its value, threshold, margin and PASS / FAIL / N.A.
// Thresholds come from the ETAG 27 table (etag27.json) only.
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

}  // namespace

void evaluate_checks(Dossier& d) {
  const Etag27& e = d.etag;
  std::vector<Check>& out = d.checks;
  out.clear();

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
    // Impact speed (ETAG test condition).
    {
      Check c{"Impact speed \u2265 " + fmt::fixed(e.min_speed, 0) + " m/s",
              L.label,
              "",
              "\u2265 " + fmt::mps(e.min_speed, 0),
              "",
              Status::kNA,
              "ETAG 27 test condition"};
      if (L.speed > 0) {
        c.value = fmt::mps(L.speed);
        c.margin = fmt::signed_fixed(L.speed - e.min_speed, 2) + " m/s";
        c.status = L.speed >= e.min_speed - 1e-9 ? Status::kPass : Status::kFail;
      } else {
        c.value = "\u2014";
        c.note = "the launch speed is not known (scene text not readable)";
      }
      out.push_back(c);
    }
    // Block stopped.
    {
      Check c{"Block stopped", L.label, "", "< " + fmt::mps(e.stopped_speed, 1) + ", held by the net", "",
              Status::kNA,     ""};
      if (L.stopped.has_value() && L.boulder_speed_end) {
        const double v = *L.boulder_speed_end;
        const bool passed = L.passed.value_or(false);
        c.value = passed ? "passed through the net" : fmt::mps(v) + " at the end of " + L.hold_name;
        c.margin = passed ? "\u2014" : fmt::signed_fixed(e.stopped_speed - v, 2) + " m/s";
        c.status = !passed && v < e.stopped_speed ? Status::kPass : Status::kFail;
        c.note = "block speed at the end of the phase that holds it (" + L.hold_name + ")";
      } else {
        c.value = "\u2014";
        c.margin = "\u2014";
        c.note = "no block in the scene at the end of the launch";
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
      if (L.passed.value_or(false)) {
        // ETAG 27 classifies the height of a kit that held the block; one it went through
        // has failed the test, and the net springing back means nothing.
        c.value = "\u2014";
        c.margin = "\u2014";
        c.note = "not classified: the block passed through the net";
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
