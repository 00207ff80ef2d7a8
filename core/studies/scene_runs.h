#pragma once
// What the studies share to run one scene text under overrides.
#include <string>
#include <vector>

#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"

namespace nf::study {

// The scene text (read once by the study) with the overrides applied, built; throws
// SceneError when the scene refuses them.
inline Model model_with(const std::string& text, const std::string& file, const std::vector<std::string>& sets) {
  SceneDoc doc = SceneDoc::parse(text, file);
  for (const std::string& set : sets) doc.apply_override(set);
  return build_model(doc);
}

// "completed", "unstable" or "stopped".
inline std::string status_of(const RunResult& r) {
  return r.completed ? "completed" : (r.unstable ? "unstable" : "stopped");
}

}  // namespace nf::study
