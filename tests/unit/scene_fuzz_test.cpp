// Fuzz test of the scene input. Valid scenes (templates/scenes/*.toml and
// tests/scenes/fuzz_*.toml) are mutated deterministically (deleted keys and tables, wrong
// types, extreme numbers, dangling references, duplicates, truncation, random bytes, deep
// nesting, --set overrides); every mutant must either build and run (bounded: 200 steps,
// no files) or fail with a SceneError whose every line names the file (and line:column).
// Mutants run in forked children, so a crash or a hang (a child silent for 30 s is
// killed) is reported as a failure with its mutant, and the rest still run. Hand-written
// scenes pin the message of each named error class and the bugs found; the command line
// is checked for leaving no half-written run folder behind (signals, kills, locks and
// damaged folders: tests/faults/).
#include <dlfcn.h>
#include <fcntl.h>
#include <execinfo.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "model/builder.h"
#include "procedures/runner.h"
#include "scene/reader.h"
#include "faults/cli.h"

namespace nf {
namespace {

using namespace cli;
using Clock = std::chrono::steady_clock;

// [s] CPU time of this thread: the per-mutant budget is about the mutant's own cost, which
// other processes loading the machine (ctest -j2, CI) must not turn into a failure.
double cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const std::string kFile = "mutant.toml";
constexpr int64_t kMaxSteps = 200;
constexpr double kMutantBudgetS = 2.0;  // per mutant, wall clock
// Mutants may legitimately build big models (cells_u = 2000 on the 10,000-node bench grid
// gives 600,000 nodes and bars, which take seconds to build). Above this many elements the
// budget grows in proportion and the run gets fewer steps (never fewer than 10).
constexpr double kBudgetElements = 100000;
constexpr double kWatchdogS = 30.0;  // a mutant this slow is a hang: its child is killed

// ------------------------------------------------------------------ text helpers

// Printable form of arbitrary bytes, cut to ~max bytes.
std::string show(const std::string& s, size_t max = 2048) {
  std::string o;
  for (size_t i = 0; i < s.size(); ++i) {
    if (o.size() >= max) {
      o += "...[" + std::to_string(s.size() - i) + " more bytes]";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '\n' || (c >= 0x20 && c < 0x7F)) {
      o += static_cast<char>(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", c);
      o += b;
    }
  }
  return o;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  size_t a = 0;
  for (;;) {
    const size_t b = s.find('\n', a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

std::string join_lines(const std::vector<std::string>& ls) {
  std::string s;
  for (size_t i = 0; i < ls.size(); ++i) s += (i ? "\n" : "") + ls[i];
  return s;
}

// ------------------------------------------------------------------ base scenes

struct KeyLine {
  int line;           // index into Base::lines
  std::string key;    // "dt"
  std::string path;   // --set form: "solver.dt", "phase.0.duration"
  size_t vb, ve;      // the value is lines[line].substr(vb, ve - vb)
  std::string value;  // "1e-5"
};

struct Block {
  int begin, end;    // lines [begin, end): the header and its keys
  std::string name;  // "solver", "phase"
  bool aot;          // [[name]]
};

struct Base {
  std::string name, text;
  std::vector<std::string> lines;
  std::vector<KeyLine> keys;
  std::vector<Block> blocks;
  std::vector<std::string> paths;  // every key and table path, --set form
};

// End of a TOML value that starts at p (strings, nested arrays, comments).
size_t value_end(const std::string& l, size_t p) {
  bool in_str = false;
  char q = 0;
  size_t last = p;
  for (size_t i = p; i < l.size(); ++i) {
    const char c = l[i];
    if (in_str) {
      if (c == '\\' && q == '"') {
        ++i;
        continue;
      }
      if (c == q) in_str = false;
      last = i + 1;
      continue;
    }
    if (c == '"' || c == '\'') {
      in_str = true;
      q = c;
      last = i + 1;
      continue;
    }
    if (c == '#') break;
    if (!std::isspace(static_cast<unsigned char>(c))) last = i + 1;
  }
  return last;
}

Base parse_base(const std::string& name, const std::string& text) {
  Base b;
  b.name = name;
  b.text = text;
  b.lines = split_lines(text);
  static const std::regex key_re(R"(^\s*([A-Za-z0-9_-]+)\s*=\s*)");
  static const std::regex head_re(R"(^\s*(\[\[?)\s*([A-Za-z0-9_.-]+)\s*\]\]?)");
  std::map<std::string, int> aot_count;
  std::string table;  // --set prefix of the current table: "", "solver", "phase.1"
  for (int i = 0; i < static_cast<int>(b.lines.size()); ++i) {
    const std::string& l = b.lines[i];
    std::smatch m;
    if (std::regex_search(l, m, head_re)) {
      const bool aot = m[1].str() == "[[";
      const std::string n = m[2].str();
      if (!b.blocks.empty() && b.blocks.back().end < 0) b.blocks.back().end = i;
      b.blocks.push_back({i, -1, n, aot});
      table = aot ? n + "." + std::to_string(aot_count[n]++) : n;
      b.paths.push_back(table);
      if (aot) b.paths.push_back(n);
    } else if (std::regex_search(l, m, key_re)) {
      KeyLine k;
      k.line = i;
      k.key = m[1].str();
      k.path = table.empty() ? k.key : table + "." + k.key;
      k.vb = static_cast<size_t>(m.length(0));
      k.ve = value_end(l, k.vb);
      k.value = l.substr(k.vb, k.ve - k.vb);
      b.keys.push_back(k);
      b.paths.push_back(k.path);
    }
  }
  if (!b.blocks.empty() && b.blocks.back().end < 0) b.blocks.back().end = static_cast<int>(b.lines.size());
  std::sort(b.paths.begin(), b.paths.end());
  b.paths.erase(std::unique(b.paths.begin(), b.paths.end()), b.paths.end());
  return b;
}

const std::vector<Base>& bases() {
  static const std::vector<Base> all = [] {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(fs::path(NETFALL_SOURCE_DIR) / "templates" / "scenes"))
      if (e.path().extension() == ".toml") files.push_back(e.path());
    // tests/scenes/fuzz_*.toml are this test's; NETFALL_FUZZ_ALL_SCENES=1 adds the other
    // test scenes too (their keys may still change while their components are written).
    const bool all_tests = std::getenv("NETFALL_FUZZ_ALL_SCENES") != nullptr;
    for (const auto& e : fs::directory_iterator(fs::path(NETFALL_SOURCE_DIR) / "tests" / "scenes"))
      if (e.path().extension() == ".toml" && (all_tests || e.path().stem().string().rfind("fuzz_", 0) == 0))
        files.push_back(e.path());
    std::sort(files.begin(), files.end());  // deterministic order, whatever the file system
    std::vector<Base> out;
    for (const auto& f : files) out.push_back(parse_base(f.filename().string(), read_file(f)));
    return out;
  }();
  return all;
}

// ------------------------------------------------------------------ random

struct Rng {
  std::mt19937 g;
  explicit Rng(uint32_t seed) : g(seed) {}
  // Own reductions (not std::uniform_*_distribution): identical mutants on every library.
  size_t below(size_t n) { return n == 0 ? 0 : static_cast<size_t>(g() % n); }
  bool chance(double p) { return (g() >> 8) * (1.0 / 16777216.0) < p; }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[below(v.size())];
  }
};

// ------------------------------------------------------------------ mutation operators

const std::vector<std::string> kWrongTypes = {
    "\"text\"",
    "\"\"",
    "true",
    "false",
    "[]",
    "[1, 2]",
    "[\"a\", \"b\", \"c\"]",
    "[1.0, \"x\", 3.0]",
    "{ a = 1 }",
    "{}",
    "1979-05-27",
    "07:32:00",
    "1979-05-27T07:32:00Z",
    "[[1.0, 2.0], [3.0]]",
    "[1.0, 2.0, 3.0, 4.0]",
    "[1.0, 2.0]",
    "[{ x = 1 }]",
    "'literal'",
    "\"\"\"multi\nline\"\"\"",
    "[true, false, true]",
    "[[]]",
    "0x1F",
    "0o17",
    "0b101",
};

const std::vector<std::string> kExtremes = {
    "0",
    "-1",
    "0.0",
    "-0.0",
    "-1e308",
    "1e308",
    "inf",
    "-inf",
    "+inf",
    "nan",
    "-nan",
    "1e-300",
    "-1e-300",
    "4.9e-324",
    "1.7976931348623157e308",
    "9223372036854775807",
    "-9223372036854775808",
    "9223372036854775808",
    "1000000000",
    "2147483647",
    "2147483648",
    "-2147483649",
    "100000",
    "100001",
    "2000",
    "2001",
    "1e7",
    "1e-7",
    "1e-12",
    "1",
    "1.0",
};

// Names nobody defines (and a few defined in some other scene). TOML escapes are kept
// as written: "a\nb" is a name with a line break in it.
const std::vector<std::string> kBadNames = {
    "nowhere",
    "",
    " ",
    "Left",
    "left ",
    "net[99,99]",
    "net[0,10",
    "net[0,0]",
    "rope[1]",
    "string[0]",
    "a\\nb",
    "tab\\there",
    "\\u001b[31mred\\u001b[0m",
    "nul\\u0000byte",
    "\\\"quoted\\\"",
    "back\\\\slash",
    "caf\\u00e9",
    "\xc3\xbc"
    "n"
    "\xc3\xaf"
    "c"
    "\xc3\xb6"
    "de",
    "\xe6\x97\xa5\xe6\x9c\xac",
    std::string(300, 'x'),
    "mass",
    "ball",
    "block",
    "pivot",
    "bob",
    "left",
    "right",
    "net",
    "grid",
    "mesh",
    "a",
    "b",
    "c",
    "rope",
    "mesh[2,3]",
    "mesh[3,3]",
    "grid[99,99]",
    "grid[100,0]",
};

// Keys whose string value names another part of the scene (or names a part itself).
bool is_ref_key(const std::string& k) {
  return k == "point" || k == "points" || k == "cable" || k == "anchor" || k == "name";
}

// Elements of a one-level array value "[a, b, c]" as [begin, end) offsets in the value.
std::vector<std::pair<size_t, size_t>> array_elements(const std::string& v) {
  std::vector<std::pair<size_t, size_t>> out;
  if (v.size() < 2 || v.front() != '[') return out;
  size_t start = 1;
  bool in_str = false;
  int depth = 0;
  for (size_t i = 1; i < v.size(); ++i) {
    const char c = v[i];
    if (in_str) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_str = false;
      continue;
    }
    if (c == '"')
      in_str = true;
    else if (c == '[' || c == '{')
      ++depth;
    else if ((c == ']' || c == '}') && depth > 0)
      --depth;
    else if ((c == ',' || c == ']') && depth == 0) {
      size_t a = start, b = i;
      while (a < b && v[a] == ' ') ++a;
      while (b > a && v[b - 1] == ' ') --b;
      if (b > a) out.push_back({a, b});
      start = i + 1;
      if (c == ']') break;
    }
  }
  return out;
}

struct Mutant {
  std::string op, text, note;
};

// A copy of the base with the value of key k replaced.
std::string with_value(const Base& b, const KeyLine& k, const std::string& v) {
  std::vector<std::string> ls = b.lines;
  ls[k.line] = ls[k.line].substr(0, k.vb) + v + ls[k.line].substr(k.ve);
  return join_lines(ls);
}

std::string note_of(const Base& b, const KeyLine& k, const std::string& v) {
  return b.name + ":" + std::to_string(k.line + 1) + ": " + k.path + " = " + k.value + "  ->  " + v;
}

Mutant delete_key(const Base& b, Rng& r, size_t i) {
  const KeyLine& k = b.keys[i % b.keys.size()];
  std::vector<std::string> ls = b.lines;
  ls.erase(ls.begin() + k.line);
  (void)r;
  return {"delete_key", join_lines(ls), b.name + ": delete line " + std::to_string(k.line + 1) + " (" + k.path + ")"};
}

Mutant delete_block(const Base& b, Rng& r, size_t i) {
  const Block& bl = b.blocks[(i + r.below(2)) % b.blocks.size()];
  std::vector<std::string> ls = b.lines;
  // Sometimes only the header goes: its keys then land in the table before it.
  const int end = r.chance(0.2) ? bl.begin + 1 : bl.end;
  ls.erase(ls.begin() + bl.begin, ls.begin() + end);
  return {
      "delete_block", join_lines(ls),
      b.name + ": delete lines " + std::to_string(bl.begin + 1) + ".." + std::to_string(end) + " ([" + bl.name + "])"};
}

Mutant wrong_type(const Base& b, Rng& r, size_t i) {
  const KeyLine& k = b.keys[i % b.keys.size()];
  std::string v = r.pick(kWrongTypes);
  const std::string& o = k.value;
  const bool is_float = !o.empty() && (std::isdigit(static_cast<unsigned char>(o[0])) || o[0] == '-') &&
                        o.find_first_of(".eE") != std::string::npos;
  const bool is_int = !o.empty() && o.find_first_not_of("-0123456789") == std::string::npos;
  const int mode = static_cast<int>(r.below(4));
  if (mode == 0 && is_float) {
    v = std::to_string(std::llround(std::strtod(o.c_str(), nullptr)));  // integer for float
  } else if (mode == 0 && is_int) {
    v = o + ".0";  // float for integer
  } else if (mode == 1 && !o.empty() && o[0] == '"') {
    v = o.substr(1, o.size() - 2);  // unquoted string: a bare word
    if (v.empty()) v = "bare";
  } else if (mode == 1 && (is_float || is_int)) {
    v = "\"" + o + "\"";  // quoted number
  } else if (mode == 2 && o.size() > 1 && o[0] == '[') {
    auto el = array_elements(o);
    if (!el.empty()) {
      const auto [a, e] = el[r.below(el.size())];
      v = o.substr(0, a) + r.pick(kWrongTypes) + o.substr(e);  // one element of an array
    }
  }
  return {"wrong_type", with_value(b, k, v), note_of(b, k, v)};
}

Mutant extreme(const Base& b, Rng& r, size_t i) {
  // Prefer keys holding numbers (or arrays of them): that is where extremes matter.
  std::vector<const KeyLine*> num;
  for (const KeyLine& k : b.keys)
    if (!k.value.empty() && k.value[0] != '"' && k.value != "true" && k.value != "false") num.push_back(&k);
  const KeyLine& k = num.empty() ? b.keys[i % b.keys.size()] : *num[i % num.size()];
  std::string v = r.pick(kExtremes);
  const auto el = array_elements(k.value);
  if (!el.empty() && r.chance(0.6)) {
    std::string o = k.value;
    // One element, sometimes all of them.
    if (r.chance(0.25)) {
      for (size_t j = el.size(); j-- > 0;) o = o.substr(0, el[j].first) + v + o.substr(el[j].second);
    } else {
      const auto [a, e] = el[r.below(el.size())];
      o = o.substr(0, a) + v + o.substr(e);
    }
    v = o;
  }
  return {"extreme", with_value(b, k, v), note_of(b, k, v)};
}

Mutant bad_ref(const Base& b, Rng& r, size_t i) {
  std::vector<const KeyLine*> refs;
  for (const KeyLine& k : b.keys)
    if (is_ref_key(k.key)) refs.push_back(&k);
  const KeyLine& k = refs.empty() ? b.keys[i % b.keys.size()] : *refs[i % refs.size()];
  const std::string name = "\"" + r.pick(kBadNames) + "\"";
  std::string v = name;
  const auto el = array_elements(k.value);
  if (!el.empty()) {
    const auto [a, e] = el[r.below(el.size())];
    v = k.value.substr(0, a) + name + k.value.substr(e);
  }
  return {"bad_ref", with_value(b, k, v), note_of(b, k, v)};
}

Mutant duplicate(const Base& b, Rng& r, size_t i) {
  std::vector<std::string> ls = b.lines;
  if (r.chance(0.5)) {
    const KeyLine& k = b.keys[i % b.keys.size()];
    // Right after itself, or with another value, or at the end of its table.
    std::string copy = ls[k.line];
    if (r.chance(0.3)) copy = copy.substr(0, k.vb) + r.pick(kExtremes);
    ls.insert(ls.begin() + k.line + 1, copy);
    return {"duplicate", join_lines(ls),
            b.name + ": duplicate line " + std::to_string(k.line + 1) + " (" + k.path + ")"};
  }
  const Block& bl = b.blocks[i % b.blocks.size()];
  std::vector<std::string> blk(ls.begin() + bl.begin, ls.begin() + bl.end);
  const bool at_end = r.chance(0.5);
  ls.insert(at_end ? ls.end() : ls.begin() + bl.end, blk.begin(), blk.end());
  return {"duplicate", join_lines(ls),
          b.name + ": duplicate [" + bl.name + "] block of line " + std::to_string(bl.begin + 1) +
              (at_end ? " at the end" : " after itself")};
}

Mutant truncate(const Base& b, Rng& r, size_t) {
  const size_t n = r.below(b.text.size() + 1);
  return {"truncate", b.text.substr(0, n), b.name + ": cut at byte " + std::to_string(n)};
}

std::string random_byte_run(Rng& r, size_t n) {
  static const std::vector<std::string> special = {std::string(1, '\0'),
                                                   "\xFF",
                                                   "\xFE",
                                                   "\xC0",
                                                   "\xC1",
                                                   "\x80",
                                                   "\xBF",
                                                   "\xED\xA0\x80",
                                                   "\xF4\x90\x80\x80",
                                                   "\xF5",
                                                   "\xC0\xAF",
                                                   "\xE0\x80\xAF",
                                                   "\xEF\xBB\xBF",
                                                   "\n",
                                                   "\r",
                                                   "\t",
                                                   "\"",
                                                   "'",
                                                   "[",
                                                   "]",
                                                   "{",
                                                   "}",
                                                   "=",
                                                   ",",
                                                   ".",
                                                   "#",
                                                   "\\",
                                                   "\x7F",
                                                   "\x1B",
                                                   "\"\"\"",
                                                   "'''",
                                                   "[[",
                                                   "]]",
                                                   "\r\n",
                                                   "\xE2\x80\xA8",
                                                   "\xC3\xA9"};
  std::string s;
  for (size_t j = 0; j < n; ++j) {
    if (r.chance(0.4))
      s += r.pick(special);
    else
      s += static_cast<char>(r.below(256));
  }
  return s;
}

Mutant insert_bytes(const Base& b, Rng& r, size_t) {
  std::string t = b.text;
  const int times = 1 + static_cast<int>(r.below(3));
  std::string note = b.name + ": insert";
  for (int j = 0; j < times; ++j) {
    const size_t at = r.below(t.size() + 1);
    const std::string bytes = random_byte_run(r, 1 + r.below(8));
    t.insert(at, bytes);
    note += " " + show(bytes) + " at byte " + std::to_string(at) + ";";
  }
  return {"insert_bytes", t, note};
}

Mutant random_file(const Base& b, Rng& r, size_t i) {
  static const std::vector<std::string> tokens = {
      "[",        "]",         "[[", "]]",     "{",      "}",          "=",     ",",     ".",     "\n",
      " ",        "\"",        "'",  "#",      "solver", "dt",         "phase", "point", "cable", "name",
      "duration", "position",  "1",  "-1",     "1e5",    "nan",        "inf",   "true",  "\"a\"", "a",
      "b.c",      "[1, 2, 3]", "\\", "\"\"\"", "0x",     "1979-05-27", "+",     "_"};
  const size_t len = r.chance(0.1) ? 0 : 1 + r.below(r.chance(0.5) ? 64 : 3000);
  std::string t;
  const int mode = static_cast<int>(i % 5);
  if (mode == 0) {
    for (size_t j = 0; j < len; ++j) t += static_cast<char>(r.below(256));
  } else if (mode == 1) {
    t = random_byte_run(r, len);
  } else if (mode == 2) {
    for (size_t j = 0; j < len; ++j) t += static_cast<char>(0x20 + r.below(0x5F));
  } else if (mode == 3) {
    while (t.size() < len) t += r.pick(tokens);
  } else {
    // The base's lines, shuffled (and some dropped): plausible TOML in a random order.
    std::vector<std::string> ls = b.lines;
    for (size_t j = ls.size(); j > 1; --j) std::swap(ls[j - 1], ls[r.below(j)]);
    ls.resize(r.below(ls.size() + 1));
    t = join_lines(ls);
  }
  return {"random_file", t,
          b.name + ": random file, mode " + std::to_string(mode) + ", " + std::to_string(t.size()) + " bytes"};
}

// A key line of any base, put at a random line of this one.
Mutant transplant(const Base& b, Rng& r, size_t) {
  const Base& from = r.pick(bases());
  const KeyLine& k = r.pick(from.keys);
  std::vector<std::string> ls = b.lines;
  const size_t at = r.below(ls.size() + 1);
  ls.insert(ls.begin() + at, from.lines[k.line]);
  return {"transplant", join_lines(ls),
          b.name + ": line " + std::to_string(at + 1) + " := " + from.name + ":" + std::to_string(k.line + 1) + " (" +
              k.path + ")"};
}

// Several value mutations at once (interactions between otherwise valid values).
Mutant multi(const Base& b, Rng& r, size_t) {
  std::vector<std::string> ls = b.lines;
  const int times = 2 + static_cast<int>(r.below(3));
  std::string note = b.name + ":";
  for (int j = 0; j < times; ++j) {
    const KeyLine& k = r.pick(b.keys);
    const auto el = array_elements(k.value);
    std::string v = r.chance(0.8) ? r.pick(kExtremes) : r.pick(kWrongTypes);
    if (!el.empty() && r.chance(0.5)) {
      const auto [a, e] = el[r.below(el.size())];
      v = k.value.substr(0, a) + v + k.value.substr(e);
    }
    // Keys are on distinct lines and mutations keep the line count, so vb/ve still hold
    // unless the same line is hit twice: then rewrite the whole value.
    const std::string& l = ls[k.line];
    const size_t ve = value_end(l, k.vb);
    ls[k.line] = l.substr(0, k.vb) + v + l.substr(ve);
    note += " " + k.path + " -> " + v + ";";
  }
  return {"multi", join_lines(ls), note};
}

using OpFn = Mutant (*)(const Base&, Rng&, size_t);
struct OpInfo {
  const char* name;
  OpFn fn;
  int per_base;  // mutants per base scene
};
const OpInfo kOps[] = {
    {"delete_key", delete_key, 45},
    {"delete_block", delete_block, 25},
    {"wrong_type", wrong_type, 60},
    {"extreme", extreme, 80},
    {"bad_ref", bad_ref, 45},
    {"duplicate", duplicate, 35},
    {"truncate", truncate, 45},
    {"insert_bytes", insert_bytes, 50},
    {"random_file", random_file, 40},
    {"transplant", transplant, 30},
    {"multi", multi, 50},
};

// Every numeric key of a base (one element of an array, in turn) set to each of the most
// dangerous values: a systematic pass the random operators may miss.
const std::vector<std::string> kSweepValues = {"0", "-1", "1e-300", "1e308", "nan", "-inf", "9223372036854775807"};
std::vector<Mutant> sweep_mutants(const Base& b) {
  std::vector<Mutant> out;
  int n = 0;
  for (const KeyLine& k : b.keys) {
    if (k.value.empty() || k.value[0] == '"' || k.value == "true" || k.value == "false") continue;
    const auto el = array_elements(k.value);
    for (const std::string& x : kSweepValues) {
      std::string v = x;
      if (!el.empty()) {
        const auto [a, e] = el[static_cast<size_t>(n++) % el.size()];
        v = k.value.substr(0, a) + x + k.value.substr(e);
      }
      out.push_back({"extreme_sweep", with_value(b, k, v), note_of(b, k, v)});
    }
  }
  // The barrier scenes have hundreds of numeric keys: sweep an even, deterministic sample
  // of at most kSweepMax per base so the test stays within its time budget (the small
  // scenes are still swept whole).
  constexpr size_t kSweepMax = 300;
  if (out.size() > kSweepMax) {
    std::vector<Mutant> kept;
    for (size_t i = 0; i < kSweepMax; ++i) kept.push_back(std::move(out[i * out.size() / kSweepMax]));
    out = std::move(kept);
  }
  return out;
}

// Texts nested deeper than any real scene, in every form toml++ recurses on.
std::vector<Mutant> deep_mutants() {
  std::vector<Mutant> out;
  const auto rep = [](const std::string& s, int n) {
    std::string o;
    for (int i = 0; i < n; ++i) o += s;
    return o;
  };
  for (int d : {50, 99, 100, 101, 102, 200, 1000, 20000}) {
    const std::string D = std::to_string(d);
    const std::vector<std::pair<std::string, std::string>> forms = {
        {"arrays", "a = " + rep("[", d) + rep("]", d) + "\n"},
        {"open arrays", "a = " + rep("[", d) + "\n"},
        {"arrays over lines", "a = " + rep("[ # c\n", d) + rep("]\n", d)},
        {"inline tables", "a = " + rep("{ b = ", d) + "1" + rep(" }", d) + "\n"},
        {"open inline tables", "a = " + rep("{b=", d) + "\n"},
        {"mixed", "a = " + rep("[{ b = ", d / 2) + "1" + rep("}]", d / 2) + "\n"},
        {"dotted key", rep("a.", d) + "a = 1\n"},
        {"dotted keys in inline tables", "a = " + rep("{ b.c.d = ", d / 3) + "1" + rep("}", d / 3) + "\n"},
        {"header", "[" + rep("a.", d) + "a]\nx = 1\n"},
        {"array of tables header", "[[" + rep("a.", d) + "a]]\nx = 1\n"},
        {"header then arrays",
         "[" + rep("t.", d / 2) + "t]\n" + rep("k.", d / 4) + "k = " + rep("[", d / 4) + rep("]", d / 4) + "\n"},
        {"strings in arrays", "a = " + rep("[\"]\", '[', \"\"\"[\n]\"\"\", ", d) + rep("]", d) + "\n"},
        {"after a valid scene", bases().front().text + "\n[solver2]\nx = " + rep("[", d) + rep("]", d) + "\n"},
    };
    for (const auto& [name, text] : forms) out.push_back({"deep", text, "depth " + D + ": " + name});
  }
  return out;
}

// ------------------------------------------------------------------ checking one mutant

// A message line is clean when it starts with "mutant.toml: ", "mutant.toml:L:C: " or
// "--set ", says something after that prefix and holds no control characters.
bool line_ok(const std::string& l, size_t n_lines, std::string& why) {
  for (unsigned char c : l)
    if (c < 0x20 || c == 0x7F) {
      why = "control character in the message";
      return false;
    }
  if (l.rfind("--set ", 0) == 0) {
    // "--set ASSIGNMENT: why" or "--set KEY: key: why": the assignment is the user's text.
    if (l.find(": ", 6) != std::string::npos) return true;
    why = "no ': ' after the override";
    return false;
  }
  if (l.rfind(kFile, 0) != 0) {
    why = "line does not start with the file name";
    return false;
  }
  size_t p = kFile.size();
  if (p + 1 < l.size() && l[p] == ':' && std::isdigit(static_cast<unsigned char>(l[p + 1]))) {
    size_t q = p + 1, line = 0, col = 0;
    while (q < l.size() && std::isdigit(static_cast<unsigned char>(l[q]))) line = line * 10 + (l[q++] - '0');
    if (q + 1 >= l.size() || l[q] != ':' || !std::isdigit(static_cast<unsigned char>(l[q + 1]))) {
      why = "malformed file:line:col";
      return false;
    }
    ++q;
    while (q < l.size() && std::isdigit(static_cast<unsigned char>(l[q]))) col = col * 10 + (l[q++] - '0');
    if (line < 1 || line > n_lines + 1 || col < 1) {
      why = "position outside the file";
      return false;
    }
    p = q;
  }
  if (l.compare(p, 2, ": ") != 0) {
    why = "no ': ' after the file name";
    return false;
  }
  p += 2;
  if (p >= l.size() || l[p] == ' ') {
    why = "nothing after the position";
    return false;
  }
  return true;
}

// A message without its quoted names and numbers: "node '*' has no mass: give th...".
std::string kind_of(const std::string& msg) {
  std::string k;
  bool in_q = false;
  for (char c : msg) {
    if (c == '\'') {
      if (!in_q) k += "'*'";
      in_q = !in_q;
    } else if (!in_q) {
      k += std::isdigit(static_cast<unsigned char>(c)) ? '#' : c;
    }
    if (k.size() >= 70) break;
  }
  return k;
}

// The capped message list ends with "... N more errors": a count, not a message.
bool is_more_line(const std::string& l) {
  static const std::regex re(R"(^\.\.\. [0-9]+ more errors?$)");
  return std::regex_match(l, re);
}

enum Outcome { kRan, kStopped, kUnstable, kSceneError, kFailed, kOutcomeCount };

struct Case {
  Mutant mu;
  std::vector<std::string> sets;  // --set overrides applied after parsing
};

struct Result {
  int out = kFailed;
  double secs = 0, build_secs = 0;  // all of it, and parse + overrides + build
  std::string complaint, detail;    // why it failed, and the message or state
  std::vector<std::string> kinds;   // SceneError lines without names and numbers ("@ ": has line:col)
};

// Tries one case: parse, overrides, build, run (200 steps, no files). Pure: no gtest.
Result evaluate(const Case& c) {
  const Mutant& mu = c.mu;
  Result res;
  const auto t0 = Clock::now();
  const double cpu0 = cpu_seconds();
  const size_t n_lines = static_cast<size_t>(std::count(mu.text.begin(), mu.text.end(), '\n')) + 1;
  double size_factor = 1;  // budget multiplier for big models
  try {
    SceneDoc doc = SceneDoc::parse(mu.text, kFile);
    for (const std::string& s : c.sets) doc.apply_override(s);
    const Model m = build_model(doc);
    res.build_secs = std::chrono::duration<double>(Clock::now() - t0).count();
    size_factor = std::max(1.0, (m.nodes.size() + m.bars.size()) / kBudgetElements);
    RunOptions o;
    o.max_steps = std::max<int64_t>(10, static_cast<int64_t>(kMaxSteps / size_factor));
    const RunResult r = run(m, o);
    if (r.unstable) {
      static const std::regex time_re(R"(t = [-+0-9.einf]+ s)");
      res.detail = r.message;
      if (r.message.empty() || !std::regex_search(r.message, time_re))
        res.complaint = "unstable run without a time in its message";
      else
        res.out = kUnstable;
    } else if (r.completed) {
      // Every dynamic phase ran its whole duration (equilibrium ones may end early).
      res.out = kRan;
      const auto& ph = r.summary["phases"];
      for (size_t k = 0; k < m.phases.size() && k < ph.size(); ++k) {
        if (m.phases[k].type != PhaseType::kDynamic) continue;
        const double ran = ph[k]["t_end"].get<double>() - ph[k]["t_start"].get<double>();
        const double want = m.phases[k].duration;
        // A phase shorter than dt still takes one step.
        const double tol = 0.5 * m.dt * (1 + 1e-9) + 1e-12 * want;
        if (!(std::abs(ran - std::max(want, m.dt)) <= tol || std::abs(ran - want) <= tol)) {
          res.out = kFailed;
          res.complaint = "completed run did not simulate its phase's duration";
          char buf[256];
          std::snprintf(buf, sizeof buf, "phase '%s': duration %.17g s, simulated %.17g s, dt %.17g s, %lld steps",
                        m.phases[k].name.c_str(), want, ran, m.dt,
                        static_cast<long long>(ph[k]["steps"].get<int64_t>()));
          res.detail = buf;
          break;
        }
      }
    } else {
      res.out = kStopped;
      if (r.message.empty()) {
        res.out = kFailed;
        res.complaint = "run stopped early without a message";
      }
    }
  } catch (const SceneError& e) {
    res.out = kSceneError;
    const std::string what = e.what();
    res.detail = what;
    if (what.empty() || e.messages.empty()) {
      res.out = kFailed;
      res.complaint = "empty SceneError";
    }
    for (const std::string& msg : e.messages)
      if (msg.find('\n') != std::string::npos && res.out != kFailed) {
        res.out = kFailed;
        res.complaint = "message holds a line break: " + show(msg.substr(0, 120));
      }
    // what() is a C string: a NUL inside a message cuts it (and everything after it).
    std::string joined;
    for (const std::string& msg : e.messages) joined += (joined.empty() ? "" : "\n") + msg;
    res.detail = joined;
    if (res.out != kFailed && joined != what) {
      res.out = kFailed;
      res.complaint = "what() differs from the messages (cut by a NUL?): " + show(joined, 120);
    }
    const auto lines = split_lines(joined);
    for (size_t i = 0; i < lines.size() && res.out != kFailed; ++i) {
      std::string why;
      if (i + 1 == lines.size() && i > 0 && is_more_line(lines[i])) continue;
      if (!line_ok(lines[i], n_lines, why)) {
        res.out = kFailed;
        res.complaint = why + ": " + show(lines[i].substr(0, 120));
      } else if (lines[i].rfind(kFile + ": ", 0) == 0) {
        res.kinds.push_back("  " + kind_of(lines[i].substr(kFile.size() + 2)));
      } else if (lines[i].rfind(kFile + ":", 0) == 0) {
        const size_t p = lines[i].find(": ");
        res.kinds.push_back("@ " + kind_of(lines[i].substr(p + 2)));
      } else {
        res.kinds.push_back("--set " + kind_of(lines[i].substr(6)));
      }
    }
  } catch (const std::exception& e) {
    res.complaint = std::string("exception other than SceneError: ") + typeid(e).name() + ": " + e.what();
  } catch (...) {
    res.complaint = "unknown exception";
  }
  res.secs = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = cpu_seconds() - cpu0;
  if (res.out != kFailed && cpu > kMutantBudgetS * size_factor) {
    res.out = kFailed;
    res.complaint = "slower than the per-mutant budget (2 s of CPU per 100,000 nodes and bars)";
    res.detail = std::to_string(cpu) + " s CPU (" + std::to_string(res.secs) + " s wall), of which build " +
                 std::to_string(res.build_secs) + " s wall";
  }
  return res;
}

// ------------------------------------------------------------------ isolation

// Cases run in a forked child, in order, each result sent back through a pipe. When the
// child dies (crash) or a case takes longer than kWatchdogS (hang), that case is recorded
// as failed and a new child goes on with the next one: one bug does not hide the others.
void put(std::string& buf, const void* p, size_t n) { buf.append(static_cast<const char*>(p), n); }
void put_str(std::string& buf, const std::string& s) {
  const uint32_t n = static_cast<uint32_t>(s.size());
  put(buf, &n, sizeof n);
  buf += s;
}

bool read_exact(int fd, void* p, size_t n) {
  char* c = static_cast<char*>(p);
  while (n > 0) {
    const ssize_t r = ::read(fd, c, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    c += r;
    n -= static_cast<size_t>(r);
  }
  return true;
}
bool get_str(int fd, std::string& s) {
  uint32_t n = 0;
  if (!read_exact(fd, &n, sizeof n)) return false;
  s.resize(n);
  return n == 0 || read_exact(fd, s.data(), n);
}

bool write_all(int fd, const std::string& s) {
  const char* p = s.data();
  size_t n = s.size();
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

// In the child: a fatal signal sends a crash record (signal and the innermost frames as
// offsets into their binaries, for addr2line) for the case being tried, then dies.
constexpr int32_t kCrashRecord = -1;
int g_child_fd = -1;
uint64_t g_child_case = 0;
std::vector<char> g_alt_stack;

extern "C" void on_child_signal(int sig) {
  void* pcs[8];
  const int n = ::backtrace(pcs, 8);
  char text[512];
  size_t len = static_cast<size_t>(std::snprintf(text, sizeof text, "CRASH: %s at", strsignal(sig)));
  // Frames 0..1 are this handler and the signal trampoline.
  for (int i = 2; i < n && i < 7 && len < sizeof text - 64; ++i) {
    Dl_info info{};
    const bool ok = ::dladdr(pcs[i], &info) && info.dli_fname;
    const uintptr_t off = reinterpret_cast<uintptr_t>(pcs[i]) - (ok ? reinterpret_cast<uintptr_t>(info.dli_fbase) : 0);
    const char* base = ok ? std::strrchr(info.dli_fname, '/') : nullptr;
    len += static_cast<size_t>(
        std::snprintf(text + len, sizeof text - len, " %s+0x%zx", base ? base + 1 : "?", static_cast<size_t>(off)));
  }
  std::string buf;  // allocation in a handler: acceptable, the process is about to die anyway
  const int32_t out = kCrashRecord;
  put(buf, &g_child_case, sizeof g_child_case);
  put(buf, &out, sizeof out);
  put_str(buf, std::string(text, std::min(len, sizeof text - 1)));
  (void)write_all(g_child_fd, buf);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

[[noreturn]] void child_loop(const std::vector<Case>& cases, size_t from, int fd) {
  struct rlimit no_core {
    0, 0
  };
  ::setrlimit(RLIMIT_CORE, &no_core);
  g_child_fd = fd;
  g_alt_stack.resize(1 << 16);  // so that a stack overflow is reported too
  stack_t ss{};
  ss.ss_sp = g_alt_stack.data();
  ss.ss_size = g_alt_stack.size();
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = on_child_signal;
  sa.sa_flags = SA_ONSTACK | SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::sigaction(sig, &sa, nullptr);
  void* warm[2];
  (void)::backtrace(warm, 2);  // loads libgcc now, not inside the handler
  for (size_t i = from; i < cases.size(); ++i) {
    g_child_case = i;
    const Result r = evaluate(cases[i]);
    std::string buf;
    const uint64_t idx = i;
    const int32_t out = r.out;
    put(buf, &idx, sizeof idx);
    put(buf, &out, sizeof out);
    put(buf, &r.secs, sizeof r.secs);
    put(buf, &r.build_secs, sizeof r.build_secs);
    put_str(buf, r.complaint);
    put_str(buf, r.detail);
    const uint32_t nf = static_cast<uint32_t>(r.kinds.size());
    put(buf, &nf, sizeof nf);
    for (const auto& s : r.kinds) put_str(buf, s);
    if (!write_all(fd, buf)) std::_Exit(3);
  }
  std::_Exit(0);
}

std::vector<Result> evaluate_all(const std::vector<Case>& cases) {
  std::vector<Result> res(cases.size());
  size_t next = 0;
  while (next < cases.size()) {
    int fds[2];
    if (::pipe(fds) != 0) {
      ADD_FAILURE() << "pipe: " << std::strerror(errno);
      return res;
    }
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      ADD_FAILURE() << "fork: " << std::strerror(errno);
      return res;
    }
    if (pid == 0) {
      ::close(fds[0]);
      child_loop(cases, next, fds[1]);
    }
    ::close(fds[1]);
    bool hung = false, crashed = false;
    for (;;) {
      pollfd pf{fds[0], POLLIN, 0};
      const int pr = ::poll(&pf, 1, static_cast<int>(kWatchdogS * 1000));
      if (pr < 0 && errno == EINTR) continue;
      if (pr == 0) {
        hung = true;
        ::kill(pid, SIGKILL);
        break;
      }
      uint64_t idx = 0;
      int32_t out = 0;
      Result r;
      if (!read_exact(fds[0], &idx, sizeof idx)) break;  // the child ended (or died)
      if (!read_exact(fds[0], &out, sizeof out)) break;
      if (out == kCrashRecord) {
        if (get_str(fds[0], r.complaint) && idx == next) {
          r.out = kFailed;
          res[idx] = std::move(r);
          crashed = true;
          ++next;
        }
        break;
      }
      bool ok = read_exact(fds[0], &r.secs, sizeof r.secs) && read_exact(fds[0], &r.build_secs, sizeof r.build_secs) &&
                get_str(fds[0], r.complaint) && get_str(fds[0], r.detail);
      uint32_t nf = 0;
      ok = ok && read_exact(fds[0], &nf, sizeof nf);
      for (uint32_t k = 0; ok && k < nf; ++k) {
        r.kinds.emplace_back();
        ok = get_str(fds[0], r.kinds.back());
      }
      if (!ok || idx != next) break;
      r.out = out;
      res[idx] = std::move(r);
      ++next;
    }
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (next >= cases.size()) break;
    if (crashed) continue;  // reported by the child's handler
    Result& r = res[next];
    r.out = kFailed;
    if (hung) {
      r.complaint = "HANG: no result within " + std::to_string(static_cast<int>(kWatchdogS)) + " s";
    } else if (WIFSIGNALED(status)) {
      r.complaint = std::string("CRASH: ") + strsignal(WTERMSIG(status));
    } else {
      r.complaint = "CRASH: the process exited with status " + std::to_string(WEXITSTATUS(status));
    }
    r.secs = hung ? kWatchdogS : 0;
    ++next;
  }
  return res;
}

// ------------------------------------------------------------------ aggregation

struct Stats {
  int count[kOutcomeCount] = {};
  double seconds = 0, slowest = 0;
  std::string slowest_note;
  int total() const {
    int n = 0;
    for (int c : count) n += c;
    return n;
  }
  void add(const Result& r, const std::string& label) {
    ++count[r.out];
    seconds += r.secs;
    if (r.secs > slowest) {
      slowest = r.secs;
      slowest_note = label;
    }
  }
};

// Failures grouped by a signature (the complaint with numbers and quoted text removed),
// so that one bug hit by 300 mutants is reported once, with a few examples.
struct Failures {
  struct Group {
    int count = 0;
    std::vector<std::string> examples;
  };
  std::map<std::string, Group> groups;
  void add(const Case& c, const Result& r) {
    std::string sig;
    bool in_q = false;
    // Crashes are told apart by where they happened: keep their offsets.
    if (r.complaint.rfind("CRASH", 0) == 0) {
      sig = c.mu.op + ": " + r.complaint;
    } else {
      for (char ch : (c.mu.op + ": " + r.complaint).substr(0, 160)) {
        if (ch == '\'' || ch == '"') {
          in_q = !in_q;
          sig += ch;
        } else if (!in_q) {
          sig += std::isdigit(static_cast<unsigned char>(ch)) ? '#' : ch;
        }
      }
    }
    Group& g = groups[sig];
    ++g.count;
    if (g.examples.size() >= 3) return;
    std::string d = c.mu.op + ": " + c.mu.note + "\n";
    for (const auto& s : c.sets) d += "  --set " + show(s, 200) + "\n";
    const size_t nl = static_cast<size_t>(std::count(c.mu.text.begin(), c.mu.text.end(), '\n')) + 1;
    d += "message/detail: " + show(r.detail, 1500) + "\n--- mutant (" + std::to_string(c.mu.text.size()) + " bytes, " +
         std::to_string(nl) + " lines) ---\n" + show(c.mu.text) + "\n--- end ---";
    g.examples.push_back(d);
  }
  int total() const {
    int n = 0;
    for (const auto& [s, g] : groups) n += g.count;
    return n;
  }
  void report() const {
    char self[4096] = {};
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    for (const auto& [sig, g] : groups) {
      std::string ex;
      for (const auto& e : g.examples) ex += "\n" + e + "\n";
      if (sig.find("CRASH") != std::string::npos && n > 0)
        ex += "(frames: addr2line -f -C -i -e " + std::string(self) + " 0x...)\n";
      ADD_FAILURE() << g.count << " mutant(s): " << sig << "\n" << ex;
    }
  }
};

// With NETFALL_FUZZ_DUMP=DIR, every failing case is written to DIR/<op>_<index>.toml
// (and its overrides, one a line, to .toml.set) for SceneFuzz.ReproduceOne and gdb.
void dump_failures(const std::vector<Case>& cases, const std::vector<Result>& res) {
  const char* dir = std::getenv("NETFALL_FUZZ_DUMP");
  if (!dir || !*dir) return;
  fs::create_directories(dir);
  for (size_t i = 0; i < cases.size(); ++i) {
    if (res[i].out != kFailed) continue;
    const fs::path p = fs::path(dir) / (cases[i].mu.op + "_" + std::to_string(i) + ".toml");
    write_file(p, cases[i].mu.text);
    if (!cases[i].sets.empty()) {
      std::string sets;
      for (const auto& s : cases[i].sets) sets += s + "\n";
      write_file(p.string() + ".set", sets);
    }
    write_file(p.string() + ".why", cases[i].mu.note + "\n" + res[i].complaint + "\n" + res[i].detail + "\n");
  }
}

std::string stats_line(const std::string& name, const Stats& s) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%-13s %5d mutants: %4d completed, %4d stopped at max_steps, %4d unstable, %5d SceneError, %4d FAILED; "
                "%6.2f s (slowest %.3f s)",
                name.c_str(), s.total(), s.count[kRan], s.count[kStopped], s.count[kUnstable], s.count[kSceneError],
                s.count[kFailed], s.seconds, s.slowest);
  return buf;
}

// ------------------------------------------------------------------ the fuzz tests

TEST(SceneFuzz, BaseScenesRun) {
  ASSERT_GE(bases().size(), 4u);
  for (const Base& b : bases()) {
    SCOPED_TRACE(b.name);
    EXPECT_GE(b.keys.size(), 5u);
    EXPECT_GE(b.blocks.size(), 2u);
    SceneDoc doc = SceneDoc::parse(b.text, kFile);
    const Model m = build_model(doc);
    RunOptions o;
    o.max_steps = kMaxSteps;
    const RunResult r = run(m, o);
    EXPECT_FALSE(r.unstable) << r.message;
  }
}

TEST(SceneFuzz, MutantsRunOrFailCleanly) {
  Rng rng(20240611u);
  std::vector<Case> cases;
  for (const OpInfo& op : kOps)
    for (const Base& b : bases())
      for (int i = 0; i < op.per_base; ++i) cases.push_back({op.fn(b, rng, static_cast<size_t>(i)), {}});
  for (const Base& b : bases())
    for (Mutant& mu : sweep_mutants(b)) cases.push_back({std::move(mu), {}});
  for (Mutant& mu : deep_mutants()) cases.push_back({std::move(mu), {}});

  const auto t0 = Clock::now();
  const std::vector<Result> res = evaluate_all(cases);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();

  std::map<std::string, Stats> per_op;
  std::map<std::string, int> kinds;
  Stats all;
  Failures fails;
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string label = cases[i].mu.op + ": " + cases[i].mu.note;
    per_op[cases[i].mu.op].add(res[i], label);
    all.add(res[i], label);
    for (const auto& k : res[i].kinds) ++kinds[k];
    if (res[i].out == kFailed) fails.add(cases[i], res[i]);
  }
  std::string summary = "scene mutants (" + std::to_string(bases().size()) + " base scenes):\n";
  for (const auto& [name, st] : per_op) summary += "  " + stats_line(name, st) + "\n";
  summary += "  " + stats_line("TOTAL", all) + "\n  wall " + std::to_string(wall) +
             " s; slowest: " + show(all.slowest_note, 300) + "\n  SceneError lines without line:column, by kind" +
             " (NETFALL_FUZZ_KINDS=1: every kind):\n";
  const bool every = std::getenv("NETFALL_FUZZ_KINDS") != nullptr;
  for (const auto& [kind, n] : kinds)
    if (every || kind.rfind("  ", 0) == 0) summary += "    " + std::to_string(n) + "x " + show(kind, 72) + "\n";
  std::printf("%s", summary.c_str());
  std::fflush(stdout);

  EXPECT_GE(all.total(), 2000);
  EXPECT_EQ(all.total(), static_cast<int>(cases.size()));
  for (const auto& [name, st] : per_op) EXPECT_GE(st.total(), 50) << name;
  EXPECT_GT(all.count[kRan] + all.count[kStopped] + all.count[kUnstable], 100) << "mutants hardly ever ran";
  EXPECT_GT(all.count[kSceneError], 1000);
  EXPECT_LT(wall, 60.0);
  dump_failures(cases, res);
  fails.report();
  EXPECT_EQ(fails.total(), 0);
}

// NETFALL_FUZZ_ONE=FILE [FILE.set]: one case, in this process (for gdb); skipped otherwise.
TEST(SceneFuzz, ReproduceOne) {
  const char* one = std::getenv("NETFALL_FUZZ_ONE");
  if (!one || !*one) GTEST_SKIP() << "set NETFALL_FUZZ_ONE=mutant.toml to try one mutant";
  Case c{{"one", read_file(one), one}, {}};
  if (fs::exists(std::string(one) + ".set"))
    for (const auto& l : split_lines(read_file(std::string(one) + ".set")))
      if (!l.empty()) c.sets.push_back(l);
  const Result r = evaluate(c);
  std::printf("outcome %d (%s), %.3f s (build %.3f s)\n%s\n%s\n", r.out, r.out == kFailed ? "FAILED" : "clean", r.secs,
              r.build_secs, r.complaint.c_str(), show(r.detail, 4000).c_str());
  EXPECT_NE(r.out, kFailed) << r.complaint;
}

// --set with random key paths and values, on every base scene.
TEST(SceneFuzz, OverridesRunOrFailCleanly) {
  Rng rng(777u);
  const std::vector<std::string> junk_paths = {"solver.nope",
                                               "phase.7.duration",
                                               "phase.x",
                                               "phase.-1.name",
                                               "phase.99999999999.name",
                                               "phase.0.name.0",
                                               "solver.dt.x",
                                               "meta.name.inner",
                                               "",
                                               ".",
                                               "a..b",
                                               "solver.",
                                               ".dt",
                                               "point.0",
                                               "cable.0.points.5",
                                               "cable.0.points.0",
                                               "cable.0.points.1.x",
                                               "boulder.0.position.2",
                                               "boulder.0.position.3",
                                               "sensor.0.segment",
                                               "new.table.deep.key",
                                               "\"quoted\".key",
                                               "sol ver.dt",
                                               "solver. dt",
                                               "\xff\xfe",
                                               "phase.0",
                                               "phase",
                                               "solver",
                                               "contact",
                                               "ground.stiffness",
                                               "effects.gravity",
                                               "effects.unknown",
                                               "cable_grid.0.cells_u",
                                               "anchor.0.release_force",
                                               std::string(500, 'k'),
                                               "a.b.c.d.e.f.g.h.i.j.k.l.m.n.o.p.q.r.s.t.u.v.w.x.y.z"};
  std::vector<std::string> values = kExtremes;
  values.insert(values.end(), kWrongTypes.begin(), kWrongTypes.end());
  for (const char* s :
       {"bare word", "\"unterminated", "[1,", "{", "a = 1", "1 2", "\xff", "\xc3", "", "=", "==", "[[1]]",
        "{x=1, y=[1,{z=2}]}", "\"a\\nb\"", "\"\\u0000\"", "\"\\u001b[2J\"", "1e-5 # comment", "[1.0, 2.0, 3.0]",
        "\"nowhere\"", "\"left\"", "\"equilibrium\"", "\"etag\"", "equilibrium", "etag",
        // plausible values, so a share of the overrides still runs
        "0.5", "1", "1.0", "2.0", "0.01", "0.2", "true", "false", "100.0"})
    values.push_back(s);
  std::vector<Case> cases;
  for (int i = 0; i < 500; ++i) {
    const Base& b = bases()[static_cast<size_t>(i) % bases().size()];
    Case c{{"override", b.text, b.name}, {}};
    const int k = 1 + static_cast<int>(rng.below(3));
    // A third of the cases: one plausible value on a real key, so a share still runs.
    if (i % 3 == 0) {
      static const std::vector<std::string> plausible = {"0.5", "1", "1.0", "2.0", "0.01", "0.2", "true", "100.0"};
      c.sets.push_back(rng.pick(b.paths) + "=" + rng.pick(plausible));
      for (const auto& s : c.sets) c.mu.note += " --set " + show(s, 80);
      cases.push_back(std::move(c));
      continue;
    }
    for (int j = 0; j < k; ++j) {
      const std::string path = rng.chance(0.65) ? rng.pick(b.paths) : rng.pick(junk_paths);
      const std::string value = rng.pick(values);
      switch (rng.below(8)) {
        case 0:
          c.sets.push_back(path + " = " + value);
          break;
        case 1:
          c.sets.push_back(path);
          break;  // no '='
        case 2:
          c.sets.push_back("=" + value);
          break;
        default:
          c.sets.push_back(path + "=" + value);
      }
    }
    for (const auto& s : c.sets) c.mu.note += " --set " + show(s, 80);
    cases.push_back(std::move(c));
  }
  const std::vector<Result> res = evaluate_all(cases);
  Stats st;
  Failures fails;
  for (size_t i = 0; i < cases.size(); ++i) {
    st.add(res[i], cases[i].mu.note);
    if (res[i].out == kFailed) fails.add(cases[i], res[i]);
  }
  std::printf("  %s\n", stats_line("override", st).c_str());
  dump_failures(cases, res);
  EXPECT_GE(st.total(), 300);
  EXPECT_GT(st.count[kSceneError], 100);
  EXPECT_GT(st.count[kRan] + st.count[kStopped] + st.count[kUnstable], 30);
  fails.report();
  EXPECT_EQ(fails.total(), 0);
}

// ------------------------------------------------------------------ named error classes

// The one SceneError of building `text` (with overrides); "" when it builds.
std::vector<std::string> errors_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    SceneDoc doc = SceneDoc::parse(text, kFile);
    for (const auto& s : sets) doc.apply_override(s);
    (void)build_model(doc);
  } catch (const SceneError& e) {
    return e.messages;
  }
  return {};
}

// 1-based line and the columns of the key and of its value on the first line holding
// `marker` (a "key = value" text).
struct Where {
  int line = 0, key_col = 0, value_col = 0;
};
Where where_of(const std::string& text, const std::string& marker) {
  Where w;
  const auto ls = split_lines(text);
  for (size_t i = 0; i < ls.size(); ++i) {
    const size_t p = ls[i].find(marker);
    if (p == std::string::npos) continue;
    w.line = static_cast<int>(i) + 1;
    // Column of the marker (the key), and of what follows its '=' (the value).
    w.key_col = static_cast<int>(p) + 1;
    const size_t eq = ls[i].find('=', p);
    size_t v = eq == std::string::npos ? p : eq + 1;
    while (v < ls[i].size() && ls[i][v] == ' ') ++v;
    w.value_col = static_cast<int>(v) + 1;
    return w;
  }
  ADD_FAILURE() << "marker not found: " << marker;
  return w;
}

// Expects a message naming mutant.toml at the line of `marker` (column of the key or of
// its value), then `key`, containing every piece; and it must be the first message (the
// others may only follow from it, e.g. a sensor on a cable that could not be built).
void expect_error(const std::string& text, const std::string& marker, const std::string& key,
                  const std::vector<std::string>& pieces, const std::vector<std::string>& sets = {}) {
  const auto msgs = errors_of(text, sets);
  ASSERT_FALSE(msgs.empty()) << "no error for " << key;
  const std::string& m = msgs[0];
  const Where w = where_of(text, marker);
  const std::string at_key = kFile + ":" + std::to_string(w.line) + ":" + std::to_string(w.key_col) + ": " + key + ": ";
  const std::string at_val =
      kFile + ":" + std::to_string(w.line) + ":" + std::to_string(w.value_col) + ": " + key + ": ";
  EXPECT_TRUE(m.rfind(at_key, 0) == 0 || m.rfind(at_val, 0) == 0)
      << "message: " << m << "\nexpected it to start with: " << at_key << "\n   or with: " << at_val
      << "\nall messages:\n"
      << join_lines(msgs);
  for (const auto& p : pieces) EXPECT_NE(m.find(p), std::string::npos) << "message: " << m << "\nlacks: " << p;
  static const std::regex re(R"(^mutant\.toml:\d+:\d+: \S)");
  EXPECT_TRUE(std::regex_search(m, re)) << m;
  const size_t n_lines = split_lines(text).size();
  for (const auto& x : msgs) {
    std::string why;
    EXPECT_TRUE(line_ok(x, n_lines, why)) << why << ": " << x;
  }
}

// A small valid scene the named-error tests edit one line of.
const std::string kSmall = R"([solver]
dt = 1e-5
gravity = [0.0, 0.0, -9.81]

[[point]]
name = "a"
position = [0.0, 0.0, 0.0]

[[point]]
name = "b"
position = [2.0, 0.0, 0.0]
mass = 3.0

[[anchor]]
point = "a"

[[cable]]
name = "rope"
points = ["a", "b"]
segments = 4
diameter = 0.01

[[boulder]]
name = "ball"
radius = 0.2
mass = 50.0
position = [1.0, 0.0, 1.0]

[contact]
friction = 0.5

[[sensor]]
name = "top"
cable = "rope"
segment = 0

[[phase]]
name = "swing"
duration = 0.01
)";

std::string edit(const std::string& text, const std::string& from, const std::string& to) {
  const size_t p = text.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p == std::string::npos) return text;
  return text.substr(0, p) + to + text.substr(p + from.size());
}

TEST(SceneErrors, SmallSceneIsValid) { EXPECT_TRUE(errors_of(kSmall).empty()) << join_lines(errors_of(kSmall)); }

TEST(SceneErrors, NegativeMass) {
  expect_error(edit(kSmall, "mass = 3.0", "mass = -3.0"), "mass = -3.0", "point[1].mass",
               {"expected a number >= 0", "got -3"});
  expect_error(edit(kSmall, "mass = 50.0", "mass = -50.0"), "mass = -50.0", "boulder[0].mass",
               {"expected a number > 0", "got -50"});
  expect_error(edit(kSmall, "mass = 50.0", "mass = 0"), "mass = 0", "boulder[0].mass",
               {"expected a number > 0", "got 0"});
}

// Values no scene can mean are refused at their key, before they blow a run up: a block at
// 1e308 m/s, a contact stiffness of 1e308 N/m, a mass of 1e300 kg.
TEST(SceneErrors, ValuesBeyondWhatASceneCanMean) {
  expect_error(edit(kSmall, "position = [1.0, 0.0, 1.0]", "position = [1.0, 0.0, 1.0]\nvelocity = [1e308, 0.0, 0.0]"),
               "1e308, 0.0", "boulder[0].velocity[0]", {"expected a number in [-1000, 1000]", "got 1e+308"});
  expect_error(edit(kSmall, "friction = 0.5", "friction = 0.5\nstiffness = 1e308"), "stiffness = 1e308",
               "contact.stiffness", {"expected a number in (0, 1e+12]", "got 1e+308"});
  expect_error(edit(kSmall, "mass = 3.0", "mass = 1e300"), "mass = 1e300", "point[1].mass",
               {"magnitude at most 1e15", "got 1e+300"});
}

// One bad value gives one error: the tables that refer to what it broke (a sensor on the
// boulder, the impact that launches it, a sensor on the cable) do not add "unknown ..." and
// "unknown key" messages of their own.
TEST(SceneErrors, OneBadValueGivesOneError) {
  const std::string launch = kSmall +
                             "\n[[sensor]]\nname = \"on_ball\"\nboulder = \"ball\"\n"
                             "[[phase]]\nname = \"hit\"\ntype = \"impact\"\nboulder = \"ball\"\nduration = 0.01\n"
                             "target = [1.0, 0.0, 0.0]\ndirection = [0.0, 0.0, -1.0]\nspeed = 5.0\n";
  ASSERT_TRUE(errors_of(launch).empty()) << join_lines(errors_of(launch));
  const auto a = errors_of(edit(launch, "mass = 50.0", "mass = -50.0"));
  ASSERT_EQ(a.size(), 1u) << join_lines(a);
  EXPECT_NE(a[0].find("boulder[0].mass: expected a number > 0"), std::string::npos) << a[0];
  const auto b = errors_of(edit(launch, "diameter = 0.01", "diameter = -0.01"));
  ASSERT_EQ(b.size(), 1u) << join_lines(b);
  EXPECT_NE(b[0].find("cable[0].diameter"), std::string::npos) << b[0];
  // A grid that fails takes its border anchors with it: a sensor on one adds no error.
  const auto g = errors_of(read_file(std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/cable_net.toml"),
                           {"cable_grid.0.cells_u=2000"});
  ASSERT_EQ(g.size(), 1u) << join_lines(g);
  EXPECT_NE(g[0].find("cells_u: expected an integer in [1, 1998]"), std::string::npos) << g[0];
  // A name that is simply wrong is still an error, once.
  const auto c = errors_of(edit(launch, "boulder = \"ball\"\nduration", "boulder = \"bal\"\nduration"));
  ASSERT_EQ(c.size(), 1u) << join_lines(c);
  EXPECT_NE(c[0].find("unknown boulder \"bal\""), std::string::npos) << c[0];
}

TEST(SceneErrors, ZeroLengthCableSpan) {
  const std::string t = edit(kSmall, "position = [2.0, 0.0, 0.0]", "position = [0.0, 0.0, 0.0]");
  expect_error(t, "points = [", "cable[0].points", {"span \"a\" -> \"b\"", "zero length", "coincide"});
}

TEST(SceneErrors, TimeStepNotPositive) {
  expect_error(edit(kSmall, "dt = 1e-5", "dt = 0"), "dt = 0", "solver.dt", {"expected a number in (0, 1]", "got 0"});
  expect_error(edit(kSmall, "dt = 1e-5", "dt = -1e-5"), "dt = -1e-5", "solver.dt",
               {"expected a number in (0, 1]", "got -1e-05"});
  expect_error(edit(kSmall, "dt = 1e-5", "dt = nan"), "dt = nan", "solver.dt",
               {"expected a number in (0, 1]", "got nan"});
}

TEST(SceneErrors, NegativeFriction) {
  expect_error(edit(kSmall, "friction = 0.5", "friction = -0.5"), "friction = -0.5", "contact.friction",
               {"expected a number >= 0", "got -0.5"});
  expect_error(kSmall + "\n[ground]\nfriction = -1\n", "friction = -1", "ground.friction",
               {"expected a number >= 0", "got -1"});
}

TEST(SceneErrors, UndefinedReference) {
  expect_error(edit(kSmall, "point = \"a\"", "point = \"nowhere\""), "point = \"nowhere\"", "anchor[0].point",
               {"unknown point", "\"nowhere\""});
  expect_error(edit(kSmall, "points = [\"a\", \"b\"]", "points = [\"a\", \"nowhere\"]"), "points = [",
               "cable[0].points", {"unknown point", "\"nowhere\""});
  expect_error(edit(kSmall, "cable = \"rope\"", "cable = \"nope\""), "cable = \"nope\"", "sensor[0].cable",
               {"unknown cable \"nope\""});
  expect_error(edit(kSmall, "cable = \"rope\"\nsegment = 0", "anchor = \"nope\""), "anchor = \"nope\"",
               "sensor[0].anchor", {"unknown anchor \"nope\""});
  expect_error(edit(kSmall, "segment = 0", "segment = 4"), "segment = 4", "sensor[0].segment",
               {"segments 0..3", "got 4"});
}

TEST(SceneErrors, UnknownKey) {
  const std::string t = edit(kSmall, "gravity = ", "gravty = ");
  expect_error(t, "gravty", "solver.gravty", {"unknown key", "did you mean \"gravity\""});
  // The key's own column, not the value's.
  const auto msgs = errors_of(t);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].rfind(kFile + ":3:1: ", 0), 0u) << msgs[0];
  expect_error(kSmall + "\n[solvr]\ndt = 1\n", "solvr]", "solvr", {"unknown key", "did you mean \"solver\""});
  expect_error(edit(kSmall, "radius = 0.2", "radius = 0.2\ncolour = \"grey\""), "colour", "boulder[0].colour",
               {"unknown key", "known keys:"});
}

TEST(SceneErrors, WrongType) {
  expect_error(edit(kSmall, "dt = 1e-5", "dt = \"1e-5\""), "dt = \"1e-5\"", "solver.dt",
               {"expected a number in (0, 1]", "got string \"1e-5\""});
  expect_error(edit(kSmall, "segments = 4", "segments = 4.0"), "segments = 4.0", "cable[0].segments",
               {"expected an integer in [0, 100000]", "got float 4.0", "write 4 without a decimal point"});
  expect_error(edit(kSmall, "position = [1.0, 0.0, 1.0]", "position = [1.0, 0.0]"), "position = [1.0, 0.0]",
               "boulder[0].position", {"expected an array of 3 numbers", "got array of 2 elements"});
  expect_error(edit(kSmall, "name = \"ball\"", "name = 5"), "name = 5", "boulder[0].name",
               {"expected a string", "got integer 5"});
  expect_error("contact = 3\n" + edit(kSmall, "[contact]\nfriction = 0.5", ""), "contact = 3", "contact",
               {"expected a table", "got integer 3"});
}

TEST(SceneErrors, SyntaxErrorNamesPosition) {
  const auto msgs = errors_of(edit(kSmall, "dt = 1e-5", "dt = 1e-5 x"));
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_TRUE(std::regex_search(msgs[0], std::regex(R"(^mutant\.toml:2:\d+: syntax error: \S)"))) << msgs[0];
}

TEST(SceneErrors, MissingRequiredKeyNamesItsTable) {
  expect_error(edit(kSmall, "mass = 50.0\n", ""), "[[boulder]]", "boulder[0].mass", {"missing required key"});
}

TEST(SceneErrors, OverrideErrorsNameTheOverride) {
  const auto a = errors_of(kSmall, {"solver.dt=-1"});
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], "--set solver.dt: solver.dt: expected a number in (0, 1], got -1");
  const auto b = errors_of(kSmall, {"phase.5.duration=1"});
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].rfind("--set phase.5.duration=1: index 5 is out of range", 0), 0u) << b[0];
}

// ------------------------------------------------------------------ bugs the fuzzer found

// Minimised mutants that failed, each tried in a child process like the fuzz cases (a
// crash fails the test, not the binary). They fail until core/ is fixed.
Result run_isolated(const std::string& text, const std::vector<std::string>& sets = {}) {
  return evaluate_all({Case{{"regression", text, "regression"}, sets}})[0];
}

std::string explain(const std::string& text, const Result& r) {
  return "scene:\n" + show(text) + "\n-> " + (r.complaint.empty() ? "clean" : r.complaint) + "\n" +
         show(r.detail, 1500);
}

// core/components/cable.cpp, cable::build(): when `points` is missing, not an array, has
// a non-string element or fewer than 2 names, Table::req_string_list() records the error
// and returns an empty list; the builder goes on and reads ends[0] of the empty vector
// (`c.nodes.push_back(ends[0])`) before build_model() throws: SIGSEGV.
TEST(SceneFuzzRegression, CableWithoutValidPointsIsAnErrorNotACrash) {
  const std::string pts = "[[point]]\nname = \"a\"\nposition = [0.0, 0.0, 0.0]\n\n";
  for (const std::string& t : {std::string("[[cable]]\n"), pts + "[[cable]]\nname = \"c\"\ndiameter = 0.01\n",
                               pts + "[[cable]]\nname = \"c\"\npoints = 1\ndiameter = 0.01\n",
                               pts + "[[cable]]\nname = \"c\"\npoints = [\"a\"]\ndiameter = 0.01\n",
                               pts + "[[cable]]\nname = \"c\"\npoints = [\"a\", 1]\ndiameter = 0.01\n",
                               pts + "[[cable]]\nname = \"c\"\npoints = []\ndiameter = 0.01\n"}) {
    const Result r = run_isolated(t);
    EXPECT_EQ(r.out, kSceneError) << explain(t, r);
    // The message names the key (or one of its elements: "cable[0].points[1]: ...").
    EXPECT_NE(r.detail.find("cable[0].points"), std::string::npos) << explain(t, r);
  }
}

// core/contact/contact.cpp, segment_depth(): an etag boulder with a tiny edge (<= ~1e-165)
// gets no faces from boulder::polyhedron_from_planes() (every vertex is a "duplicate":
// (q - p).norm() underflows to 0), so Shape::normal is empty, bound_radius is 0 and the
// mass properties are NaN. The ground contact makes the body's position NaN, the broad
// phase (`(q - c).squaredNorm() >= rb * rb` is false for NaN) lets a bar through, and
// segment_depth() reads sh.normal[0] of the empty vector: SIGSEGV, in netfall run too.
const std::string kTinyEtag = R"([solver]
dt = 1e-4

[[point]]
name = "a"
position = [0.0, 0.0, 0.0]

[[point]]
name = "b"
position = [1.0, 0.0, 0.0]

[[anchor]]
point = "a"

[[anchor]]
point = "b"

[[cable]]
name = "c"
points = ["a", "b"]
diameter = 0.01

[[boulder]]
name = "x"
shape = "etag"
edge = 1e-300
mass = 1.0
position = [0.0, 0.0, 5.0]

[ground]

[[phase]]
name = "p"
duration = 0.01
)";

TEST(SceneFuzzRegression, TinyEtagBoulderDoesNotCrash) {
  for (const char* edge : {"1e-300", "1e-200", "1e-170"}) {
    const std::string t = edit(kTinyEtag, "edge = 1e-300", std::string("edge = ") + edge);
    const Result r = run_isolated(t);
    EXPECT_NE(r.out, kFailed) << explain(t, r);
  }
}

// core/procedures/runner.cpp, run(): `n_steps = max(1, llround(p.duration / dt))`. With
// dt = 1e-300 (accepted: solver.dt is in (0, 1]) duration / dt = 1e300 does not fit in
// int64, llround() returns LLONG_MIN and the phase runs one step of 1e-300 s, reported
// "completed" (netfall run exits 0). Either the scene is refused (a SceneError naming
// solver.dt) or the whole duration is simulated.
TEST(SceneFuzzRegression, TinyTimeStepIsNotSilentlyOneStep) {
  const std::string base =
      "[solver]\ndt = 1e-4\n\n[[point]]\nname = \"m\"\nposition = [0.0, 0.0, 1.0]\nmass = 1.0\n\n"
      "[[phase]]\nname = \"fall\"\nduration = 1.0\n";
  for (const char* dt : {"1e-300", "4.9e-324"}) {
    const std::string t = edit(base, "dt = 1e-4", std::string("dt = ") + dt);
    const Result r = run_isolated(t);
    EXPECT_NE(r.out, kFailed) << explain(t, r);
  }
}

// core/components/cable.cpp, cable::build(): `static_cast<int>(std::ceil(len / seg_len -
// 1e-9))` is undefined once len / seg_len exceeds INT_MAX; on x86 it gives INT_MIN, so
// std::max(1, ...) makes it ONE segment and the "at most 100000" check never fires:
// segment_length = 1e-300 silently builds a single bar per span.
TEST(SceneFuzzRegression, TinySegmentLengthIsRefused) {
  const std::string t = edit(kSmall, "segments = 4", "segment_length = 1e-300");
  const Result r = run_isolated(t);
  EXPECT_EQ(r.out, kSceneError) << explain(t, r);
  EXPECT_NE(r.detail.find("cable[0].segment_length: "), std::string::npos) << explain(t, r);
  // For comparison: 1e-5 m is refused as it should be.
  const auto msgs = errors_of(edit(kSmall, "segments = 4", "segment_length = 1e-5"));
  ASSERT_FALSE(msgs.empty());
  EXPECT_NE(msgs[0].find("cable[0].segment_length: gives 200000 segments"), std::string::npos) << msgs[0];
}

// Names are copied into messages unescaped (ModelBuilder::node_ref "unknown point '...'",
// claim_name, read_sensors "unknown cable/anchor '...'", cable "span a -> b", ...), so a
// name holding "\n" splits one message into two lines (the second not naming the file)
// and control characters (ESC, TAB, NUL) reach the terminal; quote_text() sanitises
// strings elsewhere in reader.cpp.
TEST(SceneFuzzRegression, NamesInMessagesAreEscaped) {
  const std::string base = R"([solver]
dt = 1e-4

[[point]]
name = "a"
position = [0.0, 0.0, 0.0]
mass = 1.0

[[point]]
name = "b"
position = [1.0, 0.0, 0.0]

[[anchor]]
point = "a"

[[cable]]
name = "c"
points = ["a", "b"]
diameter = 0.01

[[sensor]]
name = "s"
cable = "c"

[[phase]]
name = "p"
duration = 0.01
)";
  ASSERT_EQ(run_isolated(base).complaint, "");
  const std::string dup_phase = edit(base, "name = \"p\"", "name = \"p\\nq\"") +
                                "\n[[phase]]\nname = \"p\\nq\"\nduration = 0.01\n";         // already used by
  for (const std::string& t : {edit(base, "point = \"a\"", "point = \"a\\nb\""),            // unknown point 'a<LF>b'
                               edit(base, "cable = \"c\"", "cable = \"x\\ny\""),            // unknown cable
                               edit(base, "cable = \"c\"", "cable = \"tab\\there\""),       // TAB
                               edit(base, "cable = \"c\"", "cable = \"\\u001b[2Jclear\""),  // ESC
                               edit(base, "cable = \"c\"", "cable = \"nul\\u0000\""),       // NUL: cuts C strings
                               dup_phase}) {
    const Result r = run_isolated(t);
    EXPECT_EQ(r.out, kSceneError) << explain(t, r);
  }
}

// build_model()'s checks after reading ("node 'x' has no mass ...", "node 'x' has a
// non-finite mass") are recorded with diag.error(doc.file(), "", ...): no line, no column
// and no key, although they come from a [[point]] (or a cable's linear_density) of the
// file. The requirement: every error names file, line, column and the key.
TEST(SceneFuzzRegression, ModelCheckErrorsNameLineAndColumn) {
  const std::string t =
      "[solver]\ndt = 1e-4\n\n[[point]]\nname = \"p\"\nposition = [0.0, 0.0, 1.0]\n\n"
      "[[phase]]\nname = \"fall\"\nduration = 1.0\n";
  const auto msgs = errors_of(t);
  ASSERT_EQ(msgs.size(), 1u) << join_lines(msgs);
  EXPECT_NE(msgs[0].find("no mass"), std::string::npos) << msgs[0];
  EXPECT_TRUE(std::regex_search(msgs[0], std::regex(R"(^mutant\.toml:[45]:\d+: point\[0\]\S*: )"))) << msgs[0];
}

// Many errors: the first 100 are listed (each clean), then one line counts the rest.
TEST(SceneFuzzRegression, ManyErrorsAreCapped) {
  std::string t = "[solver]\ndt = 1e-4\n";
  for (int i = 0; i < 150; ++i) t += "unknown_" + std::to_string(i) + " = 1\n";
  t += "[[phase]]\nname = \"p\"\nduration = 1.0\n";
  const auto msgs = errors_of(t);
  ASSERT_EQ(msgs.size(), 101u);
  for (size_t i = 0; i < 100; ++i) {
    std::string why;
    EXPECT_TRUE(line_ok(msgs[i], 160, why)) << why << ": " << msgs[i];
  }
  EXPECT_EQ(msgs[100], "... 50 more errors");
}

// ------------------------------------------------------------------ command line

const std::string kQuick = R"([solver]
dt = 1e-4

[[point]]
name = "m"
position = [0.0, 0.0, 1.0]
mass = 1.0

[[phase]]
name = "fall"
duration = 0.01
)";

TEST(SceneCli, InvalidSceneLeavesNoRunFolder) {
  TempDir tmp;
  Rng rng(99u);
  std::string junk;
  for (int i = 0; i < 500; ++i) junk += static_cast<char>(rng.below(256));
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"negative_mass.toml", edit(kQuick, "mass = 1.0", "mass = -1.0")},
      {"syntax.toml", edit(kQuick, "dt = 1e-4", "dt = = 1e-4")},
      {"unknown_key.toml", kQuick + "\n[solver2]\nx = 1\n"},
      {"no_phase.toml", edit(kQuick, "[[phase]]\nname = \"fall\"\nduration = 0.01\n", "")},
      {"random.toml", junk},
      {"empty.toml", ""},
      {"truncated.toml", kQuick.substr(0, 40)},
  };
  for (const auto& [name, text] : bad) {
    SCOPED_TRACE(name);
    const std::string scene = tmp.path + "/" + name;
    write_file(scene, text);
    for (const std::string& out : {tmp.path + "/run_" + name, tmp.path + "/deep/er/run"}) {
      const CmdResult r = netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --out " + sh_quote(out));
      EXPECT_EQ(r.rc, 1) << r.err;
      EXPECT_FALSE(r.err.empty());
      EXPECT_EQ(r.err.rfind(scene, 0), 0u) << "stderr should start with the scene path: " << r.err;
      EXPECT_FALSE(fs::exists(out)) << out << " was created";
      EXPECT_FALSE(fs::exists(tmp.path + "/deep")) << "parent folders were created";
    }
  }
  // A valid scene made invalid by --set (a missing scene file is a file error: EveryDocumentedExitCode).
  const std::string good = tmp.path + "/good.toml";
  write_file(good, kQuick);
  for (const std::string& args : {"run " + sh_quote(good) + " --quiet --set solver.dt=-1",
                                  "run " + sh_quote(good) + " --quiet --set phase.3.duration=1",
                                  "run " + sh_quote(good) + " --quiet --set point.0.mass=\\\"heavy\\\""}) {
    SCOPED_TRACE(args);
    const std::string out = tmp.path + "/run_set";
    const CmdResult r = netfall(tmp.path, args + " --out " + sh_quote(out));
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(fs::exists(out));
  }
}

// Every exit code the README documents, each from a command that should give it.
TEST(SceneCli, EveryDocumentedExitCode) {
  TempDir tmp;
  const std::string good = tmp.path + "/good.toml", bad = tmp.path + "/bad.toml", unstable = tmp.path + "/unst.toml";
  write_file(good, kQuick);
  write_file(bad, edit(kQuick, "mass = 1.0", "mass = -1.0"));
  // A light mass on a stiff cable at 2.5 times the critical step: the energy grows.
  write_file(unstable,
             "[solver]\ndt = 1e-3\nallow_dt_above_critical = true\n[[point]]\nname = \"a\"\n"
             "position = [0.0, 0.0, 0.0]\n[[point]]\nname = \"b\"\nposition = [1.0, 0.0, 0.0]\nmass = 0.01\n"
             "[[anchor]]\npoint = \"a\"\n[[cable]]\nname = \"c\"\npoints = [\"a\", \"b\"]\ndiameter = 0.02\n"
             "[[phase]]\nname = \"p\"\nduration = 0.5\n");
  fs::create_directories(tmp.path + "/empty_dir");
  fs::create_symlink(tmp.path + "/nowhere", tmp.path + "/dangling");
  const struct {
    std::string args;
    int rc;
    const char* what;
  } cases[] = {
      {"check " + sh_quote(good), 0, "a valid scene"},
      {"--help", 0, "help"},
      {"check " + sh_quote(bad), 1, "an invalid scene"},
      {"run " + sh_quote(bad) + " --quiet --out " + sh_quote(tmp.path + "/r1"), 1, "a run of an invalid scene"},
      {"", 2, "no command"},
      {"run " + sh_quote(good) + " --bogus", 2, "an unknown flag"},
      {"run", 2, "a missing argument"},
      {"render " + sh_quote(tmp.path) + " --view sideways", 2, "a bad --view"},
      {"render " + sh_quote(tmp.path) + " --size 8000x8000", 2, "a frame size beyond the renderer's memory"},
      {"run " + sh_quote(good) + " --quiet --out " + sh_quote(tmp.path + "/dangling"), 4,
       "a dangling symlink as --out"},
      {"run " + sh_quote(unstable) + " --quiet --out " + sh_quote(tmp.path + "/r2"), 3, "an unstable run"},
      {"run " + sh_quote(tmp.path + "/missing.toml") + " --quiet --out " + sh_quote(tmp.path + "/r3"), 4,
       "a missing scene file"},
      {"check " + sh_quote(tmp.path), 4, "a folder given as the scene"},
      {"report " + sh_quote(tmp.path + "/empty_dir"), 4, "a folder without a run"},
  };
  for (const auto& c : cases) {
    const CmdResult r = netfall(tmp.path, c.args);
    EXPECT_EQ(r.rc, c.rc) << c.what << ": netfall " << c.args << "\n" << r.err;
    if (c.rc != 0) {
      EXPECT_FALSE(r.err.empty()) << c.what << ": no message";
    }
  }
  EXPECT_FALSE(fs::exists(tmp.path + "/r3"));
  EXPECT_NE(netfall(tmp.path, "run " + sh_quote(good) + " --quiet --out " + sh_quote(tmp.path + "/dangling"))
                .err.find("is a symbolic link to " + tmp.path + "/nowhere, which does not exist"),
            std::string::npos);
}

// A scene whose run.h5 would fill a disk is refused by check and run, naming the estimate;
// output.max_size_gb raises the limit.
TEST(SceneCli, OutputSizeGuard) {
  TempDir tmp;
  const std::string scene = tmp.path + "/big.toml", out = tmp.path + "/run_big";
  std::string big = edit(edit(kLongGrid, "cells_u = 60", "cells_u = 200"), "cells_v = 60", "cells_v = 200");
  big = edit(edit(big, "edge_u = [4.0, 0.0, 0.0]", "edge_u = [40.0, 0.0, 0.0]"), "edge_v = [0.0, 4.0, 0.0]",
             "edge_v = [0.0, 40.0, 0.0]");  // 0.2 m cells: the step of 1e-5 s stays stable
  write_file(scene, big);
  for (const std::string& cmd :
       {"check " + sh_quote(scene), "run " + sh_quote(scene) + " --quiet --out " + sh_quote(out)}) {
    const CmdResult r = netfall(tmp.path, cmd);
    EXPECT_EQ(r.rc, 1) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find("output.max_size_gb: the run would write about"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("above the limit of 20 GB"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
  const CmdResult ok = netfall(tmp.path, "check " + sh_quote(scene) + " --set output.max_size_gb=1000");
  EXPECT_EQ(ok.rc, 0) << ok.err;
}

// --help shows each option's default, and certify's help says what it does without [test].
TEST(SceneCli, HelpShowsTheDefaults) {
  TempDir tmp;
  const CmdResult r = netfall(tmp.path, "render --help");
  ASSERT_EQ(r.rc, 0);
  for (const char* d : {"=iso", "POSITIVE=1 ", "=1280x720"})
    EXPECT_NE(r.out.find(d), std::string::npos) << d << "\n" << r.out;
  const CmdResult c = netfall(tmp.path, "certify --help");
  ASSERT_EQ(c.rc, 0);
  EXPECT_NE(c.out.find("or else the launch of its first impact phase"), std::string::npos) << c.out;
}

TEST(SceneCli, RefusesNonEmptyFolderWithoutForce) {
  TempDir tmp;
  const std::string scene = tmp.path + "/quick.toml";
  write_file(scene, kQuick);
  const fs::path out = fs::path(tmp.path) / "existing";
  fs::create_directories(out / "frames");
  write_file(out / "notes.txt", "my notes\n");
  write_file(out / "run.h5", "not really hdf5, but precious");
  write_file(out / "summary.json", "{\"old\": true}\n");
  write_file(out / "frames" / "f0.png", "png?");
  const auto before = snapshot(out);
  const auto mtime = fs::last_write_time(out / "run.h5");
  const CmdResult r = netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --out " + sh_quote(out.string()));
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(out), before);
  EXPECT_EQ(fs::last_write_time(out / "run.h5"), mtime);

  // A file where the folder should be is refused too, and left alone.
  const std::string file = tmp.path + "/a_file";
  write_file(file, "keep me");
  const CmdResult f = netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --out " + sh_quote(file));
  EXPECT_NE(f.rc, 0);
  EXPECT_FALSE(f.err.empty());
  EXPECT_EQ(read_file(file), "keep me");
}

TEST(SceneCli, ValidSceneRunsIntoFreshFolder) {
  TempDir tmp;
  const std::string scene = tmp.path + "/quick.toml";
  write_file(scene, kQuick);
  const std::string out = tmp.path + "/fresh";
  const CmdResult r = netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --out " + sh_quote(out));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(out + "/run.h5"));
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
  // An empty existing folder is fine without --force.
  const std::string empty = tmp.path + "/empty";
  fs::create_directories(empty);
  EXPECT_EQ(netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --out " + sh_quote(empty)).rc, 0);
}

// The crashes found above, through the command line: netfall must end with an exit code
// (1: invalid scene, 3: unstable), never by a signal, and never leave a run folder without
// its summary.json.
TEST(SceneCli, FuzzFoundScenesExitCleanly) {
  TempDir tmp;
  const std::vector<std::pair<std::string, std::string>> scenes = {{"cable_no_points.toml", "[[cable]]\n"},
                                                                   {"tiny_etag.toml", kTinyEtag}};
  for (const auto& [name, text] : scenes) {
    SCOPED_TRACE(name);
    const std::string scene = tmp.path + "/" + name, out = tmp.path + "/run_" + name;
    write_file(scene, text);
    const CmdResult c = netfall(tmp.path, "check " + sh_quote(scene));
    EXPECT_TRUE(c.rc == 0 || c.rc == 1) << "netfall check: exit " << c.rc << " (>= 128: killed by a signal)\n" << c.err;
    const CmdResult r = netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --out " + sh_quote(out));
    EXPECT_TRUE(r.rc == 0 || r.rc == 1 || r.rc == 3)
        << "netfall run: exit " << r.rc << " (>= 128: killed by a signal)\n"
        << r.err;
    if (fs::exists(out)) {
      EXPECT_TRUE(fs::exists(out + "/summary.json")) << "half-written run folder " << out;
    }
  }
}

}  // namespace
}  // namespace nf
