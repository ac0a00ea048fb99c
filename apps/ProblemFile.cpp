// Reading a problem file (apps/ProblemFile.hpp): a one-line TOML subset into the mesh, the
// material and the fem::Problem's stages.
#include "apps/ProblemFile.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>

namespace femxdem::apps {

namespace {

struct Value {
  enum Kind { Number, String, Bool, Array, Table } kind = Number;
  double number = 0.0;
  bool integer = false;
  std::string text;
  bool flag = false;
  std::vector<Value> items;                          // Array
  std::vector<std::pair<std::string, Value>> fields; // Table, in the file's order
};

const char* kindName(Value::Kind k) {
  switch (k) {
  case Value::Number:
    return "a number";
  case Value::String:
    return "a string";
  case Value::Bool:
    return "true or false";
  case Value::Array:
    return "an array";
  case Value::Table:
    return "an inline table { key = value, ... }";
  }
  return "?";
}

class Reader {
public:
  Reader(std::string file, int line, std::string text)
      : file_(std::move(file)), line_(line), s_(std::move(text)) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw std::invalid_argument(file_ + " line " + std::to_string(line_) + ": " + why);
  }
  void skipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t'))
      ++i_;
  }
  bool atEnd() {
    skipSpace();
    return i_ >= s_.size() || s_[i_] == '#';
  }
  std::string key() {
    skipSpace();
    const std::size_t from = i_;
    while (i_ < s_.size() &&
           (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == '-'))
      ++i_;
    if (i_ == from) {
      if (i_ < s_.size() && (s_[i_] == '"' || s_[i_] == '\''))
        fail("quoted keys are not read; name groups with letters, digits, _ and -");
      fail("a key (letters, digits, _ or -) is expected here: '" + s_.substr(from) + "'");
    }
    return s_.substr(from, i_ - from);
  }
  void expect(char c, const std::string& what) {
    skipSpace();
    if (i_ >= s_.size() || s_[i_] != c) fail(what);
    ++i_;
  }
  Value value() {
    skipSpace();
    if (i_ >= s_.size() || s_[i_] == '#') fail("a value is missing after '='");
    const char c = s_[i_];
    Value v;
    if (c == '"' || c == '\'') {
      v.kind = Value::String;
      ++i_;
      while (true) {
        if (i_ >= s_.size())
          fail(std::string("a string has no closing ") + c + " (strings are on one line)");
        char d = s_[i_++];
        if (d == c) break;
        if (c == '"' && d == '\\') {
          if (i_ >= s_.size()) fail("a string ends in a lone backslash");
          d = s_[i_++];
          if (d == 'n')
            d = '\n';
          else if (d == 't')
            d = '\t';
          else if (d != '"' && d != '\\')
            fail(std::string("unknown escape \\") + d);
        }
        v.text += d;
      }
      return v;
    }
    if (c == '[') {
      v.kind = Value::Array;
      ++i_;
      skipSpace();
      if (i_ < s_.size() && s_[i_] == ']') return ++i_, v;
      while (true) {
        v.items.push_back(value());
        skipSpace();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          skipSpace();
          if (i_ < s_.size() && s_[i_] == ']') return ++i_, v; // trailing comma
          continue;
        }
        expect(']', "an array ends with ']' on the line it starts (e.g. rev_seeds = [1, 2, 3])");
        return v;
      }
    }
    if (c == '{') {
      v.kind = Value::Table;
      ++i_;
      skipSpace();
      if (i_ < s_.size() && s_[i_] == '}') return ++i_, v;
      while (true) {
        const std::string k = key();
        for (const auto& f : v.fields)
          if (f.first == k) fail("'" + k + "' is given twice in one inline table");
        expect('=', "'" + k + "' needs '= value' in the inline table");
        v.fields.emplace_back(k, value());
        skipSpace();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        expect('}', "an inline table is { key = value, key = value } on one line");
        return v;
      }
    }
    const std::size_t from = i_;
    while (i_ < s_.size() && s_[i_] != ',' && s_[i_] != ']' && s_[i_] != '}' && s_[i_] != '#' &&
           s_[i_] != ' ' && s_[i_] != '\t')
      ++i_;
    std::string word = s_.substr(from, i_ - from);
    if (word == "true" || word == "false") {
      v.kind = Value::Bool;
      v.flag = word == "true";
      return v;
    }
    std::string digits;
    for (char d : word)
      if (d != '_') digits += d;
    static const std::regex number(R"([+-]?(\d+)(\.\d+)?([eE][+-]?\d+)?)");
    static const std::regex fraction(R"([+-]?\d*\.\d+([eE][+-]?\d+)?)");
    if (!std::regex_match(digits, number) && !std::regex_match(digits, fraction))
      fail("'" + word + "' is not a value: write numbers as 1.5 or 2e-3, text in quotes");
    v.number = std::strtod(digits.c_str(), nullptr);
    v.integer = digits.find_first_of(".eE") == std::string::npos;
    return v;
  }

private:
  std::string file_;
  int line_;
  std::string s_;
  std::size_t i_ = 0;
};

// One key = value of a table, where it came from.
struct Entry {
  Value value;
  int line;
};

struct Table {
  std::string name; // "mesh", "material", "stage"
  int line = 0;
  std::vector<std::pair<std::string, Entry>> entries;
};

std::string lineOf(const std::string& file, int line) {
  return file + " line " + std::to_string(line) + ": ";
}

double numberOf(const std::string& file, const std::string& key, const Entry& e) {
  if (e.value.kind != Value::Number)
    throw std::invalid_argument(lineOf(file, e.line) + key + " must be a number, not " +
                                kindName(e.value.kind));
  return e.value.number;
}
std::string textOf(const std::string& file, const std::string& key, const Entry& e) {
  if (e.value.kind != Value::String)
    throw std::invalid_argument(lineOf(file, e.line) + key + " must be a string in quotes, not " +
                                kindName(e.value.kind));
  return e.value.text;
}
int integerOf(const std::string& file, const std::string& key, const Entry& e) {
  const double x = numberOf(file, key, e);
  if (!e.value.integer || std::abs(x) > 1e9)
    throw std::invalid_argument(lineOf(file, e.line) + key + " must be a whole number");
  return static_cast<int>(x);
}

fem::GroupCondition groupCondition(const std::string& file, const std::string& group,
                                   const Entry& e) {
  if (e.value.kind != Value::Table)
    throw std::invalid_argument(lineOf(file, e.line) + "group '" + group +
                                "' takes an inline table of its conditions, e.g. " + group +
                                " = { uy = 0 } or " + group + " = { pressure = 1.0 }, not " +
                                kindName(e.value.kind));
  fem::GroupCondition g;
  g.group = group;
  using Dof = fem::GroupCondition::Dof;
  for (const auto& [k, v] : e.value.fields) {
    const Entry f{v, e.line};
    const std::string name = group + "." + k;
    if (k == "ux" || k == "uy" || k == "strain_x" || k == "strain_y") {
      const std::size_t c = k.back() == 'x' ? 0 : 1;
      if (g.dof[c] != Dof::Free)
        throw std::invalid_argument(lineOf(file, e.line) + "group '" + group + "' gives its " +
                                    (c ? "y" : "x") + " component twice (u and strain): give one");
      g.dof[c] = k[0] == 'u' ? Dof::Displacement : Dof::Strain;
      g.value[c] = numberOf(file, name, f);
    } else if (k == "un" || k == "ut") {
      const std::size_t c = k == "un" ? 0 : 1;
      g.rotatedHeld[c] = true;
      g.rotatedValue[c] = numberOf(file, name, f);
    } else if (k == "strain_from") {
      g.strainFrom = textOf(file, name, f);
    } else if (k == "pressure") {
      g.pressured = true;
      g.pressure = numberOf(file, name, f);
    } else if (k == "pressure_start") {
      g.pressureStart = numberOf(file, name, f);
    } else if (k == "traction_x" || k == "traction_y") {
      const std::size_t c = k.back() == 'x' ? 0 : 1;
      g.tractioned[c] = true;
      g.traction[c] = numberOf(file, name, f);
    } else {
      throw std::invalid_argument(lineOf(file, e.line) + "group '" + group + "': unknown key '" +
                                  k +
                                  "'; a group takes ux, uy, un, ut, strain_x, strain_y, "
                                  "strain_from, pressure, pressure_start, traction_x, "
                                  "traction_y");
    }
  }
  if (!std::isnan(g.pressureStart) && !g.pressured)
    throw std::invalid_argument(lineOf(file, e.line) + "group '" + group +
                                "': pressure_start without pressure (the value it ramps to)");
  return g;
}

std::string resolved(const std::string& problem, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path p(name);
  if (p.is_absolute()) return name;
  return (fs::path(problem).parent_path() / p).lexically_normal().string();
}

} // namespace

ProblemFile readProblemFile(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw std::invalid_argument("problem file " + path + " is a folder, not a TOML file");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot open the problem file " + path);
  std::vector<Table> tables;
  std::set<std::string> singles;
  std::string line;
  int lineNo = 0;
  static const std::regex header(R"(^\s*\[\s*([A-Za-z0-9_.-]*)\s*\]\s*(#.*)?$)");
  static const std::regex arrayHeader(R"(^\s*\[\[\s*([A-Za-z0-9_.-]*)\s*\]\]\s*(#.*)?$)");
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    Reader r(path, lineNo, line);
    if (r.atEnd()) continue;
    std::smatch m;
    if (std::regex_match(line, m, arrayHeader)) {
      if (m[1] != "stage") r.fail("[[" + m[1].str() + "]]: the only array of tables is [[stage]]");
      tables.push_back({"stage", lineNo, {}});
      continue;
    }
    if (std::regex_match(line, m, header)) {
      const std::string name = m[1];
      const bool regional = name.rfind("material.", 0) == 0;
      if (regional && !std::regex_match(name.substr(9), std::regex(R"([A-Za-z0-9_-]+)")))
        r.fail("[" + name +
               "]: a region's material is [material.REGION], REGION the name of "
               "a physical surface of the mesh (letters, digits, _ and -)");
      if (name != "mesh" && name != "material" && name != "initial" && !regional)
        r.fail("[" + name +
               "]: unknown table; a problem has [mesh], [material], [material.REGION], "
               "[initial] and [[stage]]" +
               (name == "stage" ? std::string(" (a stage is [[stage]], in double brackets)") : ""));
      if (!singles.insert(name).second) r.fail("[" + name + "] is given twice");
      tables.push_back({name, lineNo, {}});
      continue;
    }
    if (line.find('[') != std::string::npos && line.find('=') == std::string::npos)
      r.fail("a table header is [name] or [[stage]] alone on its line");
    const std::string k = r.key();
    r.expect('=', "'" + k + "' needs '= value' (key = value, one per line)");
    Value v = r.value();
    if (!r.atEnd()) r.fail("text after the value of '" + k + "' (one key = value per line)");
    if (tables.empty())
      r.fail("'" + k +
             "' before any table: put it under [mesh], [material], [initial] or [[stage]]");
    for (const auto& e : tables.back().entries)
      if (e.first == k)
        r.fail("'" + k + "' is given twice in this table (first on line " +
               std::to_string(e.second.line) + ")");
    tables.back().entries.emplace_back(k, Entry{std::move(v), lineNo});
  }

  ProblemFile pf;
  pf.path = path;
  bool haveMesh = false;
  for (const auto& t : tables) {
    if (t.name == "mesh") {
      haveMesh = true;
      std::string structured;
      bool w = false, h = false;
      for (const auto& [k, e] : t.entries) {
        if (k == "file")
          pf.meshFile = resolved(path, textOf(path, "mesh.file", e));
        else if (k == "structured")
          structured = textOf(path, "mesh.structured", e);
        else if (k == "width")
          pf.width = numberOf(path, "mesh.width", e), w = true;
        else if (k == "height")
          pf.height = numberOf(path, "mesh.height", e), h = true;
        else
          throw std::invalid_argument(lineOf(path, e.line) + "[mesh]: unknown key '" + k +
                                      "'; [mesh] takes file, or structured, width, height");
      }
      if (pf.meshFile.empty() == structured.empty())
        throw std::invalid_argument(lineOf(path, t.line) +
                                    "[mesh] needs file = \"NAME.msh\" or structured = \"NXxNY\" "
                                    "(with width and height), one of them");
      if (!pf.meshFile.empty() && (w || h))
        throw std::invalid_argument(lineOf(path, t.line) +
                                    "[mesh]: width and height belong to a structured mesh; a "
                                    "gmsh file has its own coordinates");
      if (!structured.empty()) {
        std::smatch m;
        if (!std::regex_match(structured, m, std::regex(R"(([1-9]\d{0,3})x([1-9]\d{0,3}))")))
          throw std::invalid_argument(lineOf(path, t.line) + "[mesh] structured = '" + structured +
                                      "' must be NXxNY with 1 to 9999 elements a side, e.g. 8x16");
        pf.nx = std::stoi(m[1]), pf.ny = std::stoi(m[2]);
        if (!(pf.width > 0 && std::isfinite(pf.width) && pf.height > 0 && std::isfinite(pf.height)))
          throw std::invalid_argument(lineOf(path, t.line) +
                                      "[mesh]: width and height must be positive lengths");
      }
    } else if (t.name == "material" || t.name.rfind("material.", 0) == 0) {
      const std::string tn = t.name;
      MaterialSpec spec;
      spec.line = t.line;
      for (const auto& [k, e] : t.entries) {
        if (k == "law")
          spec.law = textOf(path, tn + ".law", e);
        else if (k == "E")
          spec.E = numberOf(path, tn + ".E", e);
        else if (k == "nu")
          spec.nu = numberOf(path, tn + ".nu", e);
        else if (k == "rev")
          spec.rev = resolved(path, textOf(path, tn + ".rev", e));
        else if (k == "rev_seeds") {
          if (e.value.kind != Value::Array)
            throw std::invalid_argument(lineOf(path, e.line) + tn +
                                        ".rev_seeds must be an array, e.g. [1, 2, 3]");
          for (const auto& item : e.value.items)
            spec.revSeeds.push_back(integerOf(path, tn + ".rev_seeds", Entry{item, e.line}));
        } else
          throw std::invalid_argument(lineOf(path, e.line) + "[" + tn + "]: unknown key '" + k +
                                      "'; [" + tn +
                                      "] takes law, E, nu (an analytic law) or rev, "
                                      "rev_seeds (REVs)");
      }
      if (spec.law.empty() == spec.rev.empty())
        throw std::invalid_argument(lineOf(path, t.line) + "[" + tn +
                                    "] needs law = \"elastic\" or \"neo-hookean\" (with "
                                    "E and nu), or rev = \"REV.h5\", one of them");
      if (!spec.rev.empty() && (!std::isnan(spec.E) || !std::isnan(spec.nu)))
        throw std::invalid_argument(lineOf(path, t.line) + "[" + tn +
                                    "]: E and nu belong to an analytic law; the REVs "
                                    "have their own contact parameters");
      if (spec.rev.empty() && !spec.revSeeds.empty())
        throw std::invalid_argument(lineOf(path, t.line) + "[" + tn +
                                    "]: rev_seeds needs rev (the REVs' parameters)");
      if (tn == "material") {
        pf.hasMaterial = true;
        pf.law = spec.law, pf.rev = spec.rev, pf.E = spec.E, pf.nu = spec.nu;
        pf.revSeeds = spec.revSeeds;
      } else {
        pf.regionMaterials.emplace_back(tn.substr(9), spec);
      }
    } else if (t.name == "initial") {
      auto& init = pf.problem.initial;
      std::string stress;
      bool k0 = false, surcharge = false, surface = false;
      for (const auto& [k, e] : t.entries) {
        if (k == "stress")
          stress = textOf(path, "initial.stress", e);
        else if (k == "unit_weight")
          init.unitWeight = numberOf(path, "initial.unit_weight", e);
        else if (k == "k0")
          init.k0 = numberOf(path, "initial.k0", e), k0 = true;
        else if (k == "surcharge")
          init.surcharge = numberOf(path, "initial.surcharge", e), surcharge = true;
        else if (k == "surface")
          init.surface = numberOf(path, "initial.surface", e), surface = true;
        else
          throw std::invalid_argument(lineOf(path, e.line) + "[initial]: unknown key '" + k +
                                      "'; [initial] takes unit_weight (gravity), and stress = "
                                      "\"geostatic\" with k0, surcharge, surface");
      }
      if (!stress.empty() && stress != "geostatic")
        throw std::invalid_argument(lineOf(path, t.line) + "[initial] stress = '" + stress +
                                    "': the only initial stress to give is \"geostatic\" (leave "
                                    "it out for the material's own: the REVs' sigma0, or none)");
      init.geostatic = stress == "geostatic";
      if (!init.geostatic && (k0 || surcharge || surface))
        throw std::invalid_argument(lineOf(path, t.line) +
                                    "[initial]: k0, surcharge and surface describe a geostatic "
                                    "stress; add stress = \"geostatic\"");
      if (init.geostatic && !k0)
        throw std::invalid_argument(lineOf(path, t.line) +
                                    "[initial] stress = \"geostatic\" needs k0 (sigma_h / "
                                    "sigma_v, e.g. 1 - sin(phi))");
      if (init.geostatic && init.unitWeight == 0 && !surcharge)
        throw std::invalid_argument(lineOf(path, t.line) +
                                    "[initial] stress = \"geostatic\" needs unit_weight or a "
                                    "surcharge: without either there is no stress");
    } else {
      fem::ProblemStage s;
      s.steps = -1;
      for (const auto& [k, e] : t.entries) {
        if (k == "name")
          s.name = textOf(path, "stage name", e);
        else if (k == "steps")
          s.steps = integerOf(path, "steps", e);
        else
          s.groups.push_back(groupCondition(path, k, e));
      }
      const std::string at =
          lineOf(path, t.line) + "stage " + std::to_string(pf.problem.stages.size() + 1);
      if (s.name.empty()) throw std::invalid_argument(at + " needs name = \"...\"");
      if (s.steps < 0) throw std::invalid_argument(at + " ('" + s.name + "') needs steps = N");
      pf.problem.stages.push_back(std::move(s));
    }
  }
  if (!haveMesh)
    throw std::invalid_argument(path + ": no [mesh] table (file = \"NAME.msh\", or structured "
                                       "= \"NXxNY\" with width and height)");
  if (pf.problem.stages.empty())
    throw std::invalid_argument(path + ": no [[stage]]: a problem needs at least one load stage");
  return pf;
}

} // namespace femxdem::apps
