// The order of an image's three channels: OpenCV's BGR (the default everywhere here) or RGB (what
// the simulator renders, and most image libraries give).
#pragma once
#include <string>

namespace baxter::vision {

enum class Channels { kBgr, kRgb };

// "bgr" or "rgb" (as Python passes it); std::invalid_argument naming the value otherwise.
Channels parse_channels(const std::string& name);

// Luminance weights (Rec. 601, as cv::cvtColor) of the channels in this order.
struct LumaWeights {
  float c0, c1, c2;
};
inline LumaWeights luma_weights(Channels channels) {
  return channels == Channels::kRgb ? LumaWeights{0.299f, 0.587f, 0.114f} : LumaWeights{0.114f, 0.587f, 0.299f};
}

}  // namespace baxter::vision
