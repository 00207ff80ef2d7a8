#pragma once
// The dossier writers: an ETAG 27-style simulation dossier built from a run folder alone
// (summary.json, run.h5, frames/*.png), written as DIR/dossier.html (self-contained: CSS
// inline, images and charts as data: URIs, opens from disk with no network) and
// DIR/dossier.pdf (A4, cover, table of contents, page numbers, the same sections and
// charts). Both files are written to temporary names and renamed only once both are
// complete, so a failure leaves the folder as it was.
#include <string>
#include <vector>

namespace nf {

struct ReportOptions {
  std::string test = "";  // "MEL" / "SEL", or "" (from the scene's [test] preset and the phases)
  // PNG paths of frames rendered by the viz layer (frame_NNNNN.png: NNNNN is the frame
  // index in run.h5). Empty: DIR/frames/*.png when present, else the key frames section
  // says none were rendered (the schematic views drawn from run.h5 are there in any case).
  std::vector<std::string> key_frames;
  // sensitivity.json of `netfall study sensitivity` on the run's scene file ("": none): its
  // table goes in the dossier's assumptions; a study of another scene file is refused.
  std::string sensitivity;
};

struct ReportResult {
  std::string html, pdf;  // paths written
  int pages = 0;          // pages of the PDF
  // The dossier's verdict: "PASS: 9 PASS, 0 FAIL, 0 N.A. among 9 checks; test conditions: ..."
  std::string verdict;
  bool failed = false;  // the verdict is FAIL (a check fails; not a non-conforming test condition)
};

// Throws std::runtime_error with a message naming the file and what is wrong (missing or
// corrupt run.h5 or summary.json, unknown test, unwritable folder); nothing is written then.
// Creates the offscreen Qt application it needs when the program has none
// (QT_QPA_PLATFORM=offscreen); a program with its own QApplication keeps it.
ReportResult write_reports(const std::string& run_dir, const ReportOptions& o);

}  // namespace nf
