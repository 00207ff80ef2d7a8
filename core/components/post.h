#pragma once
// Rigid posts: base free, hinged or fixed; cables attach at named points; axial compression against the Euler load P_cr
// = pi^2 E I / L^2. Formulation and scene keys: the design note at the top of post.cpp.
#include <nlohmann/json.hpp>
#include <string>

#include "components/registry.h"

namespace nf::post {

// Section properties of a hollow circular tube (outer diameter D, wall t, all SI).
struct Section {
  double area = 0;           // [m^2] pi/4 (D^2 - (D - 2t)^2)
  double second_moment = 0;  // [m^4] pi/64 (D^4 - (D - 2t)^4)
};
Section tube_section(double outer_diameter, double wall);
// Euler buckling load [N] of a pinned-pinned column: pi^2 E I / L^2.
double euler_load(double youngs, double second_moment, double length);

// Index of the post named `name`, or -1 (cold: for measures and tests).
int find(const Model& m, const std::string& name);

void build(Table& root, ModelBuilder& b);  // [[post]]
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);  // a row per post
uint32_t effects(const Model& m);                          // kPosts: rigid posts
void init_state(const Model& m, State& s);
void kick(const Model& m, State& s, double h);
void drift(const Model& m, State& s);
void gather(const Model& m, State& s);
void energy(const Model& m, const State& s, Ledger& e);

// For summary.json: {post name: {max_compression_N, P_cr_N, utilisation, buckling}} with
// the largest compression of the whole run (buckling: max_compression_N > P_cr_N).
nlohmann::json measures(const Model& m, const State& s);
// The same with the largest compression since the last begin_phase() (per-phase summary).
nlohmann::json phase_measures(const Model& m, const State& s);
// Resets the per-phase maximum (call when a phase starts).
void begin_phase(const Model& m, State& s, const PhaseSpan& p);
// The posts' compressions of the phase ("posts", an empty object without posts).
void phase_summary(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& out,
                   std::vector<std::string>& warnings);
// The run's post measures ("posts") and a warning for each post past its Euler load.
void run_summary(const Model& m, const State& s, nlohmann::json& out, std::vector<std::string>& warnings);

// Kinetic damping (dynamic relaxation): the posts' kinetic energy [J], attached nodes
// included, and stop() that brings every post and its attached nodes to rest.
double kinetic(const Model& m, const State& s);
// The posts' static out-of-balance load [N] for an equilibrium's residual: the largest over
// the moving posts of |torque about the pivot| / length (and |force| for a free post), with
// the mass damping (coefficient alpha [1/s]) taken back out. Needs a force evaluation.
double residual_force(const Model& m, const State& s, double alpha, int* which = nullptr);  // which: the post
void stop(const Model& m, State& s);
// Stable-step bound of the posts (the state's inertias). stiffness_weights() gives each
// attachment node the inverse mass the post shows there [1/kg]: (h - pivot)^2 / I_t, plus
// 1 / M for a free post. With node bounds computed on those weights, a post's rotation is
// bounded by the sum of its attachments' rows, which omega2_bound() returns [1/s^2] (the
// largest over the posts, and the post in *which).
void stiffness_weights(const Model& m, const State& s, std::vector<double>& inv_mass);
double omega2_bound(const Model& m, const std::vector<double>& node_omega2, int* which = nullptr);
// Relaxation: post p's inertia (mass and moments, its angular momentum with them: the
// angular velocity kept) times g [-]; the weight is untouched. The caller books the
// kinetic energy it changes.
void scale_inertia(State& s, int p, double g);
// The largest Gershgorin bound [1/s^2] over the attachments of post p.
double omega2_of(const Model& m, const std::vector<double>& node_omega2, int p);

}  // namespace nf::post
