#include "nbv/io/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <type_traits>

#include "record_json.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::io {
namespace fs = std::filesystem;
using nlohmann::json;
using MissMap = scoring::VisibilityWeights::MissMap;

namespace {

constexpr const char* kFormatV1 = "nbv-checkpoint/1";
constexpr const char* kFormat = "nbv-checkpoint/2";
// The binary files (docs/RUN_OUTPUT.md "checkpoint/ binary files"), little-endian.
constexpr char kMagic[8] = {'N', 'B', 'V', 'C', 'K', 'P', 'T', '\n'};
constexpr std::uint32_t kBinaryVersion = 1;
constexpr std::uint32_t kFull = 0, kDelta = 1;
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the checkpoint's binary files are little-endian");
constexpr std::size_t kTileVoxels = map::OccupancyMap::kTileVoxels;

template <typename T>
T field(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) throw InputError(file, key, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw InputError(file, key, std::string("malformed: ") + e.what());
  }
}

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  return h;
}

template <typename T>
void put(std::string& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

/// An index set of LoopState (the no-return space): ascending filter-grid linear indices.
using IndexSet = std::vector<std::uint32_t>;

/// Calls f(key, value) for every field of LoopState's declaration flagged kCheckpointBinary, a
/// MissMap or an IndexSet, in declaration order: the binary files' sections.
template <class F>
class BinaryFields {
 public:
  explicit BinaryFields(F& f) : f_(f) {}
  template <typename T>
  void operator()(const char* key, T&& value, unsigned sinks, const char* /*doc*/) {
    using U = std::remove_cv_t<std::remove_reference_t<T>>;
    if (!(sinks & exploration::kCheckpointBinary)) return;
    if constexpr (std::is_same_v<U, MissMap> || std::is_same_v<U, IndexSet>) f_(key, value);
    else throw std::logic_error(std::string("checkpoint: ") + key + " is kCheckpointBinary but has no binary form");
  }
  void pose(const Isometry3&, unsigned, const char*) {}
  template <typename Fill>
  void object(const char* /*key*/, unsigned /*sinks*/, const char* /*doc*/, Fill&& fill) {
    fill(*this);
  }

 private:
  F& f_;
};

template <class S, class F>
void forBinaryFields(S& state, F&& f) {
  BinaryFields<std::remove_reference_t<F>> v(f);
  exploration::declare(v, state);
}

/// One binary file read whole: header checked against the checksum first, then walked with
/// bounds checks, every refusal an InputError naming the file and what is wrong.
class BinaryReader {
 public:
  BinaryReader(std::string file) : file_(std::move(file)) {
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw InputError(file_, "", "cannot be read (named by checkpoint/state.json's chain)");
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (bytes_.size() < sizeof(kMagic) + sizeof(std::uint64_t) || std::memcmp(bytes_.data(), kMagic, sizeof(kMagic)) != 0)
      throw InputError(file_, "", "not an nbv checkpoint file (no NBVCKPT header)");
    const std::size_t body = bytes_.size() - sizeof(std::uint64_t);
    std::uint64_t sum = 0;
    std::memcpy(&sum, bytes_.data() + body, sizeof(sum));
    if (sum != fnv1a(bytes_.data(), body))
      throw InputError(file_, "checksum", "does not match the contents (truncated or damaged file)");
    end_ = body;
    pos_ = sizeof(kMagic);
  }
  template <typename T>
  T get(const char* what) {
    T v;
    need(sizeof(T), what);
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void read(void* out, std::size_t n, const char* what) {
    need(n, what);
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  std::string name(const char* what) {
    const std::size_t n = get<std::uint8_t>(what);
    need(n, what);
    std::string s(bytes_.data() + pos_, n);
    pos_ += n;
    return s;
  }
  void expectEnd() const {
    if (pos_ != end_) throw InputError(file_, "", std::to_string(end_ - pos_) + " bytes after the last section");
  }
  [[noreturn]] void fail(const std::string& what, const std::string& why) const { throw InputError(file_, what, why); }
  const std::string& file() const { return file_; }

 private:
  void need(std::size_t n, const char* what) const {
    if (n > end_ - pos_) throw InputError(file_, what, "truncated at byte " + std::to_string(pos_));
  }
  std::string file_;
  std::string bytes_;
  std::size_t pos_ = 0, end_ = 0;
};

struct BinaryHeader {
  std::uint32_t kind = kFull;
  std::uint64_t sequence = 0, base = 0;
  double resolution = 0;
  std::int32_t min[3] = {0, 0, 0}, dims[3] = {0, 0, 0};
};

BinaryHeader readHeader(BinaryReader& r) {
  const auto version = r.get<std::uint32_t>("version");
  if (version != kBinaryVersion)
    r.fail("version", "is " + std::to_string(version) + ", this build reads " + std::to_string(kBinaryVersion));
  BinaryHeader h;
  h.kind = r.get<std::uint32_t>("kind");
  if (h.kind != kFull && h.kind != kDelta) r.fail("kind", "is " + std::to_string(h.kind) + ", expected 0 (full) or 1 (delta)");
  h.sequence = r.get<std::uint64_t>("sequence");
  h.base = r.get<std::uint64_t>("base");
  h.resolution = r.get<double>("resolution");
  for (auto& m : h.min) m = r.get<std::int32_t>("filter grid");
  for (auto& d : h.dims) d = r.get<std::int32_t>("filter grid");
  return h;
}

/// The tiles section: f(tile, log_odds[kTileVoxels]) per tile, in increasing order.
template <class F>
void readTiles(BinaryReader& r, std::size_t tile_count, F&& f) {
  const auto n = r.get<std::uint64_t>("tiles");
  float lo[kTileVoxels];
  std::int64_t last = -1;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto t = r.get<std::uint32_t>("tiles");
    if (t >= tile_count || std::int64_t(t) <= last)
      r.fail("tiles", "tile " + std::to_string(t) + " out of order or beyond the grid's " + std::to_string(tile_count));
    last = t;
    std::uint64_t known[kTileVoxels / 64];
    r.read(known, sizeof(known), "tiles");
    for (std::size_t o = 0; o < kTileVoxels; ++o) {
      if (known[o / 64] >> (o % 64) & 1u) {
        lo[o] = r.get<float>("tiles");
        if (!std::isfinite(lo[o])) r.fail("tiles", "a log-odds of tile " + std::to_string(t) + " is not finite");
      } else {
        lo[o] = std::numeric_limits<float>::quiet_NaN();
      }
    }
    f(t, lo);
  }
}

/// An index-set section: its indices join the set (ascending within the section).
void readIndexSet(BinaryReader& r, const std::string& name, IndexSet& set) {
  const auto n = r.get<std::uint64_t>(name.c_str());
  IndexSet added;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto index = r.get<std::uint32_t>(name.c_str());
    if (!added.empty() && index <= added.back())
      r.fail(name, "entry " + std::to_string(i) + " (index " + std::to_string(index) + ") not above the one before");
    added.push_back(index);
  }
  IndexSet merged;
  merged.reserve(set.size() + added.size());
  std::set_union(set.begin(), set.end(), added.begin(), added.end(), std::back_inserter(merged));
  set.swap(merged);
}

/// The sections, each by its field's name: a miss section's entries replace a voxel's
/// directions, an index set's join the set.
void readSections(BinaryReader& r, exploration::LoopState& loop) {
  const auto sections = r.get<std::uint32_t>("sections");
  std::vector<std::string> seen;
  for (std::uint32_t s = 0; s < sections; ++s) {
    const std::string name = r.name("sections");
    MissMap* target = nullptr;
    IndexSet* set = nullptr;
    forBinaryFields(loop, [&](const char* key, auto& value) {
      if (name != key) return;
      if constexpr (std::is_same_v<std::decay_t<decltype(value)>, MissMap>) target = &value;
      else set = &value;
    });
    if ((!target && !set) || std::find(seen.begin(), seen.end(), name) != seen.end())
      r.fail("sections", "unknown or repeated section '" + name + "'");
    seen.push_back(name);
    if (set) {
      readIndexSet(r, name, *set);
      continue;
    }
    const auto n = r.get<std::uint64_t>(name.c_str());
    std::int64_t last = -1;
    for (std::uint64_t i = 0; i < n; ++i) {
      const auto voxel = r.get<std::uint32_t>(name.c_str());
      const auto count = r.get<std::uint8_t>(name.c_str());
      if (std::int64_t(voxel) <= last || count == 0)
        r.fail(name, "entry " + std::to_string(i) + " (voxel " + std::to_string(voxel) + ") out of order or empty");
      last = voxel;
      std::vector<Vec3f> dirs(count);
      for (auto& d : dirs)
        for (int a = 0; a < 3; ++a) {
          d[a] = r.get<float>(name.c_str());
          if (!std::isfinite(d[a])) r.fail(name, "a direction of voxel " + std::to_string(voxel) + " is not finite");
        }
      (*target)[voxel] = std::move(dirs);
    }
  }
}

/// Walks the chain: header checks, then the tiles (to `tiles`, null: skipped past) and the misses.
template <class TileSink>
void readChain(const std::vector<std::string>& chain, std::uint64_t iterations, exploration::LoopState* loop,
               const map::OccupancyMap* grid_of, TileSink&& tiles) {
  std::uint64_t previous = 0;
  BinaryHeader first;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    BinaryReader r(chain[i]);
    const BinaryHeader h = readHeader(r);
    if ((i == 0) != (h.kind == kFull)) r.fail("kind", i == 0 ? "the chain must start with a full snapshot" : "a full snapshot within the chain");
    if (i == 0) first = h;
    else if (h.base != previous) r.fail("base", "is " + std::to_string(h.base) + ", the file before is " + std::to_string(previous));
    if (h.resolution != first.resolution || !std::equal(h.min, h.min + 3, first.min) || !std::equal(h.dims, h.dims + 3, first.dims))
      r.fail("filter grid", "differs from the chain's full snapshot");
    if (grid_of) {
      const map::VoxelGrid& g = grid_of->filterGrid();
      if (std::fabs(h.resolution - grid_of->resolution()) > 1e-9 * grid_of->resolution())
        r.fail("resolution", "is " + config::num(h.resolution) + " m, the configured map.resolution_m " +
                                 config::num(grid_of->resolution()));
      for (int a = 0; a < 3; ++a)
        if (h.min[a] != g.min_index[a] || h.dims[a] != g.dims[a])
          r.fail("filter grid", "does not match the configured map's (exploration volume or filter_scale changed?)");
    }
    previous = h.sequence;
    std::size_t tile_count = std::size_t(-1);
    if (grid_of) tile_count = grid_of->tileCount();
    readTiles(r, tile_count, tiles);
    if (loop) readSections(r, *loop);
    else {
      exploration::LoopState scratch;
      readSections(r, scratch);
    }
    r.expectEnd();
  }
  if (!chain.empty() && previous != iterations)
    throw InputError(chain.back(), "sequence", "is " + std::to_string(previous) + ", state.json's iterations " +
                                                   std::to_string(iterations));
}

}  // namespace

json toJson(const exploration::LoopState& s) {
  json j = json::object();
  detail::JsonWriter w(j, exploration::kLoopCheckpoint);
  exploration::declare(w, s);
  return j;
}

exploration::LoopState loopStateFromJson(const json& j, const std::string& file) {
  exploration::LoopState s;
  detail::JsonReader r(j, exploration::kLoopCheckpoint, file);
  exploration::declare(r, s);
  return s;
}

CheckpointWriter::CheckpointWriter(std::string run_dir, CheckpointConfig config)
    : run_dir_(std::move(run_dir)), config_(config) {}

void CheckpointWriter::save(const exploration::LoopState& loop, const map::OccupancyMap& map, const json& front_end,
                            const json& writer) {
  const fs::path dir = fs::path(run_dir_) / "checkpoint";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string(), "cannot create the checkpoint directory", ec.value());
  const std::uint64_t sequence = static_cast<std::uint64_t>(loop.summary.iterations);
  const bool full = chain_.empty() || chain_.size() >= static_cast<std::size_t>(config_.full_every) ||
                    !map.tracksChanges() || &map != map_ || map.changeCount() < map_changes_ || sequence <= sequence_;
  const std::uint64_t changes = map.changeCount();

  std::string out(kMagic, sizeof(kMagic));
  put(out, kBinaryVersion);
  put(out, full ? kFull : kDelta);
  put(out, sequence);
  put(out, full ? sequence : sequence_);
  put(out, map.resolution());
  const map::VoxelGrid& g = map.filterGrid();
  for (int a = 0; a < 3; ++a) put(out, std::int32_t(g.min_index[a]));
  for (int a = 0; a < 3; ++a) put(out, std::int32_t(g.dims[a]));
  // Tiles: index, a bit per voxel known, the known voxels' log-odds.
  const std::size_t count_at = out.size();
  put(out, std::uint64_t(0));
  std::uint64_t n_tiles = 0;
  map.tiles(full ? 0 : map_changes_, [&](std::uint32_t t, const float* lo) {
    std::uint64_t known[kTileVoxels / 64] = {};
    for (std::size_t o = 0; o < kTileVoxels; ++o)
      if (!std::isnan(lo[o])) known[o / 64] |= std::uint64_t(1) << (o % 64);
    put(out, t);
    out.append(reinterpret_cast<const char*>(known), sizeof(known));
    for (std::size_t o = 0; o < kTileVoxels; ++o)
      if (!std::isnan(lo[o])) put(out, lo[o]);
    ++n_tiles;
  });
  std::memcpy(&out[count_at], &n_tiles, sizeof(n_tiles));
  // Misses: the voxels whose directions grew since the last save (all of them in a full one).
  std::map<std::string, std::vector<std::uint8_t>> written = full ? decltype(written_){} : written_;
  std::uint32_t sections = 0;
  const std::size_t sections_at = out.size();
  put(out, sections);
  // Index sets: the indices not written since the last full snapshot (they only grow in a run).
  std::map<std::string, IndexSet> written_sets = full ? decltype(written_sets_){} : written_sets_;
  forBinaryFields(loop, [&](const char* key, const auto& value) {
    ++sections;
    const std::string name(key);
    put(out, static_cast<std::uint8_t>(name.size()));
    out += name;
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, IndexSet>) {
      IndexSet& done = written_sets[key];
      IndexSet changed;
      std::set_difference(value.begin(), value.end(), done.begin(), done.end(), std::back_inserter(changed));
      put(out, std::uint64_t(changed.size()));
      for (std::uint32_t index : changed) put(out, index);
      done = value;
      return;
    } else {
      const MissMap& misses = value;
      std::vector<std::uint8_t>& counts = written[key];
      std::vector<std::uint32_t> changed;
      for (const auto& [voxel, dirs] : misses) {
        if (dirs.size() > 255) throw std::length_error(std::string("checkpoint: over 255 directions in ") + key);
        if (voxel < counts.size() && counts[voxel] == dirs.size()) continue;
        changed.push_back(voxel);
      }
      std::sort(changed.begin(), changed.end());
      put(out, std::uint64_t(changed.size()));
      for (std::uint32_t voxel : changed) {
        const std::vector<Vec3f>& dirs = misses.at(voxel);
        put(out, voxel);
        put(out, static_cast<std::uint8_t>(dirs.size()));
        for (const Vec3f& d : dirs)
          for (int a = 0; a < 3; ++a) put(out, d[a]);
        if (voxel >= counts.size()) counts.resize(std::max<std::size_t>(voxel + 1, counts.size() * 3 / 2), 0);
        counts[voxel] = static_cast<std::uint8_t>(dirs.size());
      }
    }
  });
  std::memcpy(&out[sections_at], &sections, sizeof(sections));
  put(out, fnv1a(out.data(), out.size()));

  // The binary file first, then state.json naming it: whenever the process dies or a write
  // fails, state.json is the old or the new one and every file it names is complete.
  const std::string name = (full ? "full_" : "delta_") + std::to_string(sequence) + ".nbvc";
  writeFileAtomically((dir / name).string(), out);
  std::vector<std::string> chain = full ? std::vector<std::string>{} : chain_;
  chain.push_back(name);
  json loop_json = json::object();
  detail::JsonWriter w(loop_json, exploration::kLoopCheckpoint, nullptr, exploration::kCheckpointBinary);
  exploration::declare(w, loop);
  const json j = {{"format", kFormat}, {"chain", chain}, {"loop", loop_json}, {"front_end", front_end}, {"writer", writer}};
  // A failed state.json leaves this writer as it was: the next save starts a new chain.
  chain_.clear();
  writeJsonFile((dir / "state.json").string(), j);
  chain_ = std::move(chain);
  written_ = std::move(written);
  written_sets_ = std::move(written_sets);
  sequence_ = sequence;
  map_ = &map;
  map_changes_ = changes;
  last_bytes_ = out.size();
  last_full_ = full;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    const bool ours = f.rfind("map_", 0) == 0 || e.path().extension() == ".nbvc";
    if (ours && std::find(chain_.begin(), chain_.end(), f) == chain_.end()) fs::remove(e.path(), ec);
  }
}

void saveCheckpoint(const std::string& run_dir, const exploration::LoopState& loop, const map::OccupancyMap& map,
                    const json& front_end, const json& writer) {
  CheckpointWriter(run_dir).save(loop, map, front_end, writer);
}

Checkpoint loadCheckpoint(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoint";
  const std::string file = (dir / "state.json").string();
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "no checkpoint to resume from (the run stopped before its first iteration ended?)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file, "", "not a JSON object");
  const std::string format = field<std::string>(j, "format", file);
  if (format != kFormat && format != kFormatV1)
    throw InputError(file, "format", "is " + format + ", expected " + kFormat + " (or " + kFormatV1 + ")");
  Checkpoint c;
  c.front_end = field<json>(j, "front_end", file);
  c.writer = field<json>(j, "writer", file);
  const auto inDir = [&](const std::string& name, const char* key) {
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      throw InputError(file, key, "'" + name + "' must be a file name in checkpoint/");
    const std::string path = (dir / name).string();
    if (!pathExists(path)) throw InputError(file, key, "names " + path + ", which does not exist");
    return path;
  };
  if (format == kFormatV1) {
    c.loop = loopStateFromJson(field<json>(j, "loop", file), file);
    c.map_file = inDir(field<std::string>(j, "map", file), "map");
    return c;
  }
  {
    const json loop = field<json>(j, "loop", file);
    if (!loop.is_object()) throw InputError(file, "loop", "not a JSON object");
    detail::JsonReader r(loop, exploration::kLoopCheckpoint, file, exploration::kCheckpointBinary);
    exploration::declare(r, c.loop);
    // A field that had no binary section yet when the checkpoint was written is in state.json
    // (the no-return space before this build): read from there, the chain's sections join it.
    detail::JsonReader old(loop, exploration::kLoopCheckpoint, file);
    forBinaryFields(c.loop, [&](const char* key, auto& value) {
      if (loop.contains(key)) old(key, value, exploration::kLoopCheckpoint, "");
    });
  }
  for (const std::string& name : field<std::vector<std::string>>(j, "chain", file)) c.chain.push_back(inDir(name, "chain"));
  if (c.chain.empty()) throw InputError(file, "chain", "is empty");
  readChain(c.chain, static_cast<std::uint64_t>(c.loop.summary.iterations), &c.loop, nullptr,
            [](std::uint32_t, const float*) {});
  return c;
}

std::unique_ptr<map::OccupancyMap> loadCheckpointMap(const Checkpoint& c, const map::MapConfig& config,
                                                     const Aabb& exploration_volume) {
  if (c.chain.empty()) return map::loadOccupancyMap(c.map_file, config, exploration_volume);
  map::MapTileLoader loader(config, exploration_volume);
  readChain(c.chain, static_cast<std::uint64_t>(c.loop.summary.iterations), nullptr, &loader.map(),
            [&](std::uint32_t t, const float* lo) { loader.setTile(t, lo); });
  return loader.finish();
}

}  // namespace nbv::io
