// Effect gating in numbers: one step of the small barrier (equilibrium-settled, block
// parked) in each curtain configuration. NSL (no sliding: plain bars) must cost less per
// step than CEF (capstan solver with friction); the contact stage is in the step loop only
// because the scene has a boulder, and a parked boulder costs one check per step.
// Run: build/bin/gating_bench
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

#include "model/builder.h"
#include "scene/reader.h"
#include "step/step.h"

namespace {

nf::Model barrier(const char* curtain) {
  const std::string path = std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/barrier_small.toml";
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  nf::SceneDoc doc = nf::SceneDoc::parse(ss.str(), path);
  doc.apply_override(std::string("curtain=\"") + curtain + "\"");
  return nf::build_model(doc);
}

void BM_BarrierStep(benchmark::State& st, const char* curtain) {
  const nf::Model m = barrier(curtain);
  nf::State s = nf::make_state(m);
  nf::compute_forces(m, s);
  for (int i = 0; i < 20000; ++i) nf::step(m, s);  // the net sags into a loaded state
  for (auto _ : st) {
    nf::step(m, s);
    benchmark::ClobberMemory();
  }
  st.counters["nodes"] = m.nodes.size();
  st.counters["sliding_segments"] = m.sliding.segments();
  st.counters["ns_per_node_step"] = benchmark::Counter(static_cast<double>(st.iterations()) * m.nodes.size() * 1e-9,
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_BarrierStep, CEF, "CEF")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_BarrierStep, CENF, "CENF")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_BarrierStep, NCE, "NCE")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_BarrierStep, NSL, "NSL")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
