#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/yaml.hpp"

using namespace nbv;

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
