#pragma once
// Compact encodings of the report's embedded data (private to the report module; the JS side in
// report/src/data.js decodes them). Exposed in a header so the unit tests can check round trips.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace nbv::report::detail {

/// Calls emit(value, run) for each pair of a run file's RLE array ([value0, count0, ...]) after
/// checking it: integers, values in [min_value, max_value], runs summing to exactly `count`.
/// Throws InputError naming file, field and the bad value.
void walkRle(const nlohmann::json& rle, std::size_t count, int min_value, int max_value, const std::string& file,
             const std::string& field, const std::function<void(int value, std::size_t run)>& emit);

/// Expands an RLE array to exactly `count` values in [min_value, max_value] (see walkRle).
std::vector<int> expandRle(const nlohmann::json& rle, std::size_t count, int min_value, int max_value,
                           const std::string& file, const std::string& field);

/// Voxel states (0 unknown, 1 free, 2 occupied), one byte each: at 10 mm a map is 3.5 M voxels.
using VoxelStates = std::vector<std::uint8_t>;

/// Expands a map RLE (values 0..2) to bytes (see walkRle).
VoxelStates expandStates(const nlohmann::json& rle, std::size_t count, const std::string& file, const std::string& field);

/// Run-length encodes values (the run files' convention).
template <class Values>
std::vector<int> encodeRle(const Values& values) {
  std::vector<int> r;
  for (std::size_t n = 0; n < values.size();) {
    std::size_t m = n;
    while (m < values.size() && values[m] == values[n]) ++m;
    r.push_back(static_cast<int>(values[n]));
    r.push_back(static_cast<int>(m - n));
    n = m;
  }
  return r;
}

/// The value the diff encoding uses for "unchanged since the previous kept map".
inline constexpr int kUnchanged = 3;

/// RLE of `cur` where entries equal to `prev` become kUnchanged: maps change little between
/// iterations, so these runs are long.
template <class Values>
std::vector<int> encodeDiffRle(const Values& prev, const Values& cur) {
  if (prev.size() != cur.size()) throw std::logic_error("encodeDiffRle: maps of different sizes");
  const auto at = [&](std::size_t n) { return cur[n] == prev[n] ? kUnchanged : static_cast<int>(cur[n]); };
  std::vector<int> r;
  for (std::size_t n = 0; n < cur.size();) {
    const int v = at(n);
    std::size_t m = n + 1;
    while (m < cur.size() && at(m) == v) ++m;
    r.push_back(v);
    r.push_back(static_cast<int>(m - n));
    n = m;
  }
  return r;
}

/// Sorted, de-duplicated linear voxel indices as first value then differences. Throws InputError
/// when an index is outside [0, count).
std::vector<std::int64_t> deltaEncodeIndices(const nlohmann::json& indices, std::size_t count,
                                             const std::string& file, const std::string& field);

/// gzip (RFC 1952) of the bytes, as DecompressionStream('gzip') in the browser reads it.
std::string gzip(std::string_view bytes);

/// Standard base64 with padding.
std::string base64(std::string_view bytes);

/// Inverse of gzip(), for the tests.
std::string gunzip(std::string_view bytes);

/// Inverse of base64(), for the tests.
std::string unbase64(std::string_view text);

/// Text with &, <, > and " as HTML entities.
std::string htmlEscape(const std::string& s);

/// A page template (report or compare) with its title (escaped here) and its data (gzip of the
/// JSON text, put in as base64) filled in.
std::string fillTemplate(std::string_view page_template, const std::string& title, const std::string& gzipped_data);

/// x rounded to `decimals` decimal places (shorter numbers in the JSON; positions to 0.1 mm).
double roundTo(double x, int decimals);

}  // namespace nbv::report::detail
