#pragma once
// Boulder contact with the net (every geometric segment of every kind is a primitive, so a
// boulder cannot pass between two nodes; nodes on no segment are points) and with an optional ground plane. Penalty
// normal force with a dashpot, Coulomb friction by an incremental tangential spring
// (stick while |Ft| < mu Fn, slip at mu Fn). Normal penetration uses the body's exact
// signed distance: a sphere's, or for a convex polyhedron the largest face-plane distance,
// minimised along the segment (upper envelope of lines: exact in a few passes).
#include "components/registry.h"

namespace nf::contact {

void build(Table& root, ModelBuilder& b);  // [contact] and [ground] tables
void boulder_stage(const Model& m, State& s);
void ground_stage(const Model& m, State& s);

// Deepest point of segment a-b in a convex polyhedron (body frame). Returns the largest
// plane distance phi at the minimising t (negative inside), with t in [0, 1] and the
// generalised normal N (convex combination of the active face normals, |N| <= 1).
double segment_depth(const Shape& sh, const Vec3& a, const Vec3& b, double& t, Vec3& N);

}  // namespace nf::contact
