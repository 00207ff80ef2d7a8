// The VTK scene of a run, updated in place per frame. See scene.h.
#include "scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCylinderSource.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3D.h>
#include <vtkLookupTable.h>
#include <vtkMatrix4x4.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>

namespace nf::viz {
namespace {

// matplotlib's viridis (CC0) at t = 0, 0.1, ..., 1.
constexpr double kViridis[11][3] = {
    {0.267004, 0.004874, 0.329415}, {0.282623, 0.140926, 0.457517}, {0.253935, 0.265254, 0.529983},
    {0.206756, 0.371758, 0.553117}, {0.163625, 0.471133, 0.558148}, {0.127568, 0.566949, 0.550556},
    {0.134692, 0.658636, 0.517649}, {0.266941, 0.748751, 0.440573}, {0.477504, 0.821444, 0.318195},
    {0.741388, 0.873449, 0.149561}, {0.993248, 0.906157, 0.143936}};

constexpr double kText[3] = {0.10, 0.11, 0.13};     // dark text on the light background
constexpr double kPost[3] = {0.58, 0.62, 0.68};     // steel
constexpr double kAnchor[3] = {0.52, 0.15, 0.12};   // dark red: not on the force scale
constexpr double kBoulder[3] = {0.62, 0.55, 0.47};  // rock

// DejaVu Sans when installed (fonts-dejavu-core): VTK's embedded Arial draws '[' as '('.
void set_font(vtkTextProperty* p, bool bold) {
  const char* file =
      bold ? "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf" : "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  std::error_code ec;
  if (std::filesystem::exists(file, ec)) {
    p->SetFontFamily(VTK_FONT_FILE);
    p->SetFontFile(file);
  } else {
    p->SetFontFamilyToArial();
    p->SetBold(bold);
  }
}

vtkSmartPointer<vtkActor> make_actor(vtkPolyDataMapper* mapper) {
  auto a = vtkSmartPointer<vtkActor>::New();
  a->SetMapper(mapper);
  return a;
}

void set_matrix(vtkActor* actor, const Mat3& R, const Vec3& t) {
  vtkNew<vtkMatrix4x4> m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m->SetElement(i, j, R(i, j));
    m->SetElement(i, 3, t[i]);
  }
  actor->SetUserMatrix(m);
}

// Rotation taking +y (vtkCylinderSource's axis) onto unit d.
Mat3 y_onto(const Vec3& d) { return Eigen::Quaterniond::FromTwoVectors(Vec3::UnitY(), d).toRotationMatrix(); }

}  // namespace

double nice_ceil(double v) {
  if (!(v > 0) || !std::isfinite(v)) return 1;
  // Four legend steps of a "nice" size.
  const double step = v / 4;
  const double p = std::pow(10.0, std::floor(std::log10(step)));
  for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= step * (1 - 1e-9)) return 4 * m * p;
  return 40 * p;
}

int legend_decimals(double max) {
  if (!(max > 0)) return 0;
  const double step = max / 4;
  for (int d = 0; d <= 6; ++d) {
    const double s = step * std::pow(10.0, d);
    if (std::abs(s - std::round(s)) < 1e-6 * std::max(1.0, s)) return d;
  }
  return 6;
}

namespace {
constexpr const char* kLegendTitle = "force [kN]";
constexpr int kLegendTitlePx = 17;  // at 720 p
int font_px(int size_at_720, int height) {
  return std::max(8, static_cast<int>(std::lround(size_at_720 * height / 720.0)));
}
}  // namespace

double legend_left(int width, int height) {
  // ~0.66 em per character of DejaVu Sans Bold, plus a little room.
  const double title_px = 0.66 * font_px(kLegendTitlePx, height) * std::strlen(kLegendTitle);
  const double w = std::max(0.10, title_px / std::max(width, 1) + 0.012);
  return 0.985 - w;
}

vtkSmartPointer<vtkLookupTable> force_lookup_table(double max) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  const int n = 256;
  lut->SetNumberOfTableValues(n);
  for (int i = 0; i < n; ++i) {
    const double t = 10.0 * i / (n - 1);
    const int j = std::min(static_cast<int>(t), 9);
    const double f = t - j;
    double rgb[3];
    for (int c = 0; c < 3; ++c) rgb[c] = (1 - f) * kViridis[j][c] + f * kViridis[j + 1][c];
    lut->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  lut->SetTableRange(0, max > 0 ? max : 1);
  lut->SetBelowRangeColor(kViridis[0][0], kViridis[0][1], kViridis[0][2], 1);
  lut->SetAboveRangeColor(kAboveScale[0], kAboveScale[1], kAboveScale[2], 1);
  lut->UseBelowRangeColorOn();
  lut->UseAboveRangeColorOn();
  return lut;
}

RunScene::RunScene(const RunReader& run, vtkRenderer* ren, const SceneLook& look)
    : run_(run), n_frames_(run.n_frames()) {
  for (const PhaseRecord& p : run.phases()) phase_names_.push_back(p.name);
  // Node references must name nodes: a corrupt file would otherwise crash VTK.
  const int n = run.n_nodes();
  auto check = [&](int node, const std::string& what) {
    if (node < 0 || node >= n)
      throw std::runtime_error(run.path() + ": " + what + " names node " + std::to_string(node) + " but the run has " +
                               std::to_string(n) + " nodes (corrupt file?)");
  };
  const auto seg = run.segments();
  for (size_t s = 0; s < seg.size(); ++s)
    for (int node : seg[s]) check(node, "segment " + std::to_string(s));
  for (const auto& p : run.post_nodes())
    for (int node : p) check(node, "a post");
  for (int node : run.anchor_nodes()) check(node, "an anchor");
  run.positions(0, x_);
  presence_ = std::make_unique<BoulderPresence>(x_, run.body_position(0));
  x_.resize(run.n_nodes());
  points_->SetDataTypeToDouble();
  points_->SetNumberOfPoints(run.n_nodes());

  // Sizes follow the picture, not the (unrecorded) cable diameter: ~3 px cables at 720 p.
  const double px = look.view_height / std::max(look.height, 1);  // [m] per pixel
  const double radius = std::max(0.0022 * look.view_height, 1.0 * px);
  lut_ = force_lookup_table(look.tension_max_kN);
  build_segments(ren, radius, px);
  build_posts(ren);
  build_anchors(ren, 2.6 * radius);
  build_bodies(ren);
  build_text(ren, look);
}

RunScene::~RunScene() = default;

void RunScene::build_segments(vtkRenderer* ren, double radius, double px) {
  const auto seg = run_.segments();
  const auto kind = run_.segment_kind_name();
  force_.assign(seg.size(), 0.f);
  vtkNew<vtkCellArray> cable_lines, device_lines, ring_lines;
  std::vector<int> ring_sides;
  for (size_t s = 0; s < seg.size(); ++s) {
    const std::string k = s < kind.size() ? kind[s] : "";
    const vtkIdType ids[2] = {seg[s][0], seg[s][1]};
    if (k == "ring_net") {
      ring_sides.push_back(static_cast<int>(s));
    } else if (k == "dissipator") {
      device_lines->InsertNextCell(2, ids);
      device_seg_.push_back(static_cast<int>(s));
    } else {
      cable_lines->InsertNextCell(2, ids);
      cable_seg_.push_back(static_cast<int>(s));
    }
  }
  // Rings: walk consecutive sides into closed loops (a ring's sides are written one after
  // the other, each starting where the last ended); sides that do not chain stay lines.
  for (size_t i = 0; i < ring_sides.size();) {
    std::vector<vtkIdType> loop = {seg[ring_sides[i]][0], seg[ring_sides[i]][1]};
    size_t j = i + 1;
    while (j < ring_sides.size() && loop.back() != loop.front()) {
      const auto& e = seg[ring_sides[j]];
      if (e[0] == loop.back())
        loop.push_back(e[1]);
      else if (e[1] == loop.back())
        loop.push_back(e[0]);
      else
        break;
      ++j;
    }
    if (loop.back() == loop.front() && loop.size() > 3) {
      ring_lines->InsertNextCell(static_cast<vtkIdType>(loop.size()), loop.data());
      ring_seg_.push_back(ring_sides[i]);
      i = j;
    } else {
      const vtkIdType ids[2] = {seg[ring_sides[i]][0], seg[ring_sides[i]][1]};
      ring_lines->InsertNextCell(2, ids);
      ring_seg_.push_back(ring_sides[i]);
      ++i;
    }
  }

  struct Group {
    vtkPolyData* pd;
    vtkCellArray* lines;
    vtkFloatArray* force;
    size_t n;
    double radius;  // 0: lines
  };
  const Group groups[] = {{cables_, cable_lines, cable_force_, cable_seg_.size(), radius},
                          {devices_, device_lines, device_force_, device_seg_.size(), 2.2 * radius},
                          {rings_, ring_lines, ring_force_, ring_seg_.size(), 0}};
  for (const Group& g : groups) {
    if (g.n == 0) continue;
    g.pd->SetPoints(points_);
    g.pd->SetLines(g.lines);
    g.force->SetName("force_kN");
    g.force->SetNumberOfTuples(static_cast<vtkIdType>(g.n));
    g.force->Fill(0);
    g.pd->GetCellData()->SetScalars(g.force);
    vtkNew<vtkPolyDataMapper> mapper;
    if (g.radius > 0) {
      vtkNew<vtkTubeFilter> tube;
      tube->SetInputData(g.pd);
      tube->SetRadius(g.radius);
      tube->SetNumberOfSides(6);  // a few pixels wide: more sides cost time, not looks
      tube->SidesShareVerticesOn();
      tube->CappingOff();
      mapper->SetInputConnection(tube->GetOutputPort());
    } else {
      mapper->SetInputData(g.pd);
    }
    mapper->SetLookupTable(lut_);
    mapper->UseLookupTableScalarRangeOn();
    mapper->SetScalarModeToUseCellData();
    mapper->ScalarVisibilityOn();
    auto actor = make_actor(mapper);
    // Mostly diffuse, little specular: the tubes must show the legend's colours.
    vtkProperty* p = actor->GetProperty();
    p->SetAmbient(0.25);
    p->SetDiffuse(0.8);
    p->SetSpecular(0.08);
    p->SetSpecularPower(20);
    if (g.radius == 0) {
      // Ring wires: lines a little thinner than the cables, shaded as tubes.
      p->SetLineWidth(static_cast<float>(std::max(1.5, 0.8 * 2 * radius / px)));
      p->SetRenderLinesAsTubes(true);
    }
    ren->AddActor(actor);
  }
}

void RunScene::build_posts(vtkRenderer* ren) {
  const auto nodes = run_.post_nodes();
  const auto diam = run_.post_diameter();
  if (nodes.empty()) return;
  vtkNew<vtkCylinderSource> cyl;  // unit: height 1 along y, radius 0.5 (scaled per frame)
  cyl->SetHeight(1.0);
  cyl->SetRadius(0.5);
  cyl->SetResolution(24);
  cyl->CappingOn();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(cyl->GetOutputPort());
  mapper->ScalarVisibilityOff();
  for (size_t i = 0; i < nodes.size(); ++i) {
    Post p{nodes[i][0], nodes[i][1], i < diam.size() && diam[i] > 0 ? diam[i] : 0.1, make_actor(mapper)};
    p.actor->GetProperty()->SetColor(kPost[0], kPost[1], kPost[2]);
    p.actor->GetProperty()->SetSpecular(0.35);
    p.actor->GetProperty()->SetSpecularPower(40);
    ren->AddActor(p.actor);
    posts_.push_back(p);
  }
}

void RunScene::build_anchors(vtkRenderer* ren, double radius) {
  anchor_nodes_ = run_.anchor_nodes();
  if (anchor_nodes_.empty()) return;
  anchor_points_->SetDataTypeToDouble();
  anchor_points_->SetNumberOfPoints(static_cast<vtkIdType>(anchor_nodes_.size()));
  for (vtkIdType i = 0; i < anchor_points_->GetNumberOfPoints(); ++i) anchor_points_->SetPoint(i, 0, 0, 0);
  anchors_->SetPoints(anchor_points_);
  vtkNew<vtkSphereSource> ball;
  ball->SetRadius(radius);
  ball->SetThetaResolution(12);
  ball->SetPhiResolution(8);
  // One mesh of all the balls, rebuilt only when an anchor moves (they rarely do).
  vtkNew<vtkGlyph3D> glyphs;
  glyphs->SetInputData(anchors_);
  glyphs->SetSourceConnection(ball->GetOutputPort());
  glyphs->ScalingOff();
  glyphs->OrientOff();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(glyphs->GetOutputPort());
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(kAnchor[0], kAnchor[1], kAnchor[2]);
  actor->GetProperty()->SetSpecular(0.3);
  ren->AddActor(actor);
}

void RunScene::build_bodies(vtkRenderer* ren) {
  for (const BodyShapeRecord& b : run_.body_shapes()) {
    vtkNew<vtkPolyDataMapper> mapper;
    if (b.kind == "polyhedron" && !b.vertices.empty() && !b.faces.empty()) {
      vtkNew<vtkPoints> pts;
      pts->SetDataTypeToDouble();
      for (const Vec3& v : b.vertices) pts->InsertNextPoint(v[0], v[1], v[2]);
      vtkNew<vtkCellArray> polys;
      for (const auto& f : b.faces) {
        std::vector<vtkIdType> ids(f.begin(), f.end());
        polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      }
      vtkNew<vtkPolyData> mesh;
      mesh->SetPoints(pts);
      mesh->SetPolys(polys);
      // Faceted look: split normals at the edges.
      vtkNew<vtkPolyDataNormals> normals;
      normals->SetInputData(mesh);
      normals->SplittingOn();
      normals->SetFeatureAngle(20);
      normals->ConsistencyOn();
      normals->AutoOrientNormalsOn();
      mapper->SetInputConnection(normals->GetOutputPort());
    } else {
      vtkNew<vtkSphereSource> s;
      s->SetRadius(b.radius > 0 ? b.radius : 0.5);
      s->SetThetaResolution(48);
      s->SetPhiResolution(32);
      mapper->SetInputConnection(s->GetOutputPort());
    }
    mapper->ScalarVisibilityOff();
    Body body{make_actor(mapper)};
    vtkProperty* p = body.actor->GetProperty();
    p->SetColor(kBoulder[0], kBoulder[1], kBoulder[2]);
    p->SetSpecular(0.15);
    p->SetSpecularPower(20);
    ren->AddActor(body.actor);
    bodies_.push_back(body);
  }
}

void RunScene::build_text(vtkRenderer* ren, const SceneLook& look) {
  const double scale = look.height / 720.0;  // fonts follow the picture height
  auto style = [&](vtkTextActor* t, int size, bool bold) {
    vtkTextProperty* p = t->GetTextProperty();
    set_font(p, bold);
    p->SetFontSize(std::max(8, static_cast<int>(std::lround(size * scale))));
    p->SetColor(kText[0], kText[1], kText[2]);
    p->SetJustificationToLeft();
    p->SetVerticalJustificationToTop();
    t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  };
  style(title_, 26, true);
  title_->SetInput(look.title.c_str());
  title_->SetPosition(0.015, 0.975);
  style(stamp_, 20, false);
  stamp_->SetPosition(0.015, 0.915);
  style(corner_, 14, false);
  corner_->GetTextProperty()->SetColor(0.35, 0.36, 0.40);
  corner_->GetTextProperty()->SetVerticalJustificationToBottom();
  corner_->GetTextProperty()->SetJustificationToRight();
  corner_->SetPosition(0.985, 0.02);
  // What the colour scale is, above the legend, right-aligned.
  style(scale_note_, 14, false);
  scale_note_->GetTextProperty()->SetJustificationToRight();
  scale_note_->SetPosition(0.985, 0.975);
  scale_note_->SetInput(look.scale_note.c_str());
  ren->AddActor2D(title_);
  ren->AddActor2D(stamp_);
  ren->AddActor2D(corner_);
  if (!look.scale_note.empty()) ren->AddActor2D(scale_note_);

  legend_->SetLookupTable(lut_);
  legend_->SetTitle(kLegendTitle);
  legend_->SetNumberOfLabels(5);
  char fmt[16];
  std::snprintf(fmt, sizeof fmt, "%%.%df", legend_decimals(look.tension_max_kN));
  legend_->SetLabelFormat(fmt);
  legend_->SetOrientationToVertical();
  legend_->SetDrawAnnotations(false);
  // A swatch of the above-scale colour at the top of the bar.
  legend_->SetDrawAboveRangeSwatch(true);
  legend_->SetUnconstrainedFontSize(true);
  legend_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  const double left = legend_left(look.width, look.height);
  legend_->SetPosition(left, 0.10);
  legend_->SetPosition2(0.985 - left, 0.74);
  legend_->SetBarRatio(std::min(0.3, 0.028 / (0.985 - left)));  // bar ~2.8 % of the width
  legend_->SetTextPad(4);
  legend_->SetVerticalTitleSeparation(static_cast<int>(std::lround(8 * scale)));
  set_font(legend_->GetTitleTextProperty(), true);
  set_font(legend_->GetLabelTextProperty(), false);
  for (vtkTextProperty* p : {legend_->GetTitleTextProperty(), legend_->GetLabelTextProperty()}) {
    p->SetColor(kText[0], kText[1], kText[2]);
    p->ShadowOff();
    p->ItalicOff();
  }
  legend_->GetTitleTextProperty()->SetFontSize(font_px(kLegendTitlePx, look.height));
  legend_->GetLabelTextProperty()->SetFontSize(std::max(8, static_cast<int>(std::lround(15 * scale))));
  ren->AddActor2D(legend_);
  corner_view_ = look.view;
}

void RunScene::update(int k, const std::string& note) {
  // Nodes: straight into the shared point array (Vec3 is three packed doubles).
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  run_.positions(k, x_);
  if (!x_.empty()) {
    auto* data = vtkDoubleArray::SafeDownCast(points_->GetData());
    std::memcpy(data->GetPointer(0), x_.data(), x_.size() * sizeof(Vec3));
    points_->Modified();
  }
  // Forces [N] -> the groups' cell scalars [kN].
  if (!cable_seg_.empty() || !device_seg_.empty() || !ring_seg_.empty()) {
    run_.segment_force(k, force_);
    auto fill = [&](const std::vector<int>& segs, vtkFloatArray* a) {
      if (segs.empty()) return;
      float* out = a->GetPointer(0);
      for (size_t i = 0; i < segs.size(); ++i) {
        const size_t s = static_cast<size_t>(segs[i]);
        out[i] = s < force_.size() ? 1e-3f * force_[s] : 0.f;
      }
      a->Modified();
    };
    fill(cable_seg_, cable_force_);
    fill(device_seg_, device_force_);
    fill(ring_seg_, ring_force_);
  }
  if (!anchor_nodes_.empty()) {
    bool moved = false;
    for (size_t i = 0; i < anchor_nodes_.size(); ++i) {
      const Vec3& p = x_[static_cast<size_t>(anchor_nodes_[i])];
      double q[3];
      anchor_points_->GetPoint(static_cast<vtkIdType>(i), q);
      if (p[0] != q[0] || p[1] != q[1] || p[2] != q[2]) {
        anchor_points_->SetPoint(static_cast<vtkIdType>(i), p[0], p[1], p[2]);
        moved = true;
      }
    }
    if (moved) anchor_points_->Modified();
  }
  for (Post& p : posts_) {
    const Vec3 head = x_[static_cast<size_t>(p.head)], base = x_[static_cast<size_t>(p.base)];
    const Vec3 d = head - base;
    const double len = d.norm();
    Mat3 R = y_onto(len > 0 ? Vec3(d / len) : Vec3(Vec3::UnitZ()));
    R.col(0) *= p.diameter;
    R.col(1) *= std::max(len, 1e-6);
    R.col(2) *= p.diameter;
    set_matrix(p.actor, R, 0.5 * (head + base));
  }
  if (!bodies_.empty()) {
    const auto pos = run_.body_position(k);
    const auto rot = run_.body_orientation(k);
    for (size_t i = 0; i < bodies_.size(); ++i) {
      const Vec3 t = i < pos.size() ? pos[i] : Vec3(Vec3::Zero());
      const bool shown = presence_->in_scene(i, t);
      bodies_[i].actor->SetVisibility(shown);
      if (!shown) continue;
      const Mat3 R = i < rot.size() && rot[i].coeffs().allFinite() && rot[i].norm() > 0
                         ? rot[i].normalized().toRotationMatrix()
                         : Mat3(Mat3::Identity());
      set_matrix(bodies_[i].actor, R, t);
    }
  }
  // Time stamp and phase.
  const double t = run_.frame_time(k);
  const int ph = run_.frame_phase(k);
  const std::string phase = ph >= 0 && ph < static_cast<int>(phase_names_.size())
                                ? phase_names_[static_cast<size_t>(ph)]
                                : "phase " + std::to_string(ph);
  char buf[256];
  std::snprintf(buf, sizeof buf, "t = %.3f s    phase: %s", t, phase.c_str());
  stamp_->SetInput(note.empty() ? buf : (std::string(buf) + "\n" + note).c_str());
  std::snprintf(buf, sizeof buf, "frame %d / %d    view: %s", k, n_frames_ - 1, corner_view_.c_str());
  corner_->SetInput(buf);
}

}  // namespace nf::viz
