// The failure classes of a lost race (race_runner.h): which bar of a frame a point is at, seen along the
// flight direction, and which gates form a split-S.
#include <gtest/gtest.h>

#include "race/race_runner.h"

using namespace dr;

namespace {
// A gate centred at c, its plane normal to x, opening 2 w wide (along y) and 2 h high.
Gate gateAt(const std::string& name, const Eigen::Vector3d& c, double w = 0.9, double h = 0.9) {
  Gate g;
  g.name = name;
  g.corners = {c + Eigen::Vector3d(0, w, h), c + Eigen::Vector3d(0, -w, h), c + Eigen::Vector3d(0, -w, -h),
               c + Eigen::Vector3d(0, w, -h)};
  return g;
}
}  // namespace

TEST(RaceFailure, FrameSideIsSeenAlongTheFlightDirection) {
  const Gate g = gateAt("A", Eigen::Vector3d(5, 0, 3));
  const Eigen::Vector3d fwd = Eigen::Vector3d::UnitX();
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, 0.1, 4.0)), "top");
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, -0.2, 1.95)), "bottom");
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, 1.0, 3.2)), "left");  // +y is left flying +x
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, -1.0, 3.2)), "right");
  EXPECT_EQ(frameSide(g, -fwd, Eigen::Vector3d(5, 1.0, 3.2)), "right");  // flown the other way
  // Inside the outline (a sphere touching a bar's inner face): the nearest edge.
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, 0.8, 3.0)), "left");
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, 0.0, 2.2)), "bottom");
  // A corner's diagonal: the bar the point is farther beyond.
  EXPECT_EQ(frameSide(g, fwd, Eigen::Vector3d(5, 1.0, 4.1)), "top");
}

TEST(RaceFailure, SplitSRolesAreTheStackedPairOnly) {
  // B stands 3 m straight below A (a split-S); C is lower than B but 6 m away; D is 3 m below C but 2 m aside.
  const std::vector<Gate> race = {gateAt("A", {10, 0, 5}), gateAt("B", {10, 0.3, 2}), gateAt("C", {4, 0, 1.5}),
                                  gateAt("X", {0, 5, 4}), gateAt("D", {2, 5, 1})};
  EXPECT_EQ(splitSRole(race, 0), "upper");
  EXPECT_EQ(splitSRole(race, 1), "lower");
  EXPECT_EQ(splitSRole(race, 2), "");
  EXPECT_EQ(splitSRole(race, 3), "");
  EXPECT_EQ(splitSRole(race, 4), "");
  // Stacked but less than 2 m apart in height: not a split-S.
  const std::vector<Gate> close = {gateAt("A", {10, 0, 3.5}), gateAt("B", {10, 0, 2})};
  EXPECT_EQ(splitSRole(close, 0), "");
  EXPECT_EQ(splitSRole(close, 1), "");
}
