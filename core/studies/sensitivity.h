#pragma once
// Model sensitivity: the scene run as it stands and once per [[sensitivity]] entry (one of
// its assumptions the other way), in-process, each compared with the scene's own results
// in what a barrier engineer reads off a test: maximum elongation, residual height,
// whether the block was held, where the first launch's energy went, the dissipators'
// total elongation and the largest post compression. The dossier shows the table.
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace nf::study {

struct SensitivityRow {
  std::string name;               // "scene as it stands" for the base, else the entry's name
  std::string basis;              // what the scene assumes (the entry's basis)
  std::vector<std::string> sets;  // the entry's overrides
  std::string status;             // "completed", "unstable", "stopped", "refused"
  std::string message;            // why, when not completed
  double wall_s = 0;              // [s]
  // "elongation_m", "residual_height_m", "held" (1/0), "rings_torn", "energy_in_J",
  // "net_plastic_J", "brakes_J", "friction_J" (cable sliding + contact), "devices_m" (sum of
  // the dissipators' elongations), "post_compression_N" (largest), all from the first
  // launch's impact phase except the residual height (the last phase after it) and the
  // devices (cumulative, the last phase).
  std::map<std::string, double> values;
};

// FNV-1a of a text, as 16 hex digits: stamps the study with the scene file it ran, so a
// dossier can tell whether the table belongs to its run.
std::string text_hash(const std::string& text);

// What a run's summary says, in the row's value names (empty when no launch).
std::map<std::string, double> sensitivity_values(const nlohmann::json& summary);

using OnRow = std::function<void(const SensitivityRow&, int, int)>;

// Runs the base (scene + base_sets) and each of the scene's [[sensitivity]] entries (only
// those named in `only` when it is not empty; an unknown name throws std::invalid_argument),
// in order, on this thread. The file is read once. The base runs first; its failure
// throws std::runtime_error. scene_file_text receives the scene file's own text.
std::vector<SensitivityRow> run_sensitivity(const std::string& scene, const std::vector<std::string>& base_sets,
                                            const std::vector<std::string>& only, std::string& scene_file_text,
                                            const OnRow& on_row = {});

nlohmann::json to_json(const std::vector<SensitivityRow>& rows);
std::vector<SensitivityRow> sensitivity_from_json(const nlohmann::json& rows);
std::string to_csv(const std::vector<SensitivityRow>& rows);

}  // namespace nf::study
