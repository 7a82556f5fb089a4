// The report writer on the hand-made run directory (tests/browser/fixture/run) and on broken
// copies of it: the embedded data decodes back to the run files' content, and bad input names the
// file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <unistd.h>

#include "encode.hpp"
#include "nbv/core/error.hpp"
#include "nbv/report/report.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace nbv::report;
using namespace nbv::report::detail;

namespace {

const fs::path kFixture = fs::path(NBV_SOURCE_DIR) / "tests/browser/fixture/run";

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

json readJson(const fs::path& p) { return json::parse(readText(p)); }

void writeJson(const fs::path& p, const json& j) { std::ofstream(p) << j.dump(); }

/// Temporary copies of the fixture run, removed when the test ends.
class TempRuns : public ::testing::EmptyTestEventListener {
 public:
  static std::vector<fs::path>& dirs() {
    static std::vector<fs::path> d;
    return d;
  }
  void OnTestEnd(const ::testing::TestInfo&) override {
    for (const auto& d : dirs()) fs::remove_all(d);
    dirs().clear();
  }
};
const bool kRegistered = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new TempRuns);
  return true;
}();

/// A fresh copy of the fixture run in a temporary directory.
fs::path copyFixture(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("nbv_report_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(kFixture, dir, fs::copy_options::recursive);
  fs::remove(dir / "report.html");
  TempRuns::dirs().push_back(dir);
  return dir;
}

/// The data block of a written report, decoded as the browser does (base64, gunzip, JSON).
json embeddedData(const std::string& html) {
  const std::string open = "<script type=\"application/octet-stream\" id=\"nbv-data\">";
  const auto a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const auto b = html.find("</script>", a);
  return json::parse(gunzip(unbase64(html.substr(a + open.size(), b - a - open.size()))));
}

std::vector<int> applyDiff(const std::vector<int>& prev, const std::vector<int>& rle) {
  std::vector<int> out = prev;
  std::size_t at = 0;
  for (std::size_t p = 0; p < rle.size(); p += 2) {
    for (int n = 0; n < rle[p + 1]; ++n, ++at)
      if (rle[p] != kUnchanged) out[at] = rle[p];
  }
  EXPECT_EQ(at, prev.size());
  return out;
}

}  // namespace

TEST(ReportEncode, RleRoundTripAndErrors) {
  const std::vector<int> v = {0, 0, 0, 2, 2, 1, 0, 0};
  const auto r = encodeRle(v);
  EXPECT_EQ(r, (std::vector<int>{0, 3, 2, 2, 1, 1, 0, 2}));
  EXPECT_EQ(expandRle(json(r), v.size(), 0, 2, "f", "x"), v);
  EXPECT_THROW(expandRle(json({0, 3, 2}), 3, 0, 2, "f", "x"), nbv::InputError);          // odd length
  EXPECT_THROW(expandRle(json({0, 3, 2, 2}), 4, 0, 2, "f", "x"), nbv::InputError);       // overflows
  EXPECT_THROW(expandRle(json({0, 2}), 3, 0, 2, "f", "x"), nbv::InputError);             // too short
  EXPECT_THROW(expandRle(json({5, 3}), 3, 0, 2, "f", "x"), nbv::InputError);             // bad state
  try {
    expandRle(json({0, 2}), 3, 0, 2, "summary.json", "initial_map_rle");
    FAIL();
  } catch (const nbv::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("initial_map_rle"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("3"), std::string::npos);
  }
}

TEST(ReportEncode, DiffDeltaBase64Gzip) {
  const std::vector<int> a = {0, 0, 1, 1, 2, 0}, b = {0, 1, 1, 1, 2, 2};
  EXPECT_EQ(applyDiff(a, encodeDiffRle(a, b)), b);
  EXPECT_EQ(deltaEncodeIndices(json({9, 3, 3, 5}), 10, "f", "x"), (std::vector<std::int64_t>{3, 2, 4}));
  EXPECT_THROW(deltaEncodeIndices(json({10}), 10, "f", "x"), nbv::InputError);
  EXPECT_THROW(deltaEncodeIndices(json({-1}), 10, "f", "x"), nbv::InputError);
  std::mt19937 rng(3);
  for (std::size_t len : {0u, 1u, 2u, 3u, 4u, 100u, 100001u}) {
    std::string s(len, '\0');
    for (auto& c : s) c = static_cast<char>(rng() & 0xFF);
    EXPECT_EQ(unbase64(base64(s)), s) << len;
    EXPECT_EQ(gunzip(gzip(s)), s) << len;
  }
  EXPECT_EQ(base64("Man"), "TWFu");
  EXPECT_EQ(base64("Ma"), "TWE=");
  EXPECT_EQ(base64("M"), "TQ==");
  EXPECT_EQ(roundTo(0.1 + 0.2, 4), 0.3);
}

TEST(Report, FixtureDecodesToTheRunFiles) {
  const fs::path dir = copyFixture("ok");
  const ReportInfo info = writeReport(dir.string());
  EXPECT_EQ(fs::path(info.html_file), dir / "report.html");
  ASSERT_TRUE(fs::exists(dir / "report.html"));
  EXPECT_FALSE(fs::exists(dir / "report.html.tmp"));
  EXPECT_EQ(info.iterations, 3);
  EXPECT_EQ(info.map_stride, 1);
  const std::string html = readText(dir / "report.html");
  EXPECT_EQ(info.html_bytes, html.size());
  // Self-contained: no placeholder left, no external resource.
  EXPECT_EQ(html.find("@@NBV_"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("<title>nbv report: fixture_box (seed 7)</title>"), std::string::npos);

  const json summary = readJson(dir / "summary.json");
  const json data = embeddedData(html);
  EXPECT_EQ(data["format"], "nbv-report/1");
  EXPECT_EQ(data["summary"]["seed"], 7);
  EXPECT_FALSE(data["summary"].contains("initial_map_rle"));
  EXPECT_EQ(data["summary"]["per_iteration"], summary["per_iteration"]);
  const std::size_t count = summary["grid"]["count"];
  ASSERT_EQ(data["frames"].size(), 4u);
  ASSERT_EQ(data["iterations"].size(), 3u);

  // Frame f+1 is iteration f's map_after_rle, frame 0 the initial map.
  std::vector<int> map = expandRle(data["frames"][0], count, 0, 2, "frames", "0");
  EXPECT_EQ(map, expandRle(summary["initial_map_rle"], count, 0, 2, "s", "initial_map_rle"));
  for (int it = 0; it < 3; ++it) {
    char name[32];
    std::snprintf(name, sizeof(name), "iter_%03d.json", it);
    const json file = readJson(dir / "iterations" / name);
    map = applyDiff(map, data["frames"][it + 1].get<std::vector<int>>());
    EXPECT_EQ(map, expandRle(file["map_after_rle"], count, 0, 2, name, "map_after_rle")) << it;
    const json& got = data["iterations"][it];
    EXPECT_EQ(got["chosen"], file["chosen"]);
    ASSERT_EQ(got["candidates"].size(), file["candidates"].size());
    for (std::size_t c = 0; c < file["candidates"].size(); ++c) {
      EXPECT_EQ(got["candidates"][c]["score"], file["candidates"][c]["score"]);
      EXPECT_EQ(got["candidates"][c]["n_first"], file["candidates"][c]["n_first"]);
      EXPECT_EQ(got["candidates"][c]["n_posterior"], file["candidates"][c]["n_posterior"]);
    }
    // Voxel sets: delta-decoded back to the sorted file lists.
    for (const auto& [key, field] : {std::pair{"expected_d", "expected_voxels"}, std::pair{"realized_d", "realized_voxels"}}) {
      std::vector<long long> decoded;
      long long acc = 0;
      for (const auto& d : got[key]) decoded.push_back(acc += d.get<long long>());
      std::vector<long long> want = file[field].get<std::vector<long long>>();
      std::sort(want.begin(), want.end());
      EXPECT_EQ(decoded, want) << it << " " << field;
    }
    EXPECT_EQ(got["labels_rle"], file["cluster_labels_rle"]);
    EXPECT_EQ(got["clusters"].size(), file["clusters"].size());
    EXPECT_EQ(got["camera_path"].size(), file["camera_path"].size());
  }
}

TEST(Report, EveryDeclaredScalarOfTheIterationFilesReachesTheReport) {
  // The iteration files' scalars come from the record declarations (records.hpp): a declared key
  // the report has no code of its own for reaches its data, an undeclared one does not.
  const fs::path dir = copyFixture("ok");
  const fs::path file = dir / "iterations" / "iter_001.json";
  json it = readJson(file);
  it["retreat_states"] = 3;                  // IterationRecord
  it["fault"] = "arm stopped at waypoint 2";  // IterationRecord
  it["not_declared"] = 1;
  it["candidates"][0]["utility"] = 0.5;      // CandidateRecord
  it["candidates"][0]["not_declared"] = 1;
  std::ofstream(file) << it.dump();
  const json data = embeddedData(readText(fs::path(writeReport(dir.string()).html_file)));
  const json& got = data["iterations"][1];
  EXPECT_EQ(got.value("retreat_states", json()), 3);
  EXPECT_EQ(got.value("fault", json()), "arm stopped at waypoint 2");
  EXPECT_EQ(got.value("visited", json()), it["visited"]);
  EXPECT_FALSE(got.contains("not_declared"));
  EXPECT_EQ(got["candidates"][0].value("utility", json()), 0.5);
  EXPECT_FALSE(got["candidates"][0].contains("not_declared"));
  EXPECT_FALSE(data["iterations"][0].contains("retreat_states"));  // a file without the key: none
}

TEST(Report, MeshFromTheSceneFileOrANote) {
  const fs::path dir = copyFixture("mesh");
  ReportInfo info = writeReport(dir.string());
  json data = embeddedData(readText(dir / "report.html"));
  // The fixture scene is one 0.2 m cube: 12 triangles, vertices at +-0.1 m (1000 in 0.1 mm).
  ASSERT_TRUE(info.mesh_included) << (info.notes.empty() ? "" : info.notes.back());
  EXPECT_EQ(data["mesh"]["triangles"], 12);
  int max_x = 0;
  for (const auto& v : data["mesh"]["meshes"][0]["positions_e4"]) max_x = std::max(max_x, v.get<int>());
  EXPECT_EQ(max_x, 2000);  // z reaches 0.2 m

  // A scene the scene module cannot load (its robot file is missing): no mesh, a note says so.
  std::string text = readText(dir / "scene.yaml");
  text.replace(text.find("robots/ur10e.yaml"), std::string("robots/ur10e.yaml").size(), "robots/missing_arm.yaml");
  { std::ofstream(dir / "scene.yaml") << text; }
  info = writeReport(dir.string());
  data = embeddedData(readText(dir / "report.html"));
  EXPECT_FALSE(info.mesh_included);
  EXPECT_TRUE(data["mesh"].is_null());
  ASSERT_FALSE(info.notes.empty());
  EXPECT_NE(info.notes.back().find("mesh omitted"), std::string::npos) << info.notes.back();

  // A scene that cannot be found: no mesh, a note naming the problem, still a report.
  json s = readJson(dir / "summary.json");
  s["scene_file"] = "/nonexistent/scene.yaml";
  writeJson(dir / "summary.json", s);
  info = writeReport(dir.string());
  data = embeddedData(readText(dir / "report.html"));
  EXPECT_FALSE(info.mesh_included);
  EXPECT_TRUE(data["mesh"].is_null());
  ASSERT_EQ(data["notes"].size(), 1u);
  EXPECT_NE(data["notes"][0].get<std::string>().find("/nonexistent/scene.yaml"), std::string::npos);
}

TEST(Report, PartialRunDegradesWithNotes) {
  const fs::path dir = copyFixture("partial");
  fs::remove(dir / "iterations" / "iter_002.json");
  json it1 = readJson(dir / "iterations" / "iter_001.json");
  it1.erase("map_after_rle");
  it1.erase("cluster_labels_rle");
  writeJson(dir / "iterations" / "iter_001.json", it1);
  json s = readJson(dir / "summary.json");
  s.erase("per_iteration");
  s["status"] = "failed";
  s["error"] = "planner exploded";
  writeJson(dir / "summary.json", s);
  const fs::path out = dir / "sub" / "r.html";
  const ReportInfo info = writeReport(dir.string(), out.string());
  EXPECT_EQ(fs::path(info.html_file), out);
  EXPECT_EQ(info.iterations, 2);
  const json data = embeddedData(readText(out));
  EXPECT_EQ(data["iterations"].size(), 2u);
  EXPECT_EQ(data["frames"].size(), 3u);
  EXPECT_TRUE(data["iterations"][1]["labels_rle"].is_null());
  bool missing_file = false, missing_map = false;
  for (const auto& n : info.notes) {
    missing_file |= n.find("iter_002.json is missing") != std::string::npos;
    missing_map |= n.find("no map_after_rle") != std::string::npos;
  }
  EXPECT_TRUE(missing_file);
  EXPECT_TRUE(missing_map);
}

/// writeReport(dir) must fail with an InputError whose message holds both parts.
static void expectError(const fs::path& dir, const std::string& file_part, const std::string& field_part) {
  try {
    writeReport(dir.string());
    ADD_FAILURE() << "no error for " << field_part;
  } catch (const nbv::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file_part), std::string::npos) << what;
    EXPECT_NE(what.find(field_part), std::string::npos) << what;
  }
}

TEST(Report, BadInputNamesFileAndField) {
  expectError("/nonexistent/run", "/nonexistent/run", "not found");
  {
    const fs::path dir = copyFixture("bad1");
    json s = readJson(dir / "summary.json");
    s["grid"]["count"] = 999;
    writeJson(dir / "summary.json", s);
    expectError(dir, "summary.json", "grid.count");
  }
  {
    const fs::path dir = copyFixture("bad2");
    json it = readJson(dir / "iterations" / "iter_001.json");
    it["map_after_rle"] = json::array({0, 10});
    writeJson(dir / "iterations" / "iter_001.json", it);
    expectError(dir, "iter_001.json", "map_after_rle");
  }
  {
    const fs::path dir = copyFixture("bad3");
    json it = readJson(dir / "iterations" / "iter_000.json");
    it["chosen"] = 99;
    writeJson(dir / "iterations" / "iter_000.json", it);
    expectError(dir, "iter_000.json", "chosen");
  }
  {
    const fs::path dir = copyFixture("bad4");
    json it = readJson(dir / "iterations" / "iter_002.json");
    it["realized_voxels"].push_back(1000);
    writeJson(dir / "iterations" / "iter_002.json", it);
    expectError(dir, "iter_002.json", "realized_voxels");
  }
  {
    const fs::path dir = copyFixture("bad5");
    std::ofstream(dir / "summary.json") << "{ not json";
    expectError(dir, "summary.json", "not valid JSON");
  }
}

// Regressions of tests/fuzz/corpus/report/crash_*: each escaped as something other than an
// InputError (an uncaught nlohmann type_error, a signed overflow, a terabyte allocation).
TEST(Report, FuzzFindingsAreInputErrors) {
  {
    const fs::path dir = copyFixture("fuzz1");
    json s = readJson(dir / "summary.json");
    s["format"] = 1;
    writeJson(dir / "summary.json", s);
    expectError(dir, "summary.json", "wrong JSON type");
  }
  {
    const fs::path dir = copyFixture("fuzz2");
    json it = readJson(dir / "iterations" / "iter_001.json");
    it["clusters"] = json::array({1});
    writeJson(dir / "iterations" / "iter_001.json", it);
    expectError(dir, "iter_001.json", "wrong JSON type");
  }
  for (const json& dims : {json::array({1LL << 40, 1LL << 40, 1LL << 40}), json::array({100000, 100000, 100})}) {
    const fs::path dir = copyFixture("fuzz3");
    json s = readJson(dir / "summary.json");
    s["grid"]["dims"] = dims;
    s["grid"]["count"] = dims[0].get<long long>() * (dims[1].get<long long>() % 1000000);
    writeJson(dir / "summary.json", s);
    expectError(dir, "summary.json", "2^31 voxels");
  }
}

TEST(Report, MapBudgetKeepsEveryKthMap) {
  const fs::path dir = copyFixture("budget");
  ReportOptions opt;
  opt.max_map_bytes = 1;  // nothing fits: maps thinned until only the first and the final remain
  const ReportInfo info = writeReport(dir.string(), "", opt);
  EXPECT_GT(info.map_stride, 1);
  const json data = embeddedData(readText(dir / "report.html"));
  ASSERT_EQ(data["frames"].size(), 4u);
  EXPECT_FALSE(data["frames"][0].is_null());
  EXPECT_FALSE(data["frames"][3].is_null());  // the final map is always kept
  EXPECT_TRUE(data["frames"][1].is_null());
  // The final frame is relative to the previous kept one and still gives the final map.
  const json summary = readJson(dir / "summary.json");
  const std::size_t count = summary["grid"]["count"];
  std::vector<int> map = expandRle(data["frames"][0], count, 0, 2, "", "");
  if (!data["frames"][2].is_null()) map = applyDiff(map, data["frames"][2].get<std::vector<int>>());
  map = applyDiff(map, data["frames"][3].get<std::vector<int>>());
  const json last = readJson(dir / "iterations" / "iter_002.json");
  EXPECT_EQ(map, expandRle(last["map_after_rle"], count, 0, 2, "", ""));
  bool noted = false;
  for (const auto& n : info.notes) noted |= n.find("reduced") != std::string::npos;
  EXPECT_TRUE(noted);
}

bool hasNote(const ReportInfo& info, const json& data, const std::string& text) {
  bool in_info = false, in_data = false;
  for (const auto& n : info.notes) in_info |= n.find(text) != std::string::npos;
  for (const auto& n : data["notes"]) in_data |= n.get<std::string>().find(text) != std::string::npos;
  EXPECT_EQ(in_info, in_data) << text;  // the report shows what writeReport says
  return in_info;
}

TEST(Report, HtmlBudgetThinsMapsThenDropsLabelsAndSaysSo) {
  const fs::path dir = copyFixture("html_budget");
  const ReportInfo roomy = writeReport(dir.string(), "", ReportOptions{});
  json data = embeddedData(readText(dir / "report.html"));
  EXPECT_EQ(roomy.map_stride, 1);
  EXPECT_FALSE(data["iterations"][0]["labels_rle"].is_null());
  EXPECT_FALSE(hasNote(roomy, data, "cluster labels left out"));

  // A budget nothing meets: the maps thinned to the first and final, the labels left out, and
  // the notes say all of it.
  ReportOptions tight;
  tight.max_html_bytes = 1;
  const ReportInfo small = writeReport(dir.string(), "", tight);
  data = embeddedData(readText(dir / "report.html"));
  EXPECT_GT(small.map_stride, 1);
  EXPECT_EQ(data["map_stride"], small.map_stride);
  EXPECT_TRUE(data["frames"][1].is_null());
  for (const auto& it : data["iterations"]) EXPECT_TRUE(it["labels_rle"].is_null());
  EXPECT_TRUE(hasNote(small, data, "reduced to every"));
  EXPECT_TRUE(hasNote(small, data, "cluster labels left out"));
  EXPECT_TRUE(hasNote(small, data, "larger than its"));

  // Exactly the unreduced size fits as it is; a byte less must reduce something, and a report
  // without the over-budget note is within its budget.
  ReportOptions exact;
  exact.max_html_bytes = roomy.html_bytes;
  const ReportInfo same = writeReport(dir.string(), "", exact);
  EXPECT_EQ(same.html_bytes, roomy.html_bytes);
  EXPECT_EQ(same.map_stride, 1);
  ReportOptions less;
  less.max_html_bytes = roomy.html_bytes - 1;
  const ReportInfo reduced = writeReport(dir.string(), "", less);
  data = embeddedData(readText(dir / "report.html"));
  EXPECT_GT(reduced.map_stride, 1);
  if (!hasNote(reduced, data, "larger than its")) {
    EXPECT_LE(reduced.html_bytes, less.max_html_bytes);
  }
}
