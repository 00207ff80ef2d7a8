// write_reports: the run folder -> Dossier -> Document -> dossier.html and dossier.pdf,
// written to temporary files and renamed into place only when both are complete.
#include "report.h"

#include <unistd.h>

#include <QByteArray>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <sys/stat.h>

#include "document.h"
#include "qt_app.h"
#include "dossier.h"
#include "writers.h"

namespace nf {

namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& p, const std::string& text) {
  errno = 0;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(p.string() + ": cannot create the file (" + std::strerror(errno) + ")");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) throw std::runtime_error(p.string() + ": cannot write the file (" + std::strerror(errno) + ")");
}

}  // namespace

ReportResult write_reports(const std::string& run_dir, const ReportOptions& o) {
  // Everything is read and checked before anything is written.
  report::Dossier d;
  try {
    d = report::build_dossier(run_dir, o);
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {  // e.g. a summary.json field of an unexpected type
    throw std::runtime_error(run_dir + ": cannot read the run folder (" + e.what() + ")");
  }
  report::ensure_qt();
  const report::Document doc = report::make_document(d);

  const fs::path dir(run_dir);
  const fs::path html = dir / "dossier.html", pdf = dir / "dossier.pdf";
  const std::string tag = ".tmp-" + std::to_string(getpid());
  const fs::path html_tmp = dir / (".dossier.html" + tag), pdf_tmp = dir / (".dossier.pdf" + tag);
  auto cleanup = [&] {
    std::error_code ec;
    fs::remove(html_tmp, ec);
    fs::remove(pdf_tmp, ec);
  };
  ReportResult res;
  try {
    write_file(html_tmp, report::render_html(doc));
    res.pages = report::write_pdf(doc, pdf_tmp.string());
    std::error_code ec;
    if (fs::file_size(pdf_tmp, ec) == 0 || ec)
      throw std::runtime_error(pdf.string() + ": the PDF writer produced nothing");
    fs::rename(html_tmp, html);
    fs::rename(pdf_tmp, pdf);
  } catch (...) {
    cleanup();
    throw;
  }
  res.html = html.string();
  res.pdf = pdf.string();
  const report::Verdict v = report::verdict(d);
  res.verdict = v.line;
  res.failed = v.level == report::Verdict::kFail;
  return res;
}

}  // namespace nf
