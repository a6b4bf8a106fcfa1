// The four directions, numbered in the original web game's order. One type for everything that names
// a direction: the game's actions, the touchscreen's gestures, the swipe task's swipes.
#pragma once

#include <string>

namespace baxter::game {

enum Direction : int { kUp = 0, kRight = 1, kDown = 2, kLeft = 3 };
constexpr int kNumDirections = 4;

// "up", "right", "down", "left" (any case) or "0".."3"; std::invalid_argument naming the text otherwise.
Direction parse_direction(const std::string& text);
// 0..3 as a Direction; std::invalid_argument otherwise.
Direction to_direction(int value);
// "up", "right", "down", "left"; std::invalid_argument outside 0..3.
const char* direction_name(int direction);

}  // namespace baxter::game
