#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "nbv/core/error.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/io/engine_config.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/map/occupancy_map.hpp"

using namespace nbv;

namespace {
/// The InputError message of reading `yaml` as the run config "run.yaml", empty when it reads.
std::string runConfigError(const std::string& yaml) {
  try {
    simulation::parseRunConfig(yaml, "run.yaml");
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string();
}
}  // namespace

TEST(RunConfig, DefaultFileSaysExactlyTheStructDefaults) {
  const simulation::RunConfig from_file = simulation::loadRunConfig(std::string(NBV_SOURCE_DIR) + "/configs/default.yaml");
  const simulation::RunConfig defaults = simulation::parseRunConfig("", "empty");
  EXPECT_EQ(simulation::toJson(from_file).dump(1), simulation::toJson(defaults).dump(1));
}

TEST(RunConfig, EffectiveYamlReadsBackToTheSameConfig) {
  simulation::RunConfig c = simulation::parseRunConfig("seed: 9\nmap: {resolution_m: 0.02}\nsampling: {n_candidates: 20}\n", "x.yaml");
  EXPECT_EQ(c.exploration.seed, 9u);
  EXPECT_EQ(c.exploration.map.resolution_m, 0.02);
  EXPECT_EQ(c.exploration.sampling.n_candidates, 20);
  const simulation::RunConfig back = simulation::parseRunConfig(simulation::toYaml(c), "effective.yaml");
  EXPECT_EQ(simulation::toJson(back).dump(), simulation::toJson(c).dump());
}

TEST(RunConfig, ErrorsNameFileAndKey) {
  auto expectError = [](const std::string& yaml, const std::string& needle) {
    try {
      simulation::parseRunConfig(yaml, "run.yaml");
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
  expectError("sensor: {no_return: clear}\n", "sensor.no_return");
  expectError("sensor: {no_return: clear}\n", "clear");
  expectError("sensor: {self_filter_padding_m: -0.01}\n", "sensor.self_filter_padding_m");
  EXPECT_TRUE(simulation::parseRunConfig("sensor: {no_return: clear_to_max_range}\n", "run.yaml").exploration.sensor.clearsNoReturn());
}

// Issue 12: an empty value, or a key given twice, is an error naming the file and the key --
// never a run at the default.
TEST(RunConfig, EmptyNullAndDuplicateKeysAreErrors) {
  const auto errorOf = runConfigError;
  EXPECT_NE(errorOf("map:\n  resolution_m:\n").find("run.yaml: map.resolution_m"), std::string::npos);
  EXPECT_NE(errorOf("stop:\n  max_iterations: ~\n").find("run.yaml: stop.max_iterations"), std::string::npos);
  EXPECT_NE(errorOf("oracle:\n").find("run.yaml: oracle"), std::string::npos);
  EXPECT_NE(errorOf("map:\n  resolution_m: 0.02\n  resolution_m: 0.04\n").find("run.yaml: map.resolution_m: key given twice"),
            std::string::npos);
  EXPECT_NE(errorOf("seed: 1\nseed: 2\n").find("run.yaml: seed: key given twice"), std::string::npos);
  EXPECT_NE(errorOf("planning: {padding_m: 0.01}\nplanning: {padding_m: 0.02}\n").find("planning"),
            std::string::npos);
}

// The declarations: one list of keys serves the reader, the dump and the unknown-key check.
TEST(RunConfig, DumpAndReaderUseTheSameKeys) {
  const simulation::RunConfig d;
  const nlohmann::json j = simulation::toJson(d);
  EXPECT_EQ(config::keysOf(d), (std::vector<std::string>{"seed", "map", "camera", "sensor", "sampling", "evaluation", "scoring",
                                                         "planning", "stop", "sensing", "learning", "noise", "oracle", "checkpoint"}));
  EXPECT_EQ(config::keysOf(d.exploration.planning).size(), j["planning"].size());
  EXPECT_EQ(config::keysOf(d.exploration.map).size(), j["map"].size());
  // Every dumped key reads back; a key only the dump knew would be an unknown-key error here.
  for (const auto& [section, body] : j.items()) {
    if (!body.is_object()) continue;
    for (const auto& [key, value] : body.items()) {
      if (value.is_null()) continue;
      nlohmann::json one;
      one[section][key] = value;
      if (section == "camera") one[section] = body;  // fx/fy/cx/cy are read as a group
      EXPECT_NO_THROW(simulation::parseRunConfig(io::toYaml(one, {section}), "one.yaml")) << section << "." << key;
    }
  }
  // The engine alone (a front end without the simulator) rejects the simulator's sections.
  EXPECT_THROW(io::readExplorationConfig(YamlReader::fromString("noise: {a_m: 0}\n", "e.yaml")), InputError);
  EXPECT_NO_THROW(io::readExplorationConfig(YamlReader::fromString("noise: {a_m: 0}\n", "e.yaml"), {"noise"}));
}

// Issue 13: validation used to live in some loaders only, so a struct built in code was never
// checked; now validate() runs the same declaration (same key, same rule).
TEST(RunConfig, ValidateChecksStructsBuiltInCode) {
  auto errorOf = [](auto&& config) {
    try {
      config.validate("cfg");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  exploration::StopConfig stop;
  EXPECT_EQ(errorOf(stop), "");
  stop.score_threshold = 2;
  EXPECT_NE(errorOf(stop).find("cfg: score_threshold: must be in [0, 1], got 2"), std::string::npos) << errorOf(stop);
  exploration::SensingConfig sensing;
  sensing.step_angle_deg = 0;
  EXPECT_NE(errorOf(sensing).find("cfg: step_angle_deg"), std::string::npos);
  evaluation::EvaluationConfig ev;
  ev.type = "voxel_sortin";
  EXPECT_NE(errorOf(ev).find("cfg: type"), std::string::npos);
  scoring::ScoringConfig sc;
  sc.w = -0.1;
  EXPECT_NE(errorOf(sc).find("cfg: w"), std::string::npos);
  sensor_sim::DepthNoise noise;
  noise.b_per_m = -1;
  EXPECT_NE(errorOf(noise).find("cfg: b_per_m"), std::string::npos);
  simulation::OracleConfig oracle;
  oracle.max_attempts = oracle.n_poses - 1;
  EXPECT_NE(errorOf(oracle).find("cfg: max_attempts"), std::string::npos);
  exploration::ExplorationConfig e;
  e.stop.max_plan_attempts = 0;
  EXPECT_NE(errorOf(e).find("cfg: stop: max_plan_attempts"), std::string::npos) << errorOf(e);
  exploration::ExplorationConfig e2;
  e2.planning.collision.padding_m = -1;
  EXPECT_NE(errorOf(e2).find("cfg: planning: padding_m"), std::string::npos) << errorOf(e2);
}

TEST(RunConfig, MetricScoringNeedsAMetricEvaluation) {
  const auto errorOf = runConfigError;
  const std::string e = errorOf("evaluation:\n  type: voxel_sorting\nscoring:\n  type: metric\n");
  EXPECT_NE(e.find("run.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("scoring.type"), std::string::npos) << e;
  EXPECT_NE(e.find("evaluation.type 'voxel_sorting'"), std::string::npos) << e;
  EXPECT_NE(errorOf("scoring:\n  type: metric\n"), "");  // the default evaluation has none either
  EXPECT_NE(errorOf("evaluation:\n  type: per_pixel\nscoring:\n  type: metric\n"), "");
  for (const char* t : {"oa", "uv", "rsv", "rse", "pc", "vgaf", "ae", "frontier"})
    EXPECT_EQ(errorOf(std::string("evaluation:\n  type: ") + t + "\nscoring:\n  type: metric\n"), "") << t;
  EXPECT_EQ(errorOf("scoring:\n  type: random\n"), "");
  EXPECT_NE(errorOf("evaluation:\n  type: entropy\n").find("evaluation.type"), std::string::npos);
  // The same rule for a config built in code.
  exploration::ExplorationConfig c;
  c.scoring.type = "metric";
  EXPECT_THROW(c.validate("cfg"), InputError);
  c.evaluation.type = "rse";
  EXPECT_NO_THROW(c.validate("cfg"));
}

// docs/CONFIG.md is generated from the declarations' doc strings; rerun this test with
// NBV_WRITE_DOCS=1 to rewrite it after changing a declaration.
TEST(RunConfig, KeyReferenceIsGeneratedFromTheDeclarations) {
  const simulation::RunConfig defaults;
  const std::string text =
      "# Run config keys\n\nGenerated from the config declarations (`declare(V&, Config&)` next to each struct) by\n"
      "tests/unit/io (`NBV_WRITE_DOCS=1 test_io --gtest_filter=RunConfig.KeyReference*`); configs/default.yaml\n"
      "is the same with its defaults as a file. Keys left out keep their defaults; unknown, empty and\n"
      "repeated keys are errors.\n" +
      io::configKeyReference(defaults);
  const std::string path = std::string(NBV_SOURCE_DIR) + "/docs/CONFIG.md";
  if (std::getenv("NBV_WRITE_DOCS")) std::ofstream(path) << text;
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), text) << "docs/CONFIG.md is out of date: rerun with NBV_WRITE_DOCS=1";
}

// docs/RUN_OUTPUT.md's field reference is generated from the record declarations; rerun this
// test with NBV_WRITE_DOCS=1 to rewrite it after changing a declaration.
TEST(RunOutput, FieldReferenceIsGeneratedFromTheDeclarations) {
  const std::string path = std::string(NBV_SOURCE_DIR) + "/docs/RUN_OUTPUT.md";
  const std::string begin = "<!-- generated from the record declarations: begin -->\n",
                    end = "<!-- generated from the record declarations: end -->\n";
  std::stringstream ss;
  ss << std::ifstream(path).rdbuf();
  const std::string doc = ss.str();
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos) << path;
  ASSERT_NE(e, std::string::npos) << path;
  const std::string expected = doc.substr(0, b + begin.size()) + io::recordFieldReference() + doc.substr(e);
  if (std::getenv("NBV_WRITE_DOCS")) std::ofstream(path) << expected;
  EXPECT_EQ(doc, expected) << "docs/RUN_OUTPUT.md is out of date: rerun with NBV_WRITE_DOCS=1";
  // The CSV's columns are the declaration's, in its order.
  EXPECT_NE(io::recordFieldReference().find("| `capture_ms` | wall time of the camera's captures"), std::string::npos);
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

TEST(RunWriter, ChooserRecordGoesToTheSummaryAndItsState) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_chooser";
  std::filesystem::remove_all(dir);
  io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
  const auto summary = [&] {
    std::ifstream in(dir / "summary.json");
    return nlohmann::json::parse(in);
  };
  EXPECT_FALSE(summary().contains("explorer"));  // an autonomous run has none of its keys
  w.setChooser({"human", "assisted", {1.5, 2.25}, 3.75});
  const auto j = summary();
  EXPECT_EQ(j["explorer"], "human");
  EXPECT_EQ(j["condition"], "assisted");
  EXPECT_EQ(j["think_time_s"], (nlohmann::json{1.5, 2.25}));
  EXPECT_EQ(j["think_time_total_s"], 3.75);
  // A resumed writer keeps it (the checkpoint's writer state).
  io::RunWriter resumed(dir.string(), io::RunMetadata{}, io::RunJudges{}, w.state());
  EXPECT_EQ(resumed.summary()["think_time_s"], (nlohmann::json{1.5, 2.25}));
  std::filesystem::remove_all(dir);
}

// The placed views a human run records are read back exactly (nbv explore --place builds the same
// pose from them); a file with only them is enough, and a malformed one is refused by name.
TEST(RunWriter, PlacedViewsAreReadBackBitForBit) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_placed";
  std::filesystem::remove_all(dir);
  io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
  exploration::ChooserRecord c;
  c.explorer = "human";
  c.choices = {exploration::ChooserRecord::kPlace, exploration::ChooserRecord::kPick};
  exploration::PlacedView v;
  v.iteration = 3;
  const double p[3] = {0.1 + 0.2, 1.0 / 3.0, -0.7};
  const double q[4] = {0.2376868251818818, -0.36162746451018063, 0.7066035356556661, -0.5598589049446364};
  std::copy(p, p + 3, v.position);
  std::copy(q, q + 4, v.quaternion);
  c.placed_views = {v};
  w.setChooser(c);
  const exploration::ChooserRecord r = io::readChooser((dir / "summary.json").string());
  EXPECT_EQ(r.choices, c.choices);
  ASSERT_EQ(r.placed_views.size(), 1u);
  EXPECT_EQ(r.placed_views[0].iteration, 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.placed_views[0].position[k], p[k]);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(r.placed_views[0].quaternion[k], q[k]);
  EXPECT_TRUE(exploration::poseOf(r.placed_views[0], "x").isApprox(exploration::poseOf(v, "x"), 0));

  const auto only = dir / "placed.json";
  std::ofstream(only) << R"({"placed_views": [{"iteration": 0, "position": [1, 2, 3], "quaternion": [1, 0, 0, 0]}]})";
  EXPECT_EQ(io::readChooser(only.string()).placed_views.size(), 1u);
  std::ofstream(only) << R"({"placed_views": [{"iteration": 0, "position": [1, 2], "quaternion": [1, 0, 0, 0]}]})";
  try {
    io::readChooser(only.string());
    ADD_FAILURE() << "a position of two numbers was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("placed_views[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("position"), std::string::npos) << e.what();
  }
  exploration::PlacedView zero;
  zero.quaternion[0] = 0;
  EXPECT_THROW(exploration::poseOf(zero, "x"), InputError);
  std::filesystem::remove_all(dir);
}

namespace {

std::vector<std::map<std::string, std::string>> readCsv(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cell;
    std::stringstream ss(s);
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    if (!s.empty() && s.back() == ',') out.push_back("");
    return out;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < header.size(); ++c) row[header[c]] = c < cells.size() ? cells[c] : "";
    rows.push_back(row);
  }
  return rows;
}

/// |a & b| by brute force over sets of (i, j, k), for checking the writer's sorted merge.
std::size_t intersectionCount(const std::vector<map::VoxelIndex>& a, const std::vector<map::VoxelIndex>& b) {
  std::set<std::array<int, 3>> sa, sb;
  for (const auto& v : a) sa.insert({v.x(), v.y(), v.z()});
  for (const auto& v : b) sb.insert({v.x(), v.y(), v.z()});
  std::size_t n = 0;
  for (const auto& v : sa) n += sb.count(v);
  return n;
}

exploration::IterationRecord record(int iteration, bool visited, double pose_m, double path_m, double joint_rad,
                                    std::vector<map::VoxelIndex> expected, std::vector<map::VoxelIndex> realized) {
  exploration::IterationRecord r;
  r.iteration = iteration;
  exploration::CandidateRecord c;
  c.candidate.T_W_C.translation() = Vec3(0.1 * iteration, 0.5, 1.5);
  c.candidate.joints = VectorX::Zero(6);
  c.score = 0.1 / (iteration + 1);
  r.candidates.push_back(c);
  r.chosen = 0;
  r.best_score = c.score;
  r.visited = visited;
  r.pose_distance_m = pose_m;
  r.camera_path_m = path_m;
  r.joint_distance_rad = joint_rad;
  r.expected_voxels = std::move(expected);
  r.realized_voxels = std::move(realized);
  if (visited) {
    // The pose the arm reached: the candidate's up to IK precision (here 1 cm off, to tell them apart).
    Isometry3 reached = c.candidate.T_W_C;
    reached.translation().z() += 0.01;
    r.sensing_poses = {reached};
    r.joint_path = {VectorX::Constant(6, 0.5)};
  }
  return r;
}

}  // namespace

// The writer's new figures against independent hand computations: cumulative distances,
// visited, per-iteration and per-run prediction precision / recall, and views_to_90/95/99 from a
// scripted judge that counts only visited views.
TEST(RunWriter, DistancesPredictionAndViewsToLevels) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_writer_figures";
  std::filesystem::remove_all(dir);
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  const auto map = map::makeOccupancyMap(mc, Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  ASSERT_EQ(map->explorationGrid().dims, map::VoxelIndex(10, 10, 10));

  double okf = 0.5;  // what the fake judge says of the map now
  io::RunJudges judges;
  judges.observable_known_fraction = [&okf](const map::OccupancyMap&) { return okf; };
  judges.collisions = [] { return 0; };
  judges.observable_voxels = 100;
  io::RunWriter w(dir.string(), io::RunMetadata{}, judges);
  w.onStart(*map, Isometry3::Identity());
  EXPECT_TRUE(w.summary()["views_to_90"].is_null());

  using V = map::VoxelIndex;
  const V a(1, 1, 1), b(2, 1, 1), c(3, 1, 1), d(4, 1, 1), e(5, 1, 1), f(6, 1, 1), x(7, 1, 1), outside(20, 1, 1);
  // Iteration 0: 4 expected (one duplicate, one outside the grid ignored), 3 realised, 2 shared.
  const std::vector<V> exp0{a, b, c, d, d, outside}, real0{b, c, e};
  // Iteration 1: 1 expected, nothing realised. Iteration 2: nothing expected, 1 realised.
  // Iteration 3: not visited (the loop stopped before moving); its prediction is not judged.
  const std::vector<exploration::IterationRecord> recs = {
      record(0, true, 1.0, 1.5, 2.0, exp0, real0),
      record(1, true, 0.5, 0.75, 1.0, {f}, {}),
      record(2, true, 0.25, 0.5, 0.5, {}, {x}),
      record(3, false, 0.0, 0.0, 0.0, {a, e}, {}),
  };
  const double okfs[] = {0.92, 0.93, 0.97, 0.995};
  exploration::RunSummary totals;  // summed by the loop (Explorer), not by the writer
  for (std::size_t i = 0; i < recs.size(); ++i) {
    okf = okfs[i];
    exploration::IterationRecord r = recs[i];
    exploration::accumulate(totals, r);
    r.totals = totals;
    w.onIteration(r, *map);
  }
  exploration::RunSummary s;
  s.iterations = 4;
  s.views = 3;
  s.stop_reason = exploration::StopReason::ScoreBelowThreshold;
  s.final_best_score = 0.025;
  s.pose_distance_m = 1.75;
  s.camera_path_m = 2.75;
  s.joint_distance_rad = 3.5;
  s.final_stats = map->stats();
  w.onFinish(s, *map);

  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["iterations"], 4);
  EXPECT_EQ(j["views"], 3);
  EXPECT_DOUBLE_EQ(j["pose_distance_m"].get<double>(), 1.75);
  EXPECT_DOUBLE_EQ(j["camera_path_m"].get<double>(), 2.75);
  EXPECT_DOUBLE_EQ(j["joint_distance_rad"].get<double>(), 3.5);
  EXPECT_DOUBLE_EQ(j["final_best_score"].get<double>(), 0.025);
  EXPECT_FALSE(j.contains("camera_distance_m"));
  // 90 % after the first view, 95 % after the third; 99.5 % came with an iteration that did not
  // move (a judge artefact here), which is no view: 99 % never reached.
  EXPECT_EQ(j["views_to_90"], 1);
  EXPECT_EQ(j["views_to_95"], 3);
  EXPECT_TRUE(j["views_to_99"].is_null());
  // Hand computation over the visited iterations: shared 2 + 0 + 0; expected 4 + 1 + 0 (the
  // duplicate and the voxel outside the grid do not count); realised 3 + 0 + 1.
  EXPECT_EQ(intersectionCount(exp0, real0), 2u);
  EXPECT_DOUBLE_EQ(j["precision"].get<double>(), 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(j["recall"].get<double>(), 2.0 / 4.0);

  const auto& rows = j["per_iteration"];
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_DOUBLE_EQ(rows[0]["precision"].get<double>(), 2.0 / 4.0);
  EXPECT_DOUBLE_EQ(rows[0]["recall"].get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(rows[1]["precision"].get<double>(), 0.0);
  EXPECT_TRUE(rows[1]["recall"].is_null());
  EXPECT_TRUE(rows[2]["precision"].is_null());
  EXPECT_DOUBLE_EQ(rows[2]["recall"].get<double>(), 0.0);
  EXPECT_TRUE(rows[3]["precision"].is_null());
  EXPECT_TRUE(rows[3]["recall"].is_null());
  const double pose_cum[] = {1.0, 1.5, 1.75, 1.75}, path_cum[] = {1.5, 2.25, 2.75, 2.75},
               joint_cum[] = {2.0, 3.0, 3.5, 3.5};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rows[i]["visited"], i < 3) << i;
    EXPECT_DOUBLE_EQ(rows[i]["pose_distance_m"].get<double>(), pose_cum[i]) << i;
    EXPECT_DOUBLE_EQ(rows[i]["camera_path_m"].get<double>(), path_cum[i]) << i;
    EXPECT_DOUBLE_EQ(rows[i]["joint_distance_rad"].get<double>(), joint_cum[i]) << i;
    EXPECT_FALSE(rows[i].contains("camera_distance_m")) << i;
  }

  // iterations.csv: the same figures; visited as 0/1, a missing precision / recall empty.
  const auto csv = readCsv(dir / "iterations.csv");
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[0].count("camera_distance_m"), 0u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(csv[i].at("visited"), i < 3 ? "1" : "0") << i;
    EXPECT_DOUBLE_EQ(std::stod(csv[i].at("pose_distance_m")), pose_cum[i]) << i;
    EXPECT_DOUBLE_EQ(std::stod(csv[i].at("camera_path_m")), path_cum[i]) << i;
    EXPECT_DOUBLE_EQ(std::stod(csv[i].at("joint_distance_rad")), joint_cum[i]) << i;
  }
  EXPECT_DOUBLE_EQ(std::stod(csv[0].at("precision")), 0.5);
  EXPECT_DOUBLE_EQ(std::stod(csv[0].at("recall")), 2.0 / 3.0);
  EXPECT_EQ(csv[1].at("recall"), "");
  EXPECT_EQ(csv[2].at("precision"), "");
  EXPECT_EQ(csv[3].at("precision"), "");
  EXPECT_EQ(csv[3].at("recall"), "");

  // poses.csv: only the three visited views, at the pose the arm reached (the last sensing frame).
  std::ifstream poses(dir / "poses.csv");
  std::string line;
  std::vector<std::string> pose_rows;
  while (std::getline(poses, line)) pose_rows.push_back(line);
  ASSERT_EQ(pose_rows.size(), 1u + 3u);
  EXPECT_EQ(pose_rows[0].rfind("iteration,x,y,z,qw,qx,qy,qz,score,q1,", 0), 0u) << pose_rows[0];
  {
    std::stringstream ss(pose_rows[2]);
    std::vector<std::string> cells;
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 9u + 6u);
    EXPECT_EQ(cells[0], "1");
    EXPECT_DOUBLE_EQ(std::stod(cells[1]), 0.1);
    EXPECT_DOUBLE_EQ(std::stod(cells[3]), 1.51);
    EXPECT_DOUBLE_EQ(std::stod(cells[9]), 0.5);
  }
  // The iteration files say whether the view was visited and what it cost.
  std::ifstream it3(dir / "iterations" / "iter_003.json");
  const auto j3 = nlohmann::json::parse(it3);
  EXPECT_EQ(j3["visited"], false);
  EXPECT_DOUBLE_EQ(j3["pose_distance_m"].get<double>(), 0.0);
}

// A start frame that already reaches every level: views_to_X = 0 before any view.
TEST(RunWriter, ViewsToLevelsAreZeroWhenTheStartFrameReachesThem) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_writer_start";
  std::filesystem::remove_all(dir);
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  const auto map = map::makeOccupancyMap(mc, Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  io::RunJudges judges;
  judges.observable_known_fraction = [](const map::OccupancyMap&) { return 0.991; };
  io::RunWriter w(dir.string(), io::RunMetadata{}, judges);
  w.onStart(*map, Isometry3::Identity());
  w.onIteration(record(0, true, 1.0, 1.0, 1.0, {}, {}), *map);
  for (const char* k : {"views_to_90", "views_to_95", "views_to_99"}) EXPECT_EQ(w.summary()[k], 0) << k;
  // No prediction and nothing realised: precision and recall undefined.
  EXPECT_TRUE(w.summary()["precision"].is_null());
  EXPECT_TRUE(w.summary()["recall"].is_null());
}

// Without the coverage judge (a real robot) the levels are never known: null.
TEST(RunWriter, ViewsToLevelsAreNullWithoutTheJudge) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_writer_nojudge";
  std::filesystem::remove_all(dir);
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  const auto map = map::makeOccupancyMap(mc, Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
  w.onStart(*map, Isometry3::Identity());
  w.onIteration(record(0, true, 1.0, 1.0, 1.0, {map::VoxelIndex(1, 1, 1)}, {map::VoxelIndex(1, 1, 1)}), *map);
  for (const char* k : {"views_to_90", "views_to_95", "views_to_99"}) EXPECT_TRUE(w.summary()[k].is_null()) << k;
  EXPECT_TRUE(w.summary()["per_iteration"][0]["observable_known_fraction"].is_null());
  EXPECT_DOUBLE_EQ(w.summary()["precision"].get<double>(), 1.0);
}

// The summary's status follows the stop reason: a camera or an arm that stopped working is a
// failed run (not "ok" with a stop reason to read), a signal an interrupted one.
TEST(RunWriter, SensorAndArmFailuresAreStatusFailed) {
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  const auto map = map::makeOccupancyMap(mc, Aabb{Vec3(0, 0, 0), Vec3(1, 1, 1)});
  using exploration::StopReason;
  const std::vector<std::pair<StopReason, std::string>> cases = {{StopReason::SensorFailure, "failed"},
                                                                {StopReason::ArmFailure, "failed"},
                                                                {StopReason::Error, "failed"},
                                                                {StopReason::Interrupted, "interrupted"},
                                                                {StopReason::MaxIterations, "ok"}};
  for (const auto& [reason, status] : cases) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("nbv_test_io_writer_status_" + std::string(exploration::toString(reason)));
    std::filesystem::remove_all(dir);
    io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
    w.onStart(*map, Isometry3::Identity());
    exploration::RunSummary s;
    s.stop_reason = reason;
    s.final_stats = map->stats();
    w.onFinish(s, *map);
    std::ifstream in(dir / "summary.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["status"], status) << exploration::toString(reason);
    EXPECT_EQ(j["stop_reason"], exploration::toString(reason));
  }
}

// exploration_volume_m3 is the volume the grid measures (known + unknown), also when the
// resolution does not divide the declared box (issue 24: 0.25 m on 0.6 x 0.8 x 0.5 m).
TEST(RunWriter, ExplorationVolumeIsKnownPlusUnknownWhenTheResolutionDoesNotDivideTheBox) {
  const auto dir = std::filesystem::temp_directory_path() / "nbv_test_io_writer_snap";
  std::filesystem::remove_all(dir);
  map::MapConfig mc;
  mc.resolution_m = 0.25;
  const auto map = map::makeOccupancyMap(mc, Aabb{Vec3(0.7, -0.4, 0.4), Vec3(1.3, 0.4, 0.9)});
  io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
  w.onStart(*map, Isometry3::Identity());
  exploration::RunSummary s;
  s.stop_reason = exploration::StopReason::MaxIterations;
  s.final_stats = map->stats();
  w.onFinish(s, *map);
  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  const double known = j["known_volume_m3"], unknown = j["unknown_volume_m3"];
  EXPECT_NEAR(j["exploration_volume_m3"].get<double>(), known + unknown, 1e-12);
  EXPECT_NEAR(j["exploration_volume_m3"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(j["exploration_grid_box"]["min"], nlohmann::json::parse("[0.75, -0.5, 0.5]"));
  EXPECT_EQ(j["exploration_volume"]["max"], nlohmann::json::parse("[1.3, 0.4, 0.9]"));
}

// Sizes have caps (docs/CONFIG.md): a value past one is an InputError naming the file, the key
// and the cap, before anything is allocated (INT_MAX candidates used to end in std::bad_alloc).
TEST(RunConfig, SizesOverTheirCapsAreErrorsNamingTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sampling:\n  n_candidates: 2147483647\n", "n_candidates: must be in [1, 10000], got 2147483647"},
      {"sampling:\n  max_attempts_per_candidate: 10001\n", "max_attempts_per_candidate: must be in [1, 10000]"},
      {"stop:\n  max_iterations: 10001\n", "stop.max_iterations: must be in [1, 10000], got 10001"},
      {"stop:\n  max_plan_attempts: 10001\n", "stop.max_plan_attempts: must be in [1, 10000]"},
      {"camera:\n  width: 8193\n", "width: must be in [1, 8192], got 8193"},
      {"camera:\n  height: 100000\n", "height: must be in [1, 8192]"},
      {"oracle:\n  n_poses: 100001\n  max_attempts: 200000\n", "oracle.n_poses: must be in [1, 100000]"},
      {"oracle:\n  max_attempts: 100000001\n", "oracle.max_attempts: must be at most 1e+08"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      (void)simulation::parseRunConfig(text, "caps.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("caps.yaml"), std::string::npos) << m;
      EXPECT_NE(m.find(expected), std::string::npos) << m;
    }
  }
}
