#include "game/direction.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace baxter::game {
namespace {
const char* const kNames[kNumDirections] = {"up", "right", "down", "left"};
}  // namespace

Direction to_direction(int value) {
  if (value < 0 || value >= kNumDirections) {
    throw std::invalid_argument("direction " + std::to_string(value) + " is out of range (0 up, 1 right, 2 down, 3 left)");
  }
  return static_cast<Direction>(value);
}

Direction parse_direction(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char ch) { return std::tolower(ch); });
  for (int d = 0; d < kNumDirections; ++d) {
    if (t == kNames[d] || t == std::to_string(d)) return static_cast<Direction>(d);
  }
  throw std::invalid_argument("unknown direction '" + text + "': expected up, right, down, left or 0..3");
}

const char* direction_name(int direction) { return kNames[to_direction(direction)]; }

}  // namespace baxter::game
