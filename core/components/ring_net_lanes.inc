// The lane kernel of the ring net (components/ring_net.cpp), included once per SIMD width
// inside its target's namespace, which defines before it: W (lanes, a multiple of
// kRingStride), V (W doubles), M (a comparison's mask), vsqrt, lanes_set (bit j set where
// lane j of a mask is) and load_k (linkage k of the W rings from a linkage array of K per
// ring). Rings r0 .. r0 + W - 1 together, one lane each.

// Lane j's value of linkage 0 in a linkage array of K per ring, from the lanes' first
// (groups of kRingStride rings, K kRingStride values each).
[[gnu::always_inline]] inline int lane_offset(int j, int K) {
  return j / kRingStride * kRingStride * K + j % kRingStride;
}

// A vector of the W values f(0) .. f(W - 1).
template <class F>
[[gnu::always_inline]] inline V lanes(F f) {
  return [&]<int... j>(std::integer_sequence<int, j...>) { return V{f(j)...}; }
  (std::make_integer_sequence<int, W>{});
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
  // Linkage k of the W rings: W / kRingStride groups of kRingStride consecutive values (r0
  // is a multiple of W), a vector load per group (load_k).
  double* ep0 = &p.st.plastic[linkage_at(r0, 0, 7)];
  const double* l0 = &p.rn.rest[linkage_at(r0, 0, 6)];

  const V zero = {};
  V dx[6], dy[6], dz[6], len[6], e[6], fk[6];

  M yields = M{} != M{};  // the lanes where a law yields
  M degenerate = yields;  // the lanes with a linkage of no (or no finite) length
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    dx[k] = px[kB[k]] - px[kA[k]];
    dy[k] = py[kB[k]] - py[kA[k]];
    dz[k] = pz[kB[k]] - pz[kA[k]];
    len[k] = vsqrt(dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]);
    degenerate |= ~(len[k] > 0);
    const RingLaw& l = k < 4 ? t.side : t.diagonal;
    const V ep = load_k(ep0, k, 7);
    e[k] = len[k] - load_k(l0, k, 6);
    fk[k] = l.k * (e[k] - ep);
    if (p.plastic_on) {
      const V xi = fk[k] - l.hp * ep;  // |xi| > fy, NaN never
      yields |= (xi > l.fy) | (-xi > l.fyc);
    }
  }
  // ring_one skips a linkage of no length: such a group (never seen in a run) is left to it.
  if (lanes_set(degenerate)) {
    for (int j = 0; j < W; ++j) ring_one(p, r0 + j);
    return;
  }
  const V per = len[0] + len[1] + len[2] + len[3];
  const V ep6 = load_k(ep0, 6, 7);
  const V ew = per - t.wire_length;
  const V tf = t.perimeter.k * (ew - ep6);
  V tp = tf > 0 ? tf : zero;
  if (p.plastic_on) yields |= (tf > 0) & (tf - t.perimeter.hp * ep6 > t.perimeter.fy);

  // Yielding lanes: ring_one's laws (which update the plastic elongations), their work
  // kept per lane so that it joins the ledger in ring order.
  double inc[W][7];
  const int yielding = lanes_set(yields);
  if (yielding) {
    for (int j = 0; j < W; ++j) {
      if (!(yielding >> j & 1)) continue;
      double* ep = ep0 + lane_offset(j, 7);  // kRingStride apart
      for (int k = 0; k < 6; ++k) {
        inc[j][k] = 0;
        fk[k][j] = bar_law(e[k][j], ep[kRingStride * k], k < 4 ? t.side : t.diagonal, true, inc[j][k]);
      }
      inc[j][6] = 0;
      tp[j] = loop_law(ew[j], ep[kRingStride * 6], t.perimeter, true, inc[j][6]);
    }
  }

  V fx[4] = {zero, zero, zero, zero}, fy[4] = {zero, zero, zero, zero}, fz[4] = {zero, zero, zero, zero};
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k) {
    const V sc = (k < 4 ? fk[k] + tp : fk[k]) / len[k];
    const V ex = sc * dx[k], ey = sc * dy[k], ez = sc * dz[k];
    fx[kA[k]] += ex, fy[kA[k]] += ey, fz[kA[k]] += ez;
    fx[kB[k]] -= ex, fy[kB[k]] -= ey, fz[kB[k]] -= ez;
  }
  for (int j = 0; j < W; ++j) {
    if (yielding >> j & 1)
      for (int k = 0; k < 7; ++k) p.work += inc[j][k];
    const double fs[4] = {fk[0][j], fk[1][j], fk[2][j], fk[3][j]};
    if (!record_ring(p, r0 + j, tp[j], fs)) {
      const Vec3 fn[4] = {{fx[0][j], fy[0][j], fz[0][j]},
                          {fx[1][j], fy[1][j], fz[1][j]},
                          {fx[2][j], fy[2][j], fz[2][j]},
                          {fx[3][j], fy[3][j], fz[3][j]}};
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
