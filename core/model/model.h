#pragma once
// Model: everything the builder compiles from a scene and that never changes during a run
// (topology, rest lengths, stiffnesses, laws, flags, dt). Flat arrays per component kind,
// indexed by int; names live in cold tables beside them. Stages read `const Model&`.
#include <cassert>
#include <cstdint>
#include <string>
#include <vector>

#include "components/clip_data.h"
#include "components/dissipator_data.h"
#include "components/post_data.h"
#include "components/ring_net_data.h"
#include "components/sliding_cable_data.h"
#include "base/slots.h"
#include "base/types.h"

namespace nf {

struct State;

// Effects a scene can have. The builder sets the bit only when the scene has work for it
// (and the scene did not switch it off); the step loop runs a stage only when its bit is set.
enum Effect : uint32_t {
  kGravity = 1u << 0,
  kDamping = 1u << 1,            // mass-proportional damping (equilibrium phases)
  kContact = 1u << 2,            // boulder against nodes and cable segments
  kContactFriction = 1u << 3,    // Coulomb friction in boulder contact
  kGround = 1u << 4,             // ground plane
  kAnchorRelease = 1u << 5,      // anchors that let go above a force
  kBodies = 1u << 6,             // rigid bodies present (boulders)
  kSliding = 1u << 7,            // cables sliding through net, shackles and post heads
  kSlidingFriction = 1u << 8,    // capstan friction where cables slide
  kPlasticity = 1u << 9,         // elastoplastic ring linkages (irreversible net deformation)
  kBrakes = 1u << 10,            // energy dissipating devices
  kRupture = 1u << 11,           // ring rupture at the ultimate perimeter tension
  kPosts = 1u << 12,             // rigid posts
  kStiffnessDamping = 1u << 13,  // stiffness-proportional (Rayleigh) damping in a phase
};
struct EffectInfo {
  Effect bit;
  const char* name;  // scene key in [effects]
};
inline constexpr EffectInfo kEffectTable[] = {
    {kGravity, "gravity"},       {kDamping, "damping"},
    {kContact, "contact"},       {kContactFriction, "contact_friction"},
    {kGround, "ground"},         {kAnchorRelease, "anchor_release"},
    {kSliding, "sliding"},       {kSlidingFriction, "sliding_friction"},
    {kPlasticity, "plasticity"}, {kBrakes, "brakes"},
    {kRupture, "rupture"},       {kStiffnessDamping, "stiffness_damping"},
};

// What a node belongs to: decides how a cable routed through it slides (curtain switch).
enum class NodeKind : uint8_t { kPoint, kNet, kPost };

// Point masses, 3 DOF each.
struct Nodes {
  std::vector<double> mass;       // (n_node) [kg] lumped: cable share + point mass
  std::vector<Vec3> x0;           // (n_node) [m] initial positions
  std::vector<NodeKind> kind;     // (n_node) cold
  std::vector<std::string> name;  // (n_node) cold: "cable[3]", "grid[2,5]", point names
  int size() const { return static_cast<int>(mass.size()); }
};

// Tension-only linear elastic bars: the elements of every cable.
struct Bars {
  std::vector<int> n0, n1;       // (n_bar) end nodes
  std::vector<double> rest_len;  // (n_bar) [m] unstretched length
  std::vector<double> ea;        // (n_bar) [N] axial rigidity E*A
  std::vector<int> cable;        // (n_bar) owning cable
  int size() const { return static_cast<int>(n0.size()); }
};

// Cold description of each cable (a chain of bars).
struct CableInfo {
  std::string name;
  double diameter = 0;        // [m]
  double youngs = 0;          // [Pa]
  double linear_density = 0;  // [kg/m]
  double pretension = 0;      // [N]
  int first_bar = 0, n_bars = 0;
  std::vector<int> nodes;  // nodes along the cable, in order
  std::vector<int> route;  // cold: the scene's route points (groups expanded), in order
  // cold: the scene table that declared it ("cable", "cable_grid", or "sliding_cable" for
  // one that slides at no point); that kind describes it in the kit table
  std::string source = "cable";
};

// Anchors hold a node fixed; optionally they let go when the reaction exceeds a force.
struct Anchors {
  std::vector<int> node;              // (n_anchor)
  std::vector<double> release_force;  // (n_anchor) [N], kInf = never
  std::vector<std::string> name;      // (n_anchor) cold
  std::vector<uint8_t> generated;     // (n_anchor) cold: 1 when another kind fixed it (a grid's
                                      //   border), which describes it
  int size() const { return static_cast<int>(node.size()); }
};

// Convex shape of a rigid body, in its body frame (origin at the centre of mass).
struct Shape {
  static constexpr int kMaxFaces = 64;  // the contact query keeps per-face values on the stack
  enum Kind { kSphere, kPolyhedron } kind = kSphere;
  double radius = 0;                   // [m] sphere radius
  double bound_radius = 0;             // [m] radius of the bounding sphere about the centre of mass
  std::vector<Vec3> normal;            // (n_face) outward unit normals (polyhedron)
  std::vector<double> offset;          // (n_face) [m] plane offsets: inside when n.p <= offset
  std::vector<Vec3> vertex;            // (n_vert) [m]
  std::vector<std::vector<int>> face;  // cold, (n_face) vertex loops, counter-clockwise
  double volume = 0;                   // [m^3]
  double edge = 0, bevel = 0;          // cold: [m], [-] of an ETAG block (edge 0: not one)
};

// Rigid bodies, 6 DOF each (boulders; posts join with the component models).
struct Bodies {
  std::vector<double> mass;       // (n_body) [kg]
  std::vector<Vec3> inertia;      // (n_body) [kg m^2] principal moments (body axes)
  std::vector<Shape> shape;       // (n_body)
  std::vector<Vec3> x0, v0, w0;   // (n_body) [m], [m/s], [rad/s] initial state
  std::vector<Quat> q0;           // (n_body) initial orientation, body -> world
  std::vector<std::string> name;  // (n_body) cold
  int size() const { return static_cast<int>(mass.size()); }
};

// Penalty contact law shared by boulder contact and the ground.
struct ContactLaw {
  double stiffness = 0;           // [N/m] normal penalty of a point (a lone node, a vertex on the ground)
  double line_stiffness = 0;      // [N/m^2] normal penalty per length of a segment in contact
  double damping_ratio = 0;       // [-] of critical, on the normal dashpot
  double friction = 0;            // [-] Coulomb coefficient
  double tangential_ratio = 0.5;  // [-] tangential spring stiffness / `stiffness`
};

struct Ground {
  Vec3 point = Vec3::Zero();    // [m] a point of the plane
  Vec3 normal = Vec3::UnitZ();  // [-] unit normal, pointing to the free side
  ContactLaw law;
};

// Contact primitives: every geometric segment a kind declares (ComponentKind::segments:
// cable bars, sliding cable segments, ring sides, devices) is a segment; nodes on no
// segment are points. The segments are also what the frames draw.
struct ContactSet {
  std::vector<int> seg0, seg1;          // (n_cseg) end nodes
  std::vector<int> seg_ring;            // (n_cseg) ring a side belongs to (skipped once torn), or -1
  std::vector<int> seg_kind;            // (n_cseg) index in kind_names
  std::vector<int> seg_group;           // (n_cseg) the element of its kind (bar, segment, ring, device)
  std::vector<int> kind_index;          // (n_kind) each segment kind's index in component_kinds()
  std::vector<std::string> kind_names;  // (n_kind) cold: the kinds' names ("ring_net")
  std::vector<int> lone_node;           // (n_lone) nodes on no segment, checked as points
  int segments() const { return static_cast<int>(seg0.size()); }
  void add(int a, int b, int group, int ring = -1) {
    assert(!kind_names.empty() && a >= 0 && b >= 0 && a != b);  // a kind's segments, between two nodes
    seg0.push_back(a), seg1.push_back(b), seg_group.push_back(group), seg_ring.push_back(ring);
    seg_kind.push_back(static_cast<int>(kind_names.size()) - 1);
  }
};

// Named sensors ([[sensor]]): each reads one element of one component kind, which says
// how (ComponentKind::sensor_read, a force [N]).
struct Sensors {
  std::vector<int> kind;            // (n_sensor) index in component_kinds()
  std::vector<int> index;           // (n_sensor) the element in its kind's arrays
  std::vector<std::string> name;    // (n_sensor) cold
  std::vector<std::string> target;  // (n_sensor) cold: the element in words ("anchor 'A1'")
  int size() const { return static_cast<int>(kind.size()); }
};

// Phases of a procedure. An impact launches a boulder; an equilibrium relaxes the barrier
// (mass-proportional and/or kinetic damping) until its out-of-balance force is small;
// a dynamic phase just integrates. Any phase may first remove boulders from the net.
enum class PhaseType { kDynamic, kEquilibrium, kImpact };
struct Phase {
  std::string name;
  PhaseType type = PhaseType::kDynamic;
  double duration = 0;  // [s] simulated time (the phase's upper bound)
  // Rayleigh damping C = alpha M + beta K, in any phase (booked as damping in the ledger):
  double damping = 0;            // [1/s] mass-proportional coefficient alpha
  double stiffness_damping = 0;  // [s] stiffness-proportional coefficient beta (elastic K)
  double residual_tol = 0;       // [-] equilibrium ends when max residual / weight below this
  bool kinetic_damping = false;  // dynamic relaxation: zero velocities at kinetic peaks
  // [-] A relaxation (equilibrium with kinetic damping) steps at this fraction of the
  // critical step estimated in its current state, never below the scene's dt: the static
  // answer does not depend on the step. 0: the scene's dt.
  double step_ratio = 0;
  std::vector<int> remove;  // boulders taken out of the scene at the phase start
  // Impact: the boulder launched at the phase start (-1: none).
  int boulder = -1;
  Vec3 launch_position = Vec3::Zero();  // [m] centre of mass
  Vec3 launch_velocity = Vec3::Zero();  // [m/s]
  double stop_speed = 0;                // [m/s] > 0: the impact ends once the boulder, after contact,
                                        //   moves slower than this (it has stopped in the net)
  bool driven = false;                  // the boulder keeps its launch velocity (no rotation) for the
                                        //   whole phase, like a winch: a quasi-static pull test
};

// What the measures of summary.json need to know about the barrier: the longitudinal
// cables whose distance is the barrier height, and the span of the impacted module.
struct MeasureSpec {
  std::vector<std::vector<int>> upper, lower;  // node chains of the upper / lower cables
  int span_a = -1, span_b = -1;                // nodes bounding the impacted module along the barrier
  Vec3 direction = Vec3::Zero();               // [-] impact direction (0: the first launch's, else gravity)
};

struct Output {
  double frame_rate = 500;    // [Hz] node positions and element forces
  double force_rate = 10000;  // [Hz] named sensor series
  double max_bytes = 20e9;    // [B] largest run.h5 the phases may write ([output] max_size_gb)
  std::string where;          // cold: "file:line:col" of max_size_gb (or of [output]), for its message
};

// Selective mass scaling ([solver] mass_scaling_dt): what was added to reach the step.
struct MassScaling {
  double target_dt = 0;    // [s] asked for; 0: no scaling
  double dt_critical = 0;  // [s] estimate after scaling
  double added_kg = 0;     // [kg] mass added to the nodes
  double added_rel = 0;    // [-] added / the nodes' total mass before
  int nodes = 0;           // nodes whose mass was raised
};

// One of the scene's assumptions run the other way ([[sensitivity]]): what `netfall study
// sensitivity` varies, one at a time, to say how much each choice moves the results.
struct SensitivityCase {
  std::string name;               // what is varied ("module join")
  std::string basis;              // what the scene assumes, and on what grounds
  std::vector<std::string> sets;  // the overrides giving the alternative (--set syntax)
};

struct Model {
  // Scene provenance (stored in run.h5).
  std::string scene_path, scene_text;      // scene_text: as run (changes included)
  std::string scene_file_text;             // the file's own text
  std::vector<std::string> scene_changes;  // what changed it: "--set key=value", "erase key"

  double dt = 1e-5;           // [s] time step
  double dt_critical = kInf;  // [s] estimated explicit stability limit
  Vec3 gravity{0, 0, -9.81};  // [m/s^2]
  uint32_t effects = 0;       // Effect bits with work in this scene
  // Stops a run when the energy balance error exceeds this share of the reference energy.
  double instability_energy_rel = 0.25;  // [-]
  // [m] [solver] perturbation: every free node starts this far (per coordinate, a fixed
  // pseudo-random sign and size in [-1, 1] of it) from its built position; 0: none. For
  // measuring how far a change at round-off carries (the accuracy study's noise floor).
  double perturbation = 0;
  MassScaling mass_scaling;

  Nodes nodes;
  Bars bars;
  std::vector<CableInfo> cables;
  Anchors anchors;
  Bodies bodies;
  ContactLaw contact;
  ContactSet contact_set;
  Ground ground;
  Dissipators dissipators;
  Clips clips;
  Posts posts;
  RingNets rings;
  SlidingCables sliding;
  Sensors sensors;
  std::vector<Phase> phases;
  MeasureSpec measures;
  Output output;
  std::vector<SensitivityCase> sensitivity;  // cold: the scene's assumption alternatives
  // Data of the kinds that keep it in their own files (base/slots.h), e.g. [[load]].
  KindSlots slots;

  // Kernels of the component kinds present, in registry order (one call per kind).
  std::vector<void (*)(const Model&, State&)> force_kernels, drift_kernels, gather_kernels;
  std::vector<void (*)(const Model&, State&, double)> kick_kernels;
  std::vector<void (*)(const Model&, State&, double)> damping_kernels;  // stiffness-proportional
  // Cold, for --profile: the component kind (index in component_kinds()) of each force and
  // gather kernel.
  std::vector<int> force_kernel_kind, gather_kernel_kind;

  bool has(Effect e) const { return (effects & e) != 0; }
};

}  // namespace nf
