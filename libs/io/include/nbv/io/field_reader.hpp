#pragma once
// Reading run files of any version through the record declarations (nbv/exploration/records.hpp,
// io::WriterTotals): the readers of run directories (nbv compare's results, the report, the
// Python door) name no key of their own, so a field declared once reaches them all.

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "nbv/core/types.hpp"

namespace nbv::io {

/// A visitor of a declaration that reads the scalar fields of one file (`sink`, a RecordSink) that
/// a JSON object holds. Run directories written before a field was declared lack its key, and a
/// judge that was absent left null: such a field keeps its value, and read() tells which fields
/// were found. A value of the wrong JSON type counts as absent (the readers list, they do not
/// resume: io's own reader of the checkpoint is the strict one). Only numbers, booleans, strings
/// and their optionals are read; an enum is kept as its text (text()). Values computed from other
/// fields (passed as temporaries) and sub-objects are not read; every key of `sink` the
/// declaration names, read or not, and its JSON value is in values().
class FieldReader {
 public:
  FieldReader(const nlohmann::json& in, unsigned sink) : in_(in), sink_(sink) {}

  template <typename T>
  void operator()(const char* key, T&& value, unsigned sinks, const char* /*doc*/) {
    using U = std::remove_reference_t<T>;
    if (!(sinks & sink_) || !in_.is_object()) return;
    const auto it = in_.find(key);
    if (it == in_.end()) return;
    values_[key] = *it;
    if constexpr (std::is_lvalue_reference_v<T> && !std::is_const_v<U>) {
      if constexpr (std::is_enum_v<U>) {
        if (it->is_string()) text_[&value] = it->template get<std::string>();
      } else if (decode(*it, value)) {
        read_[&value] = true;
      }
    }
  }
  void pose(const Isometry3&, unsigned, const char*) {}
  template <typename Fill>
  void object(const char*, unsigned, const char*, Fill&&) {}

  /// The field's value if the file had it, else nullopt (an optional field: its value).
  template <typename T>
  std::optional<T> ifRead(const T& field) const {
    return read_.count(&field) ? std::optional<T>(field) : std::nullopt;
  }
  template <typename T>
  std::optional<T> ifRead(const std::optional<T>& field) const {
    return field;
  }
  /// An enum field's text as the file spells it ("" when absent).
  template <typename E>
  std::string text(const E& field) const {
    const auto it = text_.find(&field);
    return it == text_.end() ? std::string() : it->second;
  }
  /// The declared keys of `sink` the file has, with their values.
  const nlohmann::json& values() const { return values_; }

 private:
  template <typename T>
  static bool decode(const nlohmann::json& j, T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      if (!j.is_boolean()) return false;
      v = j.get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!j.is_number_integer() || (std::is_unsigned_v<T> && j.get<long long>() < 0)) return false;
      v = j.get<T>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!j.is_number()) return false;
      v = j.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!j.is_string()) return false;
      v = j.get<std::string>();
    } else {
      return decodeOptional(j, v);
    }
    return true;
  }
  template <typename T>
  static bool decodeOptional(const nlohmann::json& j, std::optional<T>& v) {
    T x{};
    if (!decode(j, x)) return false;
    v = x;
    return true;
  }
  template <typename T>
  static bool decodeOptional(const nlohmann::json&, T&) {
    return false;  // lists, maps and structs: only the strict reader reads those
  }

  const nlohmann::json& in_;
  unsigned sink_;
  nlohmann::json values_ = nlohmann::json::object();
  std::map<const void*, bool> read_;
  std::map<const void*, std::string> text_;
};

}  // namespace nbv::io
