#include "contact/contact.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace nf::contact {

namespace {

// The candidate lists' skin, relative to the body's bounding radius [-]: wider lists are
// rebuilt less often (a build tests every primitive) but test more primitives each step.
constexpr double kContactSkin = 0.2;

// [m] The default line penalty is the point penalty over this length of rope: a ring side
// (0.2-0.25 m) lying on a face is then about twice as stiff as one point contact.
constexpr double kLinePenaltyLength = 0.1;

ContactLaw read_law(Table& t, double def_k, bool lines) {
  ContactLaw L;
  L.stiffness = t.number("stiffness", def_k, Range::open_closed(0, 1e12));  // [N/m]
  if (lines)
    L.line_stiffness =
        t.number("line_stiffness", L.stiffness / kLinePenaltyLength, Range::open_closed(0, 1e13));  // [N/m^2]
  L.damping_ratio = t.number("damping_ratio", 0.0, Range::closed(0, 10));                           // [-]
  L.friction = t.number("friction", 0.5, Range::non_negative());                                    // [-]
  L.tangential_ratio = t.number("tangential_ratio", 0.5, Range::open_closed(0, 10));                // [-]
  return L;
}

// The dashpot and the friction spring of one contact at its point, on top of its elastic
// normal force fe [N] >= 0 along n (unit, from the body to the deformable side). vrel [m/s]
// velocity of that side relative to the body at the point, meff [kg]. Returns their force
// on the deformable side [N]; the total normal force fe + dashpot stays >= 0.
inline Vec3 dissipative(const ContactLaw& L, bool friction, double fe, const Vec3& n, const Vec3& vrel, double meff,
                        Vec3& u, double dt, State& s, double& elastic) {
  const double k = L.stiffness;
  const double c = 2 * L.damping_ratio * std::sqrt(k * meff);
  const double rate = -n.dot(vrel);           // [m/s] d(delta)/dt
  const double fd = std::max(c * rate, -fe);  // [N] dashpot, clipped
  s.energy.contact_damping += fd * rate * dt;
  Vec3 F = fd * n;
  if (friction && L.friction > 0) {
    const double kt = L.tangential_ratio * k;
    u -= u.dot(n) * n;  // keep the spring in the current tangent plane
    const double u_old = u.norm();
    const Vec3 vt = vrel - vrel.dot(n) * n;
    u += vt * dt;
    const double ulen = u.norm();
    const double cap = L.friction * (fe + fd) / kt;
    if (ulen > cap) {
      // Slip: the spring stays at the Coulomb limit; the slip's work is dissipated, at the
      // mean of the old and new spring force (the integrator's work over the step).
      s.energy.friction += 0.5 * kt * (std::min(u_old, ulen) + cap) * (ulen - cap);
      u *= cap / ulen;
    }
    F -= kt * u;
    elastic += 0.5 * kt * u.squaredNorm();
  }
  return F;
}

// A point's penalty contact: delta [m] > 0 along the unit normal n. Returns the force on
// the deformable side [N].
inline Vec3 point_penalty(const ContactLaw& L, bool friction, double delta, const Vec3& n, const Vec3& vrel,
                          double meff, Vec3& u, double dt, State& s, double& elastic) {
  const double fe = L.stiffness * delta;
  elastic += 0.5 * L.stiffness * delta * delta;
  return fe * n + dissipative(L, friction, fe, n, vrel, meff, u, dt, s, elastic);
}

// Ends a contact: its tangential spring energy is dissipated, not lost from the ledger.
inline void release(const ContactLaw& L, Vec3& u, uint8_t& on, State& s) {
  s.energy.friction += 0.5 * L.tangential_ratio * L.stiffness * u.squaredNorm();
  u.setZero();
  on = 0;
}

inline double clamp01(double t) { return t < 0 ? 0 : (t > 1 ? 1 : t); }

// The parameter t in [0, 1] of the point of segment a + t d closest to c.
inline double closest_param(const Vec3& a, const Vec3& d, const Vec3& c) {
  const double dd = d.squaredNorm();
  return dd > 0 ? clamp01((c - a).dot(d) / dd) : 0;
}

// The face lines of phi(t) = max_k (alpha_k + beta_k t) along a + t (b - a) in the body
// frame, each face's alpha and beta computed once (a walk of the envelope visits every face
// per kink), and k0, the line on top at t = 0.
struct FaceLines {
  FaceLines(const Shape& sh, const Vec3& a, const Vec3& b) {
    // (polyhedron_from_planes builds 1 to kMaxFaces faces; the clamp says so to the compiler)
    nf = std::clamp(static_cast<int>(sh.normal.size()), 1, Shape::kMaxFaces);
    const Vec3 d = b - a;
    for (int j = 0; j < nf; ++j) {
      al[j] = sh.normal[j].dot(a) - sh.offset[j];
      be[j] = sh.normal[j].dot(d);
      if (al[j] > al[k0] || (al[j] == al[k0] && be[j] > be[k0])) k0 = j;
    }
  }
  // The envelope's next kink after line k: the line that rises above it first and where
  // (tn), or -1 and tn = 1 when line k stays on top to t = 1.
  int next(int k, double& tn) const {
    tn = 1;
    int jn = -1;
    for (int j = 0; j < nf; ++j) {
      if (be[j] <= be[k]) continue;
      const double tj = (al[k] - al[j]) / (be[j] - be[k]);
      if (tj < tn || (tj == tn && jn >= 0 && be[j] > be[jn])) {
        tn = tj;
        jn = j;
      }
    }
    return jn;
  }
  int nf = 1, k0 = 0;
  double al[Shape::kMaxFaces], be[Shape::kMaxFaces];  // [m]
};

}  // namespace

double segment_depth(const Shape& sh, const Vec3& a, const Vec3& b, double& t, Vec3& N) {
  // phi(t) = max_k (alpha_k + beta_k t), convex: walk its upper envelope from t = 0.
  const FaceLines f(sh, a, b);
  const double* al = f.al;
  const double* be = f.be;
  int k = f.k0;
  t = 0;
  for (int guard = 0; guard < f.nf + 1; ++guard) {
    if (be[k] >= 0) break;  // rising from here: minimum at t
    double tn;
    const int jn = f.next(k, tn);
    if (jn < 0) {
      t = 1;  // line k stays on top and keeps falling to the end
      N = sh.normal[k];
      return al[k] + be[k];
    }
    t = std::max(t, tn);
    if (be[jn] >= 0) {
      // Minimum at the kink between faces k and jn: the combination whose slope is zero.
      const double lam = be[jn] / (be[jn] - be[k]);
      N = lam * sh.normal[k] + (1 - lam) * sh.normal[jn];
      return al[k] + be[k] * t;
    }
    k = jn;
  }
  N = sh.normal[k];
  return al[k] + be[k] * t;
}

namespace {

// Adds the integrals of psi = p + q t over the part of [u, v] where psi > 0 (t the segment
// parameter) with outward normal n. Simpson's rule is exact for these quadratics.
inline void add_linear_piece(double p, double q, double u, double v, const Vec3& n, LinePenetration& r) {
  double pu = p + q * u, pv = p + q * v;
  if (pu <= 0 && pv <= 0) return;
  if (pu < 0) u = -p / q, pu = 0;
  if (pv < 0) v = -p / q, pv = 0;
  if (!(v > u)) return;
  const double w = v - u, m = 0.5 * (u + v), pm = 0.5 * (pu + pv);
  r.e += w / 3 * (pu * pu + pu * pv + pv * pv);
  r.g0 += (0.5 * w * (pu + pv)) * n;
  r.g1 += (w / 6 * (pu * u + 4 * pm * m + pv * v)) * n;
}

}  // namespace

bool polyhedron_line(const Shape& sh, const Vec3& a, const Vec3& b, LinePenetration& r) {
  // psi(t) = -max_k (alpha_k + beta_k t): walk the upper envelope of the face lines from
  // t = 0 to 1 (as segment_depth does), integrating each face's piece.
  const FaceLines f(sh, a, b);
  int k = f.k0;
  r = LinePenetration{};
  double t = 0;
  for (int guard = 0; guard < f.nf + 1 && t < 1; ++guard) {
    double tn;
    const int jn = f.next(k, tn);
    tn = std::max(t, tn);
    add_linear_piece(-f.al[k], -f.be[k], t, tn, sh.normal[k], r);
    // phi is convex: outside and rising at the piece's end, it stays outside to t = 1.
    if (jn < 0 || (f.be[k] >= 0 && f.al[k] + f.be[k] * tn >= 0)) break;
    t = tn;
    k = jn;
  }
  return r.e > 0;
}

bool sphere_line(double R, const Vec3& a, const Vec3& b, LinePenetration& r) {
  // In the arc length u from the line's point closest to the centre: rho = hypot(r0, u),
  // psi = R - rho, n = (p + u e) / rho; the integrals in closed form.
  r = LinePenetration{};
  const Vec3 d = b - a;
  const double L = d.norm();
  if (!(L > 0)) return false;
  const Vec3 e = d / L;
  const double s0 = -a.dot(e);  // [m] the closest point's arc length from a
  const Vec3 p = a + s0 * e;    // [m] and its position
  const double r0 = p.norm();
  if (!(r0 < R)) return false;
  const double h = std::sqrt((R - r0) * (R + r0));
  const double u1 = std::max(0.0, s0 - h) - s0, u2 = std::min(L, s0 + h) - s0;
  if (!(u2 > u1)) return false;
  const Vec3 ph = r0 > 0 ? Vec3(p / r0) : Vec3::Zero();
  struct Prim {
    double e, q0, q1, q2;
  };
  auto prim = [&](double u) {
    const double rho = std::hypot(r0, u), S = r0 > 0 ? r0 * std::asinh(u / r0) : 0.0;
    return Prim{(R * R + r0 * r0) * u + u * u * u / 3 - R * (u * rho + r0 * S),  // int psi^2
                R * S - r0 * u,                                                  // int psi r0 / rho
                R * rho - 0.5 * u * u,                                           // int psi u / rho
                0.5 * R * (u * rho - r0 * S) - u * u * u / 3};                   // int psi u^2 / rho
  };
  const Prim A = prim(u1), B = prim(u2);
  const double E = B.e - A.e, Q0 = B.q0 - A.q0, Q1 = B.q1 - A.q1, Q2 = B.q2 - A.q2;
  const Vec3 g0 = Q0 * ph + Q1 * e;         // int psi n du [m^2]
  const Vec3 gu = (r0 * Q1) * ph + Q2 * e;  // int psi n u du [m^3]
  r.e = std::max(0.0, E) / L;
  r.g0 = g0 / L;
  r.g1 = (s0 * g0 + gu) / (L * L);
  return r.e > 0;
}

double primitive_stiffness(const ContactLaw& L, double length, double rb) {
  return length > 0 ? 0.5 * L.line_stiffness * std::min(length, 2 * rb) : L.stiffness;
}

void build(Table& root, ModelBuilder& b) {
  Table c = root.table("contact");
  b.m.contact = read_law(c, 1e7, true);
  c.finish();
  Table g = root.table("ground");
  if (g.present()) {
    b.m.ground.point = g.vec3("point", Vec3::Zero());
    const Vec3 n = g.vec3("normal", Vec3::UnitZ());
    if (!(n.norm() > 0)) g.error("normal", "expected a non-zero vector");
    b.m.ground.normal = n.norm() > 0 ? n.normalized() : Vec3::UnitZ();
    b.m.ground.law = read_law(g, 1e7, false);
    g.finish();
    b.m.effects |= kGround;
  }
}

namespace {

// Applies contact force F [N] at parameter t of node i0's segment to i1 (a point: i0 = i1)
// and its reaction to body bi at q [m].
inline void apply(State& s, int i0, int i1, double t, const Vec3& F, const Vec3& arm, Vec3& fb, Vec3& tb) {
  s.f[i0] += (1 - t) * F;
  s.f[i1] += t * F;
  fb -= F;
  tb -= arm.cross(F);
}

// The effective mass [kg] of a contact at parameter t between nodes i0 and i1 and body bi.
inline double effective_mass(const Model& m, const State& s, int bi, int i0, int i1, double t) {
  const double* inertia = node_inertia(m, s);  // [kg]
  const double mseg = (1 - t) * inertia[i0] + t * inertia[i1];
  const double M = inertial_mass(m, s, bi);
  return mseg * M / (mseg + M);
}

// Segment i0-i1 against body bi (rotation R): the line contact's elastic forces, its energy
// in `elastic`, and the dashpot and friction at its resultant point. False: not in contact.
bool line_contact(const Model& m, State& s, int bi, const Mat3& R, int i0, int i1, Vec3& u, double& elastic, Vec3& fb,
                  Vec3& tb) {
  const ContactLaw& L = m.contact;
  const Shape& sh = m.bodies.shape[bi];
  const Vec3 c = s.bx[bi], a = s.x[i0], b = s.x[i1];
  LinePenetration lp;
  if (sh.kind == Shape::kSphere) {
    if (!sphere_line(sh.radius, a - c, b - c, lp)) return false;
  } else {
    if (!polyhedron_line(sh, R.transpose() * (a - c), R.transpose() * (b - c), lp)) return false;
    lp.g0 = R * lp.g0, lp.g1 = R * lp.g1;
  }
  const Vec3 d = b - a;
  const double len = d.norm(), kl = L.line_stiffness * len;  // [m], [N/m]
  const double E = 0.5 * kl * lp.e;                          // [J]
  const Vec3 G0 = kl * lp.g0, G1 = kl * lp.g1;               // [N]
  const double fe = G0.norm();
  if (!(fe > 0)) return false;
  elastic += E;
  // E = k_l / 2 |b - a| integral psi^2 dt: its length factor pulls the ends together.
  const Vec3 axial = (E / (len * len)) * d;
  const Vec3 Fa = G0 - G1 + axial, Fb = G1 - axial;
  s.f[i0] += Fa;
  s.f[i1] += Fb;
  fb -= Fa + Fb;
  tb -= (a - c).cross(Fa) + (b - c).cross(Fb);
  // The dashpot and friction at the resultant point, along the resultant.
  const Vec3 n = G0 / fe;
  const double t = clamp01(G1.dot(n) / fe);
  const Vec3 arm = a + t * d - c;
  const Vec3 vrel = (1 - t) * s.v[i0] + t * s.v[i1] - (s.bv[bi] + s.bw[bi].cross(arm));
  const double meff = effective_mass(m, s, bi, i0, i1, t);
  const Vec3 F = dissipative(L, m.has(kContactFriction), fe, n, vrel, meff, u, s.dt, s, elastic);
  apply(s, i0, i1, t, F, arm, fb, tb);
  return true;
}

// A lone node i against body bi: the point penalty. False: not in contact.
bool point_contact(const Model& m, State& s, int bi, const Mat3& R, int i, Vec3& u, double& elastic, Vec3& fb,
                   Vec3& tb) {
  const Shape& sh = m.bodies.shape[bi];
  const Vec3 c = s.bx[bi], q = s.x[i];
  double delta;
  Vec3 n;
  if (sh.kind == Shape::kSphere) {
    const Vec3 r = q - c;
    const double dist = r.norm();
    delta = sh.radius - dist;
    n = dist > 0 ? Vec3(r / dist) : Vec3(Vec3::UnitZ());
  } else {
    double t;
    Vec3 Nb;
    const Vec3 qb = R.transpose() * (q - c);
    delta = -segment_depth(sh, qb, qb, t, Nb);
    n = R * Nb;
  }
  if (!(delta > 0)) return false;
  const Vec3 arm = q - c;
  const Vec3 vrel = s.v[i] - (s.bv[bi] + s.bw[bi].cross(arm));
  const Vec3 F = point_penalty(m.contact, m.has(kContactFriction), delta, n, vrel, effective_mass(m, s, bi, i, i, 0), u,
                               s.dt, s, elastic);
  apply(s, i, i, 0, F, arm, fb, tb);
  return true;
}

}  // namespace

void boulder_stage(const Model& m, State& s) {
  const ContactLaw& L = m.contact;
  const ContactSet& cs = m.contact_set;
  const int nbar = cs.segments();
  const int nprim = nbar + static_cast<int>(cs.lone_node.size());
  const bool rings = m.rings.size() > 0;
  double elastic = 0;
  int active = 0;
  const int nn = m.nodes.size();
  for (int bi = 0; bi < m.bodies.size(); ++bi) {
    if (!s.active[bi]) {
      s.contact_list_ok[bi] = 0;  // parked: positions may jump before it is back
      continue;
    }
    const Shape& sh = m.bodies.shape[bi];
    const Vec3 c = s.bx[bi];
    const Mat3 R = s.bq[bi].toRotationMatrix();
    const double rb = sh.bound_radius;
    Vec3 fb = Vec3::Zero(), tb = Vec3::Zero();
    Vec3* u = s.contact_u.data() + static_cast<size_t>(bi) * nprim;
    uint8_t* on = s.contact_on.data() + static_cast<size_t>(bi) * nprim;
    int* list = s.contact_list.data() + static_cast<size_t>(bi) * nprim;
    Vec3* xb = s.contact_list_x.data() + static_cast<size_t>(bi) * nn;
    auto ends = [&](int p, int& i0, int& i1) {
      const bool seg = p < nbar;
      i0 = seg ? cs.seg0[p] : cs.lone_node[p - nbar];
      i1 = seg ? cs.seg1[p] : i0;
      return seg;
    };
    // Broad phase. A primitive outside the sphere grown by the skin at the build stays
    // outside the sphere while the body and its nodes have each moved less than half the
    // skin (a segment's points move no more than its ends), so only the list is tested.
    const double skin = kContactSkin * rb, half2 = 0.25 * skin * skin;  // [m], [m^2]
    bool build = !s.contact_list_ok[bi] || (c - s.contact_list_c[bi]).squaredNorm() >= half2;
    for (int i = 0; i < nn && !build; ++i) build = (s.x[i] - xb[i]).squaredNorm() >= half2;
    if (build) {
      const double reach2 = (rb + skin) * (rb + skin);
      int n = 0;
      for (int p = 0; p < nprim; ++p) {
        int i0, i1;
        ends(p, i0, i1);
        const Vec3 a = s.x[i0], d = s.x[i1] - a;
        // A non-finite state fails the test and is listed nowhere.
        if ((a + closest_param(a, d, c) * d - c).squaredNorm() < reach2)
          list[n++] = p;
        else if (on[p])
          release(L, u[p], on[p], s);
      }
      s.contact_list_n[bi] = n;
      std::copy(s.x.begin(), s.x.begin() + nn, xb);
      s.contact_list_c[bi] = c;
      s.contact_list_ok[bi] = 1;
      ++s.contact_list_builds;
    }
    const int nlist = s.contact_list_n[bi];
    for (int li = 0; li < nlist; ++li) {
      const int p = list[li];
      int i0, i1;
      const bool seg = ends(p, i0, i1);
      // A torn ring no longer holds the boulder.
      if (rings && seg && cs.seg_ring[p] >= 0 && s.ring.broken[cs.seg_ring[p]]) {
        if (on[p]) release(L, u[p], on[p], s);
        continue;
      }
      const Vec3 a = s.x[i0], z = s.x[i1];
      // The segment's closest point to the centre against the bounding sphere.
      const Vec3 d = z - a;
      if (!((a + closest_param(a, d, c) * d - c).squaredNorm() < rb * rb)) {  // also skips a non-finite state
        if (on[p]) release(L, u[p], on[p], s);
        continue;
      }
      // (a segment of zero length presses as a point)
      const bool touching = seg && d.squaredNorm() > 0 ? line_contact(m, s, bi, R, i0, i1, u[p], elastic, fb, tb)
                                                       : point_contact(m, s, bi, R, i0, u[p], elastic, fb, tb);
      if (!touching) {
        if (on[p]) release(L, u[p], on[p], s);
        continue;
      }
      on[p] = 1;
      ++active;
    }
    s.bf[bi] += fb;
    s.bt[bi] += tb;
  }
  s.contact_elastic = elastic;
  s.n_contacts = active;
}

double body_contact_stiffness(const Model& m, const State& s, int b) {
  const ContactSet& cs = m.contact_set;
  const int nbar = cs.segments(), nprim = nbar + static_cast<int>(cs.lone_node.size());
  const uint8_t* on = s.contact_on.data() + static_cast<size_t>(b) * nprim;
  const double rb = m.bodies.shape[b].bound_radius;
  double k = 0;
  for (int p = 0; p < nprim; ++p)
    if (on[p])
      k += p < nbar ? 2 * primitive_stiffness(m.contact, (s.x[cs.seg1[p]] - s.x[cs.seg0[p]]).norm(), rb)
                    : m.contact.stiffness;
  return k;
}

std::string deepest_contact(const Model& m, const State& s, int b) {
  const ContactSet& cs = m.contact_set;
  const int nbar = cs.segments(), nprim = nbar + static_cast<int>(cs.lone_node.size());
  const uint8_t* on = s.contact_on.data() + static_cast<size_t>(b) * nprim;
  const Shape& sh = m.bodies.shape[b];
  const Mat3 R = s.bq[b].toRotationMatrix();
  double deepest = 0;
  std::string what;
  for (int p = 0; p < nprim; ++p) {
    if (!on[p]) continue;
    const int i0 = p < nbar ? cs.seg0[p] : cs.lone_node[p - nbar], i1 = p < nbar ? cs.seg1[p] : i0;
    const Vec3 a = s.x[i0] - s.bx[b], z = s.x[i1] - s.bx[b];
    double t, depth;
    Vec3 N;
    if (sh.kind == Shape::kSphere)
      depth = sh.radius - (a + closest_param(a, z - a, Vec3::Zero()) * (z - a)).norm();
    else
      depth = -segment_depth(sh, R.transpose() * a, R.transpose() * z, t, N);
    if (depth <= deepest) continue;
    deepest = depth;
    char buf[64];
    std::snprintf(buf, sizeof buf, " (%.3g m deep)", depth);
    what = (p < nbar ? "segment '" + m.nodes.name[i0] + "' - '" + m.nodes.name[i1] + "'"
                     : "node '" + m.nodes.name[i0] + "'") +
           buf;
  }
  return what;
}

void ground_stage(const Model& m, State& s) {
  const Ground& g = m.ground;
  const bool friction = m.has(kContactFriction) && g.law.friction > 0;
  const double dt = s.dt;
  double elastic = 0;
  Vec3* u = s.ground_u.data();
  const double* inertia = node_inertia(m, s);  // [kg] (the dashpot's mass)
  // Nodes.
  for (int i = 0; i < m.nodes.size(); ++i) {
    const double h = (s.x[i] - g.point).dot(g.normal);
    if (h >= 0 || s.inv_mass[i] == 0) {
      if (u[i].squaredNorm() > 0) {
        uint8_t dummy = 1;
        release(g.law, u[i], dummy, s);
      }
      continue;
    }
    s.f[i] += point_penalty(g.law, friction, -h, g.normal, s.v[i], inertia[i], u[i], dt, s, elastic);
  }
  // Bodies: the sphere's lowest point, or every vertex of a polyhedron.
  int slot = m.nodes.size();
  for (int bi = 0; bi < m.bodies.size(); ++bi) {
    const Shape& sh = m.bodies.shape[bi];
    const Mat3 R = s.bq[bi].toRotationMatrix();
    if (!s.active[bi]) {
      slot += sh.kind == Shape::kSphere ? 1 : static_cast<int>(sh.vertex.size());
      continue;
    }
    const int nv = sh.kind == Shape::kSphere ? 1 : static_cast<int>(sh.vertex.size());
    for (int k = 0; k < nv; ++k, ++slot) {
      const Vec3 arm = sh.kind == Shape::kSphere ? Vec3(-sh.radius * g.normal) : Vec3(R * sh.vertex[k]);
      const Vec3 p = s.bx[bi] + arm;
      const double h = (p - g.point).dot(g.normal);
      if (h >= 0) {
        if (u[slot].squaredNorm() > 0) {
          uint8_t dummy = 1;
          release(g.law, u[slot], dummy, s);
        }
        continue;
      }
      const Vec3 vp = s.bv[bi] + s.bw[bi].cross(arm);
      const Vec3 F = point_penalty(g.law, friction, -h, g.normal, vp, inertial_mass(m, s, bi), u[slot], dt, s, elastic);
      s.bf[bi] += F;
      s.bt[bi] += arm.cross(F);
    }
  }
  s.ground_elastic = elastic;
}

}  // namespace nf::contact
