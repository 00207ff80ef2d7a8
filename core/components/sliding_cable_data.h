#pragma once
// Data of the sliding cables: Model part and State part.
#include <cstdint>
#include <string>
#include <vector>

#include "base/types.h"

namespace nf {

// Cables whose material slides through the points of their route (ring nodes, shackles,
// post heads). Segments of all sliding cables are concatenated; a cable is a range.
// The point between segments k-1 and k of a cable is "point k" (k > first of its cable).
struct SlidingCables {
  std::vector<std::string> name;  // (n_cable) cold
  std::vector<int> first, count;  // (n_cable) segment range
  std::vector<double> ea;         // (n_cable) [N] axial rigidity E*A
  // cold, as the scene gave them (the kit description):
  std::vector<double> diameter, youngs;  // (n_cable) [m], [Pa]
  std::vector<double> linear_density;    // (n_cable) [kg/m]
  std::vector<double> pretension;        // (n_cable) [N]
  std::string curtain = "CEF";           // the scene's curtain switch (how cables slide)
  std::vector<int> n0, n1;               // (n_seg) route nodes at the segment's ends
  std::vector<double> rest0;             // (n_seg) [m] initial unstretched length
  std::vector<double> rest_min;          // (n_seg) [m] the shortest a segment may become
  std::vector<double> mu;                // (n_seg) [-] friction at point k; < 0: pinned there
  std::vector<uint8_t> free_point;       // (n_seg) point k divides a span (segment_length)
  std::vector<uint8_t> on_post;          // (n_seg) an end is a post's attachment (the post's
                                         //   rotation moves it, not dt v)
  std::vector<int> cable;                // (n_seg) owning cable
  // The solve's units: the segments, except that a span divided by free points is one (its
  // segments share its material evenly). Slot first[c] + u, u < units[c]:
  std::vector<int> units;                   // (n_cable) units of the cable (count when undivided)
  std::vector<int> unit_first, unit_count;  // (n_seg) the slot's first segment, its segments
  double tolerance = 1e-10;                 // [-] capstan residual accepted, relative to peak tension
  int step_limited = 0;                     // segments whose rest_min the time step raised
  int size() const { return static_cast<int>(name.size()); }
  int segments() const { return static_cast<int>(n0.size()); }
};

struct SlidingCableState {
  std::vector<double> rest;          // (n_seg) [m] current unstretched length
  std::vector<double> tension;       // (n_seg) [N]
  std::vector<int8_t> slip;          // (n_seg) at point k: 0 stick, +1 into k, -1 into k-1
  std::vector<double> slipped;       // (n_seg) [m] cumulated |material moved| through point k
  int64_t newton_iterations = 0;     // scalar Newton iterations of the runs, summed (solver cost)
  int64_t newton_capped = 0;         // run solves that used every iteration allowed (kNewtonMax)
  int64_t polish_updates = 0;        // point updates of the Gauss-Seidel polish (solver cost)
  int64_t solves = 0;                // cable solves in which material moved
  int64_t unconverged = 0;           // of those, ending with the capstan law violated by more
                                     //   than 1e-3 of the cable's peak tension (caps, safeguards)
  double worst_violation = 0;        // [-] the largest such violation / peak tension
  int64_t held_at_bound = 0;         // solves with a point off the law because the segment it
                                     //   drains is at its minimum length (held by construction)
  std::vector<double> unit_tension;  // (n_seg) [N] a divided cable's unit tensions (warm start)
  // The step's start for the friction work, per segment: its force on its node n0 [N] and
  // its elastic energy [J] at the last commit (the positions and lengths the next step
  // starts from). Set at init_state and by every solve; a change of s.x or rest outside a
  // step needs a force evaluation (compute_forces) before the next step.
  std::vector<Vec3> f_start;    // (n_seg)
  std::vector<double> e_start;  // (n_seg)
  // Scratch, sized once (no allocation in a step).
  std::vector<double> len, ex, sigma, coef, lnew, work, t_start;  // (n_seg)
  std::vector<Vec3> dir;                                          // (n_seg)
  std::vector<int8_t> flips;          // (n_seg) wrong-direction resets of point k in this solve
  std::vector<int> group, group_end;  // (n_seg) first and last point of point k's pinched
                                      //   group (both k when no segment beside it is at its
                                      //   minimum length)
  // A divided cable's units (gather_units): length [m], material [m], its minimum [m],
  // friction at the first point [-], slip state there, directions at the ends; and the
  // segments' lengths before the commit [m].
  std::vector<double> ulen, urest, urest_min, umu, rest_old;  // (n_seg)
  std::vector<int8_t> uslip;                                  // (n_seg)
  std::vector<Vec3> udin, udout;                              // (n_seg)
};

}  // namespace nf
