#include "io/frame_mesh.h"

#include <cmath>

#include "io/run_schema.h"

namespace nf {
namespace {

int kind_index(FrameMesh& c, const std::string& name) {
  for (size_t i = 0; i < c.kind_names.size(); ++i)
    if (c.kind_names[i] == name) return static_cast<int>(i);
  c.kind_names.push_back(name);
  return static_cast<int>(c.kind_names.size()) - 1;
}

void add_line(FrameMesh& c, int a, int b, int kind, int element) {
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

}  // namespace

FrameMesh frame_mesh(const RunReader& r) {
  // Every drawn segment when the file has them; older files only the cable bars.
  const bool segs = r.has_dataset(h5::kFramesSegmentForce) && r.n_segments() > 0;
  FrameMesh c;
  c.force = segs ? h5::kFramesSegmentForce : h5::kFramesBarTension;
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
std::vector<double> body_points(const RunReader& r, const FrameMesh& c) {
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

}  // namespace nf
