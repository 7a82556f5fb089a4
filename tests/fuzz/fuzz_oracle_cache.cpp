// CoverageOracle::load on an arbitrary cache file. The input is the file without its trailing
// SHA-256, which the harness appends (else every mutation would stop at the checksum), and the
// key asked for is the one the file carries (bytes 8..71), so the header and flags are reached.
// Property: a file that loads saves back to the same bytes.
#include <openssl/sha.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "fuzz_util.hpp"
#include "nbv/core/error.hpp"
#include "nbv/simulation/coverage_oracle.hpp"

namespace {
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  unsigned char sum[SHA256_DIGEST_LENGTH];
  SHA256(data, size, sum);
  bytes.append(reinterpret_cast<const char*>(sum), sizeof sum);
  const auto& dir = nbv::fuzz::workDir("oracle_cache");
  const auto file = dir / "oracle.bin", again = dir / "again.bin";
  nbv::fuzz::writeFile(file, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  const std::string key = size >= 72 ? bytes.substr(8, 64) : std::string(64, '0');
  try {
    std::string why;
    const auto oracle = nbv::simulation::CoverageOracle::load(file.string(), key, why);
    if (!oracle) return 0;
    if (key.find_first_not_of("0123456789abcdef") != std::string::npos) return 0;  // save() takes hex keys only
    oracle->save(again.string(), key);
    if (slurp(again) != bytes) {
      std::fprintf(stderr, "a loaded oracle cache file saves back to other bytes\n");
      std::abort();
    }
  } catch (const nbv::InputError& e) {
    nbv::fuzz::rejected(e);
  }
  return 0;
}
