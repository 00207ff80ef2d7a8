#pragma once
// Small files of a run folder (summary.json, run.xdmf), written atomically: a reader or a
// killed run never sees a half-written file, only the old one or the new one.
#include <string>

#include <nlohmann/json.hpp>

namespace nf {

// Writes text to a temporary file in the same folder, fsyncs it and renames it over path.
// Throws std::runtime_error naming the path.
void write_text_atomic(const std::string& path, const std::string& text);

// Pretty JSON (2-space indent, trailing newline), written with write_text_atomic.
void write_json_atomic(const std::string& path, const nlohmann::json& j);

// Throws std::runtime_error naming the path when it cannot be read or is not valid JSON.
nlohmann::json read_json(const std::string& path);

}  // namespace nf
