// Cost of the sliding-cable solver per step against the number of sliding points: a cable
// zig-zagging over N fixed points with unequal masses at its ends, slipping at every
// point (capstan friction mu = 0.02). The time per point should stay flat (linear cost).
#include <benchmark/benchmark.h>

#include <string>

#include "model/builder.h"
#include "scene/reader.h"
#include "step/step.h"

namespace {

std::string zigzag_scene(int n) {
  std::string s = "[solver]\ndt = 1e-5\n";
  std::string route = "\"A\"";
  for (int i = 0; i < n; ++i) {
    const double x = 0.1 * i, z = (i % 2) ? 0.02 : 0.0;
    s += "[[point]]\nname = \"P" + std::to_string(i) + "\"\nposition = [" + std::to_string(x) + ", 0.0, " +
         std::to_string(z) + "]\n[[anchor]]\npoint = \"P" + std::to_string(i) + "\"\n";
    route += ", \"P" + std::to_string(i) + "\"";
  }
  s += "[[point]]\nname = \"A\"\nposition = [0.0, 0.0, -1.0]\nmass = 100.0\n";
  s += "[[point]]\nname = \"B\"\nposition = [" + std::to_string(0.1 * (n - 1)) + ", 0.0, -1.0]\nmass = 1.0\n";
  route += ", \"B\"";
  s += "[[sliding_cable]]\nname = \"rope\"\npoints = [" + route +
       "]\ndiameter = 0.01\nlinear_density = 0.0\nfriction = 0.02\npretension = 100.0\n";
  s += "[[phase]]\nname = \"run\"\nduration = 1.0\n";
  return s;
}

void BM_SlidingSolver(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const nf::Model m = nf::build_model(nf::SceneDoc::parse(zigzag_scene(n), "zigzag.toml"));
  nf::State s = nf::make_state(m);
  nf::compute_forces(m, s);
  for (int i = 0; i < 2000; ++i) nf::step(m, s);  // warm up: the cable is slipping
  const int64_t it0 = s.slide.newton_iterations;
  for (auto _ : st) {
    nf::step(m, s);
    benchmark::ClobberMemory();
  }
  st.counters["points"] = n;
  st.counters["ns_per_point_step"] = benchmark::Counter(static_cast<double>(st.iterations()) * n * 1e-9,
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["newton_per_step"] =
      static_cast<double>(s.slide.newton_iterations - it0) / static_cast<double>(st.iterations());
}
BENCHMARK(BM_SlidingSolver)->RangeMultiplier(4)->Range(16, 4096)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
