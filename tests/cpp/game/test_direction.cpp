// The one direction type: names and numbers in the original game's order, parsed both ways.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "game/direction.h"

namespace baxter::game {
namespace {

TEST(Direction, NamesAndNumbersRoundTrip) {
  const char* names[] = {"up", "right", "down", "left"};
  for (int d = 0; d < kNumDirections; ++d) {
    EXPECT_EQ(to_direction(d), static_cast<Direction>(d));
    EXPECT_STREQ(direction_name(d), names[d]);
    EXPECT_EQ(parse_direction(names[d]), d);
    EXPECT_EQ(parse_direction(std::to_string(d)), d);
  }
  EXPECT_EQ(parse_direction("LEFT"), kLeft);
  EXPECT_EQ(parse_direction("Down"), kDown);
}

TEST(Direction, AnythingElseIsAnErrorThatNamesIt) {
  for (const char* bad : {"sideways", "", "4", "-1", "up "}) {
    try {
      parse_direction(bad);
      FAIL() << "parsed '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(bad) + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(to_direction(4), std::invalid_argument);
  EXPECT_THROW(to_direction(-1), std::invalid_argument);
  EXPECT_THROW(direction_name(7), std::invalid_argument);
}

}  // namespace
}  // namespace baxter::game
