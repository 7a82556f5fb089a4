#include <png.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "nbv/core/error.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

namespace nbv::sensor_sim {

void writeDepthPng(const std::string& path, const DepthImage& depth) {
  std::unique_ptr<FILE, int (*)(FILE*)> fp(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!fp) throw InputError(path, "", "cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) throw InputError(path, "", "libpng: cannot create write struct");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw InputError(path, "", "libpng: cannot create info struct");
  }
  // PNG rows are big-endian 16-bit; millimetres clamp at 65.535 m, far beyond any sensor range.
  std::vector<png_byte> rows(static_cast<std::size_t>(depth.width) * depth.height * 2);
  for (std::size_t i = 0; i < depth.depth_m.size(); ++i) {
    const float d = depth.depth_m[i];
    const long mm = d > 0 ? std::lround(std::min(d * 1000.0f, 65535.0f)) : 0;
    rows[2 * i] = static_cast<png_byte>((mm >> 8) & 0xFF);
    rows[2 * i + 1] = static_cast<png_byte>(mm & 0xFF);
  }
  std::vector<png_bytep> row_ptrs(static_cast<std::size_t>(depth.height));
  for (int v = 0; v < depth.height; ++v) row_ptrs[v] = rows.data() + static_cast<std::size_t>(v) * depth.width * 2;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw InputError(path, "", "libpng: write failed");
  }
  png_init_io(png, fp.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(depth.width), static_cast<png_uint_32>(depth.height), 16,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, row_ptrs.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

}  // namespace nbv::sensor_sim
