#include "contact/contact.h"

#include <algorithm>
#include <cmath>

namespace nf::contact {

namespace {

// The candidate lists' skin, relative to the body's bounding radius [-]: wider lists are
// rebuilt less often (a build tests every primitive) but test more primitives each step.
constexpr double kContactSkin = 0.2;

ContactLaw read_law(Table& t, double def_k) {
  ContactLaw L;
  L.stiffness = t.number("stiffness", def_k, Range::open_closed(0, 1e12));            // [N/m]
  L.damping_ratio = t.number("damping_ratio", 0.0, Range::closed(0, 10));             // [-]
  L.friction = t.number("friction", 0.5, Range::non_negative());                      // [-]
  L.tangential_ratio = t.number("tangential_ratio", 0.5, Range::open_closed(0, 10));  // [-]
  return L;
}

// One penalty contact. delta [m] > 0, N the generalised normal pointing from the body to
// the deformable side (|N| <= 1), vrel [m/s] velocity of that side relative to the body
// at the contact point, meff [kg]. Returns the force on the deformable side [N].
inline Vec3 penalty(const ContactLaw& L, bool friction, double delta, const Vec3& N, const Vec3& vrel, double meff,
                    Vec3& u, double dt, State& s, double& elastic) {
  const double nn = N.norm();
  const Vec3 n = N / nn;
  const double k = L.stiffness;
  const double c = 2 * L.damping_ratio * std::sqrt(k * meff);
  const double rate = -N.dot(vrel);  // [m/s] d(delta)/dt
  double fn = k * delta + c * rate;  // along N
  if (fn < 0) fn = 0;
  // Dashpot work, and the spring energy lost when the force is clipped at zero.
  s.energy.contact_damping += (fn - k * delta) * rate * dt;
  elastic += 0.5 * k * delta * delta;
  Vec3 F = fn * N;
  if (friction && L.friction > 0) {
    const double kt = L.tangential_ratio * k;
    const double fn_mag = fn * nn;
    u -= u.dot(n) * n;  // keep the spring in the current tangent plane
    const double u_old = u.norm();
    const Vec3 vt = vrel - vrel.dot(n) * n;
    u += vt * dt;
    const double ulen = u.norm();
    const double cap = L.friction * fn_mag / kt;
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

}  // namespace

double segment_depth(const Shape& sh, const Vec3& a, const Vec3& b, double& t, Vec3& N) {
  // phi(t) = max_k (alpha_k + beta_k t), convex: walk its upper envelope from t = 0. Each
  // face's alpha and beta are computed once (the walk visits every face per kink).
  // (polyhedron_from_planes builds 1 to kMaxFaces faces; the clamp says so to the compiler)
  const int nf = std::clamp(static_cast<int>(sh.normal.size()), 1, Shape::kMaxFaces);
  double al[Shape::kMaxFaces], be[Shape::kMaxFaces];
  const Vec3 d = b - a;
  int k = 0;
  for (int j = 0; j < nf; ++j) {
    al[j] = sh.normal[j].dot(a) - sh.offset[j];
    be[j] = sh.normal[j].dot(d);
    if (al[j] > al[k] || (al[j] == al[k] && be[j] > be[k])) k = j;
  }
  t = 0;
  for (int guard = 0; guard < nf + 1; ++guard) {
    if (be[k] >= 0) break;  // rising from here: minimum at t
    double tn = 1;
    int jn = -1;
    for (int j = 0; j < nf; ++j) {
      if (be[j] <= be[k]) continue;
      const double tj = (al[k] - al[j]) / (be[j] - be[k]);
      if (tj < tn || (tj == tn && jn >= 0 && be[j] > be[jn])) {
        tn = tj;
        jn = j;
      }
    }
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

void build(Table& root, ModelBuilder& b) {
  Table c = root.table("contact");
  b.m.contact = read_law(c, 1e7);
  c.finish();
  Table g = root.table("ground");
  if (g.present()) {
    b.m.ground.point = g.vec3("point", Vec3::Zero());
    const Vec3 n = g.vec3("normal", Vec3::UnitZ());
    if (!(n.norm() > 0)) g.error("normal", "expected a non-zero vector");
    b.m.ground.normal = n.norm() > 0 ? n.normalized() : Vec3::UnitZ();
    b.m.ground.law = read_law(g, 1e7);
    g.finish();
    b.m.effects |= kGround;
  }
}

void boulder_stage(const Model& m, State& s) {
  const ContactLaw& L = m.contact;
  const bool friction = m.has(kContactFriction);
  const double dt = s.dt;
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
    const double M = inertial_mass(m, s, bi);  // [kg]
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
      double t = closest_param(a, d, c);
      Vec3 q = a + t * d;
      if (!((q - c).squaredNorm() < rb * rb)) {  // also skips a non-finite state
        if (on[p]) release(L, u[p], on[p], s);
        continue;
      }
      double delta;
      Vec3 N;
      if (sh.kind == Shape::kSphere) {
        const Vec3 r = q - c;
        const double dist = r.norm();
        delta = sh.radius - dist;
        N = dist > 0 ? Vec3(r / dist) : Vec3(Vec3::UnitZ());
      } else {
        Vec3 Nb;
        const double phi = segment_depth(sh, R.transpose() * (a - c), R.transpose() * (z - c), t, Nb);
        delta = -phi;
        N = R * Nb;
        q = a + t * d;
      }
      if (!(delta > 0)) {
        if (on[p]) release(L, u[p], on[p], s);
        continue;
      }
      on[p] = 1;
      ++active;
      const Vec3 arm = q - c;
      const Vec3 vseg = (1 - t) * s.v[i0] + t * s.v[i1];
      const Vec3 vrel = vseg - (s.bv[bi] + s.bw[bi].cross(arm));
      const double mseg = (1 - t) * m.nodes.mass[i0] + t * m.nodes.mass[i1];
      const double meff = mseg * M / (mseg + M);
      const Vec3 F = penalty(L, friction, delta, N, vrel, meff, u[p], dt, s, elastic);
      if (seg) {
        s.f[i0] += (1 - t) * F;
        s.f[i1] += t * F;
      } else {
        s.f[i0] += F;
      }
      fb -= F;
      tb -= arm.cross(F);
    }
    s.bf[bi] += fb;
    s.bt[bi] += tb;
  }
  s.contact_elastic = elastic;
  s.n_contacts = active;
}

void ground_stage(const Model& m, State& s) {
  const Ground& g = m.ground;
  const bool friction = m.has(kContactFriction) && g.law.friction > 0;
  const double dt = s.dt;
  double elastic = 0;
  Vec3* u = s.ground_u.data();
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
    s.f[i] += penalty(g.law, friction, -h, g.normal, s.v[i], m.nodes.mass[i], u[i], dt, s, elastic);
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
      const Vec3 F = penalty(g.law, friction, -h, g.normal, vp, inertial_mass(m, s, bi), u[slot], dt, s, elastic);
      s.bf[bi] += F;
      s.bt[bi] += arm.cross(F);
    }
  }
  s.ground_elastic = elastic;
}

}  // namespace nf::contact
