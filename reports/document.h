#pragma once
// The dossier as a document: sections of paragraphs, tables and figures, with every word
// the reader sees. Both writers render this one document, so the HTML and the PDF hold the
// same content. Text is "markup": plain text where **bold** is bold and a single letter
// followed by _ and up to three letters is a subscript (h_R, P_cr, E_MEL).
#include <functional>
#include <string>
#include <vector>

#include "dossier.h"

class QPainter;
class QRectF;

namespace nf::report {

using DrawFn = std::function<void(QPainter&, const QRectF&)>;

struct Cell {
  std::string text;
  std::string cls;    // "pass", "fail", "na", "num", "warn", "strong"
  bool rich = false;  // markup (else literal)
};

struct TableBlock {
  std::string caption;  // markup
  int number = 0;
  std::vector<std::string> head;  // markup
  std::vector<std::vector<Cell>> rows;
  std::vector<double> widths;  // relative column widths
  std::string cls;             // "kv", "checks", "data"
};

struct FigureBlock {
  std::string id, caption;  // markup
  int number = 0;
  double aspect = 0.5625;  // height / width
  double width = 1.0;      // share of the text width
  DrawFn draw;             // charts and drawings
  std::string image_path;  // a PNG file (rendered frames)
};

struct Block {
  enum class Kind { kPara, kNote, kHeading, kTable, kFigure, kGallery, kList, kCode };
  Kind kind = Kind::kPara;
  std::string text;                // markup (para, note, code: literal)
  std::string cls;                 // note: "warn", "fail", "info"; code: "numbered" (line numbers)
  std::string id, number;          // heading
  std::vector<std::string> items;  // list (markup)
  TableBlock table;
  std::vector<FigureBlock> figures;  // figure: one; gallery: several
};

struct Section {
  std::string id, number, title;
  std::vector<Block> blocks;
};

struct CoverField {
  std::string key, value;  // markup
};

struct Document {
  std::string title, subtitle, banner, disclaimer;  // markup
  std::string short_title;                          // page headers
  std::vector<CoverField> cover;
  std::string verdict;      // "8 PASS, 1 FAIL, 3 N.A."
  std::string verdict_cls;  // "pass" / "fail"
  std::string footer;       // generator line
  std::vector<Section> sections;
};

Document make_document(const Dossier& d);

// Images per row of a gallery: as many as the first figure's width (a share of the text
// width) allows, at least one.
int gallery_columns(const std::vector<FigureBlock>& figs);

// Markup -> HTML (escaped; <b>, <sub>).
std::string markup_html(const std::string& markup);
std::string escape_html(const std::string& text);

}  // namespace nf::report
