#include "nbv/core/yaml.hpp"
#include "nbv/core/path_checks.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

namespace nbv {

struct YamlReader::Node {
  YAML::Node node;
};

YamlReader::YamlReader(std::shared_ptr<const Node> node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

namespace {

std::string lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

/// yaml-cpp keeps a repeated key and reads an empty value as null; both are mistakes in a
/// config (the second value would be silently ignored, the missing one silently defaulted), so
/// the whole document is checked once, when it is parsed.
void rejectDuplicateAndEmpty(const YAML::Node& n, const std::string& file, const std::string& path) {
  auto sub = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) throw InputError(file, sub(k), "key given twice in one map" + lineOf(kv.first));
      if (kv.second.IsNull())
        throw InputError(file, sub(k), "no value given (empty or null)" + lineOf(kv.first) +
                                           "; leave the key out to keep its default");
      rejectDuplicateAndEmpty(kv.second, file, sub(k));
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      if (n[i].IsNull()) throw InputError(file, p, "empty list element" + lineOf(n[i]));
      rejectDuplicateAndEmpty(n[i], file, p);
    }
  }
}

}  // namespace

YamlReader YamlReader::fromFile(const std::string& file) {
  if (!pathExists(file)) throw InputError(file, "", "file not found");
  try {
    YAML::Node n = YAML::LoadFile(file);
    if (n.IsNull()) n = YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) throw InputError(file, "", "top level must be a map of keys");
    rejectDuplicateAndEmpty(n, file, "");
    return YamlReader(std::make_shared<const Node>(Node{n}), file, "");
  } catch (const YAML::Exception& e) {
    throw InputError(file, "", std::string("invalid YAML: ") + e.what());
  }
}

YamlReader YamlReader::fromString(const std::string& text, const std::string& name) {
  try {
    YAML::Node n = YAML::Load(text);
    if (n.IsNull()) n = YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) throw InputError(name, "", "top level must be a map of keys");
    rejectDuplicateAndEmpty(n, name, "");
    return YamlReader(std::make_shared<const Node>(Node{n}), name, "");
  } catch (const YAML::Exception& e) {
    throw InputError(name, "", std::string("invalid YAML: ") + e.what());
  }
}

bool YamlReader::has(const std::string& key) const {
  const YAML::Node& n = node_->node;
  return n.IsMap() && n[key].IsDefined() && !n[key].IsNull();
}

bool YamlReader::isSequence(const std::string& key) const { return has(key) && node_->node[key].IsSequence(); }

std::vector<std::string> YamlReader::keys() const {
  std::vector<std::string> out;
  if (node_->node.IsMap())
    for (const auto& kv : node_->node) {
      // A complex key ("? [a, b]: 1") has no name to check against the allowed ones.
      if (!kv.first.IsScalar()) throw InputError(file_, path_, "a key must be a plain name, got a map or sequence as a key");
      out.push_back(kv.first.Scalar());
    }
  return out;
}

void YamlReader::fail(const std::string& key, const std::string& message) const {
  throw InputError(file_, keyPath(key), message);
}

namespace {
std::string scalarText(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}
}  // namespace

template <>
double YamlReader::require<double>(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  const YAML::Node n = node_->node[key];
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v))
    fail(key, "expected a number, got " + scalarText(n));
  if (!std::isfinite(v)) fail(key, "value must be finite, got " + scalarText(n));
  return v;
}

template <>
int YamlReader::require<int>(const std::string& key) const {
  const double v = require<double>(key);
  if (v != std::floor(v) || std::abs(v) > std::numeric_limits<int>::max())
    fail(key, "expected an integer, got " + scalarText(node_->node[key]));
  return static_cast<int>(v);
}

template <>
unsigned YamlReader::require<unsigned>(const std::string& key) const {
  const int v = require<int>(key);
  if (v < 0) fail(key, "must not be negative, got " + scalarText(node_->node[key]));
  return static_cast<unsigned>(v);
}

template <>
std::uint64_t YamlReader::require<std::uint64_t>(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  std::uint64_t v = 0;
  const YAML::Node n = node_->node[key];
  if (!n.IsScalar() || !YAML::convert<std::uint64_t>::decode(n, v) || n.Scalar().find('-') != std::string::npos)
    fail(key, "expected a non-negative integer, got " + scalarText(n));
  return v;
}

template <>
bool YamlReader::require<bool>(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  bool v = false;
  const YAML::Node n = node_->node[key];
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(key, "expected true or false, got " + scalarText(n));
  return v;
}

template <>
std::string YamlReader::require<std::string>(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  const YAML::Node n = node_->node[key];
  if (!n.IsScalar()) fail(key, "expected a string, got " + scalarText(n));
  return n.Scalar();
}

YamlReader YamlReader::child(const std::string& key) const {
  if (!has(key)) fail(key, "required section is missing");
  const YAML::Node n = node_->node[key];
  if (!n.IsMap()) fail(key, "expected a map, got " + scalarText(n));
  return YamlReader(std::make_shared<const Node>(Node{n}), file_, keyPath(key));
}

std::optional<YamlReader> YamlReader::optionalChild(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<YamlReader> YamlReader::sequence(const std::string& key) const {
  std::vector<YamlReader> out;
  if (!has(key)) return out;
  const YAML::Node n = node_->node[key];
  if (!n.IsSequence()) fail(key, "expected a list, got " + scalarText(n));
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = keyPath(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw InputError(file_, p, "expected a map, got " + scalarText(n[i]));
    out.push_back(YamlReader(std::make_shared<const Node>(Node{n[i]}), file_, p));
  }
  return out;
}

std::vector<double> YamlReader::requireDoubles(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  const YAML::Node n = node_->node[key];
  if (!n.IsSequence()) fail(key, "expected a list of numbers, got " + scalarText(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v))
      fail(key, "element " + std::to_string(i) + " is not a number: " + scalarText(n[i]));
    if (!std::isfinite(v))
      fail(key, "element " + std::to_string(i) + " must be finite, got " + scalarText(n[i]));
    out.push_back(v);
  }
  return out;
}

Vec3 YamlReader::requireVec3(const std::string& key) const {
  const auto v = requireDoubles(key);
  if (v.size() != 3) fail(key, "expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
  return Vec3(v[0], v[1], v[2]);
}

std::vector<std::vector<double>> YamlReader::requireDoubleRows(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  const YAML::Node n = node_->node[key];
  if (!n.IsSequence()) fail(key, "expected a list of lists of numbers, got " + scalarText(n));
  std::vector<std::vector<double>> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string row = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsSequence()) fail(row, "expected a list of numbers, got " + scalarText(n[i]));
    std::vector<double> values;
    for (std::size_t k = 0; k < n[i].size(); ++k) {
      double v = 0;
      if (!n[i][k].IsScalar() || !YAML::convert<double>::decode(n[i][k], v) || !std::isfinite(v))
        fail(row, "expected finite numbers, got " + scalarText(n[i][k]));
      values.push_back(v);
    }
    out.push_back(std::move(values));
  }
  return out;
}

void YamlReader::rejectUnknownKeys(const std::vector<std::string>& allowed) const {
  for (const std::string& k : keys()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(k, "unknown key (allowed: " + list + ")");
    }
  }
}

}  // namespace nbv
