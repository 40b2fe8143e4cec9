#include <gtest/gtest.h>

#include "common/config.h"

using dr::ConfigError;
using dr::YamlFile;

TEST(Config, ReadsValuesInRange) {
  auto y = YamlFile::fromString("a: 1.5\nb: 3\nc: [1, 2, 3]\nd: {e: x}\n", "t.yaml");
  EXPECT_DOUBLE_EQ(y.getDouble("a", 0, 2), 1.5);
  EXPECT_EQ(y.getInt("b", 0, 5), 3);
  EXPECT_DOUBLE_EQ(y.getVector3("c").z(), 3.0);
  EXPECT_EQ(y.child("d").getEnum("e", {"x", "y"}), "x");
  EXPECT_DOUBLE_EQ(y.getDouble("missing", 7.0, 0, 10), 7.0);
}

static std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ErrorsNameFileKeyAndValue) {
  auto y = YamlFile::fromString("a: 5.0\nb: abc\nc: [1, 2]\nd: {e: z}\n", "t.yaml");
  std::string e = errorOf([&] { y.getDouble("a", 0, 2); });
  EXPECT_NE(e.find("t.yaml"), std::string::npos);
  EXPECT_NE(e.find("'a'"), std::string::npos);
  EXPECT_NE(e.find("5"), std::string::npos);
  EXPECT_NE(errorOf([&] { y.getDouble("b", 0, 2); }).find("abc"), std::string::npos);
  EXPECT_NE(errorOf([&] { y.getDouble("nope", 0, 2); }).find("missing"), std::string::npos);
  EXPECT_NE(errorOf([&] { y.getVector3("c"); }).find("expected 3"), std::string::npos);
  EXPECT_NE(errorOf([&] { y.child("d").getEnum("e", {"x", "y"}); }).find("d.e"), std::string::npos);
}

TEST(Config, MissingAndMalformedFiles) {
  EXPECT_NE(errorOf([] { YamlFile::load("/nonexistent/x.yaml"); }).find("cannot open"), std::string::npos);
  EXPECT_NE(errorOf([] { YamlFile::fromString("a: [1, 2", "bad.yaml"); }).find("malformed"), std::string::npos);
}

// Strict files: a key no loader asked for is refused with the file, the full key and the nearest asked key;
// the keys of a map read with keys() (free names such as gate names) are all known; a key asked for but absent
// is no error (an optional key).
TEST(Config, UnknownKeysAreRefusedWithTheNearestKnownOne) {
  const YamlFile y = YamlFile::fromString("limits:\n  v_max: 3\n  v_unsen: 8\ngates:\n  A: {x: 1}\n", "p.yaml");
  auto read = [](const YamlFile& f) {
    const YamlFile l = f.child("limits");
    l.getDouble("v_max", 0.0, 10.0);
    l.getDouble("v_unseen", 0.0, 0.0, 10.0);
    for (const std::string& g : f.child("gates").keys()) f.child("gates").child(g).getDouble("x", 0.0, 2.0);
  };
  read(y);
  try {
    y.refuseUnknownKeys();
    FAIL() << "a misspelt key passed";
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("p.yaml"), std::string::npos) << w;
    EXPECT_NE(w.find("'limits.v_unsen'"), std::string::npos) << w;
    EXPECT_NE(w.find("did you mean 'limits.v_unseen'"), std::string::npos) << w;
  }
  const YamlFile ok = YamlFile::fromString("limits:\n  v_max: 3\ngates:\n  A: {x: 1}\n  B: {x: 2}\n", "q.yaml");
  read(ok);
  EXPECT_NO_THROW(ok.refuseUnknownKeys());
  const YamlFile deep = YamlFile::fromString("limits:\n  v_max: 3\ngates:\n  A: {x: 1, y: 2}\n", "r.yaml");
  read(deep);
  EXPECT_THROW(deep.refuseUnknownKeys(), ConfigError);  // gates.A.y: nothing reads it
  const YamlFile far = YamlFile::fromString("limits:\n  v_max: 3\ngates: {}\nspeed_profile: 2\n", "s.yaml");
  read(far);
  try {
    far.refuseUnknownKeys();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing reads it"), std::string::npos) << e.what();
  }
  // A required key misspelt: missing, naming the key the file has instead.
  const YamlFile req = YamlFile::fromString("limits:\n  v_maxx: 3\n", "t.yaml");
  try {
    req.child("limits").getDouble("v_max", 0.0, 10.0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'limits.v_max': missing (the file has 'limits.v_maxx')"), std::string::npos)
        << e.what();
  }
}
