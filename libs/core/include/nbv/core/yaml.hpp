#pragma once
// Reading YAML into plain config structs with errors that name the file and the key path
// (DESIGN.md example 2: a typo is an error, never a silent default).
//
//   YamlReader r = YamlReader::fromFile(path);
//   cfg.resolution_m = r.get("resolution_m", cfg.resolution_m);   // optional, default kept
//   auto sub = r.child("camera");                                  // nested map, path "camera"
//   r.rejectUnknownKeys({"resolution_m", "camera"});
// Every numeric value read through get/require is checked to be finite. A key given twice in one
// map, and a key given with no value (`resolution_m:` or `~`), are errors when the file is parsed:
// a forgotten number never becomes the default. Config structs are read through their
// declaration (nbv/core/config.hpp) rather than key by key. yaml-cpp stays inside yaml.cpp.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/error.hpp"
#include "nbv/core/types.hpp"

namespace nbv {

/// A YAML map node that knows which file and key path it came from, for error messages.
class YamlReader {
 public:
  /// Parses a file; throws InputError naming it when it is missing or not valid YAML.
  static YamlReader fromFile(const std::string& file);
  /// Parses a string (tests, embedded defaults); `name` stands in for the file in messages.
  static YamlReader fromString(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  /// The value at key converted to T, or `fallback` when the key is absent.
  template <typename T>
  T get(const std::string& key, const T& fallback) const {
    return has(key) ? require<T>(key) : fallback;
  }
  /// The value at key converted to T; InputError when absent or of the wrong type.
  template <typename T>
  T require(const std::string& key) const;

  /// A nested map; InputError when absent or not a map.
  YamlReader child(const std::string& key) const;
  std::optional<YamlReader> optionalChild(const std::string& key) const;
  /// Elements of a sequence at key, each as a reader with path "key[i]"; empty when absent.
  std::vector<YamlReader> sequence(const std::string& key) const;
  /// True when the value at key is a list (for keys that take a number or a list).
  bool isSequence(const std::string& key) const;

  /// Vec3 from a 3-element sequence [x, y, z].
  Vec3 requireVec3(const std::string& key) const;
  Vec3 getVec3(const std::string& key, const Vec3& fallback) const {
    return has(key) ? requireVec3(key) : fallback;
  }
  /// A numeric sequence of any length.
  std::vector<double> requireDoubles(const std::string& key) const;
  /// A list of numeric lists ([[x, y], ...]); errors name the row as "key[i]".
  std::vector<std::vector<double>> requireDoubleRows(const std::string& key) const;

  /// The keys of this map, in file order.
  std::vector<std::string> keys() const;
  /// InputError naming the first key not in `allowed`.
  void rejectUnknownKeys(const std::vector<std::string>& allowed) const;

  /// InputError for this node's key `key`: "<file>: <path.key>: <message>".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// "<file>: <path>" (or the file alone at the top level): the `where` of a section's errors.
  std::string where() const { return path_.empty() ? file_ : file_ + ": " + path_; }

 private:
  struct Node;  ///< the yaml-cpp node (yaml.cpp)
  YamlReader(std::shared_ptr<const Node> node, std::string file, std::string path);
  std::shared_ptr<const Node> node_;
  std::string file_;
  std::string path_;
};

template <>
double YamlReader::require<double>(const std::string& key) const;
template <>
int YamlReader::require<int>(const std::string& key) const;
template <>
unsigned YamlReader::require<unsigned>(const std::string& key) const;
template <>
std::uint64_t YamlReader::require<std::uint64_t>(const std::string& key) const;
template <>
bool YamlReader::require<bool>(const std::string& key) const;
template <>
std::string YamlReader::require<std::string>(const std::string& key) const;

}  // namespace nbv
