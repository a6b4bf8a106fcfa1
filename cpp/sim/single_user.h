// One user at a time: a World's MuJoCo data may be read or written by one thread at a time, and the
// bindings release the GIL in long calls, so a second thread could otherwise step or render while the
// first is inside mj_step (a crash, not an error). A Claim marks the calling thread as the user for
// its scope; a claim from the same thread nests, a claim from another thread while one is held throws
// ConcurrentUse naming both calls. Handing a World from one thread to another between calls is fine.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>

namespace baxter::sim {

class ConcurrentUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SingleUser {
 public:
  class Claim {
   public:
    Claim(const SingleUser& owner, const char* what);
    ~Claim();
    Claim(const Claim&) = delete;
    Claim& operator=(const Claim&) = delete;

   private:
    const SingleUser& owner_;
  };

  // `what` names the object in errors ("sim::World of urdf/scene.xml").
  explicit SingleUser(std::string what) : what_(std::move(what)) {}
  bool in_use() const { return user_.load() != std::thread::id(); }

 private:
  std::string what_;
  mutable std::atomic<std::thread::id> user_{};
  mutable std::atomic<const char*> call_{""};  // the outermost call of the current user
  mutable int depth_ = 0;                       // touched by the user thread only
};

}  // namespace baxter::sim
