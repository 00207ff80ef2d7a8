#pragma once
// Time histories from run.h5, streamed frame by frame (memory: a few frames, whatever the
// length of the run).
#include <vector>

#include "dossier.h"
#include "io/run_file.h"

namespace nf::report {

// The pre-test frame: the last frame before the first impact phase (the barrier as it stands
// before the first launch, the solver's reference for deflections); frame 0 without impact.
// phases: the phase index of every frame.
int pretest_frame(const std::vector<int>& frame_phase, int first_impact_phase);

// Per frame: the largest node displacement along dir (unit) from the reference frame [m]
// (the solver's max_deflection, i.e. the net's elongation along the impact); the kinetic
// energy of the blocks (translational) and of the net nodes by finite differences between
// consecutive frames of the same phase, at the mid-times.
Histories compute_histories(const RunReader& r, const V3& dir, int ref_frame);

// At most about n points of (t, v) within [t0, t1], keeping each bucket's minimum and
// maximum (peaks survive); appends to (ot, ov).
void decimate(const std::vector<double>& t, const std::vector<double>& v, double t0, double t1, int n,
              std::vector<double>& ot, std::vector<double>& ov);

}  // namespace nf::report
