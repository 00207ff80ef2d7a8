#pragma once
// Bookmarks (the PDF outline) and internal links added to a finished PDF. Qt's QPdfWriter
// writes neither (its links are URI links only), so the file is reopened with libqpdf and
// rewritten with them. Positions are in points from the page's top-left corner.
#include <string>
#include <vector>

namespace nf::report {

struct PdfDest {
  int page = 1;       // from 1
  double top_pt = 0;  // [pt] from the top of the page: the viewer scrolls there
};

struct PdfOutlineItem {
  std::string title;  // UTF-8
  PdfDest dest;
  std::vector<PdfOutlineItem> kids;
};

struct PdfLink {
  int page = 1;                           // the page the link is on, from 1
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [pt] its rectangle, from the top-left corner
  PdfDest dest;
};

// Rewrites the PDF at path with this outline (shown when the file opens) and these links.
// Throws std::runtime_error naming the file when it cannot be read or written, or when a
// page number is out of range.
void add_pdf_navigation(const std::string& path, const std::vector<PdfOutlineItem>& outline,
                        const std::vector<PdfLink>& links);

}  // namespace nf::report
