// Impact windows and the movie's clock. See timeline.h.
#include "timeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/json_file.h"

namespace nf::viz {

namespace {

// A number of a summary phase, or fallback.
double num(const nlohmann::json& p, const char* key, double fallback) {
  return p.is_object() && p.contains(key) && p[key].is_number() ? p[key].get<double>() : fallback;
}

// Index of the frame nearest to t (times ascending).
int nearest_frame(const std::vector<double>& times, double t) {
  const auto it = std::lower_bound(times.begin(), times.end(), t);
  if (it == times.begin()) return 0;
  if (it == times.end()) return static_cast<int>(times.size()) - 1;
  const int k = static_cast<int>(it - times.begin());
  return t - times[k - 1] <= times[k] - t ? k - 1 : k;
}

// The largest of 1, 2, 2.5, 5 x 10^k at or below v > 0.
double nice_floor(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  double best = p;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p <= v * (1 + 1e-9)) best = m * p;
  return best;
}

// "50 ms", "1.2 s", "250 us".
std::string duration_text(double s) {
  char buf[32];
  if (s >= 1)
    std::snprintf(buf, sizeof buf, "%.3g s", s);
  else if (s >= 1e-3)
    std::snprintf(buf, sizeof buf, "%.3g ms", s * 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.3g \u00b5s", s * 1e6);
  return buf;
}

}  // namespace

std::vector<TimeWindow> impact_windows(const std::vector<PhaseRecord>& phases, const nlohmann::json& summary_phases,
                                       double t_last) {
  std::vector<TimeWindow> out;
  for (size_t k = 0; k < phases.size(); ++k) {
    const PhaseRecord& p = phases[k];
    if (p.type != "impact") continue;
    // summary.json lists the same phases in the same order; a killed run's may lack some.
    const nlohmann::json none;
    const nlohmann::json& s =
        summary_phases.is_array() && k < summary_phases.size() && summary_phases[k].value("name", "") == p.name
            ? summary_phases[k]
            : none;
    TimeWindow w;
    w.phase = p.name;
    w.phase_index = static_cast<int>(k);
    w.t0 = p.t_start;
    w.t1 = std::min(p.t_end, t_last);
    const double tc = num(s, "first_contact_s", -1), braking = num(s, "braking_time_s", -1);
    if (tc >= p.t_start) {
      w.t_contact = tc;
      if (braking > 0) {
        w.t0 = std::max(p.t_start, tc - 0.25 * braking);
        w.t1 = tc + 1.25 * braking;
      } else {
        w.t0 = std::max(p.t_start, tc - 0.1 * (p.t_end - tc));
      }
    }
    w.t1 = std::min(w.t1, t_last);
    if (w.t1 >= w.t0) out.push_back(w);
  }
  return out;
}

std::vector<TimeWindow> impact_windows(const RunReader& run, const std::string& run_dir) {
  nlohmann::json phases;
  const std::filesystem::path sj = std::filesystem::path(run_dir) / "summary.json";
  std::error_code ec;
  if (std::filesystem::exists(sj, ec)) {
    try {
      const nlohmann::json j = read_json(sj.string());
      if (j.contains("phases")) phases = j["phases"];
    } catch (const std::exception&) {
      // An unreadable summary: the windows come from run.h5's phase table alone.
    }
  }
  const int n = run.n_frames();
  std::vector<TimeWindow> w = impact_windows(run.phases(), phases, n > 0 ? run.frame_time(n - 1) : 0);
  for (TimeWindow& x : w)
    for (int k = 0; k < n; ++k)
      if (run.frame_phase(k) == x.phase_index) {
        x.t0 = std::min(std::max(x.t0, run.frame_time(k)), x.t1);
        break;
      }
  return w;
}

std::vector<int> frames_in(const std::vector<double>& times, const std::vector<TimeWindow>& windows, int every) {
  std::vector<int> out;
  every = std::max(every, 1);
  for (const TimeWindow& w : windows) {
    const double eps = 1e-9 * std::max(1.0, std::abs(w.t1));
    int i = 0;
    for (int k = 0; k < static_cast<int>(times.size()); ++k)
      if (times[k] >= w.t0 - eps && times[k] <= w.t1 + eps && i++ % every == 0 &&
          std::find(out.begin(), out.end(), k) == out.end())
        out.push_back(k);
  }
  return out;
}

double auto_slow_motion(double span_s, double frame_dt, int fps) {
  constexpr double kMovieSeconds = 12;  // the length aimed at
  if (!(span_s > 0) || fps <= 0) return 1;
  double slow = kMovieSeconds / span_s;
  if (frame_dt > 0) slow = std::min(slow, 1 / (frame_dt * fps));
  return nice_floor(slow);
}

MoviePlan plan_movie(const std::vector<double>& times, const std::vector<TimeWindow>& windows, int fps,
                     double slow_motion) {
  if (times.empty() || windows.empty()) throw std::runtime_error("no frames to make a movie of");
  fps = std::max(fps, 1);
  MoviePlan plan;
  double span = 0, dt = 0;
  int gaps = 0;
  for (const TimeWindow& w : windows) {
    span += w.t1 - w.t0;
    // The run's frame spacing inside the window (its typical step: the median).
    std::vector<double> d;
    for (size_t k = 1; k < times.size(); ++k)
      if (times[k - 1] >= w.t0 && times[k] <= w.t1) d.push_back(times[k] - times[k - 1]);
    if (!d.empty()) {
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      dt += d[d.size() / 2];
      ++gaps;
    }
  }
  plan.slow_motion = slow_motion > 0 ? slow_motion : auto_slow_motion(span, gaps ? dt / gaps : 0, fps);
  const double step = 1 / (fps * plan.slow_motion);  // [s] simulated between movie frames
  for (size_t i = 0; i < windows.size(); ++i) {
    const TimeWindow& w = windows[i];
    const long n = static_cast<long>(std::floor((w.t1 - w.t0) / step + 1e-9)) + 1;
    if (n > 1000000) throw std::runtime_error("the movie would have more than a million frames: slow it down less");
    for (long j = 0; j < n; ++j) {
      plan.frames.push_back(nearest_frame(times, w.t0 + j * step));
      plan.window.push_back(static_cast<int>(i));
    }
  }
  plan.seconds = static_cast<double>(plan.frames.size()) / fps;
  return plan;
}

std::string playback_text(double slow) {
  char buf[96];
  if (std::abs(slow - 1) < 1e-9) return "real time";
  if (slow > 1)
    std::snprintf(buf, sizeof buf, "slow motion %gx: 1 s of movie shows %s", slow, duration_text(1 / slow).c_str());
  else
    std::snprintf(buf, sizeof buf, "time-lapse %gx: 1 s of movie shows %s", 1 / slow, duration_text(1 / slow).c_str());
  return buf;
}

}  // namespace nf::viz
