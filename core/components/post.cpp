#include "components/post.h"

// Design note: rigid posts
// ------------------------
// A post is a rigid hollow circular tube (outer diameter D, wall t, length L, density rho,
// Young's modulus E). Body frame: origin at the base, z along the axis base -> head.
//
// Scene ([[post]]):
//   name            = "P1"
//   base            = [x, y, z]          [m] position of the base
//   direction       = [dx, dy, dz]       axis base -> head (normalised; default [0, 0, 1]),
//     or inclination = 15, azimuth = 90  [deg] from the vertical, tilted towards the
//                                        azimuth (from +x towards +y): (sin i cos a,
//                                        sin i sin a, cos i); not together with direction
//   length          = 2.75               [m]
//   outer_diameter  = 0.089              [m]
//   wall            = 0.008              [m] (<= D/2; D/2 is a solid bar)
//   youngs_modulus  = 200e9              [Pa] (default)
//   density         = 7850               [kg/m^3] (default)
//   base_condition  = "hinged"           "hinged" (default) | "fixed" | "free"
//   attach          = [{name = "mid", height = 1.4}, ...]   heights [m] in [0, L]
//   angular_velocity = [wx, wy, wz]      [rad/s] initial, world frame (hinged, free)
//   velocity        = [vx, vy, vz]       [m/s] initial velocity of the centre of mass (free)
// Every attachment is a node "<post>.<name>" that cables, sliding cables and dissipators
// name in their points. "<post>.head" (height L) and "<post>.base" (height 0) always exist;
// an attach entry named "head" or "base" moves them to its height.
//
// Attached nodes are slaved to the post: init_state gives them inv_mass 0 (the node
// integrator and the damping stage leave them alone), drift() places them on the axis and
// gives them the post's velocity, kick() keeps their velocity synchronous, and gather() (after
// every force stage, before the anchors) moves the forces on them into the post's force and
// torque and zeroes them. Do not anchor an attachment node: the anchor would see no force.
// The ground stage skips nodes with inv_mass 0, so posts do not touch the ground plane.
//
// Mass. The builder requires every node to have a mass, so each attachment node carries a
// lump of the tube's mass, 0.2 m / max(n_att, 4); the lumps are carved out of the tube (the
// "rest" body: mass, centre and inertia of the tube minus the lumps), so tube = rest + lumps
// exactly. The cables' lumped shares on the attachment nodes move with the post and belong
// to its rigid body. The integrated body is therefore: tube + cable shares (mass M, centre of
// mass height z_c, transverse inertia about the pivot I_t, axial inertia I_a). Tube inertia:
// axial m (R^2 + r^2) / 2, transverse about its centre m (3 (R^2 + r^2) + L^2) / 12, moved to
// the base by the parallel-axis theorem. The lumps also keep the stable-step estimate
// conservative: a node's lumped mass is below the post's effective mass at that point.
//
// Motion (velocity Verlet, like the boulders). Hinged: the base is fixed, 3 rotational DOF:
// angular momentum about the base L, w = I^-1 L (axisymmetric: w = L_perp / I_t + L_ax / I_a),
// L += h tau in kick, q <- exp(w dt) q in drift. Free: 6 DOF, the centre of mass moves with
// the total force and L is about the centre of mass. Fixed: nothing moves; the forces are
// still collected for the compression measure. The torque is that of the attachment forces
// (which include the gravity of the nodes' masses, from the gravity stage) and of the rest
// body's gravity at its centre (added here when the scene has gravity). Mass-proportional
// damping (equilibrium phases): F -= alpha M v, tau -= alpha L, dissipated power
// alpha (M v^2 + L.w) booked in the ledger, as for the boulders.
//
// Axial compression. At a section at height z the part above exchanges with the part below
// the internal force S; N(z) = S.e (e: unit axis, positive: compression) follows from the
// momentum balance of the part above:
//   N(z) = sum_{h_k > z} [-f_k.e + m_k (phi(h_k) + g.e) - lump_k phi(h_k)] + rho A int_z^L phi
// with f_k the force on attachment node k (node gravity included), m_k its mass, and
// phi(h) = a(h).e - g.e + alpha v(h).e per unit mass: the axial acceleration less the body
// forces. For a rigid body a(h).e = a_c.e - |w_perp|^2 (h - z_c), linear in h (hinged:
// -|w_perp|^2 h, the centripetal term; fixed: 0). N is constant-plus-convex between
// attachments, so its largest value is at a section just above or just below an attachment,
// at the base or at the head; `compression` is that largest value, `base_compression` the
// value just above the base (attachments at height 0 act on the support, not through the
// section). `compression` is >= 0 (nothing acts above the head); negative values of
// base_compression are tension. For a vertical post in equilibrium: N(0+) = vertical cable pulls at the head +
// weight. The run's maximum is tracked per post and per phase, against P_cr = pi^2 E I / L^2
// (Euler, pinned-pinned, full length: the buckling check of the reference).
//
// Cost per post per step: kick and drift O(n_att) (a quaternion update and n_att node
// placements), gather O(n_att) (two passes over the attachments: force and torque, then the
// compression sections), energy O(n_att).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "base/format.h"

namespace nf::post {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLumpShare = 0.2;  // share of the tube mass lumped on the attachment nodes

inline Vec3 axis_of(const Quat& q) { return q * Vec3::UnitZ(); }

// w = I^-1 L for the axisymmetric body (transverse I_t, axial I_a about the axis e).
inline Vec3 omega_of(const Vec3& L, const Vec3& e, double it, double ia) {
  const double la = L.dot(e);
  return (L - la * e) / it + (la / ia) * e;
}

// Places the attachment nodes of post p from its pivot, orientation and velocities.
void place_nodes(const Model& m, State& s, int p) {
  const Posts& P = m.posts;
  const PostState& ps = s.post;
  const Vec3 e = axis_of(ps.q[p]);
  const int a0 = P.first_att[p], a1 = a0 + P.n_att[p];
  for (int k = a0; k < a1; ++k) {
    const int n = P.att_node[k];
    const Vec3 r = (P.att_height[k] - ps.pivot[p]) * e;
    s.x[n] = ps.x[p] + r;
    s.v[n] = ps.v[p] + ps.w[p].cross(r);
  }
}

Quat orientation_from(const Vec3& e) { return Quat::FromTwoVectors(Vec3::UnitZ(), e).normalized(); }

nlohmann::json measures_of(const Model& m, const std::vector<double>& maxima) {
  nlohmann::json j = nlohmann::json::object();
  const Posts& P = m.posts;
  if (static_cast<int>(maxima.size()) != P.size()) return j;
  for (int p = 0; p < P.size(); ++p) {
    const double c = maxima[p];
    j[P.name[p]] = {
        {"max_compression_N", c}, {"P_cr_N", P.p_cr[p]}, {"utilisation", c / P.p_cr[p]}, {"buckling", c > P.p_cr[p]}};
  }
  return j;
}

}  // namespace

Section tube_section(double D, double t) {
  const double d = std::max(D - 2 * t, 0.0);
  Section s;
  s.area = kPi / 4 * (D * D - d * d);
  s.second_moment = kPi / 64 * (D * D * D * D - d * d * d * d);
  return s;
}

double euler_load(double youngs, double second_moment, double length) {
  return kPi * kPi * youngs * second_moment / (length * length);
}

int find(const Model& m, const std::string& name) {
  for (int p = 0; p < m.posts.size(); ++p)
    if (m.posts.name[p] == name) return p;
  return -1;
}

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("post")) {
    const std::string name = t.req_string("name");
    const Vec3 base = t.req_vec3("base");  // [m]
    const bool has_dir = t.has("direction");
    const bool has_inc = t.has("inclination") || t.has("azimuth");
    Vec3 dir = t.vec3("direction", Vec3::UnitZ());
    const double inc = t.number("inclination", 0, Range::closed(-180, 180));  // [deg]
    const double az = t.number("azimuth", 0, Range::closed(-360, 360));       // [deg]
    const double len = t.req_number("length", Range::positive());             // [m]
    const double D = t.req_number("outer_diameter", Range::positive());       // [m]
    const double wall = t.req_number("wall", Range::positive());              // [m]
    const double E = t.number("youngs_modulus", 200e9, Range::positive());    // [Pa]
    const double rho = t.number("density", 7850, Range::positive());          // [kg/m^3]
    const std::string cond = t.choice("base_condition", "hinged", {"hinged", "fixed", "free"});
    const bool has_v = t.has("velocity"), has_w = t.has("angular_velocity");
    const Vec3 v0 = t.vec3("velocity", Vec3::Zero(), Range::closed(-1000, 1000));        // [m/s]
    const Vec3 w0 = t.vec3("angular_velocity", Vec3::Zero(), Range::closed(-1e4, 1e4));  // [rad/s]
    struct Att {
      std::string name;
      double height;
      Table* where;
    };
    std::vector<Table> att_tables = t.tables("attach");
    std::vector<Att> atts;
    for (Table& at : att_tables) {
      const std::string an = at.req_string("name");
      const double h = at.req_number("height", Range::non_negative());  // [m]
      at.finish();
      if (len > 0 && h > len) {
        at.error("height", "attachment height " + std::to_string(h) + " m is above the post's length " +
                               std::to_string(len) + " m");
        continue;
      }
      if (an.empty()) {
        at.error("name", "expected a non-empty name");
        continue;
      }
      atts.push_back({an, h, &at});
    }
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("post", name);
      continue;
    }

    bool ok = b.claim_name(t, "name", "post", name);
    if (has_dir && has_inc) {
      t.error("direction", "give either 'direction' or 'inclination' (with 'azimuth'), not both");
      ok = false;
    }
    if (has_dir && !(dir.norm() > 0)) {
      t.error("direction", "expected a non-zero vector (the axis from the base to the head)");
      ok = false;
    }
    if (D > 0 && wall > D / 2) {
      t.error("wall",
              "the wall (" + std::to_string(wall) + " m) is thicker than the radius (" + std::to_string(D / 2) + " m)");
      ok = false;
    }
    const PostBase bc = cond == "free" ? PostBase::kFree : cond == "fixed" ? PostBase::kFixed : PostBase::kHinged;
    if (has_v && bc != PostBase::kFree) {
      t.error("velocity", "only a free post has an initial velocity (its base is held)");
      ok = false;
    }
    if (has_w && bc == PostBase::kFixed) {
      t.error("angular_velocity", "a fixed post does not move");
      ok = false;
    }
    if (!ok || !(len > 0) || !(D > 0) || !(wall > 0)) continue;

    if (has_inc) {
      const double i = inc * kPi / 180, a = az * kPi / 180;
      dir = Vec3(std::sin(i) * std::cos(a), std::sin(i) * std::sin(a), std::cos(i));
    }
    const Vec3 e = dir.normalized();
    bool has_head = false, has_base = false;
    for (const Att& a : atts) {
      has_head = has_head || a.name == "head";
      has_base = has_base || a.name == "base";
    }
    if (!has_head) atts.push_back({"head", len, nullptr});
    if (!has_base) atts.push_back({"base", 0.0, nullptr});
    std::stable_sort(atts.begin(), atts.end(), [](const Att& x, const Att& y) { return x.height > y.height; });

    const Section sec = tube_section(D, wall);
    const double mass = rho * sec.area * len;
    const double R = D / 2, r = std::max(D / 2 - wall, 0.0);
    const double ia = mass * (R * R + r * r) / 2;
    const double it = mass * (3 * (R * R + r * r) + len * len) / 12;
    const int na = static_cast<int>(atts.size());
    const double lump = kLumpShare * mass / std::max(na, 4);

    Posts& P = b.m.posts;
    const int first = static_cast<int>(P.att_node.size());
    double lump_sum = 0, lump_moment = 0, lump_inertia = 0;
    for (const Att& a : atts) {
      const std::string node = name + "." + a.name;
      Table& where = a.where ? *a.where : t;
      if (!b.claim_name(where, "name", "node", node)) {
        ok = false;
        continue;
      }
      P.att_node.push_back(b.add_node(node, base + a.height * e, lump, NodeKind::kPost));
      P.att_height.push_back(a.height);
      P.att_lump.push_back(lump);
      P.att_name.push_back(a.name);
      lump_sum += lump;
      lump_moment += lump * a.height;
      lump_inertia += lump * a.height * a.height;
    }
    if (!ok) {
      // Keep the arrays consistent: drop this post's attachments (the build fails anyway).
      P.att_node.resize(first);
      P.att_height.resize(first);
      P.att_lump.resize(first);
      P.att_name.resize(first);
      continue;
    }
    P.name.push_back(name);
    P.base.push_back(bc);
    P.base0.push_back(base);
    P.q0.push_back(orientation_from(e));
    P.v0.push_back(v0);
    P.w0.push_back(w0);
    P.length.push_back(len);
    P.outer_diameter.push_back(D);
    P.wall.push_back(wall);
    P.youngs.push_back(E);
    P.density.push_back(rho);
    P.area.push_back(sec.area);
    P.second_moment.push_back(sec.second_moment);
    P.p_cr.push_back(euler_load(E, sec.second_moment, len));
    P.mass.push_back(mass);
    P.inertia_axial.push_back(ia);
    P.inertia_transverse.push_back(it);
    const double rest_mass = mass - lump_sum;
    P.rest_mass.push_back(rest_mass);
    P.rest_com.push_back((mass * len / 2 - lump_moment) / rest_mass);
    P.rest_inertia_base.push_back(it + mass * len * len / 4 - lump_inertia);
    P.first_att.push_back(first);
    P.n_att.push_back(na);
  }
}

int count(const Model& m) { return m.posts.size(); }

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Posts& P = m.posts;
  static const char* const kBase[] = {"free", "hinged", "fixed"};
  for (int p = 0; p < P.size(); ++p) {
    std::string spec = "L = " + fmt::m(P.length[p], 2) + ", tube \u00d8 " + fmt::fixed(P.outer_diameter[p] * 1e3, 1) +
                       " \u00d7 " + fmt::fixed(P.wall[p] * 1e3, 1) + " mm, E = " + fmt::pascal(P.youngs[p]) +
                       ", base " + kBase[static_cast<int>(P.base[p])];
    // The axis as built: inclination from the vertical (+z), azimuth from +x towards +y.
    const Vec3 a = P.q0[p] * Vec3::UnitZ();
    const double deg = 180 / std::numbers::pi;
    const double inc = std::acos(std::clamp(a.z(), -1.0, 1.0)) * deg;
    if (inc > 0.05)
      spec += ", inclined " + fmt::fixed(inc, 1) + "\u00b0 (azimuth " + fmt::fixed(std::atan2(a.y(), a.x()) * deg, 1) +
              "\u00b0)";
    std::vector<std::string> att;
    for (int k = P.first_att[p]; k < P.first_att[p] + P.n_att[p]; ++k)
      att.push_back(P.att_name[k] + " at " + fmt::m(P.att_height[k], 2));
    if (!att.empty()) spec += "; attachments " + fmt::names(att, 4);
    spec += "; Euler load " + fmt::force(P.p_cr[p]);
    rows.push_back({"Post", P.name[p], "1", spec});
  }
}

uint32_t effects(const Model& /*m*/) { return kPosts; }

void init_state(const Model& m, State& s) {
  const Posts& P = m.posts;
  const int np = P.size();
  PostState& ps = s.post;
  ps.mass.resize(np);
  ps.com.resize(np);
  ps.pivot.resize(np);
  ps.inertia_t.resize(np);
  ps.inertia_a.resize(np);
  ps.x.resize(np);
  ps.v.assign(np, Vec3::Zero());
  ps.q.resize(np);
  ps.L.assign(np, Vec3::Zero());
  ps.w.assign(np, Vec3::Zero());
  ps.force.assign(np, Vec3::Zero());
  ps.torque.assign(np, Vec3::Zero());
  ps.compression.assign(np, 0.0);
  ps.base_compression.assign(np, 0.0);
  ps.max_compression.assign(np, 0.0);
  ps.phase_max_compression.assign(np, 0.0);
  for (int p = 0; p < np; ++p) {
    // The rigid body: the rest of the tube plus the nodes (lumps + cable shares).
    double M = P.rest_mass[p], mz = P.rest_mass[p] * P.rest_com[p], ib = P.rest_inertia_base[p];
    const int a0 = P.first_att[p], a1 = a0 + P.n_att[p];
    for (int k = a0; k < a1; ++k) {
      const double mk = m.nodes.mass[P.att_node[k]], h = P.att_height[k];
      M += mk;
      mz += mk * h;
      ib += mk * h * h;
      s.inv_mass[P.att_node[k]] = 0;  // moved by the post
    }
    const double zc = mz / M;
    const bool free = P.base[p] == PostBase::kFree;
    ps.mass[p] = M;
    ps.com[p] = zc;
    ps.pivot[p] = free ? zc : 0.0;
    ps.inertia_t[p] = free ? ib - M * zc * zc : ib;
    ps.inertia_a[p] = P.inertia_axial[p];
    ps.q[p] = P.q0[p];
    const Vec3 e = axis_of(ps.q[p]);
    ps.x[p] = P.base0[p] + ps.pivot[p] * e;
    if (P.base[p] != PostBase::kFixed) {
      const Vec3 w = P.w0[p];
      // L = I w for the axisymmetric body.
      const double wa = w.dot(e);
      ps.L[p] = ps.inertia_t[p] * (w - wa * e) + ps.inertia_a[p] * wa * e;
      ps.w[p] = w;
      if (free) ps.v[p] = P.v0[p];
    }
    place_nodes(m, s, p);
  }
}

void kick(const Model& m, State& s, double h) {
  const Posts& P = m.posts;
  PostState& ps = s.post;
  for (int p = 0; p < P.size(); ++p) {
    if (P.base[p] == PostBase::kFixed) continue;
    if (P.base[p] == PostBase::kFree) ps.v[p] += (h / ps.mass[p]) * ps.force[p];
    ps.L[p] += h * ps.torque[p];
    ps.w[p] = omega_of(ps.L[p], axis_of(ps.q[p]), ps.inertia_t[p], ps.inertia_a[p]);
    // Keep the attached nodes' velocities synchronous with the post (ledger, dashpots).
    const int a0 = P.first_att[p], a1 = a0 + P.n_att[p];
    for (int k = a0; k < a1; ++k) {
      const int n = P.att_node[k];
      s.v[n] = ps.v[p] + ps.w[p].cross(s.x[n] - ps.x[p]);
    }
  }
}

void drift(const Model& m, State& s) {
  const Posts& P = m.posts;
  PostState& ps = s.post;
  const double dt = s.dt;
  for (int p = 0; p < P.size(); ++p) {
    if (P.base[p] == PostBase::kFixed) continue;
    if (P.base[p] == PostBase::kFree) ps.x[p] += dt * ps.v[p];
    const double wn = ps.w[p].norm();
    if (wn > 0) {
      ps.q[p] = (Quat(Eigen::AngleAxisd(wn * dt, ps.w[p] / wn)) * ps.q[p]).normalized();
      // The half-step angular velocity in the new orientation.
      ps.w[p] = omega_of(ps.L[p], axis_of(ps.q[p]), ps.inertia_t[p], ps.inertia_a[p]);
    }
    place_nodes(m, s, p);
  }
}

void gather(const Model& m, State& s) {
  const Posts& P = m.posts;
  PostState& ps = s.post;
  const Vec3 g = m.has(kGravity) ? m.gravity : Vec3::Zero();
  const double alpha = m.has(kDamping) && s.damping > 0 ? s.damping : 0.0;
  double power = 0;  // [W] dissipated by damping
  for (int p = 0; p < P.size(); ++p) {
    const PostBase bc = P.base[p];
    const Vec3 e = axis_of(ps.q[p]);
    const Vec3 xp = ps.x[p];
    const int a0 = P.first_att[p], a1 = a0 + P.n_att[p];
    Vec3 F = Vec3::Zero(), T = Vec3::Zero();
    for (int k = a0; k < a1; ++k) {
      const int n = P.att_node[k];
      F += s.f[n];
      T += (s.x[n] - xp).cross(s.f[n]);
    }
    // Gravity of the rest of the tube at its centre (the nodes' is already in s.f).
    const Vec3 fr = P.rest_mass[p] * g;
    F += fr;
    T += ((P.rest_com[p] - ps.pivot[p]) * e).cross(fr);
    if (alpha > 0 && bc != PostBase::kFixed) {
      F -= alpha * ps.mass[p] * ps.v[p];
      T -= alpha * ps.L[p];
      power += alpha * (ps.mass[p] * ps.v[p].squaredNorm() + ps.L[p].dot(ps.w[p]));
    }
    ps.force[p] = F;
    ps.torque[p] = T;

    // Axial force along the post: phi(h) = b0 + b1 h per unit mass (see the note).
    const double ge = g.dot(e);
    double b0 = -ge, b1 = 0;
    if (bc != PostBase::kFixed) {
      const double wa = ps.w[p].dot(e);
      const double wperp2 = std::max(ps.w[p].squaredNorm() - wa * wa, 0.0);
      b1 = -wperp2;
      if (bc == PostBase::kFree) b0 = F.dot(e) / ps.mass[p] + wperp2 * ps.com[p] - ge + alpha * ps.v[p].dot(e);
    }
    const double len = P.length[p];
    const double rho_a = P.mass[p] / len;  // [kg/m]
    auto cont = [&](double z) { return rho_a * (b0 * (len - z) + 0.5 * b1 * (len * len - z * z)); };
    double S = 0, nmax = 0 /* the head section, nothing above it */, nbase = 0;
    bool base_done = false;
    for (int k = a0; k < a1;) {
      const double h = P.att_height[k];
      const double above = S + cont(h);
      nmax = std::max(nmax, above);
      for (; k < a1 && P.att_height[k] == h; ++k) {
        const int n = P.att_node[k];
        const double phi = b0 + b1 * h;
        const double mk = m.nodes.mass[n];
        S += -s.f[n].dot(e) + mk * (phi + ge) - P.att_lump[k] * phi;
        s.f[n].setZero();  // the post carries it
      }
      if (h > 0) {
        nmax = std::max(nmax, S + cont(h));
      } else {
        nbase = above;
        base_done = true;
      }
    }
    if (!base_done) {
      nbase = S + cont(0);
      nmax = std::max(nmax, nbase);
    }
    ps.compression[p] = nmax;
    ps.base_compression[p] = nbase;
    ps.max_compression[p] = std::max(ps.max_compression[p], nmax);
    ps.phase_max_compression[p] = std::max(ps.phase_max_compression[p], nmax);
  }
  s.energy.damping += power * s.dt;
}

void energy(const Model& m, const State& s, Ledger& led) {
  const Posts& P = m.posts;
  const PostState& ps = s.post;
  const bool gravity = m.has(kGravity);
  double kin = 0, grav = 0;
  for (int p = 0; p < P.size(); ++p) {
    const Vec3 e = axis_of(ps.q[p]);
    if (P.base[p] != PostBase::kFixed) {
      // The whole rigid body, less its nodes (the ledger counts them already).
      double k = 0.5 * ps.w[p].dot(ps.L[p]) + 0.5 * ps.mass[p] * ps.v[p].squaredNorm();
      const int a0 = P.first_att[p], a1 = a0 + P.n_att[p];
      for (int a = a0; a < a1; ++a) {
        const int n = P.att_node[a];
        k -= 0.5 * m.nodes.mass[n] * s.v[n].squaredNorm();
      }
      kin += k;
    }
    if (gravity) {
      const Vec3 xr = ps.x[p] + (P.rest_com[p] - ps.pivot[p]) * e;
      grav -= P.rest_mass[p] * m.gravity.dot(xr);
    }
  }
  led.kinetic += kin;
  led.gravitational += grav;
}

nlohmann::json measures(const Model& m, const State& s) { return measures_of(m, s.post.max_compression); }

nlohmann::json phase_measures(const Model& m, const State& s) { return measures_of(m, s.post.phase_max_compression); }

double kinetic(const Model& m, const State& s) {
  const PostState& ps = s.post;
  double k = 0;
  for (int p = 0; p < m.posts.size(); ++p)
    if (m.posts.base[p] != PostBase::kFixed) k += 0.5 * ps.w[p].dot(ps.L[p]) + 0.5 * ps.mass[p] * ps.v[p].squaredNorm();
  return k;
}

double residual_force(const Model& m, const State& s, double alpha, int* which) {
  const Posts& P = m.posts;
  const PostState& ps = s.post;
  double r = 0;
  for (int p = 0; p < P.size(); ++p) {
    if (P.base[p] == PostBase::kFixed) continue;
    double rp = (ps.torque[p] + alpha * ps.L[p]).norm() / P.length[p];
    if (P.base[p] == PostBase::kFree) rp = std::max(rp, (ps.force[p] + alpha * ps.mass[p] * ps.v[p]).norm());
    if (rp > r) {
      r = rp;
      if (which) *which = p;
    }
  }
  return r;
}

void stop(const Model& m, State& s) {
  const Posts& P = m.posts;
  PostState& ps = s.post;
  for (int p = 0; p < P.size(); ++p) {
    ps.v[p].setZero();
    ps.L[p].setZero();
    ps.w[p].setZero();
    const int a0 = P.first_att[p], a1 = a0 + P.n_att[p];
    for (int k = a0; k < a1; ++k) s.v[P.att_node[k]].setZero();
  }
}

void begin_phase(const Model& /*m*/, State& s, const PhaseSpan& /*p*/) {
  std::fill(s.post.phase_max_compression.begin(), s.post.phase_max_compression.end(), 0.0);
}

void phase_summary(const Model& m, const State& s, const PhaseSpan& /*p*/, nlohmann::json& pj,
                   std::vector<std::string>& /*warnings*/) {
  pj["posts"] = m.posts.size() > 0 ? phase_measures(m, s) : nlohmann::json::object();
}

void run_summary(const Model& m, const State& s, nlohmann::json& j, std::vector<std::string>& warnings) {
  if (m.posts.size() == 0) return;
  j["posts"] = measures(m, s);
  for (auto it = j["posts"].begin(); it != j["posts"].end(); ++it)
    if (it.value().value("buckling", false))
      warnings.push_back("post '" + it.key() + "': compression " +
                         std::to_string(it.value()["max_compression_N"].get<double>()) + " N exceeds P_cr " +
                         std::to_string(it.value()["P_cr_N"].get<double>()) + " N (Euler buckling)");
}

void stiffness_weights(const Model& m, const State& s, std::vector<double>& inv_mass) {
  const Posts& P = m.posts;
  const PostState& ps = s.post;
  for (int p = 0; p < P.size(); ++p) {
    const double free = P.base[p] == PostBase::kFree ? 1.0 / ps.mass[p] : 0.0;
    if (P.base[p] == PostBase::kFixed) continue;  // its attachments never move
    for (int k = P.first_att[p]; k < P.first_att[p] + P.n_att[p]; ++k) {
      const double r = P.att_height[k] - ps.pivot[p];
      inv_mass[P.att_node[k]] = r * r / ps.inertia_t[p] + free;
    }
  }
}

double omega2_of(const Model& m, const std::vector<double>& node_omega2, int p) {
  const Posts& P = m.posts;
  double sum = 0;
  for (int k = P.first_att[p]; k < P.first_att[p] + P.n_att[p]; ++k) sum += node_omega2[P.att_node[k]];
  return sum;
}

void scale_inertia(State& s, int p, double g) {
  PostState& ps = s.post;
  ps.mass[p] *= g;
  ps.inertia_t[p] *= g;
  ps.inertia_a[p] *= g;
  ps.L[p] *= g;
}

double omega2_bound(const Model& m, const std::vector<double>& node_omega2, int* which) {
  const Posts& P = m.posts;
  double best = 0;
  for (int p = 0; p < P.size(); ++p) {
    const double sum = omega2_of(m, node_omega2, p);
    if (sum > best) {
      best = sum;
      if (which) *which = p;
    }
  }
  return best;
}

}  // namespace nf::post
