#include "cdr.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include <rosidl_runtime_c/string.h>
#include <rosidl_runtime_c/string_functions.h>
#include <rosidl_runtime_c/u16string.h>
#include <rosidl_runtime_c/u16string_functions.h>
#include <rosidl_typesupport_introspection_c/field_types.h>

namespace nbv::ros2::test {
namespace {

using Member = rosidl_typesupport_introspection_c__MessageMember;

const Members& nested(const Member& m) {
  return *static_cast<const Members*>(m.members_->data);
}

// CDR size of a primitive type id; 0 for strings and messages.
std::size_t primitiveSize(std::uint8_t type) {
  switch (type) {
    case rosidl_typesupport_introspection_c__ROS_TYPE_BOOLEAN:
    case rosidl_typesupport_introspection_c__ROS_TYPE_OCTET:
    case rosidl_typesupport_introspection_c__ROS_TYPE_UINT8:
    case rosidl_typesupport_introspection_c__ROS_TYPE_INT8:
    case rosidl_typesupport_introspection_c__ROS_TYPE_CHAR: return 1;
    case rosidl_typesupport_introspection_c__ROS_TYPE_UINT16:
    case rosidl_typesupport_introspection_c__ROS_TYPE_INT16:
    case rosidl_typesupport_introspection_c__ROS_TYPE_WCHAR: return 2;
    case rosidl_typesupport_introspection_c__ROS_TYPE_UINT32:
    case rosidl_typesupport_introspection_c__ROS_TYPE_INT32:
    case rosidl_typesupport_introspection_c__ROS_TYPE_FLOAT: return 4;
    case rosidl_typesupport_introspection_c__ROS_TYPE_UINT64:
    case rosidl_typesupport_introspection_c__ROS_TYPE_INT64:
    case rosidl_typesupport_introspection_c__ROS_TYPE_DOUBLE: return 8;
    case rosidl_typesupport_introspection_c__ROS_TYPE_LONG_DOUBLE: return 16;
    default: return 0;
  }
}

class Writer {
 public:
  Writer() : out_{0x00, 0x01, 0x00, 0x00} {}

  void align(std::size_t n) {
    while ((out_.size() - kHeader) % n != 0) out_.push_back(0);
  }
  void put(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    out_.insert(out_.end(), p, p + n);  // little-endian host (x86-64, as CI)
  }
  void putU32(std::uint32_t v) {
    align(4);
    put(&v, 4);
  }

  void element(const Member& m, const void* p) {
    switch (m.type_id_) {
      case rosidl_typesupport_introspection_c__ROS_TYPE_STRING: {
        const auto* s = static_cast<const rosidl_runtime_c__String*>(p);
        putU32(static_cast<std::uint32_t>(s->size + 1));
        put(s->data, s->size);
        out_.push_back(0);
        return;
      }
      case rosidl_typesupport_introspection_c__ROS_TYPE_WSTRING: {
        const auto* s = static_cast<const rosidl_runtime_c__U16String*>(p);
        putU32(static_cast<std::uint32_t>(s->size));
        put(s->data, 2 * s->size);
        return;
      }
      case rosidl_typesupport_introspection_c__ROS_TYPE_MESSAGE:
        message(nested(m), p);
        return;
      default: {
        const std::size_t n = primitiveSize(m.type_id_);
        if (n == 0) throw std::runtime_error(std::string("unknown rosidl type id in ") + m.name_);
        align(std::min<std::size_t>(n, 8));
        put(p, n);
      }
    }
  }

  void message(const Members& members, const void* sample) {
    const auto* base = static_cast<const std::uint8_t*>(sample);
    for (std::uint32_t i = 0; i < members.member_count_; ++i) {
      const Member& m = members.members_[i];
      const void* field = base + m.offset_;
      if (!m.is_array_) {
        element(m, field);
        continue;
      }
      const std::size_t count = m.size_function(field);
      if (m.array_size_ == 0 || m.is_upper_bound_) putU32(static_cast<std::uint32_t>(count));
      for (std::size_t k = 0; k < count; ++k) element(m, m.get_const_function(field, k));
    }
  }

  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  static constexpr std::size_t kHeader = 4;
  std::vector<std::uint8_t> out_;
};

void fillElement(const Member& m, void* p, std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  switch (m.type_id_) {
    case rosidl_typesupport_introspection_c__ROS_TYPE_STRING: {
      std::size_t len = std::uniform_int_distribution<std::size_t>(0, 6)(rng);
      if (m.string_upper_bound_ > 0) len = std::min(len, m.string_upper_bound_);
      std::string s;
      for (std::size_t i = 0; i < len; ++i) s.push_back(static_cast<char>('a' + byte(rng) % 26));
      rosidl_runtime_c__String__assign(static_cast<rosidl_runtime_c__String*>(p), s.c_str());
      return;
    }
    case rosidl_typesupport_introspection_c__ROS_TYPE_WSTRING: {
      std::size_t len = std::uniform_int_distribution<std::size_t>(0, 6)(rng);
      if (m.string_upper_bound_ > 0) len = std::min(len, m.string_upper_bound_);
      std::vector<std::uint16_t> s;
      for (std::size_t i = 0; i < len; ++i) s.push_back(static_cast<std::uint16_t>(0x3b1 + i));
      s.push_back(0);
      rosidl_runtime_c__U16String__assign(static_cast<rosidl_runtime_c__U16String*>(p), s.data());
      return;
    }
    case rosidl_typesupport_introspection_c__ROS_TYPE_MESSAGE:
      fillSample(nested(m), p, rng);
      return;
    case rosidl_typesupport_introspection_c__ROS_TYPE_BOOLEAN:
      *static_cast<bool*>(p) = byte(rng) % 2 == 1;
      return;
    case rosidl_typesupport_introspection_c__ROS_TYPE_FLOAT:
      *static_cast<float*>(p) = std::uniform_real_distribution<float>(-1e3f, 1e3f)(rng);
      return;
    case rosidl_typesupport_introspection_c__ROS_TYPE_DOUBLE:
      *static_cast<double*>(p) = std::uniform_real_distribution<double>(-1e6, 1e6)(rng);
      return;
    default: {
      // Integers: random bytes, so sign bits and high bytes are exercised too.
      const std::size_t n = primitiveSize(m.type_id_);
      auto* q = static_cast<std::uint8_t*>(p);
      for (std::size_t i = 0; i < n; ++i) q[i] = static_cast<std::uint8_t>(byte(rng));
    }
  }
}

}  // namespace

std::vector<std::uint8_t> serializeCdr(const Members& members, const void* sample) {
  Writer w;
  w.message(members, sample);
  return w.take();
}

void fillSample(const Members& members, void* sample, std::mt19937& rng) {
  auto* base = static_cast<std::uint8_t*>(sample);
  for (std::uint32_t i = 0; i < members.member_count_; ++i) {
    const Member& m = members.members_[i];
    void* field = base + m.offset_;
    if (!m.is_array_) {
      fillElement(m, field, rng);
      continue;
    }
    std::size_t count = m.array_size_;
    if (m.array_size_ == 0 || m.is_upper_bound_) {
      count = std::uniform_int_distribution<std::size_t>(0, 3)(rng);
      if (m.is_upper_bound_) count = std::min(count, m.array_size_);
      if (!m.resize_function(field, count)) throw std::runtime_error(std::string("resize ") + m.name_);
    }
    for (std::size_t k = 0; k < count; ++k) fillElement(m, m.get_function(field, k), rng);
  }
}

}  // namespace nbv::ros2::test
