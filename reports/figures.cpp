// Charts (Qt Charts in an offscreen QGraphicsScene, rendered into the target painter: a
// raster image for the HTML, the PDF page itself for vectors) and drawings of the barrier
// (orthographic projections of the run.h5 geometry with QPainter).
#include "figures.h"

#include <QtCharts/QAreaSeries>
#include <QtCharts/QBarCategoryAxis>
#include <QtCharts/QBarSeries>
#include <QtCharts/QBarSet>
#include <QtCharts/QCategoryAxis>
#include <QtCharts/QChart>
#include <QtCharts/QHorizontalStackedBarSeries>
#include <QtCharts/QLegend>
#include <QtCharts/QLegendMarker>
#include <QtCharts/QLineSeries>
#include <QtCharts/QScatterSeries>
#include <QtCharts/QValueAxis>
#include <QFontMetricsF>
#include <QGraphicsLayout>
#include <QGraphicsScene>
#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>
#include <limits>

#include "base/format.h"
#include "histories.h"

namespace nf::report {

namespace {

constexpr double kLogicalWidth = 520;  // chart scene width; fonts are in these pixels
const char* kFont = "DejaVu Sans";

const QColor kPalette[] = {QColor("#1f4e79"), QColor("#d9822b"), QColor("#2a9d8f"), QColor("#c0392b"),
                           QColor("#7b5ea7"), QColor("#8c9a3c"), QColor("#8c564b"), QColor("#d16ba5"),
                           QColor("#5f6b73"), QColor("#b8a200")};
QColor palette(int i) { return kPalette[i % 10]; }

QFont font_px(int px, bool bold = false) {
  QFont f(kFont);
  f.setPixelSize(px);
  f.setBold(bold);
  return f;
}

QString qs(const std::string& s) { return QString::fromStdString(s); }

void style_chart(QChart* c, bool legend = true) {
  c->setBackgroundRoundness(0);
  c->setBackgroundBrush(Qt::white);
  c->setMargins(QMargins(2, 2, 6, 2));
  c->layout()->setContentsMargins(0, 0, 0, 0);
  c->legend()->setVisible(legend);
  c->legend()->setAlignment(Qt::AlignBottom);
  c->legend()->setFont(font_px(10));
  c->legend()->setLabelColor(QColor("#222222"));
  // Lines show as lines (dashed ones dashed), markers as their shapes, bars and bands as boxes.
  c->legend()->setMarkerShape(QLegend::MarkerShapeFromSeries);
  c->setAnimationOptions(QChart::NoAnimation);
}

int decimals_for(double interval) {
  if (!(interval > 0)) return 2;
  int d = static_cast<int>(std::ceil(-std::log10(interval) - 1e-9));
  const double scaled = interval * std::pow(10.0, d);
  if (std::fabs(scaled - std::round(scaled)) > 1e-6) ++d;
  return std::clamp(d, 0, 6);
}

double nice_step(double raw) {
  if (!(raw > 0) || !std::isfinite(raw)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 2.5 ? 2.5 : m <= 5 ? 5 : 10) * p;
}

// A value axis with round ticks: the range is kept (round_range: widened to whole ticks).
QValueAxis* value_axis(const QString& title, double lo, double hi, int ticks = 6, bool round_range = true) {
  auto* a = new QValueAxis;
  if (!(hi > lo)) hi = lo + 1;
  const double step = nice_step((hi - lo) / std::max(1, ticks - 1));
  if (round_range) {
    lo = std::floor(lo / step + 1e-9) * step;
    hi = std::ceil(hi / step - 1e-9) * step;
  }
  a->setRange(lo, hi);
  a->setTickType(QValueAxis::TicksDynamic);
  a->setTickAnchor(std::floor(lo / step) * step);
  a->setTickInterval(step);
  a->setLabelFormat(QString("%.%1f").arg(decimals_for(step)));
  a->setTitleText(title);
  a->setTitleFont(font_px(10, true));
  a->setLabelsFont(font_px(9));
  a->setLabelsColor(QColor("#333333"));
  a->setGridLineColor(QColor("#e3e6ea"));
  a->setLinePenColor(QColor("#9aa3ab"));
  return a;
}

QValueAxis* time_axis(double t0, double t1, const QString& title = "time t [s]") {
  return value_axis(title, t0, t1, 8, false);
}

void hide_marker(QChart* c, QAbstractSeries* s) {
  for (QLegendMarker* m : c->legend()->markers(s)) m->setVisible(false);
}

std::vector<ChartLegend>* g_legends = nullptr;  // set by legends_of while it draws

void record_legend(QChart* chart) {
  ChartLegend l;
  auto drawn = [&](const QString& name) {
    if (std::find(l.drawn.begin(), l.drawn.end(), name.toStdString()) == l.drawn.end())
      l.drawn.push_back(name.toStdString());
  };
  for (QAbstractSeries* s : chart->series()) {
    if (auto* bars = qobject_cast<QAbstractBarSeries*>(s)) {
      for (QBarSet* set : bars->barSets()) drawn(set->label());
    } else {
      drawn(s->name());
    }
  }
  if (chart->legend()->isVisible())
    for (QLegendMarker* m : chart->legend()->markers())
      if (m->isVisible()) l.listed.push_back(m->label().toStdString());
  g_legends->push_back(std::move(l));
}

void render_chart(QChart* chart, QPainter& p, const QRectF& target) {
  const double W = kLogicalWidth, H = W * target.height() / target.width();
  QGraphicsScene scene;
  scene.addItem(chart);  // the scene owns the chart
  chart->setGeometry(QRectF(0, 0, W, H));
  scene.setSceneRect(0, 0, W, H);
  if (g_legends) record_legend(chart);  // in its scene: the legend is laid out
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  p.setRenderHint(QPainter::TextAntialiasing);
  scene.render(&p, target, QRectF(0, 0, W, H), Qt::IgnoreAspectRatio);
  p.restore();
}

void no_data(QPainter& p, const QRectF& r, const QString& text) {
  p.save();
  p.setPen(QPen(QColor("#9aa3ab"), r.width() / 600));
  p.drawRect(r.adjusted(1, 1, -1, -1));
  p.setFont(font_px(std::max(1, static_cast<int>(r.width() / 45))));
  p.drawText(r, Qt::AlignCenter | Qt::TextWordWrap, text);
  p.restore();
}

QLineSeries* line(const QString& name, const QColor& col, double width = 1.4, Qt::PenStyle style = Qt::SolidLine) {
  auto* s = new QLineSeries;
  s->setName(name);
  QPen pen(col, width);
  pen.setStyle(style);
  pen.setCapStyle(Qt::RoundCap);
  pen.setJoinStyle(Qt::RoundJoin);
  s->setPen(pen);
  return s;
}

void attach(QChart* c, QAbstractSeries* s, QAbstractAxis* x, QAbstractAxis* y) {
  c->addSeries(s);
  s->attachAxis(x);
  s->attachAxis(y);
}

// ---- geometry of the drawings ----

struct P3 {
  double x, y, z;
};
P3 sub(P3 a, P3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
P3 add(P3 a, P3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
P3 mul(P3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(P3 a, P3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
P3 cross(P3 a, P3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(P3 a) { return std::sqrt(dot(a, a)); }
P3 unit(P3 a) {
  const double n = norm(a);
  return n > 0 ? mul(a, 1 / n) : a;
}
P3 p3(const V3& v) { return {v[0], v[1], v[2]}; }

struct View {
  P3 ex, ey;
  QString name;
};

// Front (along the impact) and side (along the barrier) views.
std::pair<View, View> views(const Dossier& d) {
  const P3 dir = unit(p3(d.direction));
  P3 up = unit(mul(p3(d.gravity), -1));
  if (norm(up) == 0) up = {0, 0, 1};
  // Two axes normal to the impact; the barrier's longest extent among them.
  P3 t = std::fabs(dir.x) < 0.9 ? P3{1, 0, 0} : P3{0, 1, 0};
  const P3 p1 = unit(sub(t, mul(dir, dot(t, dir)))), p2 = cross(dir, p1);
  double cxx = 0, cyy = 0, cxy = 0, mx = 0, my = 0;
  const auto& x = d.geo.pretest.x;
  for (const V3& v : x) mx += dot(p3(v), p1), my += dot(p3(v), p2);
  if (!x.empty()) mx /= x.size(), my /= x.size();
  for (const V3& v : x) {
    const double a = dot(p3(v), p1) - mx, b = dot(p3(v), p2) - my;
    cxx += a * a, cyy += b * b, cxy += a * b;
  }
  double th = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  if (std::fabs(cxx - cyy) < 1e-9 * (cxx + cyy) && std::fabs(cxy) < 1e-9 * (cxx + cyy)) th = 0;
  P3 a = unit(add(mul(p1, std::cos(th)), mul(p2, std::sin(th))));
  // The barrier axis reads left to right in the usual sense (x, else y, positive).
  if (a.x + 1e-3 * a.y < 0) a = mul(a, -1);
  View front, side;
  front.ex = a;
  P3 fy = sub(up, add(mul(dir, dot(up, dir)), mul(a, dot(up, a))));
  front.ey = norm(fy) > 0.3 ? unit(fy) : unit(cross(dir, a));
  front.name = "front view (along the impact)";
  P3 sy = sub(up, mul(a, dot(up, a)));
  side.ey = norm(sy) > 0.3 ? unit(sy) : unit(cross(a, dir));
  side.ex = unit(cross(side.ey, a));
  if (dot(side.ex, dir) < 0) side.ex = mul(side.ex, -1);
  side.name = "side view (along the barrier)";
  return {front, side};
}

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  bool ok() const { return x1 >= x0 && y1 >= y0; }
  double w() const { return std::max(x1 - x0, 1e-6); }
  double h() const { return std::max(y1 - y0, 1e-6); }
  void pad(double f, double min_extent) {
    const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    const double hw = std::max(w(), min_extent) * (0.5 + f), hh = std::max(h(), min_extent) * (0.5 + f);
    x0 = cx - hw, x1 = cx + hw, y0 = cy - hh, y1 = cy + hh;
  }
};

QPointF proj(const View& v, const P3& p) { return {dot(p, v.ex), dot(p, v.ey)}; }

// Block outline at a frame: the convex hull of its projected vertices, or a circle.
QPolygonF block_outline(const Dossier& d, const View& v, const FrameShape& f, int b) {
  QPolygonF out;
  if (b < 0 || b >= static_cast<int>(d.geo.bodies.size()) || b >= static_cast<int>(f.body_x.size())) return out;
  const Geometry::Body& body = d.geo.bodies[b];
  const P3 c = p3(f.body_x[b]);
  std::vector<QPointF> pts;
  if (body.kind == "sphere" || body.vertices.empty()) {
    const QPointF pc = proj(v, c);
    for (int k = 0; k < 48; ++k) {
      const double a = 2 * M_PI * k / 48;
      out << QPointF(pc.x() + body.radius * std::cos(a), pc.y() + body.radius * std::sin(a));
    }
    return out;
  }
  const auto& q = b < static_cast<int>(f.body_q.size()) ? f.body_q[b] : std::array<double, 4>{1, 0, 0, 0};
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  auto rot = [&](const V3& p) {
    const P3 u{x, y, z}, vv = p3(p);
    const P3 t = mul(cross(u, vv), 2);
    return add(add(vv, mul(t, w)), cross(u, t));
  };
  for (const V3& p : body.vertices) pts.push_back(proj(v, add(c, rot(p))));
  std::sort(pts.begin(), pts.end(),
            [](const QPointF& a, const QPointF& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  std::vector<QPointF> h(2 * pts.size());
  size_t k = 0;
  auto cr = [](const QPointF& o, const QPointF& a, const QPointF& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cr(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cr(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k > 0 ? k - 1 : 0);
  for (const QPointF& p : h) out << p;
  return out;
}

struct Mapper {
  QRectF r;
  Box b;
  double s = 1;
  void fit(const QRectF& rect, const Box& box) {
    r = rect, b = box;
    s = std::min(r.width() / b.w(), r.height() / b.h());
  }
  QPointF operator()(const QPointF& m) const {
    const double cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
    return {r.center().x() + (m.x() - cx) * s, r.center().y() - (m.y() - cy) * s};
  }
};

const QColor kCable("#1f4e79"), kRing("#2a9d8f"), kDevice("#d9822b"), kPost("#111111"), kGhost("#c9ced3"),
    kBlock("#8c564b");

// The barrier at one frame: segments by kind, posts, anchors.
void draw_barrier(QPainter& p, const Dossier& d, const View& v, const Mapper& M, const std::vector<V3>& x, double u,
                  bool ghost) {
  const auto& seg = d.geo.segments;
  const auto& kind = d.geo.segment_kind;
  QVector<QLineF> lines[4];
  const int n = static_cast<int>(x.size());
  for (size_t e = 0; e < seg.size(); ++e) {
    const int a = seg[e][0], b = seg[e][1];
    if (a < 0 || b < 0 || a >= n || b >= n) continue;
    const int k = e < kind.size() ? std::clamp(kind[e], 0, 3) : 0;
    lines[k].push_back(QLineF(M(proj(v, p3(x[a]))), M(proj(v, p3(x[b])))));
  }
  const QColor cols[4] = {kCable, kCable, kRing, kDevice};
  const double widths[4] = {1.0, 1.0, 0.7, 2.2};
  for (int k = 0; k < 4; ++k) {
    QPen pen(ghost ? kGhost : cols[k], widths[k] * u * (ghost ? 0.8 : 1.0));
    pen.setCapStyle(Qt::RoundCap);
    p.setPen(pen);
    p.drawLines(lines[k]);
  }
  QPen pp(ghost ? kGhost : kPost, 3.0 * u);
  pp.setCapStyle(Qt::RoundCap);
  p.setPen(pp);
  for (const auto& po : d.geo.posts)
    if (po[0] >= 0 && po[1] >= 0 && po[0] < n && po[1] < n)
      p.drawLine(M(proj(v, p3(x[po[0]]))), M(proj(v, p3(x[po[1]]))));
  if (!ghost) {
    p.setPen(QPen(QColor("#444444"), 0.6 * u));
    p.setBrush(QColor("#9aa3ab"));
    const double a = 3.2 * u;
    for (int i : d.geo.anchors) {
      if (i < 0 || i >= n) continue;
      const QPointF c = M(proj(v, p3(x[i])));
      QPolygonF tri;
      tri << QPointF(c.x(), c.y() - a * 0.2) << QPointF(c.x() - a * 0.7, c.y() + a)
          << QPointF(c.x() + a * 0.7, c.y() + a);
      p.drawPolygon(tri);
    }
    p.setBrush(Qt::NoBrush);
  }
}

void scale_bar(QPainter& p, const Mapper& M, const QRectF& r, double u, double target_px = 0) {
  if (target_px <= 0) target_px = r.width() * 0.18;
  const double metres = target_px / M.s;
  const double pw = std::pow(10.0, std::floor(std::log10(metres)));
  double len = pw;
  for (double f : {1.0, 2.0, 5.0})
    if (f * pw <= metres) len = f * pw;
  const double px = len * M.s;
  const QPointF a(r.left() + 6 * u, r.bottom() - 6 * u), b(a.x() + px, a.y());
  p.setPen(QPen(QColor("#333333"), 1.2 * u));
  p.drawLine(a, b);
  p.drawLine(a, a - QPointF(0, 3 * u));
  p.drawLine(b, b - QPointF(0, 3 * u));
  p.setFont(font_px(std::max(1, static_cast<int>(8.5 * u))));
  p.drawText(QRectF(a.x(), a.y() - 16 * u, px + 60 * u, 12 * u), Qt::AlignLeft | Qt::AlignBottom,
             qs(fmt::sig(len, 2) + " m"));
}

void panel_title(QPainter& p, const QRectF& r, const QString& t, double u) {
  p.setPen(QColor("#222222"));
  p.setFont(font_px(std::max(1, static_cast<int>(9.5 * u)), true));
  p.drawText(r, Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, t);
}

Box box_of(const View& v, const std::vector<V3>& x) {
  Box b;
  for (const V3& p : x) {
    const QPointF q = proj(v, p3(p));
    b.add(q.x(), q.y());
  }
  return b;
}

// Layout of the key frames drawing: panels side by side, or stacked when the view is wide.
struct KfLayout {
  Box box;
  bool stacked = false;
  int n = 0;
};
KfLayout kf_layout(const Dossier& d, const Launch& L) {
  KfLayout k;
  const View side = views(d).second;
  k.box = box_of(side, d.geo.pretest.x);
  // Nodes of torn rings may fly off: only points near the barrier widen the view.
  Box near = k.box;
  near.pad(0, 0.3);
  double emax = 0;
  for (const KeyFrame& kf : L.key_frames) emax = std::max(emax, d.hist.elongation[kf.frame]);
  const double margin = std::max(0.5 * std::max(near.w(), near.h()), 1.5 * emax);
  auto inside = [&](double x, double y) {
    return x >= near.x0 - margin && x <= near.x1 + margin && y >= near.y0 - margin && y <= near.y1 + margin;
  };
  for (const KeyFrame& kf : L.key_frames) {
    auto it = d.geo.frames.find(kf.frame);
    if (it == d.geo.frames.end()) continue;
    for (const V3& v : it->second.x) {
      const QPointF q = proj(side, p3(v));
      if (inside(q.x(), q.y())) k.box.add(q.x(), q.y());
    }
    for (const QPointF& q : block_outline(d, side, it->second, L.block.index))
      if (inside(q.x(), q.y())) k.box.add(q.x(), q.y());
    ++k.n;
  }
  k.box.pad(0.06, 0.3);
  k.stacked = k.box.h() / k.box.w() < 0.45;
  return k;
}

}  // namespace

// ---- charts ----

DrawFn chart_elongation(const Dossier& d, const Launch* L) {
  return [&d, L](QPainter& p, const QRectF& r) {
    const Histories& h = d.hist;
    if (h.t.empty()) return no_data(p, r, "no frames");
    const double t0 = L ? L->window_t0 : h.t.front(), t1 = L ? L->window_t1 : h.t.back();
    auto* c = new QChart;
    style_chart(c);
    auto* s = line("elongation", palette(0), 1.6);
    double ymax = 0.01;
    for (size_t k = 0; k < h.t.size(); ++k)
      if (h.t[k] >= t0 - 1e-12 && h.t[k] <= t1 + 1e-12) {
        s->append(h.t[k], h.elongation[k]);
        ymax = std::max(ymax, h.elongation[k]);
      }
    auto* ax = time_axis(t0, t1);
    auto* ay = value_axis("elongation [m]", 0, ymax * 1.05, 6);
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(ay, Qt::AlignLeft);
    attach(c, s, ax, ay);
    if (!L) {
      // Phase boundaries, and the phase names on a top axis where they fit.
      auto* top = new QCategoryAxis;
      top->setRange(t0, t1);
      top->setStartValue(t0);
      top->setLabelsFont(font_px(8));
      top->setLabelsColor(QColor("#5f6b73"));
      top->setGridLineVisible(false);
      top->setLinePenColor(QColor("#9aa3ab"));
      top->setLabelsPosition(QCategoryAxis::AxisLabelsPositionCenter);
      const QFontMetricsF fm(font_px(8));
      const double px_per_s = (kLogicalWidth - 60) / std::max(t1 - t0, 1e-9);
      int blank = 0;
      bool listed = false;  // one legend entry for all the boundaries
      for (const PhaseRow& ph : d.phases) {
        const QString name = qs(ph.name);
        const bool fits = fm.horizontalAdvance(name) + 4 < (ph.t_end - ph.t_start) * px_per_s;
        top->append(fits ? name : QString(++blank, QChar(' ')), std::min(ph.t_end, t1));
        if (ph.t_start <= t0 + 1e-12) continue;
        auto* b = line("phase boundary", QColor("#9aa3ab"), 0.8, Qt::DashLine);
        b->append(ph.t_start, ay->min());
        b->append(ph.t_start, ay->max());
        attach(c, b, ax, ay);
        if (listed) hide_marker(c, b);
        listed = true;
      }
      c->addAxis(top, Qt::AlignTop);
    } else {
      const QScatterSeries::MarkerShape shapes[] = {
          QScatterSeries::MarkerShapeCircle, QScatterSeries::MarkerShapeTriangle, QScatterSeries::MarkerShapeRectangle};
      int i = 0;
      for (const KeyFrame& kf : L->key_frames) {
        if (kf.t >= t0 - 1e-12 && kf.t <= t1 + 1e-12) {
          auto* m = new QScatterSeries;
          m->setName(qs(kf.what));
          m->setMarkerShape(shapes[i % 3]);
          m->setMarkerSize(9);
          m->setColor(palette(1 + i));
          m->setBorderColor(Qt::white);
          m->append(kf.t, h.elongation[kf.frame]);
          attach(c, m, ax, ay);
        }
        ++i;
      }
    }
    render_chart(c, p, r);
  };
}

DrawFn chart_sensors(const Dossier& d, const Launch& L, int first, int count) {
  return [&d, &L, first, count](QPainter& p, const QRectF& r) {
    auto* c = new QChart;
    style_chart(c);
    const double t0 = L.window_t0, t1 = L.window_t1;
    double ymax = 1;
    std::vector<QLineSeries*> ser;
    for (int i = first; i < first + count && i < static_cast<int>(d.sensors.size()); ++i) {
      const SensorSeries& ss = d.sensors[i];
      std::vector<double> tt, vv;
      decimate(ss.t, ss.vf, t0, t1, 900, tt, vv);
      auto* s = line(qs(ss.name), palette(i - first), 1.3);
      for (size_t k = 0; k < tt.size(); ++k) {
        s->append(tt[k], vv[k] / 1e3);
        ymax = std::max(ymax, vv[k] / 1e3);
      }
      ser.push_back(s);
    }
    auto* ax = time_axis(t0, t1);
    auto* ay = value_axis("force [kN]", 0, ymax * 1.08, 6);
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(ay, Qt::AlignLeft);
    for (QLineSeries* s : ser) attach(c, s, ax, ay);
    render_chart(c, p, r);
  };
}

DrawFn chart_residual_heights(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    const Etag27& e = d.etag;
    auto* c = new QChart;
    style_chart(c);
    c->legend()->setAlignment(Qt::AlignRight);
    auto* in_net = new QBarSet("block in the net");
    auto* removed = new QBarSet("block removed");
    in_net->setColor(palette(0));
    removed->setColor(QColor("#8fb3d9"));
    in_net->setBorderColor(Qt::white);
    removed->setBorderColor(Qt::white);
    QStringList cats;
    double ymax = 100;
    bool any_removed = false;
    for (const Launch& L : d.launches) {
      cats << qs(L.label);
      *in_net << (L.h_ratio ? *L.h_ratio * 100 : 0);
      *removed << (L.h_removed_ratio ? *L.h_removed_ratio * 100 : 0);
      any_removed = any_removed || L.h_removed_ratio.has_value();
      ymax = std::max({ymax, L.h_ratio.value_or(0) * 100, L.h_removed_ratio.value_or(0) * 100});
    }
    auto* bars = new QBarSeries;
    bars->append(in_net);
    if (any_removed)
      bars->append(removed);
    else
      delete removed;
    bars->setLabelsVisible(true);
    bars->setLabelsFormat("@value %");
    bars->setLabelsPrecision(3);
    bars->setLabelsPosition(QAbstractBarSeries::LabelsInsideEnd);
    auto* ax = new QBarCategoryAxis;
    ax->append(cats);
    ax->setLabelsFont(font_px(10));
    auto* ay = value_axis("residual height h_R / h_N [%]", 0, ymax, 6);
    auto* hx = new QValueAxis;  // hidden axis for the bands and limit lines
    hx->setRange(0, 1);
    hx->setVisible(false);
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(hx, Qt::AlignTop);
    c->addAxis(ay, Qt::AlignLeft);
    auto band = [&](const QString& name, double lo, double hi, const QColor& col) {
      auto* up = new QLineSeries;
      auto* dn = new QLineSeries;
      up->append(0, hi), up->append(1, hi);
      dn->append(0, lo), dn->append(1, lo);
      auto* a = new QAreaSeries(up, dn);
      a->setName(name);
      a->setColor(col);
      a->setBorderColor(Qt::transparent);
      a->setPen(Qt::NoPen);
      attach(c, a, hx, ay);
      for (QLegendMarker* m : c->legend()->markers(a)) {
        m->setBrush(QColor(col.red(), col.green(), col.blue(), std::min(255, col.alpha() * 2)));
        m->setPen(QPen(col.darker(130)));
      }
    };
    band(qs("category C"), 0, e.cat_C_max * 100, QColor(192, 57, 43, 70));
    band(qs("category B"), e.cat_C_max * 100, e.cat_A_min * 100, QColor(217, 130, 43, 75));
    band(qs("category A"), e.cat_A_min * 100, ay->max(), QColor(42, 157, 143, 70));
    c->addSeries(bars);
    bars->attachAxis(ax);
    bars->attachAxis(ay);
    if (d.test == "SEL") {
      auto* l = line(qs("SEL " + fmt::pct(e.sel1_min, 0)), QColor("#c0392b"), 1.4, Qt::DashLine);
      l->append(0, e.sel1_min * 100), l->append(1, e.sel1_min * 100);
      attach(c, l, hx, ay);
    }
    render_chart(c, p, r);
  };
}

DrawFn chart_posts(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    auto* c = new QChart;
    style_chart(c);
    QStringList cats;
    std::vector<std::string> names;
    for (const Launch& L : d.launches)
      for (const PostResult& po : L.posts)
        if (std::find(names.begin(), names.end(), po.name) == names.end()) names.push_back(po.name);
    for (const std::string& n : names) cats << qs(n);
    auto* bars = new QBarSeries;
    double ymax = 0;
    int i = 0;
    for (const Launch& L : d.launches) {
      auto* set = new QBarSet(qs(L.label));
      set->setColor(palette(i++));
      set->setBorderColor(Qt::white);
      set->setLabelColor(QColor("#222222"));
      set->setLabelFont(font_px(9));
      for (const std::string& n : names) {
        double u = 0;
        for (const PostResult& po : L.posts)
          if (po.name == n) u = po.utilisation * 100;
        *set << u;
        ymax = std::max(ymax, u);
      }
      bars->append(set);
    }
    bars->setLabelsVisible(true);
    bars->setLabelsFormat("@value %");
    bars->setLabelsPrecision(3);
    bars->setLabelsPosition(QAbstractBarSeries::LabelsOutsideEnd);
    auto* ax = new QBarCategoryAxis;
    ax->append(cats);
    ax->setLabelsFont(font_px(10));
    // P_cr (100 %) on the scale when the posts come near it; else a zoomed scale.
    const bool full = ymax > 30;
    auto* ay =
        value_axis("compression P / P_cr [%]", 0, full ? std::max(110.0, ymax * 1.12) : std::max(1.0, ymax * 1.3), 6);
    if (!full) {
      c->setTitle("P_cr = 100 % lies above this scale");
      c->setTitleFont(font_px(9));
      c->setTitleBrush(QColor("#5f6b73"));
    }
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(ay, Qt::AlignLeft);
    c->addSeries(bars);
    bars->attachAxis(ax);
    bars->attachAxis(ay);
    if (full) {
      auto* hx = new QValueAxis;
      hx->setRange(0, 1);
      hx->setVisible(false);
      c->addAxis(hx, Qt::AlignTop);
      auto* l = line("P = P_cr (Euler buckling)", QColor("#c0392b"), 1.5, Qt::DashLine);
      l->append(0, 100), l->append(1, 100);
      attach(c, l, hx, ay);
    }
    render_chart(c, p, r);
  };
}

DrawFn chart_energy_split(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    auto* c = new QChart;
    style_chart(c);
    c->legend()->setAlignment(Qt::AlignBottom);
    const std::vector<std::pair<const char*, const char*>> groups = {
        {"net", "net plasticity"}, {"dissipators", "dissipators"},     {"friction", "friction"},
        {"damping", "damping"},    {"rebound", "removed by the hold"}, {"rest", "stored, balance"}};
    auto* bars = new QHorizontalStackedBarSeries;
    QStringList cats;
    for (const Launch& L : d.launches) cats << qs(L.label);
    int i = 0;
    for (const auto& [g, label] : groups) {
      auto* set = new QBarSet(label);
      set->setColor(palette(i++));
      set->setBorderColor(Qt::white);
      set->setLabelColor(Qt::white);
      set->setLabelFont(font_px(9));
      bool any = false;
      for (const Launch& L : d.launches) {
        double v = 0;
        for (const EnergyShare& e : L.energy_split)
          if (e.group == g) v += e.J;
        const double share = L.energy_in_J > 0 ? 100 * v / L.energy_in_J : 0;
        any = any || share >= 2;  // slivers (and a small negative rest) stay in the tables
        *set << share;
      }
      if (any)
        bars->append(set);
      else
        delete set;
    }
    bars->setLabelsVisible(true);
    bars->setLabelsFormat("@value %");
    bars->setLabelsPrecision(2);  // two significant digits
    bars->setLabelsPosition(QAbstractBarSeries::LabelsCenter);
    auto* ay = new QBarCategoryAxis;
    ay->append(cats);
    ay->setLabelsFont(font_px(10));
    auto* ax = value_axis("share of the energy brought in [%]", 0, 100, 6);
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(ay, Qt::AlignLeft);
    c->addSeries(bars);
    bars->attachAxis(ax);
    bars->attachAxis(ay);
    render_chart(c, p, r);
  };
}

DrawFn chart_energy_phases(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    if (d.phases.empty()) return no_data(p, r, "no phase in summary.json");
    auto* c = new QChart;
    style_chart(c);
    c->legend()->setAlignment(Qt::AlignRight);
    struct Term {
      const char* label;
      std::vector<const char*> keys;
    };
    const std::vector<Term> terms = {
        {"kinetic", {"kinetic_J"}},
        {"elastic", {"elastic_J"}},
        {"gravitational (change)", {"gravitational_J"}},
        {"brakes", {"brakes_J"}},
        {"net plasticity", {"net_plastic_J"}},
        {"friction and contact damping", {"friction_J", "sliding_friction_J", "contact_damping_J"}},
        {"damping", {"damping_J"}},
        {"external (launches, removals)", {"external_J"}}};
    double ylo = 0, yhi = 0.001;
    std::vector<QLineSeries*> ser;
    int i = 0;
    for (const Term& t : terms) {
      auto* s = line(t.label, palette(i), 1.4);
      s->setPointsVisible(true);
      bool nonzero = false;
      s->append(d.phases.front().t_start, 0);
      for (const PhaseRow& ph : d.phases) {
        double v = 0;
        for (const char* k : t.keys)
          if (auto it = ph.energy.find(k); it != ph.energy.end()) v += it->second;
        v /= 1e3;
        nonzero = nonzero || std::fabs(v) > 1e-9;
        s->append(ph.t_end, v);
        ylo = std::min(ylo, v), yhi = std::max(yhi, v);
      }
      ++i;
      if (nonzero)
        ser.push_back(s);
      else
        delete s;
    }
    auto* ax = time_axis(d.phases.front().t_start, d.phases.back().t_end, "time t [s] (phase ends)");
    auto* ay = value_axis("energy [kJ]", ylo - 0.04 * (yhi - ylo), yhi * 1.06, 6);
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(ay, Qt::AlignLeft);
    for (QLineSeries* s : ser) attach(c, s, ax, ay);
    render_chart(c, p, r);
  };
}

DrawFn chart_kinetic(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    const Histories& h = d.hist;
    if (h.t_mid.empty()) return no_data(p, r, "fewer than two frames");
    auto* c = new QChart;
    style_chart(c);
    double ymax = 0.001;
    auto* ax = time_axis(h.t.front(), h.t.back());
    std::vector<std::pair<QLineSeries*, bool>> ser;  // series, legend visible
    auto add = [&](const std::vector<double>& v, const QString& name, const QColor& col) {
      QLineSeries* s = nullptr;
      bool first = true;
      for (size_t k = 0; k < h.t_mid.size(); ++k) {
        if (!std::isfinite(v[k])) {
          s = nullptr;
          continue;
        }
        if (!s) {
          s = line(name, col, 1.3);
          ser.push_back({s, first});
          first = false;
        }
        s->append(h.t_mid[k], v[k] / 1e3);
        ymax = std::max(ymax, v[k] / 1e3);
      }
    };
    add(h.ke_blocks, "blocks (translational)", palette(1));
    add(h.ke_net, "net and cables (nodes)", palette(0));
    auto* ay = value_axis("kinetic energy [kJ]", 0, ymax * 1.08, 6);
    c->addAxis(ax, Qt::AlignBottom);
    c->addAxis(ay, Qt::AlignLeft);
    for (auto& [s, vis] : ser) {
      attach(c, s, ax, ay);
      if (!vis) hide_marker(c, s);
    }
    render_chart(c, p, r);
  };
}

// ---- drawings ----

double kit_aspect(const Dossier& d) {
  const auto [front, side] = views(d);
  Box bf = box_of(front, d.geo.pretest.x), bs = box_of(side, d.geo.pretest.x);
  bf.pad(0.05, 0.5), bs.pad(0.05, 0.5);
  const double H = std::max(bf.h(), bs.h());
  const double W = bf.w() + bs.w() + 0.08 * (bf.w() + bs.w());
  return std::clamp(H / W + 0.08, 0.3, 0.85);
}

DrawFn drawing_kit(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    if (d.geo.pretest.x.empty()) return no_data(p, r, "no geometry");
    const auto [front, side] = views(d);
    Box bf = box_of(front, d.geo.pretest.x), bs = box_of(side, d.geo.pretest.x);
    bf.pad(0.05, 0.5), bs.pad(0.05, 0.5);
    const double u = r.width() / kLogicalWidth;
    const double title_h = 16 * u;
    const double gap = 0.06 * r.width();
    const double H = std::max(bf.h(), bs.h());
    const double avail_w = r.width() - gap, avail_h = r.height() - title_h;
    const double s = std::min(avail_w / (bf.w() + bs.w()), avail_h / H);
    p.save();
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(r, Qt::white);
    const QRectF rf(r.left(), r.top() + title_h, bf.w() * s, avail_h);
    const QRectF rs(rf.right() + gap, r.top() + title_h, bs.w() * s, avail_h);
    const struct {
      const View* v;
      Box b;
      QRectF rect;
    } panels[2] = {{&front, bf, rf}, {&side, bs, rs}};
    for (const auto& pn : panels) {
      Mapper M;
      M.fit(pn.rect, pn.b);
      M.s = s;
      if (pn.v == &front)
        panel_title(p, QRectF(pn.rect.left(), r.top(), std::max(pn.rect.width(), 160 * u), title_h), pn.v->name, u);
      else {
        p.setPen(QColor("#222222"));
        p.setFont(font_px(std::max(1, static_cast<int>(9.5 * u)), true));
        p.drawText(QRectF(r.left(), r.top(), pn.rect.right() - r.left(), title_h), Qt::AlignRight | Qt::AlignTop,
                   pn.v->name);
      }
      draw_barrier(p, d, *pn.v, M, d.geo.pretest.x, u, false);
      // Impact points.
      p.setPen(QPen(QColor("#c0392b"), 1.4 * u));
      for (const Launch& L : d.launches) {
        const QPointF c = M(proj(*pn.v, p3(L.impact_point)));
        const QPointF dd = proj(*pn.v, p3(L.spec.direction));
        const double len = std::hypot(dd.x(), dd.y());
        if (len < 0.3) {
          const double rr = 4 * u;
          p.drawEllipse(c, rr, rr);
          p.drawLine(c + QPointF(-rr * 0.7, -rr * 0.7), c + QPointF(rr * 0.7, rr * 0.7));
          p.drawLine(c + QPointF(-rr * 0.7, rr * 0.7), c + QPointF(rr * 0.7, -rr * 0.7));
        } else {
          const QPointF dir(dd.x() / len, -dd.y() / len);
          const QPointF a = c - dir * (30 * u);
          p.drawLine(a, c);
          const QPointF nrm(-dir.y(), dir.x());
          QPolygonF head;
          head << c << c - dir * (6 * u) + nrm * (3 * u) << c - dir * (6 * u) - nrm * (3 * u);
          p.setBrush(QColor("#c0392b"));
          p.drawPolygon(head);
          p.setBrush(Qt::NoBrush);
        }
      }
      scale_bar(p, M, pn.rect, u, r.width() * 0.12);
    }
    p.restore();
  };
}

// How many devices sit in the upper and in the lower half of the front view.
std::pair<int, int> device_halves(const Dossier& d) {
  const View front = views(d).first;
  Box b = box_of(front, d.geo.pretest.x);
  const double cy = (b.y0 + b.y1) / 2;
  int top = 0, bottom = 0;
  const int n = static_cast<int>(d.geo.pretest.x.size());
  for (const auto& dev : d.geo.devices) {
    const auto& nodes = dev.second;
    if (nodes[0] < 0 || nodes[1] < 0 || nodes[0] >= n || nodes[1] >= n) continue;
    const double y =
        (proj(front, p3(d.geo.pretest.x[nodes[0]])).y() + proj(front, p3(d.geo.pretest.x[nodes[1]])).y()) / 2;
    (y > cy ? top : bottom)++;
  }
  return {top, bottom};
}

double devices_aspect(const Dossier& d) {
  Box b = box_of(views(d).first, d.geo.pretest.x);
  b.pad(0.05, 0.5);
  const auto [top, bottom] = device_halves(d);
  // The barrier, a band of labels above and / or below it, the title and the legend.
  return std::clamp(b.h() / b.w() + 0.06 + 0.1 * ((top > 0) + (bottom > 0)), 0.3, 0.9);
}

DrawFn drawing_devices(const Dossier& d) {
  return [&d](QPainter& p, const QRectF& r) {
    if (d.geo.pretest.x.empty()) return no_data(p, r, "no geometry");
    const View front = views(d).first;
    const double u = r.width() / kLogicalWidth;
    const double title_h = 14 * u, legend_h = 14 * u, band = 50 * u;
    const auto [n_top, n_bottom] = device_halves(d);
    const double band_t = n_top > 0 ? band : 0, band_b = n_bottom > 0 ? band : 0;
    Box b = box_of(front, d.geo.pretest.x);
    b.pad(0.05, 0.5);
    Mapper M;
    const QRectF area(r.left(), r.top() + title_h + band_t, r.width(),
                      r.height() - title_h - legend_h - band_t - band_b);
    M.fit(area, b);
    p.save();
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(r, Qt::white);
    const std::vector<DeviceResult> none;
    const std::vector<DeviceResult>& devs = d.launches.empty() ? none : d.launches.back().devices;
    panel_title(p, QRectF(r.left(), r.top(), r.width(), title_h),
                qs("front view, device elongation at the end of " +
                   (d.launches.empty() ? std::string("the run") : d.launches.back().hold_name)),
                u);
    draw_barrier(p, d, front, M, d.geo.pretest.x, u, true);
    const int n = static_cast<int>(d.geo.pretest.x.size());
    struct Mark {
      QPointF a, b, mid;
      QColor col;
      std::string name, value;
      double lx = 0;
    };
    std::vector<Mark> top, bottom;
    const double cy = area.center().y();
    for (const auto& [name, nodes] : d.geo.devices) {
      if (nodes[0] < 0 || nodes[1] < 0 || nodes[0] >= n || nodes[1] >= n) continue;
      const DeviceResult* dv = nullptr;
      for (const DeviceResult& x : devs)
        if (x.name == name) dv = &x;
      const double used = dv && dv->stroke_used ? *dv->stroke_used : 0;
      const bool broken = dv && dv->broken;
      Mark m;
      m.a = M(proj(front, p3(d.geo.pretest.x[nodes[0]])));
      m.b = M(proj(front, p3(d.geo.pretest.x[nodes[1]])));
      m.mid = (m.a + m.b) / 2;
      m.col = broken || used >= 0.9 ? QColor("#c0392b") : used >= 0.5 ? QColor("#d9822b") : QColor("#2e8b57");
      m.name = name;
      m.value = dv ? fmt::m(dv->elongation_m, 3) + (dv->stroke_used ? ", " + fmt::pct(used, 0) : "") +
                         (broken ? ", broken" : "")
                   : std::string("\u2014");
      (m.mid.y() < cy ? top : bottom).push_back(m);
    }
    // Labels in a row above and below the barrier, in the order of the devices along it,
    // pushed apart so that none overlaps, each joined to its device by a leader line.
    // Labels in a row above and below the barrier (two staggered rows when crowded), in the
    // order of the devices along it, pushed apart so that none overlaps, each joined to its
    // device by a leader line.
    auto place = [&](std::vector<Mark>& g, int rows) {
      std::sort(g.begin(), g.end(), [](const Mark& x, const Mark& y) { return x.mid.x() < y.mid.x(); });
      const double w = std::min(70 * u, rows * r.width() / std::max<size_t>(g.size(), 1));
      for (int row = 0; row < rows; ++row) {
        std::vector<Mark*> v;
        for (size_t i = row; i < g.size(); i += rows) v.push_back(&g[i]);
        for (size_t i = 0; i < v.size(); ++i) {
          v[i]->lx = std::clamp(v[i]->mid.x(), r.left() + w / 2, r.right() - w / 2);
          if (i > 0) v[i]->lx = std::max(v[i]->lx, v[i - 1]->lx + w);
        }
        for (size_t i = v.size(); i-- > 0;) {
          v[i]->lx = std::min(v[i]->lx, r.right() - w / 2);
          if (i + 1 < v.size()) v[i]->lx = std::min(v[i]->lx, v[i + 1]->lx - w);
        }
      }
      return w;
    };
    const int rows_t = top.size() > 8 ? 2 : 1, rows_b = bottom.size() > 8 ? 2 : 1;
    const double wt = place(top, rows_t), wb = place(bottom, rows_b);
    auto draw_group = [&](const std::vector<Mark>& g, double w, bool above, int rows) {
      const double fs = std::clamp(w / (70 * u), 0.6, 1.0);
      const double lh = (band - 4 * u) / rows;
      for (size_t i = 0; i < g.size(); ++i) {
        const Mark& m = g[i];
        const int row = static_cast<int>(i % rows);  // row 0 nearest the barrier
        const double y0 = above ? r.top() + title_h + (rows - 1 - row) * lh : area.bottom() + 4 * u + row * lh;
        const QRectF lab(m.lx - w / 2, y0, w, lh - 2 * u);
        const QPointF anchor(m.lx, above ? lab.bottom() : lab.top());
        p.setPen(QPen(QColor("#9aa3ab"), 0.6 * u));
        p.drawLine(anchor, m.mid);
        QPen pen(m.col, 4 * u);
        pen.setCapStyle(Qt::RoundCap);
        p.setPen(pen);
        if (QLineF(m.a, m.b).length() < 4 * u) {
          p.setBrush(m.col);
          p.setPen(Qt::NoPen);
          p.drawEllipse(m.mid, 3.2 * u, 3.2 * u);
          p.setBrush(Qt::NoBrush);
        } else {
          p.drawLine(m.a, m.b);
        }
        p.setPen(QColor("#222222"));
        p.setFont(font_px(std::max(1, static_cast<int>(7.5 * u * fs)), true));
        p.drawText(QRectF(lab.left(), lab.top(), lab.width(), lab.height() / 2), Qt::AlignHCenter | Qt::AlignBottom,
                   qs(m.name));
        p.setFont(font_px(std::max(1, static_cast<int>(7 * u * fs))));
        p.drawText(QRectF(lab.left(), lab.center().y(), lab.width(), lab.height() / 2), Qt::AlignHCenter | Qt::AlignTop,
                   qs(m.value));
      }
    };
    draw_group(top, wt, true, rows_t);
    draw_group(bottom, wb, false, rows_b);
    // Legend.
    const double ly = r.bottom() - legend_h * 0.5;
    double lx = r.left() + 4 * u;
    p.setFont(font_px(std::max(1, static_cast<int>(8 * u))));
    for (const auto& [col, text] :
         std::vector<std::pair<QColor, QString>>{{QColor("#2e8b57"), "< 50 % of the stroke"},
                                                 {QColor("#d9822b"), "50\u201390 %"},
                                                 {QColor("#c0392b"), "\u2265 90 % or broken"}}) {
      p.setPen(QPen(col, 4 * u, Qt::SolidLine, Qt::RoundCap));
      p.drawLine(QPointF(lx, ly), QPointF(lx + 14 * u, ly));
      p.setPen(QColor("#222222"));
      p.drawText(QRectF(lx + 18 * u, ly - 7 * u, 120 * u, 14 * u), Qt::AlignLeft | Qt::AlignVCenter, text);
      lx += 130 * u;
    }
    scale_bar(p, M, QRectF(r.right() - r.width() * 0.2, r.bottom() - legend_h, r.width() * 0.2, legend_h), u,
              r.width() * 0.12);
    p.restore();
  };
}

double key_frames_aspect(const Dossier& d, const Launch& L) {
  const KfLayout k = kf_layout(d, L);
  const int n = std::max(1, k.n);
  const double title = 0.09;
  const double a = k.stacked ? n * (k.box.h() / k.box.w() + title) : (k.box.h() / k.box.w() + title) / n;
  return std::clamp(a, 0.25, 1.3);
}

DrawFn drawing_key_frames(const Dossier& d, const Launch& L) {
  return [&d, &L](QPainter& p, const QRectF& r) {
    const KfLayout k = kf_layout(d, L);
    if (k.n == 0) return no_data(p, r, "no key frame");
    const View side = views(d).second;
    const double u = r.width() / kLogicalWidth;
    const double title_h = 26 * u, gap = 8 * u;
    p.save();
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(r, Qt::white);
    const int n = k.n;
    const double pw = k.stacked ? r.width() : (r.width() - gap * (n - 1)) / n;
    const double ph = k.stacked ? (r.height() - gap * (n - 1)) / n : r.height();
    int i = 0;
    const double s = std::min(pw / k.box.w(), (ph - title_h) / k.box.h());
    for (const KeyFrame& kf : L.key_frames) {
      auto it = d.geo.frames.find(kf.frame);
      if (it == d.geo.frames.end()) continue;
      const QRectF pr = k.stacked ? QRectF(r.left(), r.top() + i * (ph + gap), pw, ph)
                                  : QRectF(r.left() + i * (pw + gap), r.top(), pw, ph);
      const QRectF area(pr.left(), pr.top() + title_h, pr.width(), pr.height() - title_h);
      Mapper M;
      M.fit(area, k.box);
      M.s = s;
      p.setPen(QPen(QColor("#e3e6ea"), 0.8 * u));
      p.drawRect(pr);
      panel_title(p, pr.adjusted(4 * u, 3 * u, -4 * u, 0), qs(kf.what + "\nt = " + fmt::s(kf.t)), u);
      p.save();
      p.setClipRect(area);
      draw_barrier(p, d, side, M, d.geo.pretest.x, u, true);
      draw_barrier(p, d, side, M, it->second.x, u, false);
      const QPolygonF hull = block_outline(d, side, it->second, L.block.index);
      if (!hull.isEmpty()) {
        QPolygonF q;
        for (const QPointF& x : hull) q << M(x);
        p.setPen(QPen(kBlock, 1.2 * u));
        p.setBrush(QColor(140, 86, 75, 90));
        p.drawPolygon(q);
        p.setBrush(Qt::NoBrush);
      }
      p.restore();
      if (i == 0) scale_bar(p, M, area, u);
      ++i;
    }
    p.restore();
  };
}

std::vector<ChartLegend> legends_of(const DrawFn& f) {
  std::vector<ChartLegend> out;
  QImage img(520, 300, QImage::Format_RGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  g_legends = &out;
  f(p, QRectF(0, 0, img.width(), img.height()));
  g_legends = nullptr;
  return out;
}

DrawFn image_file(const std::string& path) {
  return [path](QPainter& p, const QRectF& r) {
    QImage img(qs(path));
    if (img.isNull()) return no_data(p, r, qs("cannot read " + path));
    const double s = std::min(r.width() / img.width(), r.height() / img.height());
    const QRectF t(r.center().x() - img.width() * s / 2, r.center().y() - img.height() * s / 2, img.width() * s,
                   img.height() * s);
    p.save();
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    p.drawImage(t, img);
    p.restore();
  };
}

}  // namespace nf::report
