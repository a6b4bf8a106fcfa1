// Access to the original web game's screenshots in ../shared/reference/web2048 (tests skip when the
// shared folder is absent).
#pragma once
#include <filesystem>
#include <string>

namespace baxter::vision::testing {

inline std::filesystem::path web2048_dir() {
  return std::filesystem::path(BAXTER_SOURCE_DIR) / ".." / "shared" / "reference" / "web2048";
}

inline std::string web2048_image(int index) {
  char name[16];
  std::snprintf(name, sizeof(name), "%04d.png", index);
  return (web2048_dir() / name).string();
}

}  // namespace baxter::vision::testing
