#pragma once
// Data of the ring nets: Model part and State part (filled by the ring net model, see the
// design note at the top of components/ring_net.cpp).
//
// A ring has 4 nodes, its contact points with its neighbours, in loop order
// SW(0), SE(1), NE(2), NW(3) (u to the right, v up), and 7 linkages:
//   sides      0: SW-SE, 1: SE-NE, 2: NE-NW, 3: NW-SW   elastoplastic, tension and compression
//   diagonals  4: SW-NE, 5: SE-NW                       elastoplastic, tension and compression
//   perimeter  6: the closed loop SW-SE-NE-NW-SW        tension only, rest length pi D
// Neighbouring rings share contact nodes: the net is one connected graph.
#include <cstdint>
#include <string>
#include <vector>

#include "base/types.h"

namespace nf {

struct Model;

// One-dimensional elastoplastic law with linear kinematic hardening: elastic stiffness k up
// to f - hp ep = fy in tension or -fyc in compression, then tangent k2 = k hp / (k + hp).
// fy = fyc = kInf: elastic.
struct RingLaw {
  double k = 0;       // [N/m] elastic stiffness
  double fy = kInf;   // [N] yield force (tension)
  double fyc = kInf;  // [N] yield force in compression (= fy unless a scene caps it)
  double k2 = 0;      // [N/m] post-yield tangent stiffness (scene value, 0 <= k2 < k)
  double hp = 0;      // [N/m] plastic modulus k k2 / (k - k2) (derived)
};

// A ring type: wire bundle and the three laws (see ring_net.cpp for the default set).
struct RingType {
  std::string name;                   // cold: "R275"
  double diameter = 0;                // [m] D
  int windings = 0;                   // [-] turns of wire in the bundle
  double wire_diameter = 0;           // [m]
  double wire_youngs = 0;             // [Pa]
  double density = 0;                 // [kg/m^3]
  double ultimate_tension = kInf;     // [N] ring (wire) tension at rupture; kInf: never
  double bundle_area = 0;             // [m^2] windings pi d_w^2 / 4 (derived)
  double wire_length = 0;             // [m] pi D: rest length of the perimeter (derived)
  double mass = 0;                    // [kg] density wire_length bundle_area (derived)
  RingLaw side, diagonal, perimeter;  // perimeter.k = E A_bundle / (pi D)
  bool builtin = false;               // cold: a built-in type the scene did not define
};

// Cold description of one [[ring_net]]: R alternated rows of N rings.
// Its nodes form a square lattice of pitch D/sqrt(2) along u and v; node [i, j] sits at
// origin + (i u + j v) D/sqrt(2) and is named "<net>[i,j]". Ring c of row r occupies the
// lattice cell whose SW corner is [2c + r%2, r] (odd rows are shifted by D/sqrt(2)).
struct RingNetInfo {
  std::string name;
  int type = 0;  // index in RingNets::types
  int rows = 0, rings_per_row = 0;
  int first_ring = 0, n_rings = 0;
  Vec3 origin = Vec3::Zero();  // [m] node [0,0] (SW contact point of ring r0 c0)
  Vec3 u = Vec3::UnitX();      // [-] unit, along the rows
  Vec3 v = Vec3::UnitZ();      // [-] unit, across the rows
  double pitch = 0;            // [m] lattice spacing D/sqrt(2)
  // Border nodes (belonging to one ring only, where edge cables pass), in order:
  // bottom: the S nodes of row 0 by increasing u; top: the N nodes of row R-1 by
  // increasing u; left / right: the free nodes of the first / last ring of every row, by
  // increasing v. Corner nodes are in two lists.
  std::vector<int> bottom, top, left, right;
  // Index of ring (row, col) of this net in RingNets.
  int ring_at(int row, int col) const { return first_ring + row * rings_per_row + col; }
};

// Per-linkage arrays (rest lengths: K = 6 per ring, plastic elongations: K = 7) are stored
// by groups of 4 rings, linkage-major within a group, so that linkage k of 4 consecutive
// rings is one vector load for the SIMD kernel: value k of ring r is at
// linkage_at(r, k, K), and those of one ring are kRingStride apart. Sized for whole groups.
constexpr int kRingStride = 4;
inline size_t linkage_at(int r, int k, int K) {
  return static_cast<size_t>(r / kRingStride) * kRingStride * K + kRingStride * k + r % kRingStride;
}
inline size_t linkage_size(int n_ring, int K) {
  return static_cast<size_t>((n_ring + kRingStride - 1) / kRingStride) * kRingStride * K;
}

struct RingNets {
  std::vector<RingType> types;    // scene [[ring_type]] tables and the built-ins used
  std::vector<RingNetInfo> nets;  // cold
  // Hot, per ring:
  std::vector<int> node;     // (4 n_ring) SW, SE, NE, NW
  std::vector<int> type;     // (n_ring) index in types
  std::vector<double> rest;  // (6 n_ring, by groups: linkage_at) [m] rest lengths of
                             //   sides 0-3, diagonals 4-5
  std::vector<int> net;      // (n_ring) owning net (cold use)
  int size() const { return static_cast<int>(type.size()); }
  double rest_of(int r, int k) const { return rest[linkage_at(r, k, 6)]; }  // [m]
};

struct RingNetState {
  std::vector<double> plastic;    // (7 n_ring, by groups: linkage_at) [m] plastic elongation
                                  //   of linkages 0..6
  std::vector<double> perimeter;  // (n_ring) [N] perimeter (wire) tension, last evaluation:
                                  //   the quantity checked against the ultimate
  std::vector<double> tension;    // (n_ring) [N] strand tension: perimeter + largest side
                                  //   force (2-point traction pulls with twice it)
  std::vector<double> peak;       // (n_ring) [N] largest perimeter tension so far
  std::vector<uint8_t> broken;    // (n_ring) 1 once the ring ruptured (it carries nothing)
  std::vector<double> broken_t;   // (n_ring) [s] time of rupture (kInf while intact)
  double peak_all = 0;            // [N] largest perimeter tension over the net(s)
  double peak_phase = 0;          // [N] the same since the phase started
  int broken_at_phase = 0;        // n_broken when the phase started
  int peak_ring = -1;             // ring where it occurred
  int n_broken = 0;               // rings ruptured so far
  double plastic_of(int r, int k) const { return plastic[linkage_at(r, k, 7)]; }  // [m]
};

}  // namespace nf
