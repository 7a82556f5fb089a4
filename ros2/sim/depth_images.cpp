#include "depth_images.hpp"

#include "nbv/sensor_sim/depth_image_frame.hpp"
#include "nbv/core/error.hpp"
#include "nbv/ros2/messages.hpp"

namespace nbv::ros2 {

namespace {
TopicSpec spec(const std::string& name) { return topicSpec(explorerTopics(), name, /*reverse=*/true); }
}  // namespace

DepthImagePublisher::DepthImagePublisher(Participant& participant, std::string encoding, std::string camera_frame)
    : encoding_(std::move(encoding)), frame_(std::move(camera_frame)), image_(participant, spec("/depth/image")),
      info_(participant, spec("/depth/camera_info")) {
  if (encoding_ != "16UC1" && encoding_ != "32FC1")
    throw InputError("--depth-images", "", "must be 16UC1 or 32FC1, got '" + encoding_ + "'");
}

void DepthImagePublisher::publish(const PointCloud& cloud_W, const Isometry3& T_C_W,
                                  const sensor::CameraIntrinsics& in, double stamp) {
  sensor_sim::DepthImageFrame f = sensor_sim::renderDepthImage(cloud_W, T_C_W, in, encoding_);
  info_.write(&cameraInfoMessage(f.width, f.height, f.K, f.P, frame_, stamp)->msg);
  image_.write(&imageMessage(f.encoding, f.width, f.height, f.step, f.big_endian, std::move(f.data), frame_, stamp)->msg);
}

}  // namespace nbv::ros2
