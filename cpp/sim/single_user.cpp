#include "sim/single_user.h"

#include <sstream>

namespace baxter::sim {

SingleUser::Claim::Claim(const SingleUser& owner, const char* what) : owner_(owner) {
  const std::thread::id me = std::this_thread::get_id();
  std::thread::id expected{};
  if (!owner.user_.compare_exchange_strong(expected, me) && expected != me) {
    std::ostringstream msg;
    msg << owner.what_ << ": " << what << " called from thread " << me << " while thread " << expected
        << " is inside " << owner.call_.load()
        << "; a World is used by one thread at a time (give each thread its own World, or hand it over"
           " between calls)";
    throw ConcurrentUse(msg.str());
  }
  if (owner.depth_++ == 0) owner.call_.store(what);
}

SingleUser::Claim::~Claim() {
  if (--owner_.depth_ == 0) {
    owner_.call_.store("");
    owner_.user_.store(std::thread::id());
  }
}

}  // namespace baxter::sim
