// The obstacle map on the wire: a moving obstacle's velocity goes through CDR exactly, and a map
// with a non-finite or too fast velocity is refused naming the field (the agent drops it and
// counts it as an invalid sample, as for any other bad field).
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "skein/dds/convert.hpp"
#include "skeinPubSubTypes.h"

using namespace skein;
using namespace skein::dds;

namespace {

msg::ObstacleMap wire(const msg::ObstacleMap& in) {
  msg::ObstacleMapPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<msg::ObstacleMap*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<msg::ObstacleMap*>(&in), &payload));
  msg::ObstacleMap out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(DdsConvertObstacles, VelocitiesRoundTripExactly) {
  const std::vector<Obstacle> sent = {{1000.5, -2000.25, 300, 0, 0},
                                      {5000, 7000, 1500, -100.125, 0.1},
                                      {0, 0, 50, 0, -299.9}};
  std::vector<Obstacle> got;
  ASSERT_EQ(fromObstacleMap(wire(toObstacleMap(7, 3, sent)), got), "");
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_TRUE(sameBits(got[i].x_m, sent[i].x_m) && sameBits(got[i].y_m, sent[i].y_m)) << i;
    EXPECT_TRUE(sameBits(got[i].radius_m, sent[i].radius_m)) << i;
    EXPECT_TRUE(sameBits(got[i].vx_mps, sent[i].vx_mps) && sameBits(got[i].vy_mps, sent[i].vy_mps)) << i;
    EXPECT_EQ(got[i].moving(), sent[i].moving()) << i;
  }
}

TEST(DdsConvertObstacles, BadVelocitiesAreRefusedNamingTheField) {
  struct Case {
    double vx_mps, vy_mps;
    const char* field;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const Case cases[] = {{std::numeric_limits<double>::quiet_NaN(), 0, "obstacles[1].vx_mps"},
                        {0, inf, "obstacles[1].vy_mps"},
                        {-301, 0, "obstacles[1].vx_mps"},
                        {0, 300.5, "obstacles[1].vy_mps"},
                        {250, 250, "obstacles[1].speed"}};  // each within 300, the speed not
  for (const Case& c : cases) {
    msg::ObstacleMap map = toObstacleMap(1, 1, {{0, 0, 100}, {500, 500, 100}});
    map.obstacles()[1].vx_mps(c.vx_mps);
    map.obstacles()[1].vy_mps(c.vy_mps);
    std::vector<Obstacle> out = {{1, 2, 3}};
    const std::string error = fromObstacleMap(wire(map), out);
    EXPECT_NE(error.find(c.field), std::string::npos) << c.field << ": " << error;
    ASSERT_EQ(out.size(), 1u) << "a refused map leaves the last one in force";
    EXPECT_EQ(out[0].x_m, 1);
  }
  std::vector<Obstacle> out;
  EXPECT_EQ(fromObstacleMap(wire(toObstacleMap(1, 1, {{0, 0, 100, 300, 0}, {0, 0, 100, -180, 240}})), out), "");
}
