// A CDR serializer driven by rosidl's introspection type support, written as rmw_cyclonedds_cpp's
// (humble, src/Serialization.cpp) walk: the 4-byte encapsulation header {0, 1, 0, 0} (CDR,
// little-endian, no options), then the members in order, each primitive aligned to min(size, 8)
// from the end of the header, strings as a uint32 length with the terminator and the bytes,
// wstrings as a uint32 count of UTF-16 units and the units, fixed arrays as their elements and
// sequences as a uint32 count and the elements. It is the wire format a ROS 2 node on Cyclone
// writes, so it is the reference Cyclone's own serialization of the generated types must equal.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <rosidl_typesupport_introspection_c/message_introspection.h>

namespace nbv::ros2::test {

using Members = rosidl_typesupport_introspection_c__MessageMembers;

// The CDR stream of `sample` (a rosidl C struct of type `members`), header included, unpadded.
std::vector<std::uint8_t> serializeCdr(const Members& members, const void* sample);

// Fills a sample initialised by members.init_function with values drawn from `rng`: every
// primitive, strings of 0-6 characters, sequences of 0-3 elements (bounds respected).
void fillSample(const Members& members, void* sample, std::mt19937& rng);

}  // namespace nbv::ros2::test
