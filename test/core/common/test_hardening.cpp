// Bad input at the door of the YAML layer and of the gate-corner rules (one set of rules for every
// loader): duplicate keys, non-name keys, non-string list elements, degenerate or far-away corners.
#include <gtest/gtest.h>

#include <functional>

#include "common/config.h"
#include "common/gate_corners.h"

using namespace dr;

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
Corners4 square(double x = 10, double size = 2) {
  return {Eigen::Vector3d(x, -size / 2, 1), Eigen::Vector3d(x, size / 2, 1), Eigen::Vector3d(x, size / 2, 1 + size),
          Eigen::Vector3d(x, -size / 2, 1 + size)};
}
}  // namespace

TEST(Hardening, DuplicateKeysAreRefusedAtAnyDepth) {
  std::string e = errorOf([] { YamlFile::fromString("Gate10: {a: 1}\nGate10: {a: 2}\n", "c.yaml"); });
  EXPECT_TRUE(has(e, "c.yaml") && has(e, "'Gate10'") && has(e, "twice")) << e;
  e = errorOf([] { YamlFile::fromString("g:\n  x: 1\n  x: 2\n", "n.yaml"); });
  EXPECT_TRUE(has(e, "'g.x'") && has(e, "twice")) << e;
  e = errorOf([] { YamlFile::fromString("l: [{k: 1, k: 2}]\n", "s.yaml"); });  // inside a list
  EXPECT_TRUE(has(e, "l[0].k") && has(e, "twice")) << e;
  EXPECT_EQ(errorOf([] { YamlFile::fromString("a: 1\nb: {a: 2}\n", "ok.yaml"); }), "");  // same name, other maps
}

TEST(Hardening, NonNameKeysAndNonStringElementsNameFileAndKey) {
  std::string e = errorOf([] { YamlFile::fromString("? [1, 2]\n: 3\n", "k.yaml"); });
  EXPECT_TRUE(has(e, "k.yaml") && has(e, "not a name")) << e;
  const YamlFile y = YamlFile::fromString("gate_names: [Gate1, [Gate2], {a: b}]\n", "g.yaml");
  e = errorOf([&] { y.getStrings("gate_names"); });
  EXPECT_TRUE(has(e, "g.yaml") && has(e, "'gate_names'") && has(e, "not a string")) << e;
}

TEST(Hardening, GateCornersMustBeAFiniteRectangleInsideTheArena) {
  EXPECT_EQ(checkGateCorners(square()), "");
  Corners4 c = square();
  std::swap(c[1], c[2]);  // any corner order is a rectangle
  EXPECT_EQ(checkGateCorners(c), "");
  c = square();
  c[3] = c[0];  // fourth corner equal to the first
  EXPECT_NE(checkGateCorners(c), "");
  c = square();
  c[3].x() += 1.0;  // fourth corner 1 m off the plane
  EXPECT_TRUE(has(checkGateCorners(c), "off the plane")) << checkGateCorners(c);
  c = square();
  c[3].y() += 0.8;  // a trapezoid
  EXPECT_TRUE(has(checkGateCorners(c), "not a rectangle")) << checkGateCorners(c);
  c = square();
  c[2] = c[0] + 0.5 * (c[1] - c[0]);  // collinear
  EXPECT_NE(checkGateCorners(c), "");
  EXPECT_TRUE(has(checkGateCorners(square(1e9)), "outside the arena"));
  c = square();
  c[1].z() = NAN;
  EXPECT_TRUE(has(checkGateCorners(c), "not finite"));
  EXPECT_FALSE(insideArena(Eigen::Vector3d(0, 0, 1e6)));
  EXPECT_TRUE(insideArena(Eigen::Vector3d(-50, 60, 30)));
}

TEST(Hardening, ReadGateCornersNamesFileKeyAndReason) {
  const YamlFile f = YamlFile::fromString(
      "G:\n  nominal_location: [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 0]]\n"
      "H:\n  nominal_location: [[0, 0, 1], [0, 1, 1], [0, 1, x], [0, 0, 2]]\n"
      "I:\n  nominal_location: [[0, 0, 1], [0, 1, 1], [0, 1, 2]]\n",
      "nom.yaml");
  std::string e = errorOf([&] { readGateCorners(f.child("G"), "nominal_location"); });
  EXPECT_TRUE(has(e, "nom.yaml") && has(e, "G.nominal_location") && has(e, "degenerate")) << e;
  e = errorOf([&] { readGateCorners(f.child("H"), "nominal_location"); });
  EXPECT_TRUE(has(e, "H.nominal_location") && has(e, "'x'")) << e;
  e = errorOf([&] { readGateCorners(f.child("I"), "nominal_location"); });
  EXPECT_TRUE(has(e, "I.nominal_location") && has(e, "4 corners")) << e;
}
