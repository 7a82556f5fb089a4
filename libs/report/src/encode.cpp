#include "encode.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "nbv/core/error.hpp"

namespace nbv::report::detail {

void walkRle(const nlohmann::json& rle, std::size_t count, int min_value, int max_value, const std::string& file,
             const std::string& field, const std::function<void(int value, std::size_t run)>& emit) {
  if (!rle.is_array()) throw InputError(file, field, "expected an RLE array [value, count, ...], got " + std::string(rle.type_name()));
  if (rle.size() % 2 != 0)
    throw InputError(file, field, "RLE array has odd length " + std::to_string(rle.size()) + " (pairs of value, count)");
  std::size_t total = 0;
  for (std::size_t p = 0; p < rle.size(); p += 2) {
    const auto& v = rle[p];
    const auto& n = rle[p + 1];
    if (!v.is_number_integer() || !n.is_number_integer())
      throw InputError(file, field + "[" + std::to_string(p) + "]", "RLE entries must be integers, got " + v.dump() + ", " + n.dump());
    const long long value = v.get<long long>();
    const long long run = n.get<long long>();
    if (value < min_value || value > max_value)
      throw InputError(file, field + "[" + std::to_string(p) + "]",
                       "value " + std::to_string(value) + " outside [" + std::to_string(min_value) + ", " + std::to_string(max_value) + "]");
    if (run < 0 || static_cast<unsigned long long>(run) > count - total)
      throw InputError(file, field + "[" + std::to_string(p + 1) + "]",
                       "run length " + std::to_string(run) + " overflows grid.count " + std::to_string(count));
    emit(static_cast<int>(value), static_cast<std::size_t>(run));
    total += static_cast<std::size_t>(run);
  }
  if (total != count)
    throw InputError(file, field, "RLE expands to " + std::to_string(total) + " entries, grid.count is " + std::to_string(count));
}

std::vector<int> expandRle(const nlohmann::json& rle, std::size_t count, int min_value, int max_value,
                           const std::string& file, const std::string& field) {
  std::vector<int> out;
  out.reserve(count);
  walkRle(rle, count, min_value, max_value, file, field, [&out](int v, std::size_t run) { out.insert(out.end(), run, v); });
  return out;
}

VoxelStates expandStates(const nlohmann::json& rle, std::size_t count, const std::string& file, const std::string& field) {
  VoxelStates out;
  out.reserve(count);
  walkRle(rle, count, 0, 2, file, field,
          [&out](int v, std::size_t run) { out.insert(out.end(), run, static_cast<std::uint8_t>(v)); });
  return out;
}

std::vector<std::int64_t> deltaEncodeIndices(const nlohmann::json& indices, std::size_t count,
                                             const std::string& file, const std::string& field) {
  if (!indices.is_array()) throw InputError(file, field, "expected an array of voxel indices, got " + std::string(indices.type_name()));
  std::vector<std::int64_t> v;
  v.reserve(indices.size());
  for (std::size_t n = 0; n < indices.size(); ++n) {
    const auto& e = indices[n];
    if (!e.is_number_integer() || e.get<long long>() < 0 || static_cast<unsigned long long>(e.get<long long>()) >= count)
      throw InputError(file, field + "[" + std::to_string(n) + "]",
                       "voxel index " + e.dump() + " outside [0, grid.count = " + std::to_string(count) + ")");
    v.push_back(e.get<std::int64_t>());
  }
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  for (std::size_t n = v.size(); n-- > 1;) v[n] -= v[n - 1];
  return v;
}

std::string gzip(std::string_view bytes) {
  z_stream zs{};
  // windowBits 15 + 16: gzip header and trailer.
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw std::runtime_error("zlib: deflateInit2 failed");
  std::string out(deflateBound(&zs, static_cast<uLong>(bytes.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  zs.avail_in = static_cast<uInt>(bytes.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  const std::size_t written = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error("zlib: deflate did not finish");
  out.resize(written);
  return out;
}

std::string gunzip(std::string_view bytes) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 16) != Z_OK) throw std::runtime_error("zlib: inflateInit2 failed");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  zs.avail_in = static_cast<uInt>(bytes.size());
  std::string out;
  char buf[65536];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof(buf);
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&zs);
      throw std::runtime_error("zlib: inflate failed");
    }
    out.append(buf, sizeof(buf) - zs.avail_out);
  }
  inflateEnd(&zs);
  return out;
}

namespace {
constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string base64(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t n = 0;
  for (; n + 2 < bytes.size(); n += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[n]) << 16) | (static_cast<unsigned char>(bytes[n + 1]) << 8) |
                       static_cast<unsigned char>(bytes[n + 2]);
    out += kB64[(v >> 18) & 63];
    out += kB64[(v >> 12) & 63];
    out += kB64[(v >> 6) & 63];
    out += kB64[v & 63];
  }
  if (n < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[n]) << 16;
    if (n + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[n + 1]) << 8;
    out += kB64[(v >> 18) & 63];
    out += kB64[(v >> 12) & 63];
    out += n + 1 < bytes.size() ? kB64[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string unbase64(std::string_view text) {
  std::string out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : text) {
    const char* p = std::find(kB64, kB64 + 64, c);
    if (p == kB64 + 64) continue;  // padding, whitespace
    acc = (acc << 6) | static_cast<unsigned>(p - kB64);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xFF);
    }
  }
  return out;
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fillTemplate(std::string_view page_template, const std::string& title, const std::string& gzipped_data) {
  std::string html(page_template);
  const auto replaceOnce = [&html](const std::string& key, const std::string& value) {
    const auto at = html.find(key);
    if (at == std::string::npos) throw std::logic_error("page template lacks " + key);
    html.replace(at, key.size(), value);
  };
  replaceOnce("@@NBV_TITLE@@", htmlEscape(title));
  replaceOnce("@@NBV_DATA@@", base64(gzipped_data));
  return html;
}

double roundTo(double x, int decimals) {
  // Dividing the rounded integer (rather than multiplying by a step) gives the double nearest the
  // decimal, so the JSON shows 0.3, not 0.30000000000000004.
  const double scale = std::pow(10.0, decimals);
  return std::round(x * scale) / scale;
}

}  // namespace nbv::report::detail
