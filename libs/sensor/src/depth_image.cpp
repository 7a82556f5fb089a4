#include "nbv/sensor/depth_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "nbv/core/error.hpp"

namespace nbv::sensor {

PointCloud depthImageToWorldCloud(const DepthImageView& image, const CameraInfoView& info, const Isometry3& T_W_O,
                                  double no_return_depth_m, std::size_t* no_return) {
  const std::string what = "depth image from frame '" + image.frame_id + "'";
  const bool mm = image.encoding == "16UC1" || image.encoding == "mono16";
  if (!mm && image.encoding != "32FC1")
    throw InputError(what + ": encoding '" + image.encoding + "' (expected 16UC1 in mm or 32FC1 in m)");
  if (info.width != 0 && (info.width != image.width || info.height != image.height))
    throw InputError(what + ": CameraInfo is " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                     ", the image " + std::to_string(image.width) + "x" + std::to_string(image.height));
  if (info.binning_x > 1 || info.binning_y > 1 || info.roi_width != 0 || info.roi_height != 0)
    throw InputError(what + ": CameraInfo binning or region of interest is not supported");
  const double fx = info.K[0], cx = info.K[2], fy = info.K[4], cy = info.K[5];
  if (!(fx > 0) || !(fy > 0)) throw InputError(what + ": CameraInfo K has fx or fy <= 0 (no calibration?)");
  const std::size_t bytes = mm ? 2 : 4;
  if (std::size_t(image.step) < bytes * image.width || std::size_t(image.step) * image.height > image.size)
    throw InputError(what + ": data shorter than step x height");
  const bool swap = image.big_endian != (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__);
  PointCloud out;
  out.origin_W = T_W_O.translation();
  out.points_W.reserve(std::size_t(image.width) * image.height);
  std::size_t missing = 0;
  for (std::uint32_t v = 0; v < image.height; ++v) {
    const std::uint8_t* row = image.data + std::size_t(v) * image.step;
    for (std::uint32_t u = 0; u < image.width; ++u) {
      std::uint8_t raw[4];
      std::memcpy(raw, row + u * bytes, bytes);
      if (swap) std::reverse(raw, raw + bytes);
      double z;
      if (mm) {
        std::uint16_t d;
        std::memcpy(&d, raw, 2);
        z = d == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.001 * d;
      } else {
        float d;
        std::memcpy(&d, raw, 4);
        z = d;
      }
      const double rx = (u - cx) / fx, ry = (v - cy) / fy;
      if (!std::isfinite(z) || z <= 0) {
        ++missing;
        if (no_return_depth_m > 0)
          out.no_return_W.push_back((T_W_O * (Vec3(rx, ry, 1.0) * no_return_depth_m)).cast<float>());
        continue;
      }
      out.points_W.push_back((T_W_O * Vec3(rx * z, ry * z, z)).cast<float>());
    }
  }
  if (no_return) *no_return = missing;
  return out;
}

}  // namespace nbv::sensor
