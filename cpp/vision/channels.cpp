#include "vision/channels.h"

#include <stdexcept>

namespace baxter::vision {

Channels parse_channels(const std::string& name) {
  if (name == "bgr") return Channels::kBgr;
  if (name == "rgb") return Channels::kRgb;
  throw std::invalid_argument("channels must be \"bgr\" or \"rgb\", got \"" + name + "\"");
}

}  // namespace baxter::vision
