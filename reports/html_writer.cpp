// HTML writer: the document into templates/dossier/dossier.html.mustache. Figures are drawn
// into PNG images at twice their CSS size and embedded as base64 data: URIs with the CSS, so
// the page opens from disk with no network and no other file.
#include <QBuffer>
#include <QByteArray>
#include <QFile>
#include <QImage>
#include <QPainter>
#include <cmath>
#include <kainjow/mustache.hpp>
#include <stdexcept>

#include "etag27.h"
#include "writers.h"

namespace nf::report {

namespace {

using kainjow::mustache::data;
using kainjow::mustache::mustache;

constexpr int kFullWidthPx = 1400;  // pixels of a full-width figure

std::string data_uri(const QByteArray& png) { return "data:image/png;base64," + png.toBase64().toStdString(); }

std::string render_png(const FigureBlock& f, int& w, int& h) {
  w = std::max(320, static_cast<int>(std::lround(kFullWidthPx * f.width)));
  h = std::max(60, static_cast<int>(std::lround(w * f.aspect)));
  QImage img(w, h, QImage::Format_RGB32);
  img.fill(Qt::white);
  {
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    p.setRenderHint(QPainter::TextAntialiasing);
    f.draw(p, QRectF(0, 0, w, h));
  }
  QByteArray bytes;
  QBuffer buf(&bytes);
  buf.open(QIODevice::WriteOnly);
  if (!img.save(&buf, "PNG")) throw std::runtime_error("cannot encode figure '" + f.id + "' as PNG");
  return data_uri(bytes);
}

std::string file_png(const std::string& path, int& w, int& h) {
  QFile file(QString::fromStdString(path));
  if (!file.open(QIODevice::ReadOnly)) throw std::runtime_error(path + ": cannot read the key frame image");
  const QByteArray bytes = file.readAll();
  QImage img;
  if (!img.loadFromData(bytes, "PNG")) throw std::runtime_error(path + ": not a PNG image");
  w = img.width();
  h = img.height();
  return data_uri(bytes);
}

data block_data(const Block& b) {
  data o;
  for (const char* k :
       {"is_heading", "is_para", "is_note", "is_list", "is_code", "is_table", "is_figure", "is_gallery"})
    o.set(k, false);
  switch (b.kind) {
    case Block::Kind::kHeading:
      o.set("is_heading", true);
      o.set("h_id", b.id);
      o.set("h_number", b.number);
      o.set("h_title", markup_html(b.text));
      break;
    case Block::Kind::kPara:
      o.set("is_para", true);
      o.set("p_html", markup_html(b.text));
      break;
    case Block::Kind::kNote:
      o.set("is_note", true);
      o.set("note_cls", b.cls);
      o.set("note_html", markup_html(b.text));
      break;
    case Block::Kind::kList: {
      o.set("is_list", true);
      data items{data::type::list};
      for (const std::string& it : b.items) items.push_back(data("li_html", markup_html(it)));
      o.set("items", items);
      break;
    }
    case Block::Kind::kCode: {
      // One element per line of the text, so CSS can number them and indent wrapped rows.
      o.set("is_code", true);
      o.set("code_numbered", b.cls == "numbered");
      std::string text = b.text;
      while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
      data lines{data::type::list};
      size_t at = 0;
      while (at <= text.size()) {
        const size_t nl = std::min(text.find('\n', at), text.size());
        lines.push_back(data("line", text.substr(at, nl - at)));
        at = nl + 1;
      }
      o.set("code_lines", lines);
      break;
    }
    case Block::Kind::kTable: {
      const TableBlock& t = b.table;
      o.set("is_table", true);
      o.set("t_cls", t.cls);
      o.set("t_number", std::to_string(t.number));
      o.set("t_caption", markup_html(t.caption));
      double sum = 0;
      for (double w : t.widths) sum += w;
      data cols{data::type::list};
      for (size_t i = 0; i < t.head.size(); ++i) {
        const double w = i < t.widths.size() && sum > 0 ? 100 * t.widths[i] / sum : 100.0 / t.head.size();
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1f", w);
        cols.push_back(data("w", std::string(buf)));
      }
      o.set("t_cols", cols);
      data head{data::type::list};
      for (const std::string& h : t.head) head.push_back(data("h", markup_html(h)));
      o.set("t_head", head);
      data rows{data::type::list};
      for (const auto& row : t.rows) {
        data cells{data::type::list};
        for (const Cell& c : row) {
          data cd;
          cd.set("c_cls", c.cls);
          cd.set("c_html", c.rich ? markup_html(c.text) : escape_html(c.text));
          cells.push_back(cd);
        }
        rows.push_back(data("cells", cells));
      }
      o.set("t_rows", rows);
      break;
    }
    case Block::Kind::kFigure: {
      const FigureBlock& f = b.figures.at(0);
      int w = 0, h = 0;
      const std::string src = f.image_path.empty() ? render_png(f, w, h) : file_png(f.image_path, w, h);
      o.set("is_figure", true);
      o.set("f_id", f.id);
      o.set("f_src", src);
      o.set("f_w", std::to_string(w / 2));
      o.set("f_h", std::to_string(h / 2));
      o.set("f_width", std::to_string(static_cast<int>(std::lround(100 * f.width))));
      o.set("f_alt", "Figure " + std::to_string(f.number));
      o.set("f_number", std::to_string(f.number));
      o.set("f_caption", markup_html(f.caption));
      break;
    }
    case Block::Kind::kGallery: {
      o.set("is_gallery", true);
      o.set("g_cols", std::to_string(gallery_columns(b.figures)));
      data items{data::type::list};
      for (const FigureBlock& f : b.figures) {
        int w = 0, h = 0;
        const std::string src = f.image_path.empty() ? render_png(f, w, h) : file_png(f.image_path, w, h);
        data g;
        g.set("g_src", src);
        g.set("g_w", std::to_string(w));
        g.set("g_h", std::to_string(h));
        g.set("g_alt", "Figure " + std::to_string(f.number));
        g.set("g_number", std::to_string(f.number));
        g.set("g_caption", markup_html(f.caption));
        items.push_back(g);
      }
      o.set("g_items", items);
      break;
    }
  }
  return o;
}

}  // namespace

std::string render_html(const Document& doc) {
  mustache tmpl(template_text("dossier.html.mustache"));
  if (!tmpl.is_valid()) throw std::runtime_error("templates/dossier/dossier.html.mustache: " + tmpl.error_message());
  data root;
  root.set("css", template_text("dossier.css"));
  root.set("generator", doc.footer);
  root.set("short_title", doc.short_title);
  root.set("banner", doc.banner);
  root.set("title", markup_html(doc.title));
  root.set("subtitle", markup_html(doc.subtitle));
  root.set("disclaimer", markup_html(doc.disclaimer));
  root.set("verdict", doc.verdict);
  root.set("verdict_cls", doc.verdict_cls);
  root.set("footer", doc.footer);
  data cover{data::type::list};
  for (const CoverField& f : doc.cover) {
    data c;
    c.set("key", markup_html(f.key));
    c.set("value", markup_html(f.value));
    cover.push_back(c);
  }
  root.set("cover", cover);
  data toc{data::type::list}, sections{data::type::list};
  for (const Section& s : doc.sections) {
    data t;
    t.set("id", s.id);
    t.set("number", s.number);
    t.set("title", markup_html(s.title));
    data subs{data::type::list};
    bool any = false;
    for (const Block& b : s.blocks)
      if (b.kind == Block::Kind::kHeading) {
        data sb;
        sb.set("sub_id", b.id);
        sb.set("sub_number", b.number);
        sb.set("sub_title", markup_html(b.text));
        subs.push_back(sb);
        any = true;
      }
    t.set("has_subs", any);
    t.set("subs", subs);
    toc.push_back(t);
    data sd;
    sd.set("id", s.id);
    sd.set("number", s.number);
    sd.set("title", markup_html(s.title));
    data blocks{data::type::list};
    for (const Block& b : s.blocks) blocks.push_back(block_data(b));
    sd.set("blocks", blocks);
    sections.push_back(sd);
  }
  root.set("toc", toc);
  root.set("sections", sections);
  std::string out = tmpl.render(root);
  if (!tmpl.is_valid()) throw std::runtime_error("templates/dossier/dossier.html.mustache: " + tmpl.error_message());
  return out;
}

}  // namespace nf::report
