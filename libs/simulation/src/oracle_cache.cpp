#include "nbv/simulation/oracle_cache.hpp"

#include <openssl/evp.h>
#include <spdlog/spdlog.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/engine_config.hpp"

namespace nbv::simulation {

namespace fs = std::filesystem;

namespace {

/// Incremental SHA-256 (OpenSSL's EVP interface).
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1)
      throw std::runtime_error("OpenSSL: SHA-256 initialisation failed");
  }
  void add(const void* data, std::size_t n) {
    if (n > 0 && EVP_DigestUpdate(ctx_.get(), data, n) != 1) throw std::runtime_error("OpenSSL: SHA-256 update failed");
  }
  std::array<unsigned char, 32> digest() {
    std::array<unsigned char, 32> out{};
    unsigned int n = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), out.data(), &n) != 1 || n != out.size())
      throw std::runtime_error("OpenSSL: SHA-256 final failed");
    return out;
  }
  std::string hex() {
    static const char* kHex = "0123456789abcdef";
    std::string s;
    for (unsigned char c : digest()) {
      s += kHex[c >> 4];
      s += kHex[c & 15];
    }
    return s;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};

/// Feeds typed values to a hash, each with a tag and its length, so that no two different input
/// sequences give the same byte stream.
class KeyHasher {
 public:
  void text(const char* tag, const std::string& s) {
    header(tag, s.size());
    h_.add(s.data(), s.size());
  }
  void bytes(const char* tag, const void* data, std::size_t n) {
    header(tag, n);
    h_.add(data, n);
  }
  void number(const char* tag, double v) { bytes(tag, &v, sizeof v); }
  void pose(const char* tag, const Isometry3& T) { bytes(tag, T.matrix().data(), sizeof(double) * 16); }
  void vec(const char* tag, const Vec3& v) { bytes(tag, v.data(), sizeof(double) * 3); }
  void fileContents(const char* tag, const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file, "", "cannot read (needed for the coverage oracle's cache key)");
    std::ostringstream ss;
    ss << in.rdbuf();
    text(tag, ss.str());
  }
  std::string hex() { return h_.hex(); }

 private:
  void header(const char* tag, std::uint64_t n) {
    h_.add(tag, std::strlen(tag) + 1);
    h_.add(&n, sizeof n);
  }
  Sha256 h_;
};

constexpr char kMagic[8] = {'N', 'B', 'V', 'O', 'R', 'C', '0', '1'};
constexpr std::size_t kKeyChars = 64;

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

/// Reads fixed-size values from a byte buffer; `ok` turns false at the first read past the end.
struct Cursor {
  const std::string& s;
  std::size_t at = 0;
  bool ok = true;
  template <typename T>
  T get() {
    T v{};
    if (at + sizeof v > s.size()) {
      ok = false;
      return v;
    }
    std::memcpy(&v, s.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
};

/// The scene's triangles, the robot's base pose and every field (and file) of its description.
void hashSceneAndRobot(KeyHasher& h, const scene::Scene& sc, const robot::RobotConfig& r) {
  for (const auto& m : sc.meshes) {
    h.bytes("vertices", m.vertices_W.data(), m.vertices_W.size() * sizeof(Vec3f));
    h.bytes("triangles", m.triangles.data(), m.triangles.size() * sizeof(Eigen::Vector3i));
  }
  h.pose("T_W_B", sc.robot.T_W_B);
  if (!r.file.empty()) h.fileContents("robot_yaml", r.file);
  if (!r.urdf_file.empty()) {
    h.fileContents("urdf", r.urdf_file);
    // Only a URDF with meshes adds entries, so the keys of primitive-only arms stay as they were.
    for (const std::string& mesh : robot::collisionMeshFiles(r)) h.fileContents("collision_mesh", mesh);
  }
  h.text("base_link", r.base_link);
  h.text("tip_link", r.tip_link);
  h.pose("T_F_C", r.T_F_C);
  h.number("ik", static_cast<double>(static_cast<int>(r.kinematics.ik)));
  const auto& dh = r.kinematics.dh;
  for (double v : {dh.d1, dh.a2, dh.a3, dh.d4, dh.d5, dh.d6}) h.number("dh", v);
  h.pose("T_base_dh0", r.kinematics.T_base_dh0);
  h.pose("T_dh6_tip", r.kinematics.T_dh6_tip);
}

}  // namespace

std::string worldDigest(const scene::Scene& sc, const robot::RobotConfig& robot) {
  KeyHasher h;
  h.text("format", "nbv-world/1");
  hashSceneAndRobot(h, sc, robot);
  for (double q : sc.robot.start_joints) h.number("start_joints", q);
  h.vec("volume_min", sc.exploration_volume.min);
  h.vec("volume_max", sc.exploration_volume.max);
  return h.hex();
}

std::string oracleCacheKey(const OracleInputs& in) {
  if (!in.scene || !in.robot) throw std::logic_error("oracleCacheKey: scene and robot are required");
  KeyHasher h;
  // 2: the oracle senses as the run does (the arm rendered, the sensor section applied).
  h.text("format", "nbv-oracle-cache/2");
  h.text("code", in.code_version);
  hashSceneAndRobot(h, *in.scene, *in.robot);
  h.number("judge_padding_m", in.judge_padding_m);
  h.text("camera", io::configToJson(in.camera).dump());
  h.text("map", io::configToJson(CoverageOracle::mapConfig(in.map)).dump());
  h.vec("volume_min", in.volume.min);
  h.vec("volume_max", in.volume.max);
  h.text("oracle", io::configToJson(in.oracle).dump());
  // The padding only matters while the self-filter is on.
  sensor::SensorConfig sensor = in.sensing.sensor;
  if (!sensor.self_filter) sensor.self_filter_padding_m = 0;
  h.text("sensor", io::configToJson(sensor).dump());
  h.number("render_arm", in.sensing.render_arm ? 1 : 0);
  return h.hex();
}

std::string defaultCacheDir() {
  if (const char* d = std::getenv("NBV_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "nbv-explorer").string();
  if (const char* home = std::getenv("HOME"); home && *home)
    return (fs::path(home) / ".cache" / "nbv-explorer").string();
  return {};
}

std::string fileDigest(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot read");
  Sha256 h;
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), buf.size());
    h.add(buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  return h.hex();
}

void CoverageOracle::save(const std::string& file, const std::string& key) const {
  if (key.size() != kKeyChars) throw std::logic_error("CoverageOracle::save: key must be 64 hex digits");
  std::string out(kMagic, sizeof kMagic);
  out += key;
  put<std::uint64_t>(out, poses_used_);
  put<std::uint64_t>(out, observable_count_);
  put<double>(out, grid_.resolution_m);
  for (int a = 0; a < 3; ++a) put<std::int32_t>(out, grid_.min_index[a]);
  for (int a = 0; a < 3; ++a) put<std::int32_t>(out, grid_.dims[a]);
  put<std::uint64_t>(out, observable_.size());
  std::string bits((observable_.size() + 7) / 8, '\0');
  for (std::size_t i = 0; i < observable_.size(); ++i)
    if (observable_[i]) bits[i / 8] = static_cast<char>(bits[i / 8] | (1 << (i % 8)));
  out += bits;
  Sha256 h;
  h.add(out.data(), out.size());
  const auto sum = h.digest();
  out.append(reinterpret_cast<const char*>(sum.data()), sum.size());

  writeFileAtomically(file, out);
}

std::optional<CoverageOracle> CoverageOracle::load(const std::string& file, const std::string& key, std::string& why) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    why = "missing";
    return std::nullopt;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  constexpr std::size_t kSum = 32;
  if (s.size() < sizeof kMagic + kKeyChars + kSum || std::memcmp(s.data(), kMagic, sizeof kMagic) != 0) {
    why = "not an oracle cache file (bad magic or too short)";
    return std::nullopt;
  }
  Sha256 h;
  h.add(s.data(), s.size() - kSum);
  const auto sum = h.digest();
  if (std::memcmp(sum.data(), s.data() + s.size() - kSum, kSum) != 0) {
    why = "checksum mismatch";
    return std::nullopt;
  }
  if (s.compare(sizeof kMagic, kKeyChars, key) != 0) {
    why = "written for another key";
    return std::nullopt;
  }
  Cursor c{s, sizeof kMagic + kKeyChars};
  CoverageOracle o;
  o.poses_used_ = c.get<std::uint64_t>();
  const auto count = c.get<std::uint64_t>();
  o.grid_.resolution_m = c.get<double>();
  for (int a = 0; a < 3; ++a) o.grid_.min_index[a] = c.get<std::int32_t>();
  for (int a = 0; a < 3; ++a) o.grid_.dims[a] = c.get<std::int32_t>();
  const auto n = c.get<std::uint64_t>();
  const bool dims_ok = o.grid_.dims.minCoeff() > 0 && o.grid_.resolution_m > 0;
  if (!c.ok || !dims_ok || n != o.grid_.count() || c.at + (n + 7) / 8 + kSum != s.size()) {
    why = "inconsistent header (grid or sizes)";
    return std::nullopt;
  }
  o.observable_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    o.observable_[i] = (static_cast<unsigned char>(s[c.at + i / 8]) >> (i % 8)) & 1u;
    o.observable_count_ += o.observable_[i];
  }
  if (o.observable_count_ != count) {
    why = "observable count does not match the flags";
    return std::nullopt;
  }
  return o;
}

CachedOracle loadOrComputeOracle(const std::string& key, const std::string& cache_dir,
                                 const std::function<CoverageOracle()>& compute) {
  CachedOracle r;
  if (cache_dir.empty()) {
    r.oracle = compute();
    return r;
  }
  r.file = (fs::path(cache_dir) / ("oracle-" + key + ".bin")).string();
  std::string why;
  if (auto cached = CoverageOracle::load(r.file, key, why)) {
    r.oracle = std::move(*cached);
    r.from_cache = true;
    return r;
  }
  // Runs started together (nbv compare's children) would each compute the same oracle: the first
  // holds an exclusive lock beside the file while it computes, the others wait for it and then
  // read what it stored. The kernel drops the lock if its holder dies; without a lock file (a
  // read-only cache) every run computes on its own, as before.
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  const int lock_fd = ec ? -1 : ::open((r.file + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  struct Unlock {
    int fd;
    ~Unlock() {
      if (fd >= 0) ::close(fd);  // closing releases the flock
    }
  } unlock{lock_fd};
  if (lock_fd >= 0) {
    while (::flock(lock_fd, LOCK_EX) != 0 && errno == EINTR) {
    }
    if (auto cached = CoverageOracle::load(r.file, key, why)) {
      r.oracle = std::move(*cached);
      r.from_cache = true;
      return r;
    }
  }
  if (why != "missing") spdlog::warn("coverage oracle cache: {} is unusable ({}); recomputing", r.file, why);
  r.oracle = compute();
  try {
    if (ec) throw InputError(cache_dir, "", "cannot create the cache directory: " + ec.message());
    r.oracle.save(r.file, key);
  } catch (const std::runtime_error& e) {  // InputError or IoError (a full disk, a read-only cache)
    // The run does not need the cache; the next one recomputes.
    spdlog::warn("coverage oracle cache: not stored: {}", e.what());
    r.file.clear();
  }
  return r;
}

}  // namespace nbv::simulation
