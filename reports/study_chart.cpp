#include "study_chart.h"

#include <QColor>
#include <QFont>
#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <QString>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "qt_app.h"

namespace nf::report {

namespace {

QColor group_colour(const std::string& g) {
  if (g == "dt") return QColor(31, 119, 180);
  if (g == "mass scaling") return QColor(214, 39, 40);
  if (g == "sliding solver") return QColor(44, 160, 44);
  if (g == "ring law") return QColor(148, 103, 189);
  return QColor(90, 90, 90);
}

// Decades spanning [lo, hi] (log10), at least one.
void decades(double lo, double hi, double& a, double& b) {
  a = std::floor(std::log10(lo));
  b = std::ceil(std::log10(hi));
  if (b <= a) b = a + 1;
}

QString tick_label(double e) {
  const double v = std::pow(10.0, e);
  if (e >= 0 && e < 4) return QString::number(v, 'f', 0);
  if (e < 0 && e > -4) return QString::number(v, 'f', static_cast<int>(-e));
  return QString("1e%1").arg(static_cast<int>(e));
}

}  // namespace

void write_accuracy_chart(const std::vector<study::Outcome>& rows, const std::string& title,
                          const std::string& png_path) {
  ensure_qt();
  const int W = 1400, H = 900, L = 110, R = 260, T = 110, B = 90;
  QImage img(W, H, QImage::Format_ARGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  p.setRenderHint(QPainter::Antialiasing);
  QFont f("DejaVu Sans", 11);
  p.setFont(f);

  // Ranges: wall time of every completed setting; error (%) of the non-reference ones, with
  // the reference (error 0 by definition) drawn on the bottom edge.
  double w0 = 1e300, w1 = 0, e0 = 1e300, e1 = 0;
  for (const auto& o : rows) {
    if (o.status != "completed") continue;
    w0 = std::min(w0, o.wall_s);
    w1 = std::max(w1, o.wall_s);
    if (!o.reference && std::isfinite(o.err_max) && o.err_max > 0) {
      e0 = std::min(e0, 100 * o.err_max);
      e1 = std::max(e1, 100 * (std::isfinite(o.err_max_hi) ? std::max(o.err_max, o.err_max_hi) : o.err_max));
    }
  }
  if (!(w1 > 0)) w0 = 0.1, w1 = 1;
  if (!(e1 > 0)) e0 = 0.01, e1 = 1;
  double xa, xb, ya, yb;
  decades(std::max(w0, 1e-6), std::max(w1, 1e-6), xa, xb);
  decades(std::max(e0, 1e-6), std::max(e1, 1e-6), ya, yb);
  ya -= 1;  // room for the reference strip
  const double pw = W - L - R, ph = H - T - B;
  auto X = [&](double w) { return L + (std::log10(std::max(w, 1e-12)) - xa) / (xb - xa) * pw; };
  auto Y = [&](double e) { return T + ph - (std::log10(std::max(e, 1e-12)) - ya) / (yb - ya) * ph; };

  // Frame, grid, ticks.
  p.setPen(QPen(QColor(225, 225, 225), 1));
  for (double e = xa; e <= xb + 1e-9; ++e)
    for (int k = 1; k < 10 && e + std::log10(k) <= xb + 1e-9; ++k)
      p.drawLine(QPointF(X(k * std::pow(10, e)), T), QPointF(X(k * std::pow(10, e)), T + ph));
  for (double e = ya; e <= yb + 1e-9; ++e)
    for (int k = 1; k < 10 && e + std::log10(k) <= yb + 1e-9; ++k)
      p.drawLine(QPointF(L, Y(k * std::pow(10, e))), QPointF(L + pw, Y(k * std::pow(10, e))));
  p.setPen(QPen(Qt::black, 1.2));
  p.drawRect(QRectF(L, T, pw, ph));
  for (double e = xa; e <= xb + 1e-9; ++e)
    p.drawText(QRectF(X(std::pow(10, e)) - 50, T + ph + 6, 100, 20), Qt::AlignHCenter, tick_label(e));
  for (double e = ya + 1; e <= yb + 1e-9; ++e)
    p.drawText(QRectF(L - 100, Y(std::pow(10, e)) - 10, 92, 20), Qt::AlignRight | Qt::AlignVCenter, tick_label(e));
  p.drawText(QRectF(L, T + ph + 34, pw, 24), Qt::AlignHCenter, "wall time of the run [s] (one core)");
  p.save();
  p.translate(28, T + ph / 2);
  p.rotate(-90);
  p.drawText(QRectF(-ph / 2, -12, ph, 24), Qt::AlignHCenter,
             "largest error against the reference [%] (elongation, residual height, sensors, devices)");
  p.restore();
  // The reference strip: error 0, drawn one decade below the smallest error.
  const double ref_e = std::pow(10.0, ya + 0.5);
  p.setPen(QPen(QColor(150, 150, 150), 1, Qt::DashLine));
  p.drawLine(QPointF(L, Y(std::pow(10.0, ya + 1))), QPointF(L + pw, Y(std::pow(10.0, ya + 1))));
  p.setPen(QColor(110, 110, 110));
  p.drawText(QRectF(L + 6, Y(std::pow(10.0, ya + 1)) + 2, 300, 18), Qt::AlignLeft, "reference (error 0 by definition)");

  // The Pareto front, by increasing wall time.
  std::vector<std::pair<double, double>> front;
  for (const auto& o : rows)
    if (o.pareto) front.push_back({o.wall_s, o.reference ? ref_e : 100 * o.err_max});
  std::sort(front.begin(), front.end());
  if (front.size() > 1) {
    QPainterPath path(QPointF(X(front[0].first), Y(front[0].second)));
    for (size_t i = 1; i < front.size(); ++i) {
      path.lineTo(QPointF(X(front[i].first), Y(front[i - 1].second)));  // staircase: dominance
      path.lineTo(QPointF(X(front[i].first), Y(front[i].second)));
    }
    p.setPen(QPen(QColor(255, 140, 0), 2.5));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
  }

  // Markers and labels.
  std::vector<std::string> failed;
  std::vector<QRectF> placed;  // label boxes drawn so far
  for (const auto& o : rows) {
    if (o.status != "completed" || !(o.reference || std::isfinite(o.err_max))) {
      failed.push_back(o.setting.label + ": " + o.status);
      continue;
    }
    const QPointF c(X(o.wall_s), Y(o.reference ? ref_e : std::max(100 * o.err_max, std::pow(10.0, ya + 1))));
    const QColor col = group_colour(o.setting.group);
    if (!o.reference && std::isfinite(o.err_max_lo) && std::isfinite(o.err_max_hi)) {
      // The band of the setting's replicate runs (round-off apart), capped at both ends.
      const double floor_e = std::pow(10.0, ya + 1);  // [%] the axis' bottom
      const double y0 = Y(std::max(100 * o.err_max_lo, floor_e)), y1 = Y(std::max(100 * o.err_max_hi, floor_e));
      p.setPen(QPen(col.darker(130), 1.5));
      p.drawLine(QPointF(c.x(), y0), QPointF(c.x(), y1));
      p.drawLine(QPointF(c.x() - 5, y0), QPointF(c.x() + 5, y0));
      p.drawLine(QPointF(c.x() - 5, y1), QPointF(c.x() + 5, y1));
    }
    if (o.pareto) {
      p.setPen(QPen(QColor(255, 140, 0), 2.5));
      p.setBrush(Qt::NoBrush);
      p.drawEllipse(c, 11, 11);
    }
    p.setPen(QPen(col.darker(130), 1));
    p.setBrush(col);
    p.drawEllipse(c, 6.5, 6.5);
    // The label next to its marker: upper right, else lower right, upper left, lower left,
    // whichever clashes with no label already placed (settings with close wall times and
    // errors stay readable); the first when all clash.
    const QString text = QString::fromStdString(o.setting.label);
    const double tw = p.fontMetrics().horizontalAdvance(text) + 4;
    const QRectF spots[4] = {QRectF(c.x() + 12, c.y() - 20, tw, 18), QRectF(c.x() + 12, c.y() + 2, tw, 18),
                             QRectF(c.x() - 12 - tw, c.y() - 20, tw, 18), QRectF(c.x() - 12 - tw, c.y() + 2, tw, 18)};
    QRectF box = spots[0];
    for (const QRectF& spot : spots) {
      bool clash = false;
      for (const QRectF& r : placed) clash = clash || r.intersects(spot);
      if (!clash) {
        box = spot;
        break;
      }
    }
    placed.push_back(box);
    p.setPen(QColor(40, 40, 40));
    p.drawText(box, Qt::AlignLeft, text);
  }

  // Title, legend, the settings that did not complete.
  QFont tf = f;
  tf.setPointSize(15);
  tf.setBold(true);
  p.setFont(tf);
  p.setPen(Qt::black);
  p.drawText(QRectF(L, 20, W - L - 20, 30), Qt::AlignLeft, QString::fromStdString(title));
  p.setFont(f);
  const bool bands = std::any_of(rows.begin(), rows.end(), [](const auto& o) { return !o.replicates.empty(); });
  p.drawText(QRectF(L, 56, W - L - 20, 22), Qt::AlignLeft,
             bands ? "each point: the first run of a setting, its bar the range over its runs moved at round-off; "
                     "circled: the Pareto front (no setting is both faster and more accurate)"
                   : "each point: one run of the scene under one setting; circled: the Pareto front (no setting is "
                     "both faster and more accurate)");
  double ly = T + 10;
  const double lx = L + pw + 24;
  std::map<std::string, bool> seen;
  for (const auto& o : rows) {
    if (seen[o.setting.group]) continue;
    seen[o.setting.group] = true;
    p.setPen(Qt::NoPen);
    p.setBrush(group_colour(o.setting.group));
    p.drawEllipse(QPointF(lx + 7, ly + 9), 6.5, 6.5);
    p.setPen(Qt::black);
    p.drawText(QRectF(lx + 22, ly, R - 40, 20), Qt::AlignLeft, QString::fromStdString(o.setting.group));
    ly += 26;
  }
  p.setPen(QPen(QColor(255, 140, 0), 2.5));
  p.drawLine(QPointF(lx, ly + 9), QPointF(lx + 16, ly + 9));
  p.setPen(Qt::black);
  p.drawText(QRectF(lx + 22, ly, R - 40, 20), Qt::AlignLeft, "Pareto front");
  ly += 40;
  if (!failed.empty()) {
    p.drawText(QRectF(lx, ly, R - 30, 20), Qt::AlignLeft, "did not complete:");
    ly += 22;
    p.setPen(QColor(180, 30, 30));
    for (const std::string& s : failed) {
      p.drawText(QRectF(lx, ly, R - 30, 40), Qt::AlignLeft | Qt::TextWordWrap, QString::fromStdString(s));
      ly += 40;
    }
  }
  p.end();
  if (!img.save(QString::fromStdString(png_path), "PNG"))
    throw std::runtime_error(png_path + ": cannot write the chart");
}

}  // namespace nf::report
