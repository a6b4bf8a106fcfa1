#include "kinematics/urdf_loader.h"

#include <cerrno>
#include <console_bridge/console.h>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>
#include <urdf_parser/urdf_parser.h>

namespace baxter::kinematics {
namespace {

// Collects urdfdom's error and warning messages while it parses. console_bridge's handler is
// process-global, so parses are serialised and the previous handler is restored afterwards.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages_.empty()) messages_ += "; ";
      messages_ += text;
    }
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

std::mutex& parse_mutex() {
  static std::mutex m;
  return m;
}

// urdfdom accepts a joint whose parent is its own child, and longer loops, as long as some other link
// is the root; everything that walks up the tree would then loop forever. Walk up from every link, at
// most as many steps as there are links, and name the joint that closes a loop. urdfdom's links hold
// their children by shared_ptr, so a loop is also a reference cycle: it is cut before the model is
// dropped, or the refused model would leak.
void reject_cycles(const urdf::ModelInterface& model, const std::string& source) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  for (const urdf::LinkSharedPtr& start : links) {
    std::set<std::string> seen{start->name};
    for (urdf::LinkConstSharedPtr l = start; l && l->parent_joint;) {
      const urdf::JointConstSharedPtr joint = l->parent_joint;
      l = model.getLink(joint->parent_link_name);
      if (l && !seen.insert(l->name).second) {
        for (const urdf::LinkSharedPtr& link : links) {
          link->child_links.clear();
          link->child_joints.clear();
        }
        throw std::invalid_argument("URDF file '" + source + "' is malformed: joint '" + joint->name +
                                    "' closes a loop (link '" + l->name + "' is its own ancestor)");
      }
    }
  }
}

}  // namespace

urdf::ModelInterfaceSharedPtr load_urdf_string(const std::string& xml, const std::string& source) {
  CollectingHandler handler;
  urdf::ModelInterfaceSharedPtr model;
  {
    std::lock_guard<std::mutex> lock(parse_mutex());
    console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
    console_bridge::useOutputHandler(&handler);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      console_bridge::useOutputHandler(previous);
      throw std::invalid_argument("URDF file '" + source + "' is malformed: " + e.what());
    }
    console_bridge::useOutputHandler(previous);
  }
  if (!model) {
    const std::string why = handler.messages().empty() ? "urdfdom rejected it without a message"
                                                       : handler.messages();
    throw std::invalid_argument("URDF file '" + source + "' is malformed: " + why);
  }
  reject_cycles(*model, source);
  return model;
}

urdf::ModelInterfaceSharedPtr load_urdf_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::invalid_argument("URDF file '" + path + "' cannot be read: it is a directory");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw std::invalid_argument("URDF file '" + path + "' cannot be read: " +
                                (err != 0 ? std::strerror(err) : "cannot open it"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw std::invalid_argument("URDF file '" + path + "' cannot be read: I/O error");
  }
  return load_urdf_string(text.str(), path);
}

}  // namespace baxter::kinematics
