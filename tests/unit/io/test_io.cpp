#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "nbv/core/error.hpp"
#include "nbv/io/run_config.hpp"
#include "nbv/io/run_writer.hpp"

using namespace nbv;

TEST(RunConfig, DefaultFileSaysExactlyTheStructDefaults) {
  const io::RunConfig from_file = io::loadRunConfig(std::string(NBV_SOURCE_DIR) + "/configs/default.yaml");
  const io::RunConfig defaults = io::parseRunConfig("", "empty");
  EXPECT_EQ(io::toJson(from_file).dump(1), io::toJson(defaults).dump(1));
}

TEST(RunConfig, EffectiveYamlReadsBackToTheSameConfig) {
  io::RunConfig c = io::parseRunConfig("seed: 9\nmap: {resolution_m: 0.02}\nsampling: {n_candidates: 20}\n", "x.yaml");
  EXPECT_EQ(c.exploration.seed, 9u);
  EXPECT_EQ(c.exploration.map.resolution_m, 0.02);
  EXPECT_EQ(c.exploration.sampling.n_candidates, 20);
  const io::RunConfig back = io::parseRunConfig(io::toYaml(c), "effective.yaml");
  EXPECT_EQ(io::toJson(back).dump(), io::toJson(c).dump());
}

TEST(RunConfig, ErrorsNameFileAndKey) {
  auto expectError = [](const std::string& yaml, const std::string& needle) {
    try {
      io::parseRunConfig(yaml, "run.yaml");
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("run.yaml"), std::string::npos) << e.what();
    }
  };
  expectError("mapp: {}\n", "mapp");
  expectError("stop: {score_threshold: 2}\n", "stop.score_threshold");
  expectError("stop: {max_iteration: 3}\n", "stop.max_iteration");
  expectError("sensing: {step_distance_m: 0}\n", "sensing.step_distance_m");
  expectError("oracle: {n_poses: 0}\n", "oracle.n_poses");
  expectError("seed: -3\n", "seed");
  expectError("noise: {enabled: maybe}\n", "noise.enabled");
}

TEST(RunLength, RoundTripAndBadInput) {
  const std::vector<std::int64_t> v = {0, 0, 0, 1, 2, 2, -1, -1, -1, -1};
  const auto rle = io::runLengthEncode(v);
  EXPECT_EQ(rle, (std::vector<std::int64_t>{0, 3, 1, 1, 2, 2, -1, 4}));
  EXPECT_EQ(io::runLengthDecode(rle), v);
  EXPECT_TRUE(io::runLengthEncode({}).empty());
  EXPECT_THROW(io::runLengthDecode({1, 2, 3}), InputError);
  EXPECT_THROW(io::runLengthDecode({1, -2}), InputError);
}

TEST(RunWriter, FailureBeforeTheLoopLeavesAValidSummary) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_writer";
  std::filesystem::remove_all(dir);
  io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
  w.writeFailure("bad input: x");
  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["stop_reason"], "error");
  EXPECT_EQ(j["error"], "bad input: x");
}
