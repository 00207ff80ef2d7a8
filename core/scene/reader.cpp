#include "scene/reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <tuple>
#include <utility>

namespace nf {

namespace {

constexpr size_t kMaxSceneBytes = 16u << 20;  // 16 MiB: far above any real scene
constexpr size_t kMaxMessages = 100;          // beyond this, errors are only counted
// toml++ 3.3 recurses once per level of dotted keys, table headers and nested
// arrays/inline tables (~3 KB of stack each) and bounds only the last kind (at 256), so a
// crafted file overflows the stack. scan_depth() bounds the total depth beforehand.
constexpr int kMaxDepth = 100;
constexpr size_t kMaxQuoted = 60;  // longer strings are cut in messages

// ---------------------------------------------------------------- text helpers

// Length of the valid UTF-8 sequence starting at s[i], or 0 when invalid.
size_t utf8_len(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  size_t len = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF)
    len = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    if (c == 0xE0) lo = 0xA0;  // overlong
    if (c == 0xED) hi = 0x9F;  // surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    if (c == 0xF0) lo = 0x90;  // overlong
    if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  if (b(1) < lo || b(1) > hi) return 0;
  for (size_t k = 2; k < len; ++k)
    if (b(k) < 0x80 || b(k) > 0xBF) return 0;
  return len;
}

bool valid_utf8(std::string_view s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = utf8_len(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

// Makes text safe for a terminal: control characters and invalid UTF-8 become escapes.
// With quote_chars, '"' and '\' are escaped too (for text shown inside quotes).
std::string sanitize(std::string_view s, bool quote_chars, size_t max_len = std::string::npos) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const size_t n = utf8_len(s, i);
    if (n > 1) {
      out.append(s.substr(i, n));
      i += n;
      continue;
    }
    ++i;
    if (quote_chars && (c == '"' || c == '\\')) {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7F || n == 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string quote_text(std::string_view s) { return '"' + sanitize(s, true, kMaxQuoted) + '"'; }

// A key as it appears in a dotted path: bare when TOML allows it bare, else quoted.
std::string key_text(std::string_view k) {
  const bool bare = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  return bare ? std::string(k) : quote_text(k);
}

// Shortest text that reads back as the same double ("-1e-05", "0.25", "inf").
std::string fmt_num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A float as TOML would show it: always with a '.', 'e', "inf" or "nan".
std::string fmt_float(double v) {
  std::string s = fmt_num(v);
  if (s.find_first_of(".ein") == std::string::npos) s += ".0";
  return s;
}

std::string plural(size_t n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); }

// What a node holds, for "got ..." in messages: `integer 3`, `string "abc"`, `table`.
std::string describe(const toml::node& n) {
  std::ostringstream os;
  switch (n.type()) {
    case toml::node_type::string:
      return "string " + quote_text(n.as_string()->get());
    case toml::node_type::integer:
      return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point:
      return "float " + fmt_float(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return n.as_boolean()->get() ? "boolean true" : "boolean false";
    case toml::node_type::date:
      os << "date " << n.as_date()->get();
      return os.str();
    case toml::node_type::time:
      os << "time " << n.as_time()->get();
      return os.str();
    case toml::node_type::date_time:
      os << "date-time " << n.as_date_time()->get();
      return os.str();
    case toml::node_type::array: {
      const size_t k = n.as_array()->size();
      return k == 0 ? "empty array" : "array of " + plural(k, "element");
    }
    case toml::node_type::table:
      return "table";
    default:
      return "nothing";
  }
}

std::string lower(std::string_view s) {
  std::string o(s);
  for (char& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

// Optimal string alignment distance (a swap of two neighbours counts as one edit),
// case-insensitive.
size_t edit_distance(std::string_view a0, std::string_view b0) {
  const std::string a = lower(a0), b = lower(b0);
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// The candidate a user most likely meant by `word`: within 2 edits (and not mostly
// edits, so "x" does not suggest "dt"), else one that is a prefix of the other.
std::optional<std::string> closest(std::string_view word, const std::vector<std::string>& cands) {
  if (word.size() > 64) return std::nullopt;  // no sense in aligning long garbage
  std::optional<std::string> best;
  size_t best_d = 3;
  for (const auto& c : cands) {
    const size_t d = edit_distance(word, c);
    if (d < best_d && 2 * d <= std::min(word.size(), c.size())) {
      best = c;
      best_d = d;
    }
  }
  if (best) return best;
  const std::string w = lower(word);
  for (const auto& c : cands) {
    const std::string lc = lower(c);
    const size_t k = std::min(w.size(), lc.size());
    if (k >= 3 && w.compare(0, k, lc, 0, k) == 0) return c;
  }
  return std::nullopt;
}

// "file:line:col" of a node. Nodes from --set carry "--set KEY" as their path; their
// line:column would point into a synthetic "v = ..." line, so only the path is shown.
std::string position_of(const toml::source_region& src, const std::string& file) {
  const std::string path = src.path ? *src.path : file;
  if (src.begin.line == 0 || path.rfind("--set ", 0) == 0) return path;
  return path + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

std::string position(const toml::node& n, const std::string& file) { return position_of(n.source(), file); }

// toml++ says "Error while parsing key-value pair: expected value, saw '\n'"; users read
// "expected value, saw '\n' (while parsing key-value pair)" more easily.
std::string syntax_text(std::string_view d) {
  constexpr std::string_view prefix = "Error while parsing ";
  std::string out;
  const size_t colon = d.find(": ");
  if (d.rfind(prefix, 0) == 0 && colon != std::string_view::npos) {
    out = std::string(d.substr(colon + 2)) + " (while parsing " +
          std::string(d.substr(prefix.size(), colon - prefix.size())) + ")";
  } else {
    out = std::string(d);
    // "Encountered ..." -> "encountered ...", but leave words like "TOML" alone.
    if (out.size() > 1 && std::isupper(static_cast<unsigned char>(out[0])) &&
        std::islower(static_cast<unsigned char>(out[1])))
      out[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(out[0])));
  }
  return out;
}

void emit(Diagnostics* d, const std::string& where, const std::string& key, const std::string& what) {
  if (d) {
    d->error(where, key, what);
    return;
  }
  // No collector given: fail at once rather than lose the message.
  Diagnostics local;
  local.error(where, key, what);
  local.throw_if_errors();
}

std::string int_range_text(int lo, int hi) {
  if (lo == INT_MIN && hi == INT_MAX) return "an integer";
  if (hi == INT_MAX) return "an integer >= " + std::to_string(lo);
  if (lo == INT_MIN) return "an integer <= " + std::to_string(hi);
  return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

// No quantity a scene means is this large in SI units (a key's own range is narrower).
constexpr double kLargestValue = 1e15;

// Reads a number; on failure returns the message.
std::optional<std::string> check_number(const toml::node& n, const Range& r, double& out) {
  if (const auto* i = n.as_integer()) {
    out = static_cast<double>(i->get());
    if (!r.contains(out)) return "expected " + r.describe() + ", got " + std::to_string(i->get());
    if (std::fabs(out) > kLargestValue)
      return "expected a number of magnitude at most 1e15 (SI units), got " + std::to_string(i->get());
    return std::nullopt;
  }
  if (const auto* f = n.as_floating_point()) {
    out = f->get();
    if (!r.contains(out)) return "expected " + r.describe() + ", got " + fmt_num(out);
    if (std::isfinite(out) && std::fabs(out) > kLargestValue)
      return "expected a number of magnitude at most 1e15 (SI units), got " + fmt_num(out);
    return std::nullopt;
  }
  return "expected " + r.describe() + ", got " + describe(n);
}

std::optional<std::string> check_integer(const toml::node& n, int lo, int hi, int& out) {
  const std::string want = "expected " + int_range_text(lo, hi) + ", got ";
  if (const auto* i = n.as_integer()) {
    const int64_t v = i->get();
    if (v < lo || v > hi) return want + std::to_string(v);
    out = static_cast<int>(v);
    return std::nullopt;
  }
  std::string msg = want + describe(n);
  if (const auto* f = n.as_floating_point()) {
    const double v = f->get();
    if (std::isfinite(v) && v == std::floor(v) && v >= lo && v <= hi)
      msg += " (write " + fmt_num(v) + " without a decimal point)";
  }
  return msg;
}

// A value inside r, returned by required getters that failed so that callers which go on
// computing before throw_if_errors() do not divide by zero or allocate absurd sizes.
double placeholder(const Range& r) {
  for (double v : {0.0, 1.0})
    if (r.contains(v)) return v;
  if (std::isfinite(r.lo) && std::isfinite(r.hi)) return 0.5 * (r.lo + r.hi);
  if (std::isfinite(r.lo)) return r.lo_open ? r.lo + std::max(1.0, std::abs(r.lo)) : r.lo;
  if (std::isfinite(r.hi)) return r.hi_open ? r.hi - std::max(1.0, std::abs(r.hi)) : r.hi;
  return 0;
}

// "boulder[0].shape" -> "boulder.shape": the [[header]] that writes that array.
std::string header_name(const std::string& path) {
  std::string out;
  bool in_index = false;
  for (char c : path) {
    if (c == '[')
      in_index = true;
    else if (c == ']')
      in_index = false;
    else if (!in_index)
      out += c;
  }
  return out;
}

std::string options_text(const std::vector<std::string>& options) {
  std::string s;
  for (const auto& o : options) s += (s.empty() ? "" : ", ") + quote_text(o);
  return s;
}

std::string trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  size_t a = 0, b = s.size();
  while (a < b && ws(s[a])) ++a;
  while (b > a && ws(s[b - 1])) --b;
  return std::string(s.substr(a, b - a));
}

// Line and column (1-based, counting code points) of a byte offset.
std::pair<size_t, size_t> line_col(std::string_view s, size_t off) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < off && i < s.size(); ++i) {
    if (s[i] == '\n') {
      ++line;
      col = 1;
    } else if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) {
      ++col;
    }
  }
  return {line, col};
}

// Byte offset where the nesting of tables (headers, dotted keys) plus arrays and inline
// tables first exceeds kMaxDepth, if it does. A light lexer: it skips strings and
// comments and tells keys from values; on invalid input it may be wrong, which only
// matters if it then reports "too deep" where toml++ would report another syntax error.
std::optional<size_t> scan_depth(std::string_view s) {
  const size_t n = s.size();
  size_t i = 0;
  const auto skip_string = [&] {
    const char q = s[i];
    const bool escapes = q == '"';
    if (i + 2 < n && s[i + 1] == q && s[i + 2] == q) {  // multi-line
      i += 3;
      while (i < n) {
        if (escapes && s[i] == '\\') {
          i += 2;
        } else if (s[i] == q && i + 2 < n && s[i + 1] == q && s[i + 2] == q) {
          i += 3;
          while (i < n && s[i] == q) ++i;  // up to two quotes may end the content
          return;
        } else {
          ++i;
        }
      }
      return;
    }
    ++i;
    while (i < n && s[i] != '\n') {
      if (escapes && s[i] == '\\') {
        i += 2;
      } else if (s[i++] == q) {
        return;
      }
    }
  };
  const auto skip_comment = [&] {
    while (i < n && s[i] != '\n') ++i;
  };
  // Segments of a dotted key ending at `term`; leaves i on the terminator.
  const auto key_segments = [&](char term) {
    int segs = 1;
    while (i < n && s[i] != term && s[i] != '\n') {
      if (s[i] == '"' || s[i] == '\'') {
        skip_string();
        continue;
      }
      if (s[i] == '.') ++segs;
      ++i;
    }
    return segs;
  };
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };

  struct Frame {
    bool array;
    int level;  // level of the container itself
  };
  std::vector<Frame> stack;
  enum { kLineStart, kKey, kValue } mode = kLineStart;
  int table_level = 0;  // level of the table the last [header] opened
  int cur = 0;          // level of the value being read
  while (i < n) {
    const char c = s[i];
    if (mode == kLineStart || mode == kKey) {
      if (space(c)) {
        ++i;
        continue;
      }
      if (mode == kLineStart && c == '#') {
        skip_comment();
        continue;
      }
      const size_t start = i;
      if (mode == kLineStart && c == '[') {
        const bool aot = i + 1 < n && s[i + 1] == '[';
        i += aot ? 2 : 1;
        const int segs = key_segments(']');
        table_level = aot ? 2 * segs : segs;  // each [[...]] level is an array and a table
        if (table_level > kMaxDepth) return start;
        cur = table_level;
        mode = kValue;  // the rest of the line (only "]" and a comment are valid)
        continue;
      }
      if (mode == kKey && c == '}') {
        mode = kValue;  // empty inline table; kValue pops it
        continue;
      }
      const int base = mode == kKey && !stack.empty() ? stack.back().level : table_level;
      cur = base + key_segments('=');
      if (cur > kMaxDepth) return start;
      if (i < n && s[i] == '=') ++i;
      mode = kValue;
      continue;
    }
    switch (c) {
      case '"':
      case '\'':
        skip_string();
        break;
      case '#':
        skip_comment();
        break;
      case '\n':
        ++i;
        if (stack.empty()) mode = kLineStart;
        break;
      case '[':
        stack.push_back({true, cur});
        if (++cur > kMaxDepth) return i;
        ++i;
        break;
      case '{':
        stack.push_back({false, cur});
        if (cur + 1 > kMaxDepth) return i;
        ++i;
        mode = kKey;
        break;
      case ']':
        if (!stack.empty() && stack.back().array) stack.pop_back();
        ++i;
        break;
      case '}':
        if (!stack.empty() && !stack.back().array) stack.pop_back();
        ++i;
        break;
      case ',':
        ++i;
        if (!stack.empty()) {
          if (stack.back().array)
            cur = stack.back().level + 1;
          else
            mode = kKey;
        }
        break;
      default:
        ++i;
    }
  }
  return std::nullopt;
}

std::string join_lines(const std::vector<std::string>& msgs) {
  if (msgs.empty()) return "invalid scene";
  std::string s;
  for (const auto& m : msgs) s += (s.empty() ? "" : "\n") + m;
  return s;
}

std::string too_large(const std::string& file, const std::string& size) {
  return file + ": scene file is too large (" + size + "; the limit is 16 MiB)";
}

// A TOML basic string holding s (s must be valid UTF-8).
std::string toml_quote(std::string_view s) {
  std::string o = "\"";
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += ch;
    } else if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", c);
      o += buf;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

}  // namespace

// ---------------------------------------------------------------- SceneError, Range

SceneError::SceneError(std::vector<std::string> msgs, bool unreadable_file)
    : std::runtime_error(join_lines(msgs)), messages(std::move(msgs)), unreadable(unreadable_file) {}

std::string Range::describe() const {
  const bool has_lo = lo != -kInf, has_hi = hi != kInf;
  std::string s = "a number";
  if (has_lo && has_hi) {
    s += std::string(" in ") + (lo_open ? "(" : "[") + fmt_num(lo) + ", " + fmt_num(hi) + (hi_open ? ")" : "]");
  } else if (has_lo) {
    s += (lo_open ? " > " : " >= ") + fmt_num(lo);
  } else if (has_hi) {
    s += (hi_open ? " < " : " <= ") + fmt_num(hi);
  }
  if (allow_inf && !has_hi) s += " or inf";
  return s;
}

bool Range::contains(double x) const {
  if (std::isnan(x)) return false;
  if (std::isinf(x)) return allow_inf && x > 0 && hi == kInf && lo != kInf;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

// ---------------------------------------------------------------- Diagnostics

void Diagnostics::error(const std::string& where, const std::string& key, const std::string& what) {
  if (msgs_.size() >= kMaxMessages) {
    // The last line counts what was left out.
    ++dropped_;
    const std::string more = "... " + std::to_string(dropped_) + " more error" + (dropped_ == 1 ? "" : "s");
    if (dropped_ == 1)
      msgs_.push_back(more);
    else
      msgs_.back() = more;
    return;
  }
  std::string m = where.empty() ? "" : where + ": ";
  if (!key.empty()) m += key + ": ";
  msgs_.push_back(m + what);
}

void Diagnostics::throw_if_errors() const {
  if (!msgs_.empty()) throw SceneError(msgs_);
}

// ---------------------------------------------------------------- Table

Table::Table(const toml::table* t, std::string path, std::string file, Diagnostics* diag)
    : t_(t),
      path_(std::move(path)),
      file_(std::move(file)),
      diag_(diag),
      known_(std::make_shared<std::vector<std::string>>()),
      errors_(std::make_shared<int>(0)) {}

bool Table::has(std::string_view key) const { return t_ && t_->contains(key); }

const toml::node* Table::get(std::string_view key) {
  if (std::find(known_->begin(), known_->end(), key) == known_->end()) known_->emplace_back(key);
  return t_ ? t_->get(key) : nullptr;
}

std::string Table::full(std::string_view key) const {
  if (key.empty()) return path_;
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string Table::where(std::string_view key) const {
  if (!t_) return file_;
  if (const toml::node* n = t_->get(key)) return position(*n, file_);
  // The root's region is just 1:1, which would point at whatever comes first.
  if (path_.empty()) return file_;
  return position(*t_, file_);
}

void Table::error(std::string_view key, const std::string& what) {
  if (!key.empty()) get(key);  // the caller knows the key: finish() must not call it unknown
  emit((note_error(), diag_), where(key), full(key), what);
}

double Table::number(std::string_view key, double def, Range r) {
  const toml::node* n = get(key);
  if (!n) return def;
  double v = 0;
  if (auto msg = check_number(*n, r, v)) {
    emit((note_error(), diag_), position(*n, file_), full(key), *msg);
    return def;
  }
  return v;
}

int Table::integer(std::string_view key, int def, int lo, int hi) {
  const toml::node* n = get(key);
  if (!n) return def;
  int v = 0;
  if (auto msg = check_integer(*n, lo, hi, v)) {
    emit((note_error(), diag_), position(*n, file_), full(key), *msg);
    return def;
  }
  return v;
}

bool Table::boolean(std::string_view key, bool def) {
  const toml::node* n = get(key);
  if (!n) return def;
  if (const auto* b = n->as_boolean()) return b->get();
  emit((note_error(), diag_), position(*n, file_), full(key),
       "expected a boolean (true or false), got " + describe(*n));
  return def;
}

std::string Table::string(std::string_view key, const std::string& def) {
  const toml::node* n = get(key);
  if (!n) return def;
  if (const auto* s = n->as_string()) return s->get();
  emit((note_error(), diag_), position(*n, file_), full(key), "expected a string, got " + describe(*n));
  return def;
}

Vec3 Table::vec3(std::string_view key, const Vec3& def, Range r) {
  const toml::node* n = get(key);
  if (!n) return def;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) {
    std::string want = "expected an array of 3 numbers";
    if (r.lo != -kInf || r.hi != kInf) want += ", each " + r.describe();
    emit((note_error(), diag_), position(*n, file_), full(key), want + ", got " + describe(*n));
    return def;
  }
  Vec3 v;
  bool ok = true;
  for (size_t i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(i);
    if (auto msg = check_number(e, r, v[static_cast<int>(i)])) {
      emit((note_error(), diag_), position(e, file_), full(key) + "[" + std::to_string(i) + "]", *msg);
      ok = false;
    }
  }
  return ok ? v : def;
}

std::string Table::choice(std::string_view key, const std::string& def, const std::vector<std::string>& options) {
  const toml::node* n = get(key);
  if (!n) return def;
  const std::string want = "expected one of " + options_text(options) + ", got ";
  const auto* s = n->as_string();
  if (!s) {
    emit((note_error(), diag_), position(*n, file_), full(key), want + describe(*n));
    return def;
  }
  if (std::find(options.begin(), options.end(), s->get()) != options.end()) return s->get();
  std::string msg = want + quote_text(s->get());
  if (auto c = closest(s->get(), options)) msg += " (did you mean " + quote_text(*c) + "?)";
  emit((note_error(), diag_), position(*n, file_), full(key), msg);
  return def;
}

double Table::req_number(std::string_view key, Range r) {
  if (!get(key)) {
    emit((note_error(), diag_), where(key), full(key), "missing required key");
    return placeholder(r);
  }
  return number(key, placeholder(r), r);
}

int Table::req_integer(std::string_view key, int lo, int hi) {
  const int ph = lo <= 0 && 0 <= hi ? 0 : lo;
  if (!get(key)) {
    emit((note_error(), diag_), where(key), full(key), "missing required key");
    return ph;
  }
  return integer(key, ph, lo, hi);
}

std::string Table::req_string(std::string_view key) {
  if (!get(key)) {
    emit((note_error(), diag_), where(key), full(key), "missing required key");
    return {};
  }
  return string(key, {});
}

Vec3 Table::req_vec3(std::string_view key, Range r) {
  const Vec3 ph = Vec3::Constant(placeholder(r));
  if (!get(key)) {
    emit((note_error(), diag_), where(key), full(key), "missing required key");
    return ph;
  }
  return vec3(key, ph, r);
}

std::vector<double> Table::req_number_list(std::string_view key, size_t min_len, Range r) {
  const toml::node* n = get(key);
  if (!n) {
    emit((note_error(), diag_), where(key), full(key), "missing required key");
    return {};
  }
  const toml::array* a = n->as_array();
  if (!a || a->size() < std::max<size_t>(min_len, 1)) {
    emit((note_error(), diag_), position(*n, file_), full(key),
         "expected an array of at least " + std::to_string(std::max<size_t>(min_len, 1)) + " numbers, got " +
             describe(*n));
    return {};
  }
  std::vector<double> out(a->size());
  bool ok = true;
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (auto msg = check_number(e, r, out[i])) {
      emit((note_error(), diag_), position(e, file_), full(key) + "[" + std::to_string(i) + "]", *msg);
      ok = false;
    }
  }
  return ok ? out : std::vector<double>{};
}

std::vector<std::string> Table::req_string_list(std::string_view key, size_t min_len) {
  const toml::node* n = get(key);
  if (!n) {
    emit((note_error(), diag_), where(key), full(key), "missing required key");
    return {};
  }
  const std::string want = min_len <= 1 ? "expected an array of strings"
                                        : "expected an array of at least " + std::to_string(min_len) + " strings";
  const toml::array* a = n->as_array();
  if (!a || a->size() < min_len || a->empty()) {
    emit((note_error(), diag_), position(*n, file_), full(key), want + ", got " + describe(*n));
    return {};
  }
  std::vector<std::string> out;
  bool ok = true;
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const std::string k = full(key) + "[" + std::to_string(i) + "]";
    const auto* s = e.as_string();
    if (!s) {
      emit((note_error(), diag_), position(e, file_), k, "expected a string, got " + describe(e));
      ok = false;
    } else if (s->get().empty()) {
      emit((note_error(), diag_), position(e, file_), k, "expected a non-empty string, got \"\"");
      ok = false;
    } else {
      out.push_back(s->get());
    }
  }
  return ok ? out : std::vector<std::string>{};
}

Table Table::child(const toml::table* t, std::string path) const {
  Table c(t, std::move(path), file_, diag_);
  c.variants_ = variants_;
  return c;
}

Table Table::table(std::string_view key) {
  const toml::node* n = get(key);
  const std::string p = full(key);
  if (!n) return child(nullptr, p);
  if (const auto* t = n->as_table()) return child(t, p);
  std::string msg = "expected a table, got " + describe(*n);
  if (const auto* a = n->as_array(); a && !a->empty() && a->is_array_of_tables())
    msg += " (write [" + header_name(p) + "], not [[" + header_name(p) + "]])";
  emit((note_error(), diag_), position(*n, file_), p, msg);
  return child(nullptr, p);
}

namespace {

// "name=a|b" -> (name, {a, b}); nullopt when malformed.
std::optional<std::pair<std::string, std::vector<std::string>>> parse_when(const std::string& w) {
  const size_t eq = w.find('=');
  if (eq == std::string::npos) return std::nullopt;
  std::pair<std::string, std::vector<std::string>> out{trim(std::string_view(w).substr(0, eq)), {}};
  for (size_t a = eq + 1;;) {
    const size_t b = w.find('|', a);
    out.second.push_back(trim(std::string_view(w).substr(a, b == std::string::npos ? b : b - a)));
    if (out.second.back().empty()) return std::nullopt;
    if (b == std::string::npos) break;
    a = b + 1;
  }
  if (out.first.empty()) return std::nullopt;
  return out;
}

}  // namespace

bool Table::selected(Table& e) {
  if (!e.has("when")) return true;
  const std::string w = e.string("when", "");
  if (e.failed()) return false;
  const auto cond = parse_when(w);
  if (!cond) {
    e.error("when", "expected \"variant=value\" (or \"variant=a|b\"), got " + quote_text(w));
    return false;
  }
  const auto it = variants_ ? variants_->find(cond->first) : Variants::const_iterator{};
  if (!variants_ || it == variants_->end()) {
    std::string known;
    if (variants_)
      for (const auto& [k, v] : *variants_) known += (known.empty() ? "" : ", ") + k;
    e.error("when", "unknown variant " + quote_text(cond->first) +
                        (known.empty() ? " (the scene has no [variants] table)"
                                       : " (the [variants] table declares " + known + ")"));
    return false;
  }
  return std::find(cond->second.begin(), cond->second.end(), it->second) != cond->second.end();
}

std::vector<Table> Table::tables(std::string_view key) {
  const toml::node* n = get(key);
  std::vector<Table> out;
  if (!n) return out;
  const std::string p = full(key);
  const toml::array* a = n->as_array();
  if (!a) {
    emit((note_error(), diag_), position(*n, file_), p,
         "expected an array of tables ([[" + header_name(p) + "]]), got " + describe(*n));
    return out;
  }
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const std::string ep = p + "[" + std::to_string(i) + "]";
    if (const auto* t = e.as_table()) {
      Table el = child(t, ep);
      if (selected(el)) out.push_back(std::move(el));
    } else
      emit((note_error(), diag_), position(e, file_), ep, "expected a table, got " + describe(e));
  }
  return out;
}

void Table::finish() {
  if (!t_) return;
  struct Unknown {
    toml::source_index line, col;
    std::string key;
    const toml::key* k;
    const toml::node* node;
  };
  std::vector<Unknown> unknown;
  for (const auto& [k, v] : *t_) {
    if (std::find(known_->begin(), known_->end(), k.str()) != known_->end()) continue;
    unknown.push_back({k.source().begin.line, k.source().begin.column, std::string(k.str()), &k, &v});
  }
  // Report in file order, which is how the user reads them.
  std::stable_sort(unknown.begin(), unknown.end(), [](const Unknown& a, const Unknown& b) {
    return std::tie(a.line, a.col) < std::tie(b.line, b.col);
  });
  std::vector<std::string> sorted = *known_;
  std::sort(sorted.begin(), sorted.end());
  std::string listing;
  for (const auto& k : sorted) listing += (listing.empty() ? "" : ", ") + k;
  for (const auto& u : unknown) {
    std::string msg = "unknown key";
    if (auto c = closest(u.key, *known_))
      msg += " (did you mean " + quote_text(*c) + "?)";
    else if (!listing.empty())
      msg += " (known keys: " + listing + ")";
    else
      msg += " (no keys are expected here)";
    // Point at the key itself; keys inserted by --set have no region, their values do.
    const std::string at = u.line > 0 ? position_of(u.k->source(), file_) : position(*u.node, file_);
    emit((note_error(), diag_), at, full(key_text(u.key)), msg);
  }
}

// ---------------------------------------------------------------- SceneDoc

SceneDoc::SceneDoc() = default;
SceneDoc::SceneDoc(SceneDoc&&) noexcept = default;
SceneDoc& SceneDoc::operator=(SceneDoc&&) noexcept = default;
SceneDoc::~SceneDoc() = default;

SceneDoc SceneDoc::parse(const std::string& text, const std::string& file) {
  if (text.size() > kMaxSceneBytes) throw SceneError({too_large(file, std::to_string(text.size()) + " bytes")});
  const auto syntax_error = [&](const toml::parse_error& e) {
    const toml::source_region& src = e.source();
    std::string where = src.path ? *src.path : file;
    if (src.begin.line > 0) where += ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
    return SceneError({where + ": syntax error: " + sanitize(syntax_text(e.description()), false, 300)});
  };
  if (auto off = scan_depth(text)) {
    // Garbage often looks deeply nested to the pre-pass; an earlier syntax error in the
    // text before that point is the more useful report. The prefix is safe to parse (the
    // pre-pass found it shallow); it ends abruptly, so an error at its last character is
    // that cut, not a real one.
    const auto [line, col] = line_col(text, *off);
    const auto last = line_col(text, *off > 0 ? *off - 1 : 0);
    try {
      (void)toml::parse(std::string_view(text).substr(0, *off), std::string_view(file));
    } catch (const toml::parse_error& e) {
      const auto& b = e.source().begin;
      if (std::pair<size_t, size_t>(b.line, b.column) < last) throw syntax_error(e);
    } catch (const std::exception&) {
    }
    throw SceneError({file + ":" + std::to_string(line) + ":" + std::to_string(col) +
                      ": syntax error: nesting deeper than " + std::to_string(kMaxDepth) +
                      " levels (tables, dotted keys, arrays and inline tables together)"});
  }
  SceneDoc doc;
  doc.text_ = text;
  doc.file_ = file;
  try {
    doc.tbl_ = std::make_unique<toml::table>(toml::parse(std::string_view(text), std::string_view(file)));
  } catch (const toml::parse_error& e) {
    throw syntax_error(e);
  } catch (const std::exception& e) {
    throw SceneError({file + ": cannot parse scene (" + sanitize(e.what(), false, 300) + ")"});
  }
  return doc;
}

SceneDoc SceneDoc::load(const std::string& path) {
  const auto fail = [&](const std::string& reason) {
    throw SceneError({path + ": cannot read scene file (" + reason + ")"}, true);
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail("it is a directory");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxSceneBytes) throw SceneError({too_large(path, std::to_string(size) + " bytes")}, true);

  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(std::strerror(errno));
  // Read at most one byte past the limit, so that pipes and devices are bounded too.
  std::string text;
  char buf[1 << 16];
  bool failed = false;
  int err = 0;
  while (text.size() <= kMaxSceneBytes) {
    const size_t got = std::fread(buf, 1, sizeof buf, f);
    text.append(buf, got);
    if (got < sizeof buf) {
      if (std::ferror(f)) {
        failed = true;
        err = errno;
      }
      break;
    }
  }
  std::fclose(f);
  if (failed) fail(err ? std::strerror(err) : "read error");
  if (text.size() > kMaxSceneBytes) throw SceneError({too_large(path, "more than 16777216 bytes")});
  return parse(text, path);
}

void SceneDoc::apply_override(const std::string& assignment) {
  const auto fail = [&](const std::string& why) {
    throw SceneError({"--set " + sanitize(assignment, false, 200) + ": " + why});
  };
  if (!tbl_) fail("no scene is loaded");
  const char* form = "expected the form key=value (e.g. --set solver.dt=2e-5)";
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos) fail(std::string("no '=' found; ") + form);
  const std::string key = trim(std::string_view(assignment).substr(0, eq));
  const std::string val = trim(std::string_view(assignment).substr(eq + 1));
  if (key.empty()) fail(std::string("empty key; ") + form);
  if (!valid_utf8(key) || !valid_utf8(val)) fail("not valid UTF-8");

  std::vector<std::string> segs;
  for (size_t a = 0;;) {
    const size_t b = key.find('.', a);
    segs.push_back(trim(std::string_view(key).substr(a, b == std::string::npos ? b : b - a)));
    if (segs.back().empty()) fail("empty segment in key \"" + key + "\"");
    if (b == std::string::npos) break;
    a = b + 1;
  }

  // The value as TOML; a bare word (or anything else that is not TOML) is a string. The
  // source path names the override, so messages about the value point at it.
  const std::string origin = "--set " + key;
  toml::table holder;
  bool parsed = false;
  try {
    holder = toml::parse("v = " + val, std::string_view(origin));
    parsed = true;
  } catch (const toml::parse_error&) {
  }
  if (parsed && (holder.size() != 1 || !holder.contains("v"))) fail("the value must be a single TOML value");
  if (!parsed) {
    try {
      holder = toml::parse("v = " + toml_quote(val), std::string_view(origin));
    } catch (const toml::parse_error& e) {
      fail("cannot use the value (" + sanitize(e.description(), false, 200) + ")");
    }
  }
  toml::node& value = *holder.get("v");
  // A table made by the override (for a missing intermediate key) reports the override.
  const auto new_table = [&] {
    toml::table t = toml::parse("v = {}", std::string_view(origin));
    return std::move(*t.get_as<toml::table>("v"));
  };

  toml::node* cur = tbl_.get();
  std::string walked;  // path so far, in message form: "phase[1].cable"
  for (size_t s = 0; s < segs.size(); ++s) {
    const std::string& seg = segs[s];
    const bool last = s + 1 == segs.size();
    toml::node* next = nullptr;
    if (auto* t = cur->as_table()) {
      if (last) {
        t->insert_or_assign(seg, std::move(value));
        changes_.push_back("--set " + assignment);
        set_paths_.push_back(segs);
        return;
      }
      next = t->get(seg);
      if (!next) next = &t->insert(seg, new_table()).first->second;
      walked += (walked.empty() ? "" : ".") + key_text(seg);
    } else if (auto* a = cur->as_array()) {
      const bool digits = std::all_of(seg.begin(), seg.end(), [](char c) { return c >= '0' && c <= '9'; });
      const std::string has =
          a->empty() ? walked + " is an empty array" : walked + " is an array of " + plural(a->size(), "element");
      if (!digits) fail(has + "; expected an index after it, got \"" + sanitize(seg, true, 40) + "\"");
      const size_t idx = seg.size() > 9 ? SIZE_MAX : std::stoul(seg);
      if (idx >= a->size())
        fail("index " + seg + " is out of range: " + has +
             (a->empty() ? "" : " (valid indices 0.." + std::to_string(a->size() - 1) + ")"));
      if (last) {
        a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(idx), std::move(value));
        changes_.push_back("--set " + assignment);
        set_paths_.push_back(segs);
        return;
      }
      next = a->get(idx);
      walked += "[" + seg + "]";
    }
    if (!next->is_table() && !next->is_array())
      fail("cannot set a key inside " + walked + ": it is " + describe(*next) + ", not a table");
    cur = next;
  }
}

namespace {

// The element a dotted path starts in ("phase.1.x" -> phase[1]), and its index; null when
// the path does not start in an element of an array of tables.
const toml::table* element_at(const toml::table& root, const std::vector<std::string>& path, size_t* index) {
  if (path.size() < 2) return nullptr;
  const toml::array* a = root.get_as<toml::array>(path[0]);
  char* end = nullptr;
  const unsigned long i = std::strtoul(path[1].c_str(), &end, 10);
  if (!a || path[1].empty() || *end != 0 || i >= a->size()) return nullptr;
  *index = i;
  return a->get(i)->as_table();
}

// Every value each variant's `when` keys name (elements of top-level arrays of tables).
std::map<std::string, std::vector<std::string>> when_values(const toml::table& root) {
  std::map<std::string, std::vector<std::string>> named;
  for (const auto& [k, v] : root) {
    const toml::array* a = v.as_array();
    if (!a || !a->is_array_of_tables()) continue;
    for (const toml::node& e : *a)
      if (const auto* w = e.as_table()->get_as<std::string>("when"))
        if (auto c = parse_when(w->get()))
          for (const std::string& val : c->second) {
            auto& vals = named[c->first];
            if (std::find(vals.begin(), vals.end(), val) == vals.end()) vals.push_back(val);
          }
  }
  return named;
}

}  // namespace

bool variant_selected(const toml::table& root, const toml::table& element) {
  const auto* w = element.get_as<std::string>("when");
  if (!w) return true;
  const auto cond = parse_when(w->get());
  const toml::table* v = root.get_as<toml::table>("variants");
  const auto* chosen = v && cond ? v->get_as<std::string>(cond->first) : nullptr;
  return chosen && std::find(cond->second.begin(), cond->second.end(), chosen->get()) != cond->second.end();
}

std::vector<VariantChoice> variant_choices(const toml::table& root) {
  std::vector<VariantChoice> out;
  const toml::table* v = root.get_as<toml::table>("variants");
  if (!v) return out;
  const auto named = when_values(root);
  for (const auto& [k, val] : *v) {
    VariantChoice c;
    c.name = std::string(k.str());
    if (const auto* s = val.as_string()) c.value = s->get();
    if (auto it = named.find(c.name); it != named.end()) c.values = it->second;
    out.push_back(std::move(c));
  }
  return out;
}

std::shared_ptr<const Table::Variants> SceneDoc::read_variants(Table& root) const {
  // [variants]: each key a variant's selected value; the values it may take are those the
  // scene's `when` keys name (so a misspelt selection is caught).
  Table vt = root.table("variants");
  auto chosen = std::make_shared<Table::Variants>();
  if (const toml::table* t = tbl_->get_as<toml::table>("variants"))
    for (const auto& [k, v] : *t) (*chosen)[std::string(k.str())] = vt.string(k.str(), "");
  const auto named = when_values(*tbl_);
  for (const auto& [name, value] : *chosen) {
    const auto it = named.find(name);
    if (it == named.end())
      vt.error(name, "no table of the scene names this variant in a `when` key");
    else if (std::find(it->second.begin(), it->second.end(), value) == it->second.end())
      vt.error(name, "expected one of " + options_text(it->second) +
                         " (the values the scene's `when` keys name), got " + quote_text(value));
  }
  // A --set into an element the selection leaves out would change nothing: say so.
  for (const std::vector<std::string>& path : set_paths_) {
    size_t i = 0;
    const toml::table* e = element_at(*tbl_, path, &i);
    const auto* w = e ? e->get_as<std::string>("when") : nullptr;
    const auto cond = w ? parse_when(w->get()) : std::nullopt;
    if (!cond || !chosen->count(cond->first)) continue;
    const std::string& val = chosen->at(cond->first);
    if (std::find(cond->second.begin(), cond->second.end(), val) != cond->second.end()) continue;
    std::string key;
    for (const std::string& seg : path) key += (key.empty() ? "" : ".") + seg;
    vt.error(cond->first, "--set " + sanitize(key, false, 200) + " changes " + path[0] + "[" + std::to_string(i) +
                              "], which this choice (" + quote_text(val) +
                              ") leaves out (its when = " + quote_text(w->get()) + ")");
  }
  vt.finish();
  return chosen;
}

Table SceneDoc::root(Diagnostics* diag) const {
  Table root(tbl_.get(), "", file_, diag);
  if (root.has("variants")) root.set_variants(read_variants(root));
  return root;
}

std::string quoted(std::string_view s) { return quote_text(s); }

// The node at a dotted path: table keys, and integer segments indexing arrays
// ("phase.1.target"); nullptr when any step is missing. Shared by value_text and erase
// (Node: toml::node or const toml::node).
template <class Node>
static Node* node_at(Node* n, const std::string& path) {
  size_t start = 0;
  while (n && start <= path.size()) {
    const size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (auto* t = n->as_table()) {
      n = t->get(key);
    } else if (auto* a = n->as_array()) {
      char* end = nullptr;
      const unsigned long i = std::strtoul(key.c_str(), &end, 10);
      n = (!key.empty() && *end == 0 && i < a->size()) ? a->get(i) : nullptr;
    } else {
      n = nullptr;
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return n;
}

std::string SceneDoc::value_text(const std::string& path) const {
  if (!tbl_) return {};
  const toml::node* n = node_at<const toml::node>(tbl_.get(), path);
  if (!n || n->is_table() || n->is_array_of_tables()) return {};
  std::ostringstream os;
  n->visit([&](const auto& v) { os << v; });
  return os.str();
}

std::string SceneDoc::effective_text() const {
  if (changes_.empty() || !tbl_) return text_;
  std::ostringstream os;
  os << "# " << file_ << " as run: the file's text with these changes\n";
  for (const std::string& c : changes_) os << "#   " << c << "\n";
  os << *tbl_ << "\n";
  return os.str();
}

bool SceneDoc::erase(const std::string& path) {
  if (!tbl_) return false;
  // The last key is erased from the table its parent path names.
  const size_t dot = path.rfind('.');
  toml::node* parent = dot == std::string::npos ? tbl_.get() : node_at<toml::node>(tbl_.get(), path.substr(0, dot));
  toml::table* t = parent ? parent->as_table() : nullptr;
  if (!t) return false;
  if (t->erase(dot == std::string::npos ? path : path.substr(dot + 1)) == 0) return false;
  changes_.push_back("erase " + path);
  return true;
}

}  // namespace nf
