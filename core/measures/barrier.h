#pragma once
// Barrier measures of ETAG 27: the height between the upper and lower longitudinal cables
// in the impacted module (normal to the impact direction), and deflections along it.
#include <cstdint>
#include <vector>

#include "model/model.h"

namespace nf::measures {

// Impact direction used by the measures: the scene's, else the first launch's, else gravity.
Vec3 impact_direction(const Model& m);

// Smallest distance, normal to dir, from the upper cables' nodes inside the impacted module
// to the lower cables' polylines [m]; NaN when the scene names no upper / lower cables.
double barrier_height(const Model& m, const std::vector<Vec3>& x, const Vec3& dir);

// Largest displacement of any node along dir from ref [m], leaving out the nodes flagged in
// skip (debris: contact points nothing holds any more); skip may be empty.
double max_deflection(const std::vector<Vec3>& x, const std::vector<Vec3>& ref, const Vec3& dir,
                      const std::vector<uint8_t>& skip = {});

}  // namespace nf::measures
