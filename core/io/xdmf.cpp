#include "io/xdmf.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "io/h5_util.h"
#include "io/json_file.h"
#include "io/run_file.h"
#include "io/run_schema.h"

namespace nf {
namespace {

using namespace h5util;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Shortest text that reads back to the same double, so frame times match run.h5 exactly.
std::string num(double x) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

// The cells every frame shares, and the blocks' vertices in their body frames.
struct Cells {
  std::vector<int> topology;  // XDMF Mixed: 2 2 a b (line), 4 a b c (triangle), 1 a (vertex)
  std::vector<int> kind, element;
  std::vector<std::string> kind_names;
  int n = 0;           // cells
  int n_force = 0;     // the first n_force cells have a force in /frames (segments or bars)
  int n_topology = 0;  // entries of topology
  // Blocks: their vertices (body frame, appended after the nodes) and owning body.
  std::vector<Vec3> body_vertex;
  std::vector<int> body_of_vertex;
};

int kind_index(Cells& c, const std::string& name) {
  for (size_t i = 0; i < c.kind_names.size(); ++i)
    if (c.kind_names[i] == name) return static_cast<int>(i);
  c.kind_names.push_back(name);
  return static_cast<int>(c.kind_names.size()) - 1;
}

void add_line(Cells& c, int a, int b, int kind, int element) {
  c.topology.insert(c.topology.end(), {2, 2, a, b});
  c.kind.push_back(kind);
  c.element.push_back(element);
  ++c.n;
}

// A sphere drawn as a latitude-longitude mesh (its vertices and triangles, body frame).
void sphere_mesh(double r, std::vector<Vec3>& v, std::vector<std::vector<int>>& faces) {
  constexpr int kLat = 8, kLon = 16;
  const double pi = std::acos(-1.0);
  v.push_back(Vec3(0, 0, r));
  for (int i = 1; i < kLat; ++i)
    for (int j = 0; j < kLon; ++j) {
      const double th = pi * i / kLat, ph = 2 * pi * j / kLon;
      v.push_back(r * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  v.push_back(Vec3(0, 0, -r));
  const int south = static_cast<int>(v.size()) - 1;
  auto at = [](int i, int j) { return 1 + (i - 1) * kLon + (j % kLon); };
  for (int j = 0; j < kLon; ++j) {
    faces.push_back({0, at(1, j), at(1, j + 1)});
    faces.push_back({south, at(kLat - 1, j + 1), at(kLat - 1, j)});
    for (int i = 1; i + 1 < kLat; ++i) {
      faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
}

Cells make_cells(const RunReader& r, bool segs) {
  Cells c;
  const int nn = r.n_nodes();
  if (segs) {
    const auto seg = r.segments();
    const auto kinds = r.segment_kind_name();
    for (size_t i = 0; i < seg.size(); ++i) add_line(c, seg[i][0], seg[i][1], kind_index(c, kinds[i]), -1);
    const std::vector<int> g = r.segment_group();
    for (size_t i = 0; i < g.size() && i < c.element.size(); ++i) c.element[i] = g[i];
  } else {
    const auto bars = r.bar_nodes();
    const auto cable = r.bar_cable();
    for (size_t i = 0; i < bars.size(); ++i)
      add_line(c, bars[i][0], bars[i][1], kind_index(c, "cable"), i < cable.size() ? cable[i] : -1);
  }
  c.n_force = c.n;
  const auto posts = r.post_nodes();
  for (size_t i = 0; i < posts.size(); ++i)
    add_line(c, posts[i][0], posts[i][1], kind_index(c, "post"), static_cast<int>(i));
  const auto shapes = r.body_shapes();
  for (size_t b = 0; b < shapes.size(); ++b) {
    std::vector<Vec3> v = shapes[b].vertices;
    std::vector<std::vector<int>> faces = shapes[b].faces;
    if (shapes[b].kind == "sphere") {
      v.clear();
      faces.clear();
      sphere_mesh(shapes[b].radius, v, faces);
    }
    const int first = nn + static_cast<int>(c.body_vertex.size());
    for (const Vec3& p : v) {
      c.body_vertex.push_back(p);
      c.body_of_vertex.push_back(static_cast<int>(b));
    }
    const int kb = kind_index(c, "block");
    for (const auto& f : faces)  // a fan of triangles per face loop
      for (size_t k = 1; k + 1 < f.size(); ++k) {
        c.topology.insert(c.topology.end(), {4, first + f[0], first + f[k], first + f[k + 1]});
        c.kind.push_back(kb);
        c.element.push_back(static_cast<int>(b));
        ++c.n;
      }
  }
  // Nothing to draw as lines or faces: every node as a vertex cell.
  if (c.n == 0)
    for (int i = 0; i < nn; ++i) {
      c.topology.insert(c.topology.end(), {1, i});
      c.kind.push_back(kind_index(c, "node"));
      c.element.push_back(i);
      ++c.n;
    }
  c.n_topology = static_cast<int>(c.topology.size());
  return c;
}

// The blocks' vertices in the world, every frame: (n_f, n_body_vertex, 3).
std::vector<double> body_points(const RunReader& r, const Cells& c) {
  const int nf = r.n_frames(), nv = static_cast<int>(c.body_vertex.size());
  std::vector<double> out(static_cast<size_t>(nf) * nv * 3);
  for (int k = 0; k < nf && nv > 0; ++k) {
    const auto x = r.body_position(k);
    const auto q = r.body_orientation(k);
    for (int i = 0; i < nv; ++i) {
      const int b = c.body_of_vertex[i];
      const Vec3 p = x[b] + q[b] * c.body_vertex[i];
      for (int d = 0; d < 3; ++d) out[(static_cast<size_t>(k) * nv + i) * 3 + d] = p[d];
    }
  }
  return out;
}

// One mapping of a virtual dataset: rows [v0, v0 + rows) of the view take row k of source
// (a (n_f, rows...) dataset of the same file).
void map_row(hid_t dcpl, hid_t vspace, int rank, hsize_t v0, const char* source, const std::vector<int64_t>& src_shape,
             hsize_t k, hsize_t rows, const std::string& file) {
  std::vector<hsize_t> sdims(src_shape.begin(), src_shape.end());
  Id sspace(H5Screate_simple(static_cast<int>(sdims.size()), sdims.data(), nullptr), H5Sclose);
  std::vector<hsize_t> sstart(sdims.size(), 0), scount(sdims);
  sstart[0] = k;
  scount[0] = 1;
  check_status(H5Sselect_hyperslab(sspace.get(), H5S_SELECT_SET, sstart.data(), nullptr, scount.data(), nullptr), file,
               std::string("cannot select a frame of ") + source);
  std::vector<hsize_t> vstart(rank, 0), vcount(rank, 3);
  vstart[0] = v0;
  vcount[0] = rows;
  check_status(H5Sselect_hyperslab(vspace, H5S_SELECT_SET, vstart.data(), nullptr, vcount.data(), nullptr), file,
               "cannot select rows of a view");
  check_status(H5Pset_virtual(dcpl, vspace, ".", source, sspace.get()), file,
               std::string("cannot map a view onto ") + source);
}

void set_units(hid_t g, const char* name, const char* units, const std::string& file) {
  Id d(check(H5Oopen(g, name, H5P_DEFAULT), file, std::string("cannot open /xdmf/") + name), H5Oclose);
  write_attr_string(d.get(), file, "units", units);
}

// /xdmf/<array>/<k> for every frame: the virtual datasets the index points at.
void write_views(const std::string& h5_path, const Cells& c, const std::vector<double>& bpts, int nf, int nn,
                 const char* force, const std::vector<int64_t>& pos_shape, const std::vector<int64_t>& force_shape) {
  silence_hdf5();
  Id file(check(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), h5_path, "cannot open for writing"), H5Fclose);
  const hid_t f = file.get();
  if (H5Lexists(f, "/xdmf", H5P_DEFAULT) > 0)
    check_status(H5Ldelete(f, "/xdmf", H5P_DEFAULT), h5_path, "cannot replace /xdmf");
  Id g = make_group(f, h5_path, "/xdmf");
  write_attr_string(g.get(), h5_path, "description",
                    "views of /frames for run.xdmf (ParaView, meshio): virtual datasets, one per frame");
  write_ints(g.get(), h5_path, "topology", c.topology);
  write_ints(g.get(), h5_path, "element_kind", c.kind);
  write_ints(g.get(), h5_path, "element", c.element);
  write_strings(g.get(), h5_path, "element_kind_names", c.kind_names);
  const hsize_t nv = c.body_vertex.size();
  write_array(g.get(), h5_path, "body_points", {static_cast<hsize_t>(nf), nv, 3}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
              bpts.data());
  for (const char* d : {"topology", "element_kind", "element", "element_kind_names"})
    set_units(g.get(), d, "-", h5_path);
  set_units(g.get(), "body_points", "m", h5_path);
  Id gp = make_group(g.get(), h5_path, "points"), gf = make_group(g.get(), h5_path, "force");
  const std::vector<int64_t> body_shape{nf, static_cast<int64_t>(nv), 3};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int k = 0; k < nf; ++k) {
    const std::string name = std::to_string(k);
    {
      hsize_t dims[2] = {static_cast<hsize_t>(nn) + nv, 3};
      Id space(H5Screate_simple(2, dims, nullptr), H5Sclose);
      Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      if (nn > 0) map_row(dcpl.get(), space.get(), 2, 0, h5::kFramesPositions, pos_shape, k, nn, h5_path);
      if (nv > 0) map_row(dcpl.get(), space.get(), 2, nn, "/xdmf/body_points", body_shape, k, nv, h5_path);
      H5Sselect_all(space.get());
      Id d(check(H5Dcreate2(gp.get(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 h5_path, "cannot create /xdmf/points/" + name),
           H5Dclose);
      write_attr_string(d.get(), h5_path, "units", "m");
    }
    {
      hsize_t dims[1] = {static_cast<hsize_t>(c.n)};
      Id space(H5Screate_simple(1, dims, nullptr), H5Sclose);
      Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      check_status(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_FLOAT, &nan), h5_path, "cannot set the fill value");
      if (c.n_force > 0) map_row(dcpl.get(), space.get(), 1, 0, force, force_shape, k, c.n_force, h5_path);
      H5Sselect_all(space.get());
      Id d(check(H5Dcreate2(gf.get(), name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 h5_path, "cannot create /xdmf/force/" + name),
           H5Dclose);
      write_attr_string(d.get(), h5_path, "units", "N");
    }
  }
}

std::string data_item(const std::string& dims, const char* type, int precision, const std::string& h5,
                      const std::string& path) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + type + "\" Precision=\"" + std::to_string(precision) +
         "\" Format=\"HDF\">" + h5 + ":" + path + "</DataItem>";
}

std::string index_text(const Cells& c, const std::vector<double>& times, int nn, const std::string& h5) {
  const int nf = static_cast<int>(times.size());
  const std::string np = std::to_string(nn + static_cast<int>(c.body_vertex.size()));
  std::string kinds;
  for (size_t i = 0; i < c.kind_names.size(); ++i)
    kinds += (i ? ", " : "") + std::to_string(i) + " = " + c.kind_names[i];
  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n"
    << "<Xdmf Version=\"3.0\">\n"
    << "  <Domain>\n"
    << "    <Information Name=\"element_kind\" Value=\"" << xml_escape(kinds) << "\"/>\n"
    << "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (int k = 0; k < nf && c.n > 0; ++k) {
    const std::string K = std::to_string(k);
    o << "      <Grid Name=\"frame_" << k << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << num(times[k]) << "\"/>\n"
      << "        <Topology TopologyType=\"Mixed\" NumberOfElements=\"" << c.n << "\">"
      << data_item(std::to_string(c.n_topology), "Int", 4, h5, "/xdmf/topology") << "</Topology>\n"
      << "        <Geometry GeometryType=\"XYZ\">" << data_item(np + " 3", "Float", 8, h5, "/xdmf/points/" + K)
      << "</Geometry>\n"
      << "        <Attribute Name=\"force [N]\" AttributeType=\"Scalar\" Center=\"Cell\">"
      << data_item(std::to_string(c.n), "Float", 4, h5, "/xdmf/force/" + K) << "</Attribute>\n"
      << "        <Attribute Name=\"element_kind\" AttributeType=\"Scalar\" Center=\"Cell\">"
      << data_item(std::to_string(c.n), "Int", 4, h5, "/xdmf/element_kind") << "</Attribute>\n"
      << "        <Attribute Name=\"element\" AttributeType=\"Scalar\" Center=\"Cell\">"
      << data_item(std::to_string(c.n), "Int", 4, h5, "/xdmf/element") << "</Attribute>\n"
      << "        <Attribute Name=\"position [m]\" AttributeType=\"Vector\" Center=\"Node\">"
      << data_item(np + " 3", "Float", 8, h5, "/xdmf/points/" + K) << "</Attribute>\n"
      << "      </Grid>\n";
  }
  o << "    </Grid>\n"
    << "  </Domain>\n"
    << "</Xdmf>\n";
  return o.str();
}

}  // namespace

void write_xdmf(const std::string& xdmf_path, const std::string& h5_path) {
  Cells c;
  std::vector<double> times, bpts;
  int nn = 0;
  const char* force = nullptr;
  std::vector<int64_t> pos_shape, force_shape;
  {
    const RunReader r(h5_path);
    // Every drawn segment when the file has them; older files only the cable bars.
    const bool segs = r.has_dataset(h5::kFramesSegmentForce) && r.n_segments() > 0;
    force = segs ? h5::kFramesSegmentForce : h5::kFramesBarTension;
    nn = r.n_nodes();
    c = make_cells(r, segs);
    times = r.frame_times();
    bpts = body_points(r, c);
    // The sources' real extents: a killed run may hold one extra, partial row.
    pos_shape = r.dataset_shape(h5::kFramesPositions);
    force_shape = r.dataset_shape(force);
  }
  write_views(h5_path, c, bpts, static_cast<int>(times.size()), nn, force, pos_shape, force_shape);
  const std::string name = std::filesystem::path(h5_path).filename().string();
  write_text_atomic(xdmf_path, index_text(c, times, nn, xml_escape(name)));
}

}  // namespace nf
