#pragma once
// `netfall compare`: two or more run folders side by side. Each folder is read as the
// dossier reads it (build_dossier: summary.json and run.h5, a pair from two runs refused),
// under a shared lock; the headline results of every launch (an impact phase and its hold) go
// into one table with each run's difference to the first, and the HTML page adds the runs'
// time histories overlaid (aligned on each launch's start) as inline SVG charts.
#include <optional>
#include <string>
#include <vector>

#include "dossier.h"

namespace nf::report {

// One run folder as compare reads it.
struct CompareRun {
  std::string dir;     // as given
  std::string letter;  // "A", "B", ... (the first run is the reference of the differences)
  Dossier d;
  nlohmann::json summary;  // summary.json as read (the sensors' raw peaks per phase)
};

// One row of the table: a quantity, per run its value (SI; shown times `scale`) or a text.
struct CompareRow {
  std::string group;              // "run", "Launch 1", ...
  std::string label;              // "max deflection (elongation)"
  std::string unit;               // shown unit: "m", "kN", "kJ", "%", "" (a text row)
  double scale = 1;               // shown value = value * scale (N -> kN: 1e-3)
  int decimals = 3;               // shown decimals; < 0: significant digits (-decimals)
  std::vector<Opt> values;        // per run; none: not available in that run
  std::vector<std::string> text;  // per run: the shown cell (a value's note, or why it is missing)
  bool numeric() const { return !unit.empty(); }
};

struct Comparison {
  std::vector<CompareRun> runs;
  std::vector<CompareRow> rows;
  // What could not be compared, or differs in kind between the runs (phase structures,
  // launches, sensors or devices one run lacks, runs that did not complete).
  std::vector<std::string> notes;
  int launches = 0;  // the most launches of any run
};

// Reads the run folders (at least two) and builds the table. Throws std::runtime_error
// naming the folder and what is wrong: not a folder, not a run folder (no run.h5 and no
// summary.json), a run still being written (the folder is locked by its writer) or killed
// before its summary (netfall recover), a missing, unreadable or corrupt run.h5 or
// summary.json, or a pair from two runs. std::invalid_argument for fewer than two folders.
Comparison load_comparison(const std::vector<std::string>& dirs);

// A shown value: fixed decimals (or significant digits), a plain '-' for negatives.
std::string compare_number(double shown, int decimals);
// The difference of run i to the first run in shown units, and in % of the first run's value
// (none when a value is missing, or the first is 0 for the %).
Opt compare_delta(const CompareRow& r, size_t i);
Opt compare_delta_pct(const CompareRow& r, size_t i);

// The table as plain text for a terminal (what `netfall compare` prints): the runs' legend,
// the rows with each run's value and its difference to the first, then the notes.
std::string comparison_text(const Comparison& c);

// The self-contained HTML page: the same table and notes, and per launch the runs' net
// elongation, every sensor (matched by name; a run without it is said so in the chart),
// the block's kinetic energy and where the energy went, as inline SVG (no script, no file).
std::string comparison_html(const Comparison& c);

// Where the page goes: "" -> ./compare.html; an existing folder or a path ending in '/'
// -> FOLDER/compare.html; anything else is the file.
std::string compare_html_path(const std::string& out);

// Writes comparison_html to compare_html_path(out) atomically; returns the path. Throws
// std::runtime_error naming the path when it cannot be written.
std::string write_comparison_html(const Comparison& c, const std::string& out);

}  // namespace nf::report
