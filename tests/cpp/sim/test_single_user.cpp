// One World, one thread at a time: a second thread's call while the first is inside raises
// ConcurrentUse (no crash); the same thread nests; a World handed over between calls works.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>

#include "sim/single_user.h"
#include "sim/world.h"

namespace baxter::sim {
namespace {

const std::string kScene = std::string(BAXTER_SOURCE_DIR) + "/urdf/scene.xml";

TEST(SingleUser, AnotherThreadsClaimThrowsTheSameThreadNests) {
  SingleUser user("thing");
  SingleUser::Claim outer(user, "outer");
  { SingleUser::Claim inner(user, "inner"); }
  EXPECT_TRUE(user.in_use());
  std::string error;
  std::thread([&] {
    try {
      SingleUser::Claim c(user, "intruder");
    } catch (const ConcurrentUse& e) {
      error = e.what();
    }
  }).join();
  EXPECT_NE(error.find("intruder"), std::string::npos) << error;
  EXPECT_NE(error.find("inside outer"), std::string::npos) << error;
}

TEST(SingleUser, ReleasedWhenTheOutermostClaimEnds) {
  SingleUser user("thing");
  { SingleUser::Claim c(user, "a"); }
  EXPECT_FALSE(user.in_use());
  bool ok = false;
  std::thread([&] {
    SingleUser::Claim c(user, "b");
    ok = true;
  }).join();
  EXPECT_TRUE(ok);
}

TEST(SingleUser, TwoThreadsSteppingOneWorldRaiseInsteadOfCrashing) {
  World w(kScene);
  std::atomic<int> refused{0}, done{0};
  auto run = [&] {
    for (int i = 0; i < 200; ++i) {
      try {
        w.step(5);
        ++done;
      } catch (const ConcurrentUse&) {
        ++refused;
      }
    }
  };
  std::thread a(run), b(run);
  a.join();
  b.join();
  EXPECT_EQ(refused + done, 400);
  EXPECT_GT(done, 0);
  w.step(1);  // still usable
}

TEST(SingleUser, AStepWhileAnotherThreadIsInsideTheWorldThrows) {
  World w(kScene);
  std::atomic<bool> inside{false}, tried{false};
  std::thread holder([&] {
    auto use = w.claim("a long call");
    inside = true;
    while (!tried) std::this_thread::yield();
  });
  while (!inside) std::this_thread::yield();
  try {
    w.step(1);
    ADD_FAILURE() << "stepped while another thread was inside the World";
  } catch (const ConcurrentUse& e) {
    EXPECT_NE(std::string(e.what()).find("step called from thread"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("inside a long call"), std::string::npos) << e.what();
  }
  tried = true;
  holder.join();
  EXPECT_EQ(w.time(), 0.0);
}

TEST(SingleUser, AWorldHandedToAnotherThreadWorks) {
  World w(kScene);
  w.step(3);
  std::thread([&] { w.step(3); }).join();
  EXPECT_NEAR(w.time(), 6 * w.timestep(), 1e-12);
}

}  // namespace
}  // namespace baxter::sim
