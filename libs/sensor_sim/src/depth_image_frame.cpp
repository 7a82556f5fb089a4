#include "nbv/sensor_sim/depth_image_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace nbv::sensor_sim {

DepthImageFrame renderDepthImage(const PointCloud& cloud_W, const Isometry3& T_C_W,
                                 const sensor::CameraIntrinsics& in, const std::string& encoding) {
  if (encoding != "16UC1" && encoding != "32FC1")
    throw std::invalid_argument("depth image encoding must be 16UC1 or 32FC1, got '" + encoding + "'");
  const bool mm = encoding == "16UC1";
  DepthImageFrame img;
  img.encoding = encoding;
  img.width = static_cast<std::uint32_t>(in.width);
  img.height = static_cast<std::uint32_t>(in.height);
  img.big_endian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
  img.step = img.width * (mm ? 2 : 4);
  std::vector<float> depth(std::size_t(in.width) * in.height, std::numeric_limits<float>::quiet_NaN());
  for (const Vec3f& pw : cloud_W.points_W) {
    const Vec3 pc = T_C_W * pw.cast<double>();
    const auto uv = in.project(pc);
    if (!uv) continue;
    const int u = static_cast<int>(std::floor((*uv)(0))), v = static_cast<int>(std::floor((*uv)(1)));
    if (u < 0 || v < 0 || u >= in.width || v >= in.height) continue;
    depth[std::size_t(v) * in.width + u] = static_cast<float>(pc.z());
  }
  img.data.resize(std::size_t(img.step) * img.height);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (mm) {
      const std::uint16_t d =
          std::isfinite(depth[i]) ? static_cast<std::uint16_t>(std::clamp(std::lround(depth[i] * 1000.0f), 1L, 65535L)) : 0;
      std::memcpy(img.data.data() + 2 * i, &d, 2);
    } else {
      std::memcpy(img.data.data() + 4 * i, &depth[i], 4);
    }
  }
  img.K = {in.fx, 0, in.cx - 0.5, 0, in.fy, in.cy - 0.5, 0, 0, 1};
  img.P = {in.fx, 0, in.cx - 0.5, 0, 0, in.fy, in.cy - 0.5, 0, 0, 0, 1, 0};
  return img;
}

}  // namespace nbv::sensor_sim
