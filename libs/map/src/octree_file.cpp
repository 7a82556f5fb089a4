// .bt / .ot files: a validating pre-parser that runs before OctoMap sees a byte (OctoMap 1.9.7
// recurses without a depth limit and overflows its stack on a crafted file), then OctoMap's own
// reader on the validated buffer, then a copy of the leaves into the configured backend.
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "internal.hpp"
#include "octree_keys.hpp"
#include "nbv/core/error.hpp"

namespace nbv::map {
namespace detail {
namespace {

constexpr unsigned kTreeDepth = 16;  // octomap::OcTree's fixed depth
constexpr const char* kBinaryHeader = "# Octomap OcTree binary file";
constexpr const char* kTextHeader = "# Octomap OcTree file";

/// Walks the node stream iteratively (explicit stack, so the validator itself cannot overflow).
class StreamChecker {
 public:
  StreamChecker(const std::string& bytes, std::size_t pos, const std::string& file)
      : b_(bytes), pos_(pos), file_(file) {}

  /// .bt: per node two bytes of child bit pairs (10 free leaf, 01 occupied leaf, 11 inner, 00 none),
  /// then the inner children's nodes in child order.
  std::size_t binaryNodes() {
    std::size_t nodes = 1;  // the root
    walk([&](unsigned depth) {
      if (pos_ + 2 > b_.size()) fail("node stream truncated at byte " + std::to_string(b_.size()));
      const auto c14 = static_cast<unsigned char>(b_[pos_]), c58 = static_cast<unsigned char>(b_[pos_ + 1]);
      pos_ += 2;
      unsigned inner = 0;
      for (int half = 0; half < 2; ++half) {
        const unsigned char byte = half == 0 ? c14 : c58;
        for (unsigned i = 0; i < 4; ++i) {
          const bool b0 = (byte >> (2 * i)) & 1u, b1 = (byte >> (2 * i + 1)) & 1u;
          if (b0 || b1) ++nodes;
          if (b0 && b1) ++inner;
        }
      }
      checkDepth(c14 || c58, depth);
      return inner;
    });
    return nodes;
  }

  /// .ot: per node a float log-odds and one byte of child-exists bits, then the children in order.
  std::size_t textNodes() {
    std::size_t nodes = 0;
    walk([&](unsigned depth) {
      if (pos_ + sizeof(float) + 1 > b_.size()) fail("node stream truncated at byte " + std::to_string(b_.size()));
      float v;
      std::memcpy(&v, b_.data() + pos_, sizeof(float));
      if (!std::isfinite(v)) fail("node " + std::to_string(nodes) + " has a non-finite log-odds value");
      const auto children = static_cast<unsigned char>(b_[pos_ + sizeof(float)]);
      pos_ += sizeof(float) + 1;
      ++nodes;
      checkDepth(children != 0, depth);
      unsigned n = 0;
      for (unsigned i = 0; i < 8; ++i) n += (children >> i) & 1u;
      return n;
    });
    return nodes;
  }

  std::size_t pos() const { return pos_; }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(file_, "", "invalid octree file: " + why); }

 private:
  // Depth-first over the node stream with an explicit stack (a hostile file must not recurse
  // OctoMap-style into a stack overflow): read_node(depth) consumes one node and returns how many
  // child nodes follow it in the stream.
  template <typename ReadNode>
  void walk(ReadNode&& read_node) {
    struct Frame {
      unsigned depth;
      unsigned pending;
    };
    std::vector<Frame> stack;
    stack.push_back({0, 1});  // one root node to read
    while (!stack.empty()) {
      Frame& f = stack.back();
      if (f.pending == 0) {
        stack.pop_back();
        continue;
      }
      --f.pending;
      const unsigned depth = f.depth;
      const unsigned children = read_node(depth);  // may grow the stack: f is not used after this
      if (children > 0) stack.push_back({depth + 1, children});
    }
  }

  void checkDepth(bool has_children, unsigned depth) const {
    if (has_children && depth >= kTreeDepth)
      fail("node at depth " + std::to_string(depth) + " has children (tree depth is at most 16)");
  }

  const std::string& b_;
  std::size_t pos_;
  const std::string& file_;
};

}  // namespace

OctreeFileInfo validateOctreeFile(const std::string& bytes, const std::string& file, bool binary) {
  auto fail = [&](const std::string& why) { throw InputError(file, "", "invalid octree file: " + why); };
  OctreeFileInfo info;
  info.binary = binary;
  if (bytes.empty()) fail("file is empty");
  const std::string header = binary ? kBinaryHeader : kTextHeader;
  const auto eol = bytes.find('\n');
  const std::string first = bytes.substr(0, eol);
  if (first.compare(0, header.size(), header) != 0)
    fail("first line does not start with '" + header + "'");
  if (eol == std::string::npos) fail("header ends after the first line");
  // Tokens as AbstractOcTree::readHeader reads them (operator>> on whitespace), so the data offset
  // found here is where OctoMap starts reading nodes.
  std::size_t pos = eol + 1;
  auto skipLine = [&]() {
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    if (pos < bytes.size()) ++pos;
  };
  auto token = [&]() {
    while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    const std::size_t b = pos;
    while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
    return bytes.substr(b, pos - b);
  };
  bool have_size = false, have_res = false, have_data = false;
  for (int guard = 0; guard < 64 && !have_data; ++guard) {
    const std::string t = token();
    if (t.empty()) fail("header has no 'data' line");
    if (t == "data") {
      skipLine();
      have_data = true;
    } else if (t[0] == '#') {
      skipLine();
    } else if (t == "id") {
      info.id = token();
    } else if (t == "size") {
      const std::string v = token();
      if (v.empty() || v.size() > 10 || v.find_first_not_of("0123456789") != std::string::npos)
        fail("bad size '" + v + "'");
      info.size = std::stoull(v);
      if (info.size > 0xffffffffull) fail("size " + v + " out of range");
      have_size = true;
    } else if (t == "res") {
      const std::string v = token();
      char* endp = nullptr;
      info.resolution = std::strtod(v.c_str(), &endp);
      if (v.empty() || *endp != '\0' || !std::isfinite(info.resolution) || info.resolution <= 0.0)
        fail("bad res '" + v + "'");
      have_res = true;
    } else {
      fail("unknown header keyword '" + t + "'");
    }
  }
  if (!have_data) fail("header too long or without 'data' line");
  if (info.id != "OcTree") fail("unknown tree id '" + info.id + "' (expected OcTree)");
  if (!have_size) fail("header has no 'size'");
  if (!have_res) fail("header has no 'res'");
  info.data_offset = pos;
  if (info.size == 0) {
    if (pos != bytes.size()) fail("size 0 but " + std::to_string(bytes.size() - pos) + " bytes of node data follow");
    return info;
  }
  StreamChecker sc(bytes, pos, file);
  const std::size_t nodes = binary ? sc.binaryNodes() : sc.textNodes();
  if (nodes != info.size)
    fail("node stream holds " + std::to_string(nodes) + " nodes, header says size " + std::to_string(info.size));
  if (sc.pos() != bytes.size())
    fail(std::to_string(bytes.size() - sc.pos()) + " bytes of trailing data after the node stream");
  return info;
}

}  // namespace detail

namespace {

std::unique_ptr<OccupancyMap> loadNamedFile(const std::string& file, const MapConfig& config,
                                            const Aabb& exploration_volume) {
  const bool binary = detail::isBinaryOctreePath(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  const detail::OctreeFileInfo info = detail::validateOctreeFile(bytes, file, binary);
  if (std::fabs(info.resolution - config.resolution_m) > 1e-6 * config.resolution_m)
    throw InputError(file, "res", "file resolution " + config::num(info.resolution) +
                                      " m differs from the configured resolution_m " +
                                      config::num(config.resolution_m));

  std::unique_ptr<detail::MapBackend> map = config.backend == "octomap"
                                                ? detail::makeOctomapBackend(config, exploration_volume)
                                                : detail::makeFastBackend(config, exploration_volume);
  if (info.size == 0) {
    map->finishLoad();
    return map;
  }
  std::unique_ptr<octomap::OcTree> tree;
  std::istringstream is(bytes);
  const detail::MuteStdErr mute;
  if (binary) {
    tree = std::make_unique<octomap::OcTree>(config.resolution_m);
    tree->setClampingThresMin(config.clamp_min);
    tree->setClampingThresMax(config.clamp_max);
    tree->setOccupancyThres(config.occupancy_threshold);
    if (!tree->readBinary(is)) throw InputError(file, "", "OctoMap could not read the binary tree");
  } else {
    std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(is));
    auto* ot = dynamic_cast<octomap::OcTree*>(t.get());
    if (!ot) throw InputError(file, "", "OctoMap could not read an OcTree");
    t.release();
    tree.reset(ot);
  }
  // Pruned leaves cover 2^(16 - depth) finest voxels per axis: expand, clipped to the filter grid.
  const VoxelGrid& fg = map->filterGrid();
  const VoxelIndex gmin = fg.min_index, gmax = fg.min_index + fg.dims - VoxelIndex::Ones();
  const int offset = detail::keyOffset(*tree);
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    const float lo = it->getLogOdds();
    const octomap::OcTreeKey k = it.getIndexKey();  // the leaf's smallest key
    const int side = 1 << (16 - it.getDepth());
    VoxelIndex a, b;
    for (int d = 0; d < 3; ++d) {
      const int base = int(k[d]) - offset;
      const int lo_i = base - (base & (side - 1)) ;
      a[d] = std::max(lo_i, gmin[d]);
      b[d] = std::min(lo_i + side - 1, gmax[d]);
    }
    for (int z = a.z(); z <= b.z(); ++z)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int x = a.x(); x <= b.x(); ++x) map->loadVoxel(VoxelIndex(x, y, z), lo);
  }
  map->finishLoad();
  return map;
}

}  // namespace

std::unique_ptr<OccupancyMap> loadOccupancyMap(const std::string& file, const MapConfig& config,
                                               const Aabb& exploration_volume) {
  config.validate("map config");
  // Every refusal names the file, also those of the map it would be loaded into (a resolution
  // too coarse for the volume) and OctoMap's own exceptions.
  try {
    return loadNamedFile(file, config, exploration_volume);
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind(file + ": ", 0) == 0) throw;
    throw InputError(file, "", std::string("cannot be loaded: ") + e.what());
  } catch (const std::exception& e) {
    throw InputError(file, "", std::string("cannot be loaded: ") + e.what());
  }
}

}  // namespace nbv::map
