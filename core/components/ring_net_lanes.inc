// The ring kernel on W rings at a time, one SIMD lane each, included by ring_net.cpp once
// per instruction set (namespaces sse2 and avx there), with V a GCC vector of W doubles
// and vsqrt its square root. The same operations in the same order as ring_one, so forces,
// plastic elongations and the ledger are bit-identical (tests/unit/ring_net_test.cpp,
// RingNetDynamics.LanesMatchRingByRing). The laws run on all lanes with their elastic
// branch; a lane where one yields runs its laws again with ring_one's code. The rings must
// be intact and of one type.

// A vector of the W values f(0) .. f(W - 1).
template <class F>
[[gnu::always_inline]] inline V lanes(F f) {
  if constexpr (W == 2) return V{f(0), f(1)};
  else return V{f(0), f(1), f(2), f(3)};
}

template <class M>
[[gnu::always_inline]] inline bool any(M m) {
  if constexpr (W == 2) return (m[0] | m[1]) != 0;
  else return (m[0] | m[1] | m[2] | m[3]) != 0;
}

void ring_lanes(Pass& p, int r0) {
  const int* q = &p.rn.node[4 * r0];
  const Vec3* x = p.x;
  const RingType& t = p.rn.types[p.rn.type[r0]];
  V px[4], py[4], pz[4];
  for (int i = 0; i < 4; ++i) {
    px[i] = lanes([&](int j) { return x[q[4 * j + i]].x(); });
    py[i] = lanes([&](int j) { return x[q[4 * j + i]].y(); });
    pz[i] = lanes([&](int j) { return x[q[4 * j + i]].z(); });
  }
  double* ep0 = &p.st.plastic[7 * r0];
  const double* l0 = &p.rn.rest[6 * r0];
  const V zero = lanes([](int) { return 0.0; });
  V dx[6], dy[6], dz[6], len[6], e[6], fk[6];
  bool yields = false;
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    dx[k] = px[kB[k]] - px[kA[k]];
    dy[k] = py[kB[k]] - py[kA[k]];
    dz[k] = pz[kB[k]] - pz[kA[k]];
    len[k] = vsqrt(dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]);
    const RingLaw& l = k < 4 ? t.side : t.diagonal;
    const V ep = lanes([&](int j) { return ep0[7 * j + k]; });
    e[k] = len[k] - lanes([&](int j) { return l0[6 * j + k]; });
    fk[k] = l.k * (e[k] - ep);
    if (p.plastic_on) {
      const V xi = fk[k] - l.hp * ep;  // |xi| > fy, NaN never
      yields |= any(xi > l.fy) || any(-xi > l.fy);
    }
  }
  const V per = len[0] + len[1] + len[2] + len[3];
  const V ep6 = lanes([&](int j) { return ep0[7 * j + 6]; });
  const V ew = per - t.wire_length;
  const V tf = t.perimeter.k * (ew - ep6);
  V tp = tf > 0 ? tf : zero;
  if (p.plastic_on) yields |= any(tf > 0 && tf - t.perimeter.hp * ep6 > t.perimeter.fy);

  // Yielding lanes: ring_one's laws (which update the plastic elongations), their work
  // kept per lane so that it joins the ledger in ring order.
  double inc[W][7];
  bool lane_yields[W] = {};
  if (yields) {
    for (int j = 0; j < W; ++j) {
      double* ep = ep0 + 7 * j;
      bool y = tf[j] > 0 && tf[j] - t.perimeter.hp * ep[6] > t.perimeter.fy;
      for (int k = 0; k < 6; ++k) {
        const RingLaw& l = k < 4 ? t.side : t.diagonal;
        y |= std::abs(fk[k][j] - l.hp * ep[k]) > l.fy;
      }
      if (!y) continue;
      lane_yields[j] = true;
      for (int k = 0; k < 6; ++k) {
        inc[j][k] = 0;
        fk[k][j] = bar_law(e[k][j], ep[k], k < 4 ? t.side : t.diagonal, true, inc[j][k]);
      }
      inc[j][6] = 0;
      tp[j] = loop_law(ew[j], ep[6], t.perimeter, true, inc[j][6]);
    }
  }

  V fx[4] = {zero, zero, zero, zero}, fy[4] = {zero, zero, zero, zero}, fz[4] = {zero, zero, zero, zero};
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    const V sc = (k < 4 ? fk[k] + tp : fk[k]) / len[k];
    const auto live = len[k] > 0;  // ring_one skips a linkage of no length
    const V ex = live ? sc * dx[k] : zero, ey = live ? sc * dy[k] : zero,
             ez = live ? sc * dz[k] : zero;
    fx[kA[k]] += ex, fy[kA[k]] += ey, fz[kA[k]] += ez;
    fx[kB[k]] -= ex, fy[kB[k]] -= ey, fz[kB[k]] -= ez;
  }
  for (int j = 0; j < W; ++j) {
    if (lane_yields[j])
      for (int k = 0; k < 7; ++k) p.work += inc[j][k];
    const double fs[4] = {fk[0][j], fk[1][j], fk[2][j], fk[3][j]};
    if (!record_ring(p, r0 + j, tp[j], fs)) {
      const Vec3 fn[4] = {{fx[0][j], fy[0][j], fz[0][j]}, {fx[1][j], fy[1][j], fz[1][j]},
                          {fx[2][j], fy[2][j], fz[2][j]}, {fx[3][j], fy[3][j], fz[3][j]}};
      break_ring(p, r0 + j, fn);
      continue;
    }
    // Component by component from the lanes (a Vec3 built from them would go through
    // memory, a store-forwarding stall per node).
    for (int i = 0; i < 4; ++i) {
      double* fi = p.f[q[4 * j + i]].data();
      fi[0] += fx[i][j];
      fi[1] += fy[i][j];
      fi[2] += fz[i][j];
    }
  }
}
