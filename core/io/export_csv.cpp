#include "io/export_csv.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

#include "io/run_file.h"
#include "io/run_schema.h"

namespace nf {
namespace {

namespace fs = std::filesystem;

// A CSV field: quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Shortest text that reads back to the same double.
std::string num(double x) {
  if (std::isnan(x)) return "nan";
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

// Streams a file to out_dir/name through a temporary one, renamed when complete, so a
// reader never sees half a file and a failure leaves the previous one.
void write_file(const fs::path& path, const std::function<void(std::ostream&)>& body, std::vector<std::string>& done) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary);
    if (!o) throw std::runtime_error(path.string() + ": cannot write the file");
    body(o);
    o.flush();
    if (!o) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(path.string() + ": cannot write the file (disk full?)");
    }
  }
  fs::rename(tmp, path);
  done.push_back(path.string());
}

void sensors_csv(const RunReader& r, std::ostream& o) {
  const std::vector<std::string> names = r.sensor_names(), kinds = r.sensor_strings("kinds");
  const std::vector<double> t = r.sensor_times();
  std::vector<std::vector<double>> v;
  for (int k = 0; k < r.n_sensors(); ++k) v.push_back(r.sensor_series(k));
  o << "time [s],sensor,kind,value [N]\n";
  for (size_t i = 0; i < t.size(); ++i)
    for (size_t k = 0; k < v.size(); ++k)
      o << num(t[i]) << ',' << field(names[k]) << ',' << field(k < kinds.size() ? kinds[k] : "") << ',' << num(v[k][i])
        << '\n';
}

void devices_csv(const RunReader& r, std::ostream& o) {
  const std::vector<std::string> names = r.strings(h5::kTopologyDissipatorNames);
  const std::vector<double> t = r.frame_times(), e = r.doubles(h5::kFramesDissipatorElongation);
  const size_t nd = names.size();
  o << "time [s],device,elongation [m]\n";
  for (size_t k = 0; k < t.size() && nd > 0 && e.size() >= t.size() * nd; ++k)
    for (size_t d = 0; d < nd; ++d) o << num(t[k]) << ',' << field(names[d]) << ',' << num(e[k * nd + d]) << '\n';
}

void anchors_csv(const RunReader& r, std::ostream& o) {
  const std::vector<std::string> names = r.anchor_names();
  const std::vector<double> t = r.frame_times(), f = r.doubles(h5::kFramesAnchorReaction);
  const size_t na = names.size();
  o << "time [s],anchor,Fx [N],Fy [N],Fz [N],|F| [N]\n";
  for (size_t k = 0; k < t.size() && na > 0 && f.size() >= t.size() * na * 3; ++k)
    for (size_t a = 0; a < na; ++a) {
      const double* x = f.data() + (k * na + a) * 3;
      o << num(t[k]) << ',' << field(names[a]) << ',' << num(x[0]) << ',' << num(x[1]) << ',' << num(x[2]) << ','
        << num(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])) << '\n';
    }
}

void energy_csv(const RunReader& r, std::ostream& o) {
  const std::vector<std::string> terms = r.strings(h5::kTopologyEnergyTerms);
  const std::vector<double> t = r.frame_times(), e = r.doubles(h5::kFramesEnergy);
  const std::vector<PhaseRecord> phases = r.phases();
  const std::vector<std::string> full = r.strings(h5::kTopologyPhaseNames);
  o << "time [s],phase";
  for (std::string term : terms) {  // "kinetic_J" -> "kinetic [J]"
    if (term.size() > 2 && term.compare(term.size() - 2, 2, "_J") == 0) term = term.substr(0, term.size() - 2);
    o << ',' << field(term + " [J]");
  }
  o << '\n';
  const size_t nt = terms.size();
  for (size_t k = 0; k < t.size() && nt > 0 && e.size() >= t.size() * nt; ++k) {
    const int ph = r.frame_phase(static_cast<int>(k));
    const std::string name = ph >= 0 && ph < static_cast<int>(full.size())     ? full[ph]
                             : ph >= 0 && ph < static_cast<int>(phases.size()) ? phases[ph].name
                                                                               : "";
    o << num(t[k]) << ',' << field(name);
    for (size_t j = 0; j < nt; ++j) o << ',' << num(e[k * nt + j]);
    o << '\n';
  }
}

void phases_csv(const RunReader& r, std::ostream& o) {
  const std::vector<PhaseRecord> phases = r.phases();
  const std::vector<std::string> full = r.strings(h5::kTopologyPhaseNames);
  o << "phase,type,start [s],end [s],steps\n";
  for (size_t k = 0; k < phases.size(); ++k)
    o << field(k < full.size() ? full[k] : phases[k].name) << ',' << field(phases[k].type) << ','
      << num(phases[k].t_start) << ',' << num(phases[k].t_end) << ',' << phases[k].steps << '\n';
}

}  // namespace

bool is_vtk_frame(const std::string& n) {
  if (n.size() != 15 || n.rfind("frame_", 0) != 0 || n.compare(11, 4, ".vtp") != 0) return false;
  for (size_t i = 6; i < 11; ++i)
    if (!std::isdigit(static_cast<unsigned char>(n[i]))) return false;
  return true;
}

void remove_export_files(const std::string& run_dir) {
  std::error_code ec;
  const fs::path d = fs::path(run_dir) / "export", v = d / "vtk";
  if (!fs::is_directory(d, ec)) return;
  for (const char* f : kExportFiles) fs::remove(d / f, ec);
  if (fs::is_directory(v, ec)) {
    for (const auto& e : fs::directory_iterator(v, ec))
      if (e.is_regular_file(ec) && is_vtk_frame(e.path().filename().string())) fs::remove(e.path(), ec);
    fs::remove(v, ec);  // only when empty
  }
  fs::remove(d, ec);  // only when empty
}

std::vector<std::string> export_csv(const std::string& h5_path, const std::string& out_dir) {
  const RunReader r(h5_path);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create the folder (" + ec.message() + ")");
  std::vector<std::string> done;
  const fs::path d(out_dir);
  write_file(
      d / "sensors.csv", [&](std::ostream& o) { sensors_csv(r, o); }, done);
  write_file(
      d / "devices.csv", [&](std::ostream& o) { devices_csv(r, o); }, done);
  write_file(
      d / "anchors.csv", [&](std::ostream& o) { anchors_csv(r, o); }, done);
  write_file(
      d / "energy.csv", [&](std::ostream& o) { energy_csv(r, o); }, done);
  write_file(
      d / "phases.csv", [&](std::ostream& o) { phases_csv(r, o); }, done);
  return done;
}

}  // namespace nf
