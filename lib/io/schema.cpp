#include "io/schema.hpp"

#include <cctype>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace lab {

namespace {

// {"state-v1", R"LABSCHEMA(<text of data-schema/state-v1.schema>)LABSCHEMA"}, ...
const std::pair<const char*, const char*> kSchemas[] = {
#include "schemas.inc"
};

bool is_symbol(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

bool is_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

bool is_integer(const std::string& s) { return is_digits(s[0] == '-' ? s.substr(1) : s); }

bool is_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return *end == '\0';
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    size_t end = s.find(sep, start);
    out.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

// Checks a constraint's argument; returns an error text or "".
std::string check_constraint(const SchemaEntry& e, const SchemaEntry::Constraint& c) {
  static const std::set<std::string> no_arg = {"finite", "integral", "positive", "nonnegative", "unique",
                                               "ordered_pairs", "children"};
  const bool attr = e.kind == SchemaEntry::Kind::Attribute;
  if (no_arg.count(c.name)) return c.arg.empty() ? "" : "constraint " + c.name + " takes no argument";
  if (c.name == "range") {
    size_t dots = c.arg.find("..");
    if (dots == std::string::npos || !is_number(c.arg.substr(0, dots)) || !is_number(c.arg.substr(dots + 2)))
      return "range needs LO..HI";
    return "";
  }
  if (c.name == "enum") {
    for (const auto& v : split(c.arg, '|'))
      if (!is_integer(v)) return "enum needs integers joined by |";
    return "";
  }
  if (c.name == "index" || c.name == "count") return is_symbol(c.arg) ? "" : c.name + " needs a dimension symbol";
  if (c.name == "equals") return attr && !c.arg.empty() ? "" : "equals needs text and applies to attributes";
  if (c.name == "version") return attr && is_digits(c.arg) ? "" : "version needs an integer and applies to attributes";
  return "unknown constraint " + c.name;
}

}  // namespace

const SchemaEntry::Constraint* SchemaEntry::find(const std::string& constraint) const {
  for (const auto& c : constraints)
    if (c.name == constraint) return &c;
  return nullptr;
}

const SchemaEntry* Schema::find(const std::string& path) const {
  for (const auto& e : entries)
    if (e.path == path) return &e;
  return nullptr;
}

const SchemaEntry& Schema::at(const std::string& path) const {
  const SchemaEntry* e = find(path);
  if (!e) throw std::logic_error("schema " + name + " has no entry " + path);
  return *e;
}

Schema parse_schema(const std::string& name, const std::string& text) {
  Schema schema;
  schema.name = name;
  std::set<std::string> seen;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    auto bad = [&](const std::string& what) {
      throw std::runtime_error(name + ".schema:" + std::to_string(number) + ": " + what);
    };
    size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;

    std::istringstream fields(line);
    std::string path, kind, type, shape, unit, constraints;
    if (!(fields >> path >> kind >> type >> shape >> unit >> constraints))
      bad("expected path kind type shape unit constraints [description]");
    SchemaEntry e;
    std::getline(fields, e.description);
    size_t d0 = e.description.find_first_not_of(" \t");
    size_t d1 = e.description.find_last_not_of(" \t\r");
    e.description = d0 == std::string::npos ? "" : e.description.substr(d0, d1 - d0 + 1);
    e.path = path;
    e.unit = unit;
    e.line = number;

    if (path.empty() || path[0] != '/') bad("path must start with /");
    if (!seen.insert(path).second) bad("duplicate path " + path);
    if (kind == "group") e.kind = SchemaEntry::Kind::Group;
    else if (kind == "dataset") e.kind = SchemaEntry::Kind::Dataset;
    else if (kind == "attribute") e.kind = SchemaEntry::Kind::Attribute;
    else bad("kind must be group, dataset or attribute");

    size_t at = path.find('@');
    if ((at != std::string::npos) != (e.kind == SchemaEntry::Kind::Attribute))
      bad("attributes, and only they, are written OBJECT@NAME");
    if (at != std::string::npos) {
      e.object = at == 1 ? "/" : path.substr(0, at);
      e.attribute = path.substr(at + 1);
      if (e.attribute.empty() || e.attribute.find('/') != std::string::npos) bad("bad attribute name");
      e.wildcard = e.attribute == "*";
    } else {
      e.object = path;
      if (path.size() > 2 && path.compare(path.size() - 2, 2, "/*") == 0) {
        if (e.kind != SchemaEntry::Kind::Dataset) bad("only datasets and attributes can be wildcards");
        e.wildcard = true;
        e.object = path.size() == 2 ? "/" : path.substr(0, path.size() - 2);
      }
    }
    if (e.object.find('*') != std::string::npos) bad("* is only allowed as the last component");

    if (e.kind == SchemaEntry::Kind::Group) {
      if (type != "-" || shape != "-") bad("groups have type - and shape -");
    } else {
      for (const auto& t : split(type, '|')) {
        if (t != "float64" && t != "int64" && t != "int32" && t != "uint8" && t != "string") bad("unknown type " + t);
        e.types.push_back(t);
      }
      if (shape == "scalar") {
        e.scalar = true;
      } else {
        for (const auto& s : split(shape, ','))
          if (!is_digits(s) && !is_symbol(s)) bad("bad extent '" + s + "' in shape");
        e.shape = split(shape, ',');
      }
    }

    if (constraints != "-") {
      for (const auto& c : split(constraints, ',')) {
        size_t colon = c.find(':');
        SchemaEntry::Constraint con{c.substr(0, colon), colon == std::string::npos ? "" : c.substr(colon + 1)};
        if (con.name == "optional" && con.arg.empty()) {
          e.optional = true;
          continue;
        }
        std::string err = check_constraint(e, con);
        if (!err.empty()) bad(err);
        e.constraints.push_back(con);
      }
    }
    schema.entries.push_back(std::move(e));
  }
  return schema;
}

namespace {

const std::map<std::string, Schema>& registry() {
  static const std::map<std::string, Schema> all = [] {
    std::map<std::string, Schema> m;
    for (const auto& s : kSchemas) m.emplace(s.first, parse_schema(s.first, s.second));
    return m;
  }();
  return all;
}

}  // namespace

const Schema& schema(const std::string& name) {
  auto it = registry().find(name);
  if (it == registry().end()) throw std::logic_error("no compiled-in schema " + name);
  return it->second;
}

std::vector<std::string> schema_names() {
  std::vector<std::string> names;
  for (const auto& s : registry()) names.push_back(s.first);
  return names;
}

}  // namespace lab
