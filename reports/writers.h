#pragma once
// The two writers of a Document (document.h): the HTML text (mustache template from
// templates/dossier, CSS inline, images as data: URIs) and the PDF file (QPdfWriter, A4).
#include <string>

#include "document.h"

namespace nf::report {

// The whole HTML page; throws std::runtime_error on a template error or an unreadable image.
std::string render_html(const Document& doc);

// Writes the PDF to path (the caller renames it into place); returns the page count.
// Throws std::runtime_error when the file cannot be written.
int write_pdf(const Document& doc, const std::string& path);

}  // namespace nf::report
