#pragma once
// Boulders: rigid bodies (6 DOF) shaped as a sphere or as the ETAG 27 block (a cube of
// edge L_ext with bevelled edges and cut corners). The mass is given; the inertia comes
// from the shape's hull scaled to that mass.
#include "components/registry.h"

namespace nf::boulder {

// ETAG block: cube |x|,|y|,|z| <= L/2 cut by 12 edge planes |x|+|y| <= L(1 - bevel) and
// 8 corner planes |x|+|y|+|z| <= L(1.5 - 2 bevel). bevel = 0 gives the plain cube.
Shape etag_block(double edge, double bevel);
Shape sphere(double radius);
// Convex polyhedron from face planes (n.p <= offset): vertices, faces, volume.
Shape polyhedron_from_planes(const std::vector<Vec3>& normal, const std::vector<double>& offset);
// Volume [m^3], centroid [m] and inertia tensor about the centroid for unit density.
void mass_properties(const Shape& s, double& volume, Vec3& centroid, Mat3& inertia);

void build(Table& root, ModelBuilder& b);  // [[boulder]]
int count(const Model& m);
// Each block: shape, size, mass; values edge_m / radius_m, bevel, min_size_m (the smallest
// dimension: the edge L_ext or 2 r), mass_kg, volume_m3.
void describe(const Model& m, std::vector<KitRow>& rows);
// Sensor on the force the barrier exerts on a boulder (contacts and ground: its total force
// without its weight, magnitude; 0 while it is out of the scene): key `boulder`.
int sensor_find(const Model& m, Table& t, std::string& target);
double sensor_read(const Model& m, const State& s, int boulder);

}  // namespace nf::boulder
