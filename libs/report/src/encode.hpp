#pragma once
// Compact encodings of the report's embedded data (private to the report module; the JS side in
// report/src/data.js decodes them). Exposed in a header so the unit tests can check round trips.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace nbv::report::detail {

/// Expands a run file's RLE array ([value0, count0, value1, count1, ...]) to exactly `count`
/// values in [min_value, max_value]. Throws InputError naming file, field and the bad value.
std::vector<int> expandRle(const nlohmann::json& rle, std::size_t count, int min_value, int max_value,
                           const std::string& file, const std::string& field);

/// Run-length encodes values (the run files' convention).
std::vector<int> encodeRle(const std::vector<int>& values);

/// The value the diff encoding uses for "unchanged since the previous kept map".
inline constexpr int kUnchanged = 3;

/// RLE of `cur` where entries equal to `prev` become kUnchanged: maps change little between
/// iterations, so these runs are long.
std::vector<int> encodeDiffRle(const std::vector<int>& prev, const std::vector<int>& cur);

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

/// x rounded to `decimals` decimal places (shorter numbers in the JSON; positions to 0.1 mm).
double roundTo(double x, int decimals);

}  // namespace nbv::report::detail
