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
