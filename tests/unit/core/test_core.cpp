#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "nbv/core/config.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/yaml.hpp"

using namespace nbv;

// Every front end's main ends through runReportingErrors: the CLI's wording and exit codes.
TEST(ExitStatus, BadInputIsTwoAnyOtherErrorOneEachPrintedAndLogged) {
  std::vector<std::string> logged;
  auto log = [&](const char* what) { logged.emplace_back(what); };
  testing::internal::CaptureStderr();
  EXPECT_EQ(runReportingErrors([]() -> int { throw InputError("f.yaml", "seed", "must be >= 0"); }, log),
            kExitBadInput);
  EXPECT_EQ(runReportingErrors([]() -> int { throw RunError("the planner failed"); }, log), kExitRunFailed);
  EXPECT_EQ(runReportingErrors([]() -> int { throw IoError("out/x", "write", 28); }, log), kExitRunFailed);
  EXPECT_EQ(runReportingErrors([] { return 7; }, log), 7);
  EXPECT_EQ(runReportingErrors([] { return 0; }), kExitOk);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(kExitBadInput, 2);
  EXPECT_EQ(kExitRunFailed, 1);
  EXPECT_EQ(err.rfind("error: f.yaml: seed: must be >= 0\nerror: the planner failed\nerror: out/x: write: ", 0), 0u)
      << err;
  ASSERT_EQ(logged.size(), 3u);
  EXPECT_EQ(logged[0], "f.yaml: seed: must be >= 0");
  EXPECT_EQ(logged[1], "the planner failed");
}

TEST(Rng, SameSeedSameSequenceAndForksDiffer) {
  Rng a(42), b(42), c(43);
  const double va = a.uniform(), vb = b.uniform(), vc = c.uniform();
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vc);
  Rng f1 = a.fork(1), f1b = b.fork(1), f2 = a.fork(2);
  EXPECT_EQ(f1.uniform(), f1b.uniform());
  EXPECT_NE(Rng(42).fork(1).uniform(), f2.uniform());
}

TEST(Rng, UnitVectorIsUnit) {
  Rng r(1);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(r.unitVector().norm(), 1.0, 1e-12);
}

TEST(Aabb, VolumeContainsScale) {
  Aabb b{Vec3(0, 0, 0), Vec3(1, 2, 3)};
  EXPECT_DOUBLE_EQ(b.volume(), 6.0);
  EXPECT_TRUE(b.contains(Vec3(0.5, 1, 1)));
  EXPECT_FALSE(b.contains(Vec3(1.5, 1, 1)));
  const Aabb s = b.scaledAboutCenter(2.0);
  EXPECT_DOUBLE_EQ(s.volume(), 48.0);
  EXPECT_TRUE(s.center().isApprox(b.center()));
}

TEST(Parallel, EveryIndexOnceAndErrorsPropagate) {
  std::vector<int> hits(1000, 0);
  parallelFor(hits.size(), 0, [&](std::size_t i) { hits[i]++; });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_THROW(parallelFor(10, 2, [](std::size_t i) {
                 if (i == 5) throw std::runtime_error("x");
               }),
               std::runtime_error);
}

TEST(Yaml, ErrorsNameFileAndKeyPath) {
  auto r = YamlReader::fromString("a: 1\nb: {c: nan, d: x}\ne: [1, 2]\n", "cfg.yaml");
  EXPECT_EQ(r.require<int>("a"), 1);
  EXPECT_EQ(r.get<double>("zz", 3.5), 3.5);
  try {
    r.child("b").require<double>("c");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.yaml: b.c"), std::string::npos) << e.what();
  }
  try {
    r.child("b").require<double>("d");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(r.requireVec3("e"), InputError);
  try {
    r.rejectUnknownKeys({"a", "b"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e: unknown key"), std::string::npos) << e.what();
  }
  EXPECT_THROW(YamlReader::fromFile("/nonexistent/x.yaml"), InputError);
  EXPECT_THROW(YamlReader::fromString("a: [1,", "bad.yaml"), InputError);
}

// Regression of tests/fuzz/corpus/run_config/crash_complex_key: a YAML complex key ("? [a]") used
// to escape as a yaml-cpp exception from rejectUnknownKeys instead of an InputError.
TEST(Yaml, ComplexKeyIsAnInputError) {
  const YamlReader r = YamlReader::fromString("? [a]\n: 1\n", "complex.yaml");
  try {
    r.rejectUnknownKeys({"a"});
    ADD_FAILURE() << "a sequence as a key was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("complex.yaml"), std::string::npos) << e.what();
  }
}

TEST(Ply, RoundTrip) {
  const std::string path = (std::filesystem::temp_directory_path() / "nbv_test_core.ply").string();
  std::vector<Vec3f> pts = {Vec3f(1, 2, 3), Vec3f(-1, 0.5f, 7)};
  writePlyPoints(path, pts);
  const auto back = readPlyPoints(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1], pts[1]);
  std::remove(path.c_str());
  EXPECT_THROW(readPlyPoints(path), InputError);
}

namespace {

/// The error text of `f`, or "" when it does not throw InputError.
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Issue 12: a key with no value used to read as absent, i.e. silently as the default.
TEST(Yaml, EmptyAndNullValuesAreErrorsNamingFileAndKey) {
  for (const std::string text : {"map:\n  resolution_m:\n", "map:\n  resolution_m: ~\n", "map: {resolution_m: null}\n"}) {
    const std::string e = errorOf([&] { YamlReader::fromString(text, "run.yaml"); });
    EXPECT_NE(e.find("run.yaml: map.resolution_m: no value given"), std::string::npos) << text << " -> " << e;
  }
  EXPECT_NE(errorOf([] { YamlReader::fromString("noise:\n", "run.yaml"); }).find("run.yaml: noise: no value"),
            std::string::npos);
  EXPECT_NE(errorOf([] { YamlReader::fromString("v: [1, , 3]\n", "run.yaml"); }).find("v[1]"), std::string::npos);
  // An empty document is still an empty map (every default), and strings that say null are fine.
  EXPECT_TRUE(YamlReader::fromString("", "empty.yaml").keys().empty());
  EXPECT_EQ(YamlReader::fromString("name: 'null'\n", "x.yaml").require<std::string>("name"), "null");
}

TEST(Yaml, DuplicateKeysAreErrorsNamingFileKeyAndLine) {
  const std::string top = errorOf([] { YamlReader::fromString("seed: 1\nseed: 2\n", "run.yaml"); });
  EXPECT_NE(top.find("run.yaml: seed: key given twice"), std::string::npos) << top;
  EXPECT_NE(top.find("line 2"), std::string::npos) << top;
  const std::string nested =
      errorOf([] { YamlReader::fromString("map:\n  prob_hit: 0.7\n  prob_hit: 0.8\n", "run.yaml"); });
  EXPECT_NE(nested.find("run.yaml: map.prob_hit: key given twice"), std::string::npos) << nested;
  const std::string in_list = errorOf([] { YamlReader::fromString("l:\n  - {a: 1, a: 2}\n", "s.yaml"); });
  EXPECT_NE(in_list.find("l[0].a"), std::string::npos) << in_list;
  // The same key in two different maps is fine.
  EXPECT_NO_THROW(YamlReader::fromString("a: {x: 1}\nb: {x: 2}\n", "ok.yaml"));
}

TEST(Yaml, DuplicateAndEmptyKeysInAFileNameTheFile) {
  const std::string path = (std::filesystem::temp_directory_path() / "nbv_test_core_dup.yaml").string();
  std::ofstream(path) << "map:\n  resolution_m: 0.02\n  resolution_m: 0.04\n";
  EXPECT_NE(errorOf([&] { YamlReader::fromFile(path); }).find(path + ": map.resolution_m"), std::string::npos);
  std::ofstream(path) << "map:\n  resolution_m:\n";
  EXPECT_NE(errorOf([&] { YamlReader::fromFile(path); }).find(path + ": map.resolution_m"), std::string::npos);
  std::remove(path.c_str());
}

namespace {

/// A config struct declared the way every module declares its own.
struct Toy {
  double gain = 0.5;
  int count = 3;
  std::string mode = "a";
  std::optional<double> limit;
  Vec3 axis = Vec3::UnitZ();
  bool flag = false;
};
template <class V>
void declare(V& v, Toy& c) {
  using config::Check;
  v("gain", c.gain, "a fraction", Check::range(0, 1));
  v("count", c.count, "how many", Check::atLeast(1));
  v("mode", c.mode, "a or b", Check::oneOf({"a", "b"}));
  v("limit", c.limit, "none = no limit", Check::above(0).finite());
  v("axis", c.axis, "a direction", Check::nonZero());
  v("flag", c.flag, "a switch");
  v.rule("count", c.count <= 10 || c.mode == "b", "must be at most 10 in mode a");
}
constexpr config::ErrorStyle errorStyle(const Toy*) { return config::ErrorStyle::KeyPath; }

}  // namespace

// Numbers in messages read back to the value they name: a stream's 6 digits, more only where needed.
TEST(ConfigNum, PrintsTheShortestTextThatReadsBack) {
  EXPECT_EQ(config::num(0.1000004), "0.1000004");
  EXPECT_EQ(config::num(0.1), "0.1");
  EXPECT_EQ(config::num(0.04), "0.04");
  EXPECT_EQ(config::num(1e-9), "1e-09");
  EXPECT_EQ(config::num(3.5), "3.5");
  EXPECT_EQ(config::num(10), "10");
  EXPECT_EQ(config::num(180), "180");
  EXPECT_EQ(config::num(2147483648.0), "2147483648");
  EXPECT_EQ(config::num(0.1 + 0.2), "0.30000000000000004");
}

TEST(ConfigDeclaration, ReadsEveryDeclaredKeyAndKeepsDefaults) {
  EXPECT_EQ(config::keysOf(Toy{}), (std::vector<std::string>{"gain", "count", "mode", "limit", "axis", "flag"}));
  const Toy d = config::load<Toy>(YamlReader::fromString("", "t.yaml"));
  EXPECT_EQ(d.gain, 0.5);
  EXPECT_FALSE(d.limit);
  const Toy t = config::load<Toy>(
      YamlReader::fromString("gain: 0.25\ncount: 7\nmode: b\nlimit: 2\naxis: [1, 0, 0]\nflag: true\n", "t.yaml"));
  EXPECT_EQ(t.gain, 0.25);
  EXPECT_EQ(t.count, 7);
  EXPECT_EQ(t.mode, "b");
  EXPECT_EQ(t.limit, 2.0);
  EXPECT_EQ(t.axis, Vec3::UnitX());
  EXPECT_TRUE(t.flag);
}

TEST(ConfigDeclaration, ReadingRejectsUnknownKeysAndBadValuesNamingTheKeyPath) {
  auto readError = [](const std::string& body) {
    const YamlReader top = YamlReader::fromString("toy:\n" + body, "t.yaml");
    return errorOf([&] { config::load<Toy>(top.child("toy")); });
  };
  EXPECT_NE(readError("  gian: 0.1\n").find("t.yaml: toy.gian: unknown key"), std::string::npos);
  EXPECT_NE(readError("  gain: 2\n").find("t.yaml: toy.gain: must be in [0, 1], got 2"), std::string::npos);
  EXPECT_NE(readError("  count: 0\n").find("toy.count: must be >= 1"), std::string::npos);
  EXPECT_NE(readError("  mode: c\n").find("toy.mode: must be one of a, b, got 'c'"), std::string::npos);
  EXPECT_NE(readError("  limit: -1\n").find("toy.limit"), std::string::npos);
  EXPECT_NE(readError("  axis: [0, 0, 0]\n").find("toy.axis: must not be zero"), std::string::npos);
  EXPECT_NE(readError("  count: 11\n").find("toy.count: must be at most 10 in mode a"), std::string::npos);
  EXPECT_NE(readError("  count: 2.5\n").find("toy.count: expected an integer"), std::string::npos);
}

TEST(ConfigDeclaration, ValidateChecksAStructBuiltInCode) {
  Toy t;
  EXPECT_NO_THROW(config::validate(t, "toy"));
  t.gain = std::nan("");
  EXPECT_NE(errorOf([&] { config::validate(t, "toy"); }).find("toy: gain: must be in [0, 1], got nan"),
            std::string::npos);
  t.gain = 0.5;
  t.limit = std::numeric_limits<double>::infinity();
  EXPECT_NE(errorOf([&] { config::validate(t, "toy"); }).find("toy: limit: must be > 0 and finite"),
            std::string::npos);
  t.limit.reset();
  t.count = 20;
  EXPECT_NE(errorOf([&] { config::validate(t, "toy"); }).find("toy: count: must be at most 10"), std::string::npos);
  t.mode = "b";
  EXPECT_NO_THROW(config::validate(t, "toy"));
}

// Regression of tests/fuzz/corpus/ply/crash_huge_vertex_count: a header claiming more vertices
// than the file can hold is an InputError before anything is allocated (it was a 12 GB malloc).
TEST(Ply, VertexCountBeyondTheFileIsRejected) {
  const std::string path = (std::filesystem::temp_directory_path() / "nbv_test_core_count.ply").string();
  const std::string header = "ply\nformat ascii 1.0\nelement vertex %s\nproperty float x\nproperty float y\n"
                             "property float z\nend_header\n";
  auto write = [&](const std::string& count, const std::string& body) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, header.c_str(), count.c_str());
    std::fputs(body.c_str(), f);
    std::fclose(f);
  };
  write("1000000000", "1 2 3\n");
  try {
    readPlyPoints(path);
    ADD_FAILURE() << "a billion vertices in 6 bytes were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("element vertex"), std::string::npos) << e.what();
  }
  write("1", "1 2 3");  // the shortest body that holds one vertex still reads
  const auto one = readPlyPoints(path);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], Vec3f(1, 2, 3));
  std::remove(path.c_str());
}
