#pragma once
// The run files' visitors of the record declarations (nbv/exploration/records.hpp, LoopState in
// explorer.hpp): JSON writing and reading of the fields of one file (a RecordSink), and the key
// list. Private to io.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "json_values.hpp"
#include "nbv/core/error.hpp"
#include "nbv/exploration/explorer.hpp"

namespace nbv::io::detail {

inline nlohmann::json pose(const Isometry3& T) {
  const Quat q(T.rotation());
  return {{"position", vec(Vec3(T.translation()))}, {"quaternion", nlohmann::json::array({q.w(), q.x(), q.y(), q.z()})}};
}

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

/// Writes the declared fields that go to `sink` into a JSON object. Voxel lists become sorted
/// linear indices of `grid` (only the iteration file has them).
class JsonWriter {
 public:
  /// Fields carrying a flag of `exclude` are left out (kCheckpointBinary: written elsewhere).
  JsonWriter(nlohmann::json& out, unsigned sink, const map::VoxelGrid* grid = nullptr, unsigned exclude = 0)
      : out_(out), sink_(sink), grid_(grid), exclude_(exclude) {
    if (!out_.is_object()) out_ = nlohmann::json::object();
  }

  template <typename T>
  void operator()(const char* key, const T& value, unsigned sinks, const char* /*doc*/) {
    if (!(sinks & sink_) || (sinks & exclude_)) return;
    if constexpr (IsOptional<T>::value)
      if (!value && (sinks & exploration::kOmitEmpty)) return;
    out_[key] = encode(value);
  }
  void pose(const Isometry3& T, unsigned sinks, const char* /*doc*/) {
    if (!(sinks & sink_)) return;
    out_.update(detail::pose(T));
  }
  template <typename Fill>
  void object(const char* key, unsigned sinks, const char* /*doc*/, Fill&& fill) {
    if (!(sinks & sink_)) return;
    nlohmann::json sub = nlohmann::json::object();
    JsonWriter w(sub, sink_, grid_, exclude_);
    fill(w);
    out_[key] = std::move(sub);
  }

 private:
  template <typename T>
  nlohmann::json encode(const T& v) const {
    if constexpr (std::is_enum_v<T>) {
      using exploration::toString;
      return toString(v);
    } else {
      return nlohmann::json(v);
    }
  }
  nlohmann::json encode(const std::string& s) const { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); }
  template <typename T>
  nlohmann::json encode(const std::optional<T>& v) const {
    return v ? encode(*v) : nlohmann::json(nullptr);
  }
  nlohmann::json encode(const Vec3& v) const { return vec(v); }
  nlohmann::json encode(const VectorX& v) const { return vec(v); }
  nlohmann::json encode(const Isometry3& T) const { return detail::pose(T); }
  nlohmann::json encode(const std::pair<std::size_t, std::size_t>& p) const { return {p.first, p.second}; }
  template <typename T, std::size_t N>
  nlohmann::json encode(const T (&a)[N]) const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& x : a) out.push_back(encode(x));
    return out;
  }
  nlohmann::json encode(const exploration::CandidateRecord& c) const {
    nlohmann::json j;
    JsonWriter w(j, sink_, grid_);
    exploration::declare(w, c);
    return j;
  }
  nlohmann::json encode(const exploration::PlacedView& p) const {
    nlohmann::json j;
    JsonWriter w(j, sink_, grid_);
    exploration::declare(w, p);
    return j;
  }
  nlohmann::json encode(const std::vector<map::VoxelIndex>& voxels) const;
  nlohmann::json encode(const std::vector<map::Cluster>& clusters) const;
  nlohmann::json encode(const scoring::VisibilityWeights::MissMap& misses) const;
  template <typename T>
  nlohmann::json encode(const std::vector<T>& v) const {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& x : v) a.push_back(encode(x));
    return a;
  }

  nlohmann::json& out_;
  unsigned sink_;
  const map::VoxelGrid* grid_;
  unsigned exclude_;
};

/// Reads the declared fields of `sink` from a JSON object: InputError naming `file` and the key
/// when one is missing (unless declared kOmitEmpty) or malformed. Values computed from other
/// fields (passed as temporaries) are not read.
class JsonReader {
 public:
  /// Fields carrying a flag of `exclude` are not read (kCheckpointBinary: read elsewhere).
  JsonReader(const nlohmann::json& in, unsigned sink, std::string file, unsigned exclude = 0)
      : in_(in), sink_(sink), file_(std::move(file)), exclude_(exclude) {}

  template <typename T>
  void operator()(const char* key, T&& value, unsigned sinks, const char* /*doc*/) {
    using U = std::remove_reference_t<T>;
    if constexpr (std::is_lvalue_reference_v<T> && !std::is_const_v<U> && !std::is_enum_v<U>) {
      if (!(sinks & sink_) || (sinks & exclude_)) return;
      if (!in_.contains(key)) {
        if (sinks & exploration::kOmitEmpty) return;
        throw InputError(file_, key, "missing");
      }
      decode(key, in_.at(key), value);
    }
  }
  void pose(const Isometry3&, unsigned, const char*) {}
  template <typename Fill>
  void object(const char* key, unsigned sinks, const char* /*doc*/, Fill&& fill) {
    if (!(sinks & sink_)) return;
    if (!in_.contains(key)) throw InputError(file_, key, "missing");
    JsonReader r(in_.at(key), sink_, file_, exclude_);
    fill(r);
  }

 private:
  template <typename T>
  void decode(const char* key, const nlohmann::json& j, T& v) const {
    try {
      v = j.get<T>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file_, key, std::string("malformed: ") + e.what());
    }
  }
  // The writer writes an empty string as null (JsonWriter::encode).
  void decode(const char* key, const nlohmann::json& j, std::string& v) const {
    if (j.is_null()) {
      v.clear();
      return;
    }
    if (!j.is_string()) throw InputError(file_, key, "malformed: expected a string");
    v = j.get<std::string>();
  }
  template <typename T>
  void decode(const char* key, const nlohmann::json& j, std::optional<T>& v) const {
    if (j.is_null()) {
      v.reset();
      return;
    }
    T x{};
    decode(key, j, x);
    v = x;
  }
  template <typename T, std::size_t N>
  void decode(const char* key, const nlohmann::json& j, T (&v)[N]) const {
    if (!j.is_array() || j.size() != N) throw InputError(file_, key, "expected a list of " + std::to_string(N));
    for (std::size_t i = 0; i < N; ++i) decode(key, j[i], v[i]);
  }
  void decode(const char* key, const nlohmann::json& j, Vec3& v) const;
  void decode(const char* key, const nlohmann::json& j, std::vector<VectorX>& v) const;
  void decode(const char* key, const nlohmann::json& j, std::vector<Vec3>& v) const;
  void decode(const char* key, const nlohmann::json& j, std::vector<std::pair<std::size_t, std::size_t>>& v) const;
  void decode(const char* key, const nlohmann::json& j, scoring::VisibilityWeights::MissMap& v) const;
  void decode(const char* key, const nlohmann::json& j, std::vector<exploration::PlacedView>& v) const;

  const nlohmann::json& in_;
  unsigned sink_;
  std::string file_;
  unsigned exclude_;
};

/// The keys a declaration writes to `sink`, in declaration order (sub-objects by their key).
class KeyLister {
 public:
  explicit KeyLister(unsigned sink) : sink_(sink) {}
  std::vector<std::string> keys;
  template <typename T>
  void operator()(const char* key, T&&, unsigned sinks, const char*) {
    if (sinks & sink_) keys.emplace_back(key);
  }
  void pose(const Isometry3&, unsigned sinks, const char*) {
    if (sinks & sink_) keys.insert(keys.end(), {"position", "quaternion"});
  }
  template <typename Fill>
  void object(const char* key, unsigned sinks, const char*, Fill&&) {
    if (sinks & sink_) keys.emplace_back(key);
  }

 private:
  unsigned sink_;
};

/// Key, files and doc of every declared field, sub-objects' fields as "object.key".
class DocLister {
 public:
  struct Row {
    std::string key;
    unsigned sinks;
    std::string doc;
  };
  std::vector<Row> rows;
  template <typename T>
  void operator()(const char* key, T&&, unsigned sinks, const char* doc) {
    rows.push_back({prefix_ + key, sinks, doc});
  }
  void pose(const Isometry3&, unsigned sinks, const char* doc) {
    rows.push_back({prefix_ + "position", sinks, std::string(doc) + ": position [x, y, z]"});
    rows.push_back({prefix_ + "quaternion", sinks, std::string(doc) + ": quaternion [w, x, y, z]"});
  }
  template <typename Fill>
  void object(const char* key, unsigned sinks, const char* doc, Fill&& fill) {
    rows.push_back({prefix_ + key, sinks, doc});
    DocLister sub;
    sub.prefix_ = prefix_ + key + ".";
    fill(sub);
    rows.insert(rows.end(), sub.rows.begin(), sub.rows.end());
  }

 private:
  std::string prefix_;
};

/// iterations.csv's columns: the record's kIterationRow keys.
const std::vector<std::string>& iterationRowKeys();

}  // namespace nbv::io::detail
