// The numbers the batch racer hands its racer must be the ones ROS messages carry (docs/results.md "The ROS race
// is the batch race"): stamps in whole nanoseconds, pixels as float32.
#include <gtest/gtest.h>

#include "common/types.h"

namespace dr {

TEST(StampTime, WholeNanosecondsAsAHeaderCarriesThem) {
  const double dt = 1.0 / 960.0;
  EXPECT_NE(4 * dt, 0.004166667);               // the raw sim time of the first control tick...
  // ...and as a stamp: 4166667 ns, read back as ros::Time::toSec() does (sec + 1e-9 nsec)
  EXPECT_EQ(stampTime(4 * dt), 1e-9 * 4166667.0);
  EXPECT_EQ(stampTime(19094 * dt), 19.0 + 1e-9 * 889583333.0);
  EXPECT_EQ(stampTime(0.9999999999), 1.0);      // the nanoseconds carry into the seconds
  EXPECT_EQ(stampTime(3.0), 3.0);
  for (int k = 0; k < 20000; k += 7) {          // a stamp is its own stamp (what a node re-publishes)
    const double s = stampTime(k * dt);
    EXPECT_EQ(stampTime(s), s);
    EXPECT_LE(std::abs(s - k * dt), 0.5e-9 + 1e-15);
  }
  EXPECT_EQ(stampTime(-1.0), -1.0);             // outside ros::Time's range: unchanged
}

TEST(AsFloat32, AFloatMessageFieldRoundTrip) {
  EXPECT_NE(asFloat32(0.1), 0.1);
  EXPECT_EQ(asFloat32(0.1), static_cast<double>(0.1f));
  EXPECT_EQ(asFloat32(412.3456789), static_cast<double>(412.3456789f));
  EXPECT_EQ(asFloat32(256.0), 256.0);           // exactly representable values pass unchanged
}

}  // namespace dr
