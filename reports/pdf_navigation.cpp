// The PDF outline and internal links, added with libqpdf to the file QPdfWriter wrote: the
// file is read, the catalog gets /Outlines (open, shown when the file opens: /PageMode
// /UseOutlines) and each link page an /Annots entry of /Link annotations with a /Dest, and
// the whole is written to a temporary file renamed over the original.
#include "pdf_navigation.h"

#include <qpdf/QPDF.hh>
#include <qpdf/QPDFObjectHandle.hh>
#include <qpdf/QPDFPageDocumentHelper.hh>
#include <qpdf/QPDFPageObjectHelper.hh>
#include <qpdf/QPDFWriter.hh>

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace nf::report {

namespace {

using Obj = QPDFObjectHandle;

struct Pages {
  std::vector<QPDFPageObjectHelper> list;
  std::string path;

  QPDFPageObjectHelper& at(int page) {
    if (page < 1 || page > static_cast<int>(list.size()))
      throw std::runtime_error(path + ": no page " + std::to_string(page) + " for a bookmark or link (the file has " +
                               std::to_string(list.size()) + ")");
    return list[page - 1];
  }
  // [pt] the top of a page in PDF user space (origin at the bottom left).
  double top(int page) { return at(page).getMediaBox().getArrayAsRectangle().ury; }

  // [page /XYZ left top zoom]: the page, scrolled to that height, zoom unchanged.
  Obj dest(const PdfDest& d) {
    return Obj::newArray({at(d.page).getObjectHandle(), Obj::newName("/XYZ"), Obj::newReal(0.0, 2),
                          Obj::newReal(top(d.page) - d.top_pt, 2), Obj::newNull()});
  }
};

// Links the items under parent (First, Last, Prev, Next, Parent); returns how many items the
// open outline shows under it.
int add_items(QPDF& pdf, Pages& pages, Obj parent, const std::vector<PdfOutlineItem>& items) {
  int visible = 0;
  Obj prev = Obj::newNull();
  for (const PdfOutlineItem& it : items) {
    Obj o = pdf.makeIndirectObject(Obj::newDictionary());
    o.replaceKey("/Title", Obj::newUnicodeString(it.title));
    o.replaceKey("/Parent", parent);
    o.replaceKey("/Dest", pages.dest(it.dest));
    if (prev.isNull()) {
      parent.replaceKey("/First", o);
    } else {
      prev.replaceKey("/Next", o);
      o.replaceKey("/Prev", prev);
    }
    parent.replaceKey("/Last", o);
    if (!it.kids.empty()) {
      const int n = add_items(pdf, pages, o, it.kids);
      o.replaceKey("/Count", Obj::newInteger(n));  // positive: open
      visible += n;
    }
    ++visible;
    prev = o;
  }
  return visible;
}

void add_link(QPDF& pdf, Pages& pages, const PdfLink& l) {
  const double top = pages.top(l.page);
  Obj a = pdf.makeIndirectObject(Obj::newDictionary());
  a.replaceKey("/Type", Obj::newName("/Annot"));
  a.replaceKey("/Subtype", Obj::newName("/Link"));
  a.replaceKey("/Rect", Obj::newArray(Obj::Rectangle(l.x0, top - l.y1, l.x1, top - l.y0)));
  a.replaceKey("/Border", Obj::newArray({Obj::newInteger(0), Obj::newInteger(0), Obj::newInteger(0)}));
  a.replaceKey("/Dest", pages.dest(l.dest));
  Obj page = pages.at(l.page).getObjectHandle();
  Obj annots = page.getKey("/Annots");
  if (!annots.isArray()) {
    annots = Obj::newArray();
    page.replaceKey("/Annots", annots);
  }
  annots.appendItem(a);
}

}  // namespace

void add_pdf_navigation(const std::string& path, const std::vector<PdfOutlineItem>& outline,
                        const std::vector<PdfLink>& links) {
  const std::string tmp = path + ".nav";
  try {
    {
      QPDF pdf;
      pdf.processFile(path.c_str());
      Pages pages{QPDFPageDocumentHelper(pdf).getAllPages(), path};
      Obj root = pdf.getRoot();
      if (!outline.empty()) {
        Obj o = pdf.makeIndirectObject(Obj::newDictionary());
        o.replaceKey("/Type", Obj::newName("/Outlines"));
        o.replaceKey("/Count", Obj::newInteger(add_items(pdf, pages, o, outline)));
        root.replaceKey("/Outlines", o);
        root.replaceKey("/PageMode", Obj::newName("/UseOutlines"));
      }
      for (const PdfLink& l : links) add_link(pdf, pages, l);
      QPDFWriter w(pdf, tmp.c_str());
      w.write();
    }
    std::filesystem::rename(tmp, path);
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    const std::string what = e.what();
    // qpdf's messages name the file already.
    throw std::runtime_error(what.find(path) != std::string::npos ? what : path + ": bookmarks and links: " + what);
  }
}

}  // namespace nf::report
