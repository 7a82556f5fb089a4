#pragma once
// One declaration per config struct (issue 13). Each struct has, next to it, a function
//
//   template <class V> void declare(V& v, MapConfig& c) {
//     v("resolution_m", c.resolution_m, "voxel side (paper Table 1)", Check::range(0.001, 10));
//     v.rule("clamp_min", c.clamp_min < c.clamp_max, "must be below clamp_max");
//   }
//
// listing every field once with its file key, a doc string and the check its value must pass,
// plus the rules that tie fields together. Everything else comes from visiting it:
//   - reading (config::read: unknown keys are errors, absent keys keep the struct's default),
//   - validation (config::validate, also for a struct built in code),
//   - the key list (config::keysOf) and the JSON/YAML dump (nbv/io/engine_config.hpp).
// Defaults stay the struct's member initialisers. A visitor V provides
//   operator()(key, field&, doc[, check]), rule(key, ok, message), section(key, sub[, loader]).
// Field types: bool, int, unsigned, std::uint64_t, double, std::string, Vec3 and std::optional of
// double or Vec3 (absent = none). No yaml-cpp type appears here: the reader goes through YamlReader.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/error.hpp"
#include "nbv/core/types.hpp"
#include "nbv/core/yaml.hpp"

namespace nbv::config {

/// What one value must satisfy. A default Check accepts anything; the message of a failed
/// check says the rule and the value ("must be in [0, 1], got 2").
class Check {
 public:
  Check() = default;
  static Check above(double lo);             ///< v > lo
  static Check atLeast(double lo);           ///< v >= lo
  static Check atMost(double hi);            ///< v <= hi
  /// v in the interval; `lo_open`/`hi_open` exclude the bound.
  static Check range(double lo, double hi, bool lo_open = false, bool hi_open = false);
  static Check oneOf(std::vector<std::string> allowed);  ///< a string from the list
  static Check nonZero();                    ///< a Vec3 of non-zero length
  /// Also requires a finite value (by default `above(0)` accepts infinity); `Check().finite()`
  /// requires only that.
  Check finite() const;

  /// The rule in words ("in [0, 1]", "> 0, finite", "one of a, b"); empty for a default Check.
  std::string describe() const;

  /// The failure message, empty when the value passes. NaN fails every numeric check.
  std::string operator()(double v) const;
  std::string operator()(const std::string& v) const;
  std::string operator()(const Vec3& v) const;
  std::string operator()(bool) const { return {}; }
  std::string operator()(int v) const { return (*this)(static_cast<double>(v)); }
  std::string operator()(unsigned v) const { return (*this)(static_cast<double>(v)); }
  std::string operator()(std::uint64_t v) const { return (*this)(static_cast<double>(v)); }
  template <typename T>
  std::string operator()(const std::optional<T>& v) const {
    return v ? (*this)(*v) : std::string();
  }

 private:
  enum class Kind { Any, Range, OneOf, NonZero };
  Kind kind_ = Kind::Any;
  double lo_ = 0, hi_ = 0;
  bool has_lo_ = false, has_hi_ = false, lo_open_ = false, hi_open_ = false, finite_ = false;
  std::vector<std::string> allowed_;
};

/// Decimal text that reads back to the same double: 6 significant digits (as a stream prints, "0.04",
/// "1e-09", "10") or, where those do not read back, as many as it takes ("0.1000004").
std::string num(double v);

/// How a section's validation errors name a key when read from a file. Both forms are kept
/// because the messages users (and tests) see predate the declarations:
///   Section: "<file>: map: resolution_m: ..."   KeyPath: "<file>: stop.score_threshold: ..."
enum class ErrorStyle { Section, KeyPath };
/// The style of a struct; a struct that wants KeyPath declares an overload next to it.
template <typename S>
constexpr ErrorStyle errorStyle(const S*) {
  return ErrorStyle::Section;
}

/// Validation visitor: throws InputError for the first field that fails its check or rule.
class Validator {
 public:
  /// Errors read "<where>: <key>: <message>" (Section) or "<where>: <prefix><key>: ..." (KeyPath).
  explicit Validator(std::string where, std::string key_prefix = "")
      : where_(std::move(where)), prefix_(std::move(key_prefix)) {}
  template <typename T>
  void operator()(const char* key, const T& value, const char* /*doc*/, const Check& check = {}) {
    const std::string message = check(value);
    if (!message.empty()) throw InputError(where_, prefix_ + key, message);
  }
  void rule(const char* key, bool ok, const std::string& message) {
    if (!ok) throw InputError(where_, prefix_ + key, message);
  }
  template <typename S, typename... Loader>
  void section(const char* key, S& sub, Loader&&...);

 private:
  std::string where_, prefix_;
};

/// Key visitor: the keys a declaration reads, in declaration order.
struct KeyLister {
  std::vector<std::string> keys;
  template <typename T>
  void operator()(const char* key, T&, const char*, const Check& = {}) {
    keys.emplace_back(key);
  }
  void rule(const char*, bool, const std::string&) {}
  template <typename S, typename... Loader>
  void section(const char* key, S&, Loader&&...) {
    keys.emplace_back(key);
  }
};

template <typename S>
std::vector<std::string> keysOf(const S& config) {
  KeyLister k;
  S copy = config;  // declarations take a mutable struct (one form serves the reader too)
  declare(k, copy);
  return k.keys;
}

/// Checks a struct built in code (or read) against its declaration; `where` prefixes the errors.
template <typename S>
void validate(const S& config, const std::string& where) {
  Validator v(where);
  S copy = config;  // declarations take a mutable struct (one form serves the reader too)
  declare(v, copy);
}

/// The file's form of validate: errors name the file and section in the struct's ErrorStyle.
template <typename S>
void validateRead(const S& config, const YamlReader& r) {
  const S* tag = nullptr;
  if (errorStyle(tag) == ErrorStyle::KeyPath) {
    Validator v(r.file(), r.path().empty() ? "" : r.path() + ".");
    S copy = config;
    declare(v, copy);
  } else {
    validate(config, r.where());
  }
}

/// Reading visitor over one YAML map.
class Reader {
 public:
  explicit Reader(const YamlReader& r) : r_(r) {}
  template <typename T>
  void operator()(const char* key, T& value, const char*, const Check& = {}) {
    value = r_.get<T>(key, value);
  }
  void operator()(const char* key, Vec3& value, const char*, const Check& = {}) { value = r_.getVec3(key, value); }
  void operator()(const char* key, std::optional<Vec3>& value, const char*, const Check& = {}) {
    if (r_.has(key)) value = r_.requireVec3(key);
  }
  void operator()(const char* key, std::optional<double>& value, const char*, const Check& = {}) {
    if (r_.has(key)) value = r_.require<double>(key);
  }
  void rule(const char*, bool, const std::string&) {}
  /// A nested section read by its own declaration, or by `loader(const YamlReader&) -> S` when
  /// its file form differs from its fields (the camera's fov form).
  template <typename S, typename... Loader>
  void section(const char* key, S& sub, Loader&&... loader);

 private:
  const YamlReader& r_;
};

/// Reads a section into `config` (absent keys keep its values): unknown keys first, then the
/// fields, then validation, all naming the file and key path.
template <typename S>
void read(const YamlReader& r, S& config) {
  r.rejectUnknownKeys(keysOf(config));
  Reader reader(r);
  declare(reader, config);
  validateRead(config, r);
}

/// A struct read from a section, starting from its defaults.
template <typename S>
S load(const YamlReader& r) {
  S config;
  read(r, config);
  return config;
}

template <typename S, typename... Loader>
void Reader::section(const char* key, S& sub, Loader&&... loader) {
  const std::optional<YamlReader> child = r_.optionalChild(key);
  if (!child) return;
  if constexpr (sizeof...(Loader) == 0) {
    read(*child, sub);
  } else {
    sub = (loader(*child), ...);
  }
}

template <typename S, typename... Loader>
void Validator::section(const char* key, S& sub, Loader&&...) {
  validate(sub, where_.empty() ? std::string(key) : where_ + ": " + key);
}

}  // namespace nbv::config
