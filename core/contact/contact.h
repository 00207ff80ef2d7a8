#pragma once
// Boulder contact with the net (every geometric segment of every kind is a primitive, so a
// boulder cannot pass between two nodes; nodes on no segment are points) and with an
// optional ground plane.
//
// A segment's contact is a line contact: the penetration psi(s) >= 0 of each of its points
// into the body (a sphere's exact depth, or for a convex polyhedron the depth below its
// face planes) stores E = k_l / 2 * integral of psi^2 ds over the part inside, and the
// forces on its nodes and on the body are the exact gradient of E. E is C1 in the nodes:
// a segment lying along a face at round-off shares the load between its ends instead of
// jumping from one end to the other, so an equilibrium exists there. A point (a lone node,
// a vertex on the ground) has the point penalty k delta^2 / 2. On top of the elastic force,
// a normal dashpot and Coulomb friction by an incremental tangential spring (stick while
// |Ft| < mu Fn, slip at mu Fn) act at the contact's resultant point.
#include <string>

#include "components/registry.h"

namespace nf::contact {

void build(Table& root, ModelBuilder& b);  // [contact] and [ground] tables
void boulder_stage(const Model& m, State& s);
void ground_stage(const Model& m, State& s);

// Deepest point of segment a-b in a convex polyhedron (body frame). Returns the largest
// plane distance phi at the minimising t (negative inside), with t in [0, 1] and the
// generalised normal N (convex combination of the active face normals, |N| <= 1).
double segment_depth(const Shape& sh, const Vec3& a, const Vec3& b, double& t, Vec3& N);

// A segment's line contact, in t in [0, 1] along a + t (b - a), relative to the body's
// centre (body frame for a polyhedron): e = integral of psi^2 dt [m^2], g0 = integral of
// psi n dt and g1 = integral of psi n t dt [m] (n the outward normal at each point).
// Returns false when no point of the segment is inside.
struct LinePenetration {
  double e = 0;
  Vec3 g0 = Vec3::Zero(), g1 = Vec3::Zero();
};
bool polyhedron_line(const Shape& sh, const Vec3& a, const Vec3& b, LinePenetration& r);
bool sphere_line(double radius, const Vec3& a, const Vec3& b, LinePenetration& r);

// [N/m] The most a segment of this length [m] can add to a node's stiffness in contact with
// a body of bounding radius rb [m] (the Gershgorin row of the line contact's Hessian, the
// contact covering at most the body's diameter); a point's is the point penalty.
double primitive_stiffness(const ContactLaw& L, double length, double rb);

// [N/m] The most body b's current contacts (as the last force evaluation left them) can
// add to its stiffness: each segment's line penalty over the length it can touch, k per point.
double body_contact_stiffness(const Model& m, const State& s, int b);

// Body b's deepest contact as the last force evaluation left them, e.g. "segment 'a' - 'b'
// (0.64 m deep)", or "" when it touches nothing.
std::string deepest_contact(const Model& m, const State& s, int b);

}  // namespace nf::contact
