// How far barrier A's step is from this machine's limit. Three figures:
//  1. the core's throughput for independent double multiply-adds, compiled as the solver
//     is (-O2, baseline x86-64: SSE2, no FMA), and its memory bandwidth (triad, 32 MB);
//  2. barrier A's step in the impact (block in the net, sliding cables moving): wall time
//     per step, node-steps per second, time factor at dt = 1e-5 s;
//  3. an estimate of the arithmetic one step needs (element counts from the Model times
//     hand-counted operations per element of each kernel, below), and the floor it sets
//     at the measured throughput. The working set (about 1 MB) sits in cache, so the floor
//     is arithmetic, not bandwidth; the gap between the step and the floor is what
//     branches, indirect loads, square roots, divisions and transcendental calls cost.
//     The floor counts scalar operations: the ring kernel, in AVX lanes where the CPU has
//     them, does four rings per instruction and can beat its share of it.
// BM_RingKernel times the ring kernel alone, ring by ring and in lanes (the same bits).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "components/ring_net.h"
#include "model/builder.h"
#include "model/state.h"
#include "procedures/runner.h"
#include "step/step.h"

namespace {

using Clock = std::chrono::steady_clock;

// Independent multiply-add chains (16 accumulators, enough to hide the latency):
// operations per second [op/s]. Kept scalar, as the solver's code is outside the ring
// lanes and as the floor counts operations: -O3 would pack the chains two to an SSE2
// register (19.5 against 6.8 Gop/s scalar in one run on this machine).
__attribute__((optimize("no-tree-vectorize"))) double measure_op_rate(double seconds) {
  double a[16];
  for (int k = 0; k < 16; ++k) a[k] = 1 + 0.1 * k;
  const double m = 0.999999, c = 1e-7;
  int64_t iters = 0;
  const auto t0 = Clock::now();
  double el = 0;
  while (el < seconds) {
    for (int k = 0; k < 1 << 20; ++k)
      for (double& x : a) x = x * m + c;
    iters += 1 << 20;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  benchmark::DoNotOptimize(a);
  return static_cast<double>(iters) * 16 * 2 / el;
}

void BM_MachineMulAdd(benchmark::State& st) {
  double rate = 0;
  for (auto _ : st) rate = measure_op_rate(0.5);
  st.counters["Gop_per_s"] = rate * 1e-9;
}
BENCHMARK(BM_MachineMulAdd)->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_MachineTriad(benchmark::State& st) {
  const size_t n = 4 << 20;  // 3 arrays of 32 MB
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
  for (auto _ : st) {
    for (size_t i = 0; i < n; ++i) a[i] = b[i] + 1.0001 * c[i];
    benchmark::ClobberMemory();
  }
  st.counters["GB_per_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * n * 24 * 1e-9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MachineTriad)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Operations per element and step, counted from the kernels (an estimate: a square root,
// a division or a transcendental counts as one operation here, though each costs 5-20
// cycles of latency).
struct OpCounts {
  double node = 23;   // two half kicks (7 each), drift (6), gravity (3)
  double bar = 25;    // difference, length, tension, force, two accumulations
  double ring = 260;  // 6 linkages (elastoplastic bar ~35 each) + the perimeter loop
  // Geometry 15, capstan factor 45, start tensions 5, the runs' Newton (about 2.3 segment
  // iterations per solve x 10), the active-set passes (1.8 x 12), the committed values,
  // safeguard, friction work and honesty check 50, forces 10 (the run solver; a
  // tridiagonal Newton would take ~6 iterations x 40, 310 in all).
  double sliding_seg = 170;
  double contact_seg = 30;      // the boulder's distance test against a listed contact segment
  double contact_node = 8;      // per node: its displacement since the candidate list was built
  double contact_active = 300;  // an active contact: closest features, penalty, friction
  double device = 40;           // elastoplastic bar with stroke logic
};

// Barrier A into the impact: a short equilibrium (the state need not be settled to time a
// step; at the scene's dt, 30,000 steps), then 0.08 s of the launch, when the block is deep
// in the net and the cables slide. Built once, shared by the benchmarks.
struct IntoImpact {
  nf::Model m = nf::load_model(NETFALL_SOURCE_DIR "/templates/scenes/barrier_a.toml",
                               {"phase.0.duration=0.3", "phase.0.residual_tol=0", "phase.0.step_ratio=0"});
  nf::State s;
  IntoImpact() {
    nf::RunOptions o;
    o.max_steps = 30000 + 8000;
    s = nf::run(m, o).state;
    for (int i = 0; i < 100; ++i) nf::step(m, s);
  }
};
const IntoImpact& into_impact() {
  static const IntoImpact a;
  return a;
}

// The ring kernel alone on that state, at most range(0) rings per SIMD group (1: ring by
// ring; 4: AVX, 8: AVX-512 where the CPU has them): all give the same bits, this is what
// each costs.
void BM_RingKernel(benchmark::State& st) {
  const IntoImpact& a = into_impact();
  nf::State s = a.s;
  int used = 0;
  for (auto _ : st) {
    used = nf::ring_net::forces_lanes(a.m, s, static_cast<int>(st.range(0)));
    benchmark::ClobberMemory();
  }
  st.counters["lanes_used"] = used;
  // [s] per ring, printed with an SI prefix (n: ns)
  st.counters["s_per_ring"] = benchmark::Counter(static_cast<double>(st.iterations()) * a.m.rings.size(),
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RingKernel)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

void BM_BarrierAImpactStep(benchmark::State& st) {
  const IntoImpact& a = into_impact();
  const nf::Model& m = a.m;
  nf::State s = a.s;
  const int contacts = s.n_contacts;  // the block is deep in the net here
  int listed = 0;                     // candidate primitives the contact stage tests
  for (int b = 0; b < m.bodies.size(); ++b)
    if (s.active[b]) listed += s.contact_list_n[b];
  const int64_t builds0 = s.contact_list_builds;
  for (auto _ : st) {
    nf::step(m, s);
    benchmark::ClobberMemory();
  }
  const double op_rate = measure_op_rate(0.3);
  const OpCounts c;
  // A list build tests every primitive; its share per step is measured over the timing.
  const double builds_per_step =
      static_cast<double>(s.contact_list_builds - builds0) / static_cast<double>(st.iterations());
  const double ops = c.node * m.nodes.size() + c.bar * m.bars.size() + c.ring * m.rings.size() +
                     c.sliding_seg * m.sliding.segments() + c.contact_seg * listed +
                     c.contact_seg * builds_per_step * m.contact_set.segments() + c.contact_node * m.nodes.size() +
                     c.contact_active * contacts + c.device * m.dissipators.size();
  const double floor_s = ops / op_rate;
  st.counters["nodes"] = m.nodes.size();
  st.counters["contacts_at_start"] = contacts;
  st.counters["contact_listed"] = listed;
  st.counters["list_builds_per_step"] = builds_per_step;
  st.counters["node_steps_per_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()) * m.nodes.size(), benchmark::Counter::kIsRate);
  st.counters["time_factor"] = benchmark::Counter(static_cast<double>(st.iterations()) * m.dt,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["ops_per_step"] = ops;
  st.counters["floor_us"] = floor_s * 1e6;
  st.counters["floor_time_factor"] = floor_s / m.dt;
}
BENCHMARK(BM_BarrierAImpactStep)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
