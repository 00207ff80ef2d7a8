// PDF writer: the document laid out on A4 pages with QPainter on a QPdfWriter. Two passes of
// the same layout code: the first only measures (page of every heading, page count), the
// second paints, so the table of contents and "page n of N" are exact. Charts are drawn
// straight into the PDF (vectors), rendered frames as images. The outline (bookmarks) and
// the contents page's links are added to the finished file (pdf_navigation.h).
#include <QFontMetricsF>
#include <QPageLayout>
#include <QPageSize>
#include <QPainter>
#include <QPdfWriter>
#include <QAbstractTextDocumentLayout>
#include <QTextDocument>
#include <QTextOption>
#include <cctype>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "figures.h"
#include "pdf_navigation.h"
#include "writers.h"

namespace nf::report {

namespace {

constexpr int kDpi = 720;  // device units: 10 per point
constexpr double kPt = kDpi / 72.0;
const char* kSans = "DejaVu Sans";
const char* kMono = "DejaVu Sans Mono";

const QColor kInk("#1d2731"), kMuted("#5f6b73"), kAccent("#1f4e79"), kLine("#d5dbe1"), kZebra("#f7f9fb"),
    kPassFg("#1e7b4f"), kPassBg("#e2f3e9"), kFailFg("#a61b1b"), kFailBg("#fbe3e1"), kNaFg("#5f6b73"), kNaBg("#eceff2"),
    kWarnBg("#fff4df"), kWarnFg("#8a5a00"), kNoteBg("#e8eef5");

QFont font(double pt, bool bold = false, const char* family = kSans) {
  QFont f(family);
  f.setPointSizeF(pt);
  f.setBold(bold);
  return f;
}

QString qs(const std::string& s) { return QString::fromStdString(s); }

QString plain_title(const std::string& markup) {
  // Headings carry only subscripts: show them inline (h_R -> hR).
  std::string s;
  for (size_t i = 0; i < markup.size(); ++i) {
    if (markup[i] == '_' && i > 0 && std::isalpha(static_cast<unsigned char>(markup[i - 1])) && i + 1 < markup.size() &&
        std::isalpha(static_cast<unsigned char>(markup[i + 1])))
      continue;
    if (markup.compare(i, 2, "**") == 0) {
      ++i;
      continue;
    }
    s += markup[i];
  }
  return qs(s);
}

// A block of rich text laid out for one width.
struct TextBox {
  std::unique_ptr<QTextDocument> doc;
  double h = 0;
};

class Layout {
 public:
  // pages, dests and total come from the measuring pass (empty and 0 in it).
  Layout(QPdfWriter& w, QPainter* p, const Document& doc, std::map<std::string, int> pages,
         std::map<std::string, PdfDest> dests, int total)
      : w_(w), p_(p), doc_(doc), known_(std::move(pages)), dests_known_(std::move(dests)), total_(total) {
    W_ = w_.width();
    H_ = w_.height();
    x0_ = mm(18);
    x1_ = W_ - mm(18);
    y0_ = mm(22);
    y1_ = H_ - mm(19);
  }

  void run() {
    cover();
    contents();
    for (const Section& s : doc_.sections) section(s);
  }

  std::map<std::string, int> pages;      // section / heading id -> page
  std::map<std::string, PdfDest> dests;  // section / heading id (and "contents") -> where it starts
  std::vector<PdfLink> links;            // the contents entries (paint pass)
  int page = 0;

 private:
  QPdfWriter& w_;
  QPainter* p_;
  const Document& doc_;
  std::map<std::string, int> known_;
  std::map<std::string, PdfDest> dests_known_;
  int total_;
  double W_, H_, x0_, x1_, y0_, y1_, y_ = 0;

  static double mm(double v) { return v / 25.4 * kDpi; }
  // Where id starts: this page, a little above the current line.
  void mark(const std::string& id) { dests[id] = {page, std::max(0.0, y_ / kPt - 8)}; }
  double width() const { return x1_ - x0_; }

  TextBox text(const std::string& html, const QFont& f, double width, const QColor& col = kInk,
               Qt::Alignment align = Qt::AlignLeft) const {
    TextBox t;
    t.doc = std::make_unique<QTextDocument>();
    t.doc->documentLayout()->setPaintDevice(&w_);
    t.doc->setDefaultFont(f);
    t.doc->setDocumentMargin(0);
    QTextOption opt;
    opt.setAlignment(align);
    opt.setWrapMode(QTextOption::WrapAtWordBoundaryOrAnywhere);
    t.doc->setDefaultTextOption(opt);
    t.doc->setDefaultStyleSheet(QString("body { color: %1; }").arg(col.name()));
    t.doc->setTextWidth(width);
    t.doc->setHtml("<body>" + qs(html) + "</body>");
    t.h = t.doc->size().height();
    return t;
  }
  void draw(const TextBox& t, double x, double y) {
    if (!p_) return;
    p_->save();
    p_->translate(x, y);
    t.doc->drawContents(p_);
    p_->restore();
  }

  void new_page() {
    if (p_ && page > 0) w_.newPage();
    ++page;
    y_ = y0_;
    if (!p_) return;
    // Header (not on the cover) and footer with the page number.
    p_->save();
    if (page > 1) {
      p_->setPen(kMuted);
      p_->setFont(font(7.5));
      const QRectF hr(x0_, mm(10), width(), mm(6));
      p_->drawText(hr, Qt::AlignLeft | Qt::AlignVCenter, qs(doc_.short_title));
      p_->setPen(kFailFg);
      p_->setFont(font(7.5, true));
      p_->drawText(hr, Qt::AlignRight | Qt::AlignVCenter, qs(doc_.banner));
      p_->setPen(QPen(kLine, 0.6 * kPt));
      p_->drawLine(QPointF(x0_, mm(16.5)), QPointF(x1_, mm(16.5)));
    }
    p_->setPen(QPen(kLine, 0.6 * kPt));
    p_->drawLine(QPointF(x0_, H_ - mm(14)), QPointF(x1_, H_ - mm(14)));
    const QRectF fr(x0_, H_ - mm(13.5), width(), mm(6));
    p_->setPen(kMuted);
    p_->setFont(font(7.5));
    p_->drawText(fr, Qt::AlignLeft | Qt::AlignVCenter, qs(doc_.footer));
    p_->setFont(font(8, true));
    p_->drawText(fr, Qt::AlignRight | Qt::AlignVCenter,
                 QString("Page %1 of %2").arg(page).arg(total_ > 0 ? total_ : page));
    p_->restore();
  }

  void ensure(double h) {
    if (y_ + h > y1_) new_page();
  }

  // ---- cover and contents ----

  void cover() {
    new_page();
    if (p_) p_->fillRect(QRectF(0, 0, W_, mm(7)), kAccent);
    y_ = mm(30);
    // Banner.
    {
      const QFont f = font(15, true);
      const QFontMetricsF fm(f, &w_);
      const double bw = fm.horizontalAdvance(qs(doc_.banner)) + 16 * kPt, bh = fm.height() + 10 * kPt;
      if (p_) {
        p_->fillRect(QRectF(x0_, y_, bw, bh), kFailFg);
        p_->setPen(Qt::white);
        p_->setFont(f);
        p_->drawText(QRectF(x0_, y_, bw, bh), Qt::AlignCenter, qs(doc_.banner));
      }
      y_ += bh + 18 * kPt;
    }
    TextBox k = text("NETFALL SIMULATION DOSSIER", font(8.5, true), width(), kMuted);
    draw(k, x0_, y_);
    y_ += k.h + 4 * kPt;
    TextBox t = text(markup_html(doc_.title), font(22, true), width(), kAccent);
    draw(t, x0_, y_);
    y_ += t.h + 6 * kPt;
    TextBox st = text(markup_html(doc_.subtitle), font(12), width(), kMuted);
    draw(st, x0_, y_);
    y_ += st.h + 16 * kPt;
    // Disclaimer box.
    {
      const double pad = 8 * kPt;
      TextBox dbox = text(markup_html(doc_.disclaimer), font(10), width() - 2 * pad, kInk);
      const QRectF r(x0_, y_, width(), dbox.h + 2 * pad);
      if (p_) {
        p_->fillRect(r, kFailBg);
        p_->setPen(QPen(kFailFg, 1.5 * kPt));
        p_->drawRect(r);
      }
      draw(dbox, x0_ + pad, y_ + pad);
      y_ += r.height() + 18 * kPt;
    }
    // Fields.
    const double key_w = mm(38);
    for (const CoverField& f : doc_.cover) {
      TextBox kb = text(markup_html(f.key), font(9.5, true), key_w - 6 * kPt, kMuted);
      TextBox vb = text(markup_html(f.value), font(9.5), width() - key_w, kInk);
      const double h = std::max(kb.h, vb.h) + 8 * kPt;
      draw(kb, x0_, y_ + 4 * kPt);
      draw(vb, x0_ + key_w, y_ + 4 * kPt);
      y_ += h;
      if (p_) {
        p_->setPen(QPen(kLine, 0.6 * kPt));
        p_->drawLine(QPointF(x0_, y_), QPointF(x1_, y_));
      }
    }
    y_ += 16 * kPt;
    {
      const bool fail = doc_.verdict_cls == "fail";
      TextBox vb =
          text("<b>" + markup_html(doc_.verdict) + "</b>", font(11), width() - 16 * kPt, fail ? kFailFg : kPassFg);
      const QRectF r(x0_, y_, width(), vb.h + 14 * kPt);
      if (p_) p_->fillRect(r, fail ? kFailBg : kPassBg);
      draw(vb, x0_ + 8 * kPt, y_ + 7 * kPt);
      y_ += r.height();
    }
  }

  void contents() {
    new_page();
    mark("contents");
    TextBox h = text("Contents", font(15, true), width(), kAccent);
    draw(h, x0_, y_);
    y_ += h.h + 4 * kPt;
    rule(1.5 * kPt, kAccent);
    y_ += 10 * kPt;
    for (const Section& s : doc_.sections) {
      toc_line(s.number, s.title, s.id, 0);
      for (const Block& b : s.blocks)
        if (b.kind == Block::Kind::kHeading) toc_line(b.number, b.text, b.id, 1);
    }
  }

  void toc_line(const std::string& num, const std::string& title, const std::string& id, int level) {
    const QFont f = font(level == 0 ? 10.5 : 9.5, level == 0);
    const QFontMetricsF fm(f, &w_);
    const double lh = fm.lineSpacing() * (level == 0 ? 1.55 : 1.35);
    ensure(lh);
    const double indent = level * 16 * kPt;
    const double num_w = 30 * kPt;
    auto it = known_.find(id);
    const QString pg = it != known_.end() ? QString::number(it->second) : QString("00");
    // The whole line, number to page number, is the link.
    if (p_ && dests_known_.count(id))
      links.push_back({page, (x0_ + indent) / kPt, y_ / kPt, x1_ / kPt, (y_ + lh) / kPt, dests_known_.at(id)});
    if (p_) {
      p_->setFont(f);
      p_->setPen(kAccent);
      const double base = y_ + fm.ascent() + (lh - fm.height()) / 2;
      p_->drawText(QPointF(x0_ + indent, base), qs(num));
      p_->setPen(kInk);
      const QString t = plain_title(title);
      const double tx = x0_ + indent + num_w;
      p_->drawText(QPointF(tx, base), t);
      const double tw = fm.horizontalAdvance(t), pw = fm.horizontalAdvance(pg);
      // Dotted leader.
      p_->setPen(QPen(kMuted, 0.8 * kPt, Qt::DotLine));
      if (x1_ - pw - 6 * kPt > tx + tw + 6 * kPt)
        p_->drawLine(QPointF(tx + tw + 4 * kPt, base), QPointF(x1_ - pw - 4 * kPt, base));
      p_->setPen(kInk);
      p_->drawText(QPointF(x1_ - pw, base), pg);
    }
    y_ += lh;
  }

  void rule(double width_du, const QColor& col) {
    if (p_) {
      p_->setPen(QPen(col, width_du));
      p_->drawLine(QPointF(x0_, y_), QPointF(x1_, y_));
    }
  }

  // ---- sections ----

  void section(const Section& s) {
    new_page();
    pages[s.id] = page;
    mark(s.id);
    TextBox h = text("<span style=\"color:" + kAccent.name().toStdString() + "\">" + s.number + "</span>&nbsp;&nbsp;" +
                         markup_html(s.title),
                     font(15, true), width(), kAccent);
    draw(h, x0_, y_);
    y_ += h.h + 4 * kPt;
    rule(1.5 * kPt, kAccent);
    y_ += 10 * kPt;
    for (const Block& b : s.blocks) block(b);
  }

  void block(const Block& b) {
    switch (b.kind) {
      case Block::Kind::kHeading: {
        TextBox h = text("<span style=\"color:" + kAccent.name().toStdString() + "\">" + b.number +
                             "</span>&nbsp;&nbsp;" + markup_html(b.text),
                         font(11.5, true), width(), kInk);
        y_ += 8 * kPt;
        ensure(h.h + 90 * kPt);  // no heading alone at the foot of a page
        pages[b.id] = page;
        mark(b.id);
        draw(h, x0_, y_);
        y_ += h.h + 6 * kPt;
        break;
      }
      case Block::Kind::kPara: {
        paragraph(markup_html(b.text), font(9.5), 0);
        break;
      }
      case Block::Kind::kNote: {
        const QColor bg = b.cls == "fail" ? kFailBg : b.cls == "warn" ? kWarnBg : kNoteBg;
        const QColor bar = b.cls == "fail" ? kFailFg : b.cls == "warn" ? QColor("#d9822b") : kAccent;
        const double pad = 6 * kPt;
        TextBox t = text(markup_html(b.text), font(9.5), width() - 2 * pad - 3 * kPt);
        ensure(t.h + 2 * pad);
        const QRectF r(x0_, y_, width(), t.h + 2 * pad);
        if (p_) {
          p_->fillRect(r, bg);
          p_->fillRect(QRectF(x0_, y_, 3 * kPt, r.height()), bar);
        }
        draw(t, x0_ + pad + 3 * kPt, y_ + pad);
        y_ += r.height() + 7 * kPt;
        break;
      }
      case Block::Kind::kList: {
        for (const std::string& it : b.items) {
          TextBox t = text(markup_html(it), font(9.5), width() - 14 * kPt);
          ensure(t.h);
          if (p_) {
            p_->setPen(kAccent);
            p_->setFont(font(9.5, true));
            p_->drawText(QPointF(x0_ + 3 * kPt, y_ + QFontMetricsF(font(9.5), &w_).ascent()),
                         QString::fromUtf8("\u2022"));
          }
          draw(t, x0_ + 14 * kPt, y_);
          y_ += t.h + 3 * kPt;
        }
        y_ += 5 * kPt;
        break;
      }
      case Block::Kind::kCode:
        code(b.text, b.cls == "numbered");
        break;
      case Block::Kind::kTable:
        table(b.table);
        break;
      case Block::Kind::kFigure:
        figure(b.figures.at(0));
        break;
      case Block::Kind::kGallery:
        gallery(b.figures);
        break;
    }
  }

  void paragraph(const std::string& html, const QFont& f, double indent) {
    TextBox t = text(html, f, width() - indent);
    if (y_ + t.h > y1_ && t.h < (y1_ - y0_)) new_page();
    draw(t, x0_ + indent, y_);
    y_ += t.h + 7 * kPt;
  }

  // Monospace text as written: long lines wrap at the column limit (numbered blocks number
  // each line of the text, not each printed row), and a block cut by a page break says so on
  // the next page.
  void code(const std::string& text_in, bool numbered) {
    const QFont f = font(7, false, kMono);
    const QFontMetricsF fm(f, &w_);
    const double pad = 6 * kPt;
    const double lh = fm.lineSpacing();
    const QColor bg("#f6f8fa");
    struct Row {
      QString text;
      int number = 0;  // 0: a wrapped continuation
    };
    std::vector<Row> rows;
    const QStringList all = qs(text_in).split('\n');
    const double gutter = numbered ? fm.horizontalAdvance(QString(QString::number(all.size()).size() + 1, '0')) : 0;
    const int cols = std::max(20, static_cast<int>((width() - 2 * pad - gutter) / fm.horizontalAdvance('M')));
    for (int n = 0; n < all.size(); ++n) {
      QString rest = all[n];
      rest.replace('\t', "    ");
      if (rest.isEmpty()) rows.push_back({"", n + 1});
      for (bool first = true; !rest.isEmpty(); first = false) {
        rows.push_back({rest.left(cols), first ? n + 1 : 0});
        rest = rest.mid(cols);
      }
    }
    while (!rows.empty() && rows.back().text.trimmed().isEmpty()) rows.pop_back();
    ensure(lh * 3 + 2 * pad);
    if (p_) p_->fillRect(QRectF(x0_, y_, width(), pad), bg);
    y_ += pad;
    for (const Row& row : rows) {
      if (y_ + lh > y1_) {
        new_page();
        TextBox cont = text("<i>(continued)</i>", font(8), width(), kMuted);
        draw(cont, x0_, y_);
        y_ += cont.h + 3 * kPt;
        if (p_) p_->fillRect(QRectF(x0_, y_, width(), pad), bg);
        y_ += pad;
      }
      if (p_) {
        p_->fillRect(QRectF(x0_, y_, width(), lh), bg);
        p_->setFont(f);
        if (numbered) {
          p_->setPen(kMuted);
          const QString num = row.number > 0 ? QString::number(row.number) : QString::fromUtf8("\u21aa");
          p_->drawText(QRectF(x0_ + pad, y_, gutter - fm.horizontalAdvance('0'), lh), Qt::AlignRight | Qt::AlignTop,
                       num);
        }
        p_->setPen(kInk);
        p_->drawText(QPointF(x0_ + pad + gutter, y_ + fm.ascent()), row.text);
      }
      y_ += lh;
    }
    if (p_) p_->fillRect(QRectF(x0_, y_, width(), pad), bg);
    y_ += pad + 8 * kPt;
  }

  void table(const TableBlock& t) {
    const size_t nc = t.head.size();
    if (nc == 0) return;
    std::vector<double> cw(nc, width() / nc);
    double sum = 0;
    for (size_t i = 0; i < nc && i < t.widths.size(); ++i) sum += t.widths[i];
    if (sum > 0 && t.widths.size() >= nc)
      for (size_t i = 0; i < nc; ++i) cw[i] = width() * t.widths[i] / sum;
    const double px = 3.5 * kPt, py = 2.6 * kPt;
    const QFont fb = font(8), fh = font(8, true);
    auto cell_html = [](const Cell& c) { return c.rich ? markup_html(c.text) : escape_html(c.text); };
    // Header row.
    std::vector<TextBox> head;
    double hh = 0;
    for (size_t i = 0; i < nc; ++i) {
      head.push_back(text(markup_html(t.head[i]), fh, cw[i] - 2 * px, Qt::white));
      hh = std::max(hh, head.back().h);
    }
    hh += 2 * py;
    TextBox cap = text("<b><span style=\"color:" + kAccent.name().toStdString() + "\">Table " +
                           std::to_string(t.number) + ".</span> " + markup_html(t.caption) + "</b>",
                       font(8.5), width());
    // Rows laid out first (their heights decide the page breaks).
    std::vector<std::vector<TextBox>> rows;
    std::vector<double> rh;
    for (const auto& row : t.rows) {
      std::vector<TextBox> cells;
      double h = 0;
      for (size_t i = 0; i < nc; ++i) {
        const Cell c = i < row.size() ? row[i] : Cell{};
        const bool status = c.cls == "pass" || c.cls == "fail" || c.cls == "na";
        const QColor fg = c.cls == "pass"   ? kPassFg
                          : c.cls == "fail" ? kFailFg
                          : c.cls == "na"   ? kNaFg
                          : c.cls == "warn" ? kWarnFg
                                            : kInk;
        const bool bold = status || c.cls == "strong";
        cells.push_back(
            text(cell_html(c), font(8, bold), cw[i] - 2 * px, fg, status ? Qt::AlignHCenter : Qt::AlignLeft));
        h = std::max(h, cells.back().h);
      }
      rows.push_back(std::move(cells));
      rh.push_back(h + 2 * py);
    }
    const double first = rh.empty() ? 0 : rh[0];
    ensure(cap.h + 4 * kPt + hh + first);
    draw(cap, x0_, y_);
    y_ += cap.h + 4 * kPt;
    auto header = [&] {
      if (p_) {
        p_->fillRect(QRectF(x0_, y_, width(), hh), kAccent);
        double x = x0_;
        for (size_t i = 0; i < nc; ++i) {
          draw(head[i], x + px, y_ + py);
          x += cw[i];
        }
      }
      y_ += hh;
    };
    header();
    for (size_t r = 0; r < rows.size(); ++r) {
      if (y_ + rh[r] > y1_) {
        new_page();
        TextBox cont = text("<i>Table " + std::to_string(t.number) + " (continued)</i>", font(8), width(), kMuted);
        draw(cont, x0_, y_);
        y_ += cont.h + 3 * kPt;
        header();
      }
      if (p_) {
        if (r % 2 == 1) p_->fillRect(QRectF(x0_, y_, width(), rh[r]), kZebra);
        double x = x0_;
        for (size_t i = 0; i < nc; ++i) {
          const std::string cls = i < t.rows[r].size() ? t.rows[r][i].cls : "";
          const QColor bg = cls == "pass"   ? kPassBg
                            : cls == "fail" ? kFailBg
                            : cls == "na"   ? kNaBg
                            : cls == "warn" ? kWarnBg
                                            : QColor();
          if (bg.isValid()) p_->fillRect(QRectF(x, y_, cw[i], rh[r]), bg);
          draw(rows[r][i], x + px, y_ + py);
          x += cw[i];
        }
        p_->setPen(QPen(kLine, 0.5 * kPt));
        p_->drawLine(QPointF(x0_, y_ + rh[r]), QPointF(x1_, y_ + rh[r]));
      }
      y_ += rh[r];
    }
    y_ += 10 * kPt;
  }

  void figure(const FigureBlock& f) {
    double w = width() * f.width, h = w * f.aspect;
    TextBox cap = text("<span style=\"color:" + kAccent.name().toStdString() + "\"><b>Figure " +
                           std::to_string(f.number) + ".</b></span> " + markup_html(f.caption),
                       font(8), width(), kMuted);
    const double room = (y1_ - y0_) - cap.h - 10 * kPt;
    if (h > room) h = room, w = h / f.aspect;
    ensure(h + cap.h + 8 * kPt);
    const double x = x0_ + (width() - w) / 2;
    if (p_) {
      const DrawFn fn = f.draw ? f.draw : image_file(f.image_path);
      p_->save();
      p_->setClipRect(QRectF(x, y_, w, h));
      fn(*p_, QRectF(x, y_, w, h));
      p_->restore();
      p_->setPen(QPen(kLine, 0.5 * kPt));
      p_->setBrush(Qt::NoBrush);
      p_->drawRect(QRectF(x, y_, w, h));
    }
    y_ += h + 4 * kPt;
    draw(cap, x0_, y_);
    y_ += cap.h + 12 * kPt;
  }

  void gallery(const std::vector<FigureBlock>& figs) {
    const int per_row = gallery_columns(figs);
    const double gap = 8 * kPt;
    const double w = (width() - gap * (per_row - 1)) / per_row;
    for (size_t i = 0; i < figs.size(); i += per_row) {
      double row_h = 0;
      std::vector<TextBox> caps;
      std::vector<double> hs;
      for (size_t j = i; j < figs.size() && j < i + per_row; ++j) {
        caps.push_back(text("<b>Figure " + std::to_string(figs[j].number) + ".</b> " + markup_html(figs[j].caption),
                            font(7.5), w, kMuted));
        double aspect = figs[j].aspect;
        QImage probe(qs(figs[j].image_path));
        if (!probe.isNull() && probe.width() > 0) aspect = double(probe.height()) / probe.width();
        hs.push_back(w * aspect);
        row_h = std::max(row_h, w * aspect + 3 * kPt + caps.back().h);
      }
      ensure(row_h);
      for (size_t j = i, k = 0; j < figs.size() && j < i + per_row; ++j, ++k) {
        const double x = x0_ + k * (w + gap);
        if (p_) {
          image_file(figs[j].image_path)(*p_, QRectF(x, y_, w, hs[k]));
          p_->setPen(QPen(kLine, 0.5 * kPt));
          p_->drawRect(QRectF(x, y_, w, hs[k]));
        }
        draw(caps[k], x, y_ + hs[k] + 3 * kPt);
      }
      y_ += row_h + 10 * kPt;
    }
  }
};

// The bookmarks: the contents, then each section with its subsections, as numbered there.
std::vector<PdfOutlineItem> outline(const Document& doc, const std::map<std::string, PdfDest>& dests) {
  std::vector<PdfOutlineItem> out;
  auto item = [&](const std::string& number, const std::string& title, const std::string& id) {
    const auto it = dests.find(id);
    if (it == dests.end()) throw std::runtime_error("PDF layout: no page for '" + id + "'");
    return PdfOutlineItem{(number.empty() ? "" : number + "  ") + plain_title(title).toStdString(), it->second, {}};
  };
  out.push_back(item("", "Contents", "contents"));
  for (const Section& s : doc.sections) {
    PdfOutlineItem sec = item(s.number, s.title, s.id);
    for (const Block& b : s.blocks)
      if (b.kind == Block::Kind::kHeading) sec.kids.push_back(item(b.number, b.text, b.id));
    out.push_back(std::move(sec));
  }
  return out;
}

}  // namespace

int write_pdf(const Document& doc, const std::string& path) {
  int pages = 0;
  std::vector<PdfLink> links;
  std::map<std::string, PdfDest> dests;
  {
    QPdfWriter writer(qs(path));
    writer.setPageSize(QPageSize(QPageSize::A4));
    writer.setPageOrientation(QPageLayout::Portrait);
    writer.setPageMargins(QMarginsF(0, 0, 0, 0), QPageLayout::Millimeter);
    writer.setResolution(kDpi);
    writer.setTitle(qs(doc.short_title));
    writer.setCreator("netfall");
    // Pass 1: measure.
    Layout measure(writer, nullptr, doc, {}, {}, 0);
    measure.run();
    // Pass 2: paint with the page numbers and link targets known.
    QPainter painter;
    if (!painter.begin(&writer)) throw std::runtime_error(path + ": cannot write the PDF");
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setRenderHint(QPainter::TextAntialiasing);
    Layout paint(writer, &painter, doc, measure.pages, measure.dests, measure.page);
    paint.run();
    if (!painter.end()) throw std::runtime_error(path + ": cannot finish the PDF");
    if (paint.page != measure.page)
      throw std::runtime_error("PDF layout: the two passes disagree on the page count (" +
                               std::to_string(measure.page) + " and " + std::to_string(paint.page) + ")");
    pages = paint.page;
    links = std::move(paint.links);
    dests = std::move(paint.dests);
  }  // the writer closes the file
  add_pdf_navigation(path, outline(doc, dests), links);
  return pages;
}

}  // namespace nf::report
