#pragma once
// Validated reading of a TOML scene. Every lookup goes through a Table, which checks type
// and range and records the key as known; finish() then reports every key nobody asked
// for. Errors are collected (not thrown one at a time) so a user sees all of them at once;
// each names file:line:column, the key path and what was expected.
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "base/types.h"

namespace nf {

// A scene string made safe for a message: quoted, control characters escaped, length capped.
std::string quoted(std::string_view s);

// Thrown when a scene is invalid; what() holds every message, one per line.
struct SceneError : std::runtime_error {
  explicit SceneError(std::vector<std::string> msgs, bool unreadable_file = false);
  std::vector<std::string> messages;
  bool unreadable = false;  // the scene file itself could not be read (a file error, not a bad scene)
};

// Allowed interval of a number. Non-finite values are always rejected unless allow_inf.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool allow_inf = false;  // +inf accepted (e.g. "never" thresholds)
  static Range any() { return {}; }
  static Range positive() { return {0, kInf, true, false}; }       // > 0
  static Range non_negative() { return {0, kInf, false, false}; }  // >= 0
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }
  std::string describe() const;  // "a number > 0", "a number in [0, 1]"
  bool contains(double x) const;
};

class Diagnostics {
 public:
  // where: "file:line:col" (or "file" when unknown); key: dotted path; what: the message.
  void error(const std::string& where, const std::string& key, const std::string& what);
  bool ok() const { return msgs_.empty(); }
  const std::vector<std::string>& messages() const { return msgs_; }
  void throw_if_errors() const;  // throws SceneError when any error was recorded

 private:
  std::vector<std::string> msgs_;
  size_t dropped_ = 0;  // messages beyond the cap, summarised in the last line
};

class Table {
 public:
  // t may be null (an absent optional table): every getter then returns its default.
  Table(const toml::table* t, std::string path, std::string file, Diagnostics* diag);

  bool present() const { return t_ != nullptr; }
  bool has(std::string_view key) const;
  const std::string& path() const { return path_; }  // "cable[2]", "solver"

  // Optional values: the default when absent; on a wrong type or range an error is
  // recorded and the default returned.
  double number(std::string_view key, double def, Range r = Range::any());
  int integer(std::string_view key, int def, int lo, int hi);
  bool boolean(std::string_view key, bool def);
  std::string string(std::string_view key, const std::string& def);
  Vec3 vec3(std::string_view key, const Vec3& def, Range r = Range::any());
  // One of the listed words (error lists them).
  std::string choice(std::string_view key, const std::string& def, const std::vector<std::string>& options);

  // Required values: an error (naming this table's position) when absent.
  double req_number(std::string_view key, Range r = Range::any());
  int req_integer(std::string_view key, int lo, int hi);
  std::string req_string(std::string_view key);
  Vec3 req_vec3(std::string_view key, Range r = Range::any());
  std::vector<std::string> req_string_list(std::string_view key, size_t min_len = 1);
  // An array of at least min_len numbers, each in r (errors at the element).
  std::vector<double> req_number_list(std::string_view key, size_t min_len = 1, Range r = Range::any());

  // Sub-tables. Absent optional ones give a Table with present() == false.
  Table table(std::string_view key);
  // An array of tables ([[key]]); empty when absent. Elements are named "key[i]" (i the
  // index in the file). An element with a `when = "variant=value"` key (or
  // "variant=a|b") is left out unless the scene's [variants] table selects that value.
  std::vector<Table> tables(std::string_view key);

  // The scene's variant choices ([variants]: name -> selected value), shared by every
  // table read from one root.
  using Variants = std::map<std::string, std::string>;
  void set_variants(std::shared_ptr<const Variants> v) { variants_ = std::move(v); }

  // Records an error about a key of this table at the key's position (or the table's).
  void error(std::string_view key, const std::string& what);
  // Position "file:line:col" of a key (or of the table when the key is absent).
  std::string where(std::string_view key) const;

  // True once any error was recorded on this table (a factory then builds nothing of it).
  bool failed() const { return *errors_ > 0; }

  // Reports keys of this table that no getter asked for (with a "did you mean" hint).
  void finish();

 private:
  const toml::node* get(std::string_view key);   // marks the key known
  std::string full(std::string_view key) const;  // "cable[2].diameter"

  const toml::table* t_;
  std::string path_, file_;
  Diagnostics* diag_;
  std::shared_ptr<std::vector<std::string>> known_;  // shared by copies of this Table
  std::shared_ptr<int> errors_;                      // errors recorded through this table
  std::shared_ptr<const Variants> variants_;         // null: the scene has no [variants]
  void note_error() const { ++*errors_; }
  Table child(const toml::table* t, std::string path) const;
  bool selected(Table& element);  // the element's `when` holds (errors recorded)
};

// Whether an element of one of the scene's arrays of tables is in the scene: true without
// a `when` key, else whether root's [variants] selects a value the `when` names (for
// readers of the scene text other than Table, which checks and reports).
bool variant_selected(const toml::table& root, const toml::table& element);
// The scene's variants: name, selected value, and every value its `when` keys name.
struct VariantChoice {
  std::string name, value;
  std::vector<std::string> values;
};
std::vector<VariantChoice> variant_choices(const toml::table& root);

// A parsed scene document: owns the TOML tree.
class SceneDoc {
 public:
  // Parses text; a syntax error becomes a SceneError naming file:line:col.
  static SceneDoc parse(const std::string& text, const std::string& file);
  // Reads a file (error when missing/unreadable) then parses it.
  static SceneDoc load(const std::string& path);

  // Applies "key.path=value" overrides (value in TOML syntax; a bare word is taken as a
  // string). Path segments that are integers index arrays of tables: "phase.1.duration".
  // Errors (bad syntax, path through a non-table, index out of range) are SceneErrors
  // whose messages start with "--set key=value:".
  void apply_override(const std::string& assignment);
  // Removes a key given by a dotted path ("test.speed", "phase.1.target": array indices
  // allowed); false when absent.
  bool erase(const std::string& path);
  // The TOML text of the value at a dotted path ("phase.1.target": array indices allowed),
  // ready for apply_override; empty when there is no such value.
  std::string value_text(const std::string& path) const;

  Table root(Diagnostics* diag) const;
  const std::string& text() const { return text_; }
  // What changed the file's text, in order: "--set key=value" and "erase key".
  const std::vector<std::string>& changes() const { return changes_; }
  // The scene as run: the file's text when nothing changed it, else the changed document
  // written out as TOML after a comment header listing the changes (comments are lost).
  std::string effective_text() const;
  const std::string& file() const { return file_; }

  SceneDoc(SceneDoc&&) noexcept;
  SceneDoc& operator=(SceneDoc&&) noexcept;
  ~SceneDoc();

 private:
  SceneDoc();
  std::unique_ptr<toml::table> tbl_;
  std::string text_, file_;
  std::vector<std::string> changes_;                 // "--set k=v" / "erase k", in order
  std::vector<std::vector<std::string>> set_paths_;  // each --set's key, by segment
  // [variants] read and checked: the selection every table of the root shares.
  std::shared_ptr<const Table::Variants> read_variants(Table& root) const;
};

}  // namespace nf
