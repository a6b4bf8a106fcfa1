// URDF reading and the KDL tree builder: error messages, and the tree's content against the URDF.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <stdexcept>
#include <string>

#include "kinematics/kdl_tree_builder.h"
#include "kinematics/urdf_loader.h"
#include "test_support.h"

using baxter::kinematics::build_kdl_tree;
using baxter::kinematics::load_urdf_file;
using baxter::kinematics::load_urdf_string;

using kinematics_test::contains;
using kinematics_test::message_of;

TEST(UrdfLoader, MissingFileNamesTheFileAndTheProblem) {
  const std::string msg = message_of([] { load_urdf_file("/nonexistent/dir/robot.urdf"); });
  EXPECT_TRUE(contains(msg, "/nonexistent/dir/robot.urdf")) << msg;
  EXPECT_TRUE(contains(msg, "No such file")) << msg;
  const std::string dir = message_of([] { load_urdf_file(BAXTER_SOURCE_DIR); });
  EXPECT_TRUE(contains(dir, "is a directory")) << dir;
}

TEST(UrdfLoader, MalformedXmlNamesTheFileAndUrdfdomsComplaint) {
  const std::string path = testing::TempDir() + "broken_robot.urdf";
  std::ofstream(path) << "<robot name='r'><link name='a'/><joint name='j' type='revolute'>"
                         "<parent link='a'/><child link='b'/></joint><link name='b'/></robot>";
  const std::string msg = message_of([&] { load_urdf_file(path); });
  EXPECT_TRUE(contains(msg, path)) << msg;
  EXPECT_TRUE(contains(msg, "malformed")) << msg;
  EXPECT_TRUE(contains(msg, "does not specify limits")) << msg;  // urdfdom's own words
  std::remove(path.c_str());

  const std::string truncated = message_of([] { load_urdf_string("<robot name='r'><li", "x.urdf"); });
  EXPECT_TRUE(contains(truncated, "x.urdf")) << truncated;
  EXPECT_TRUE(contains(truncated, "malformed")) << truncated;
  const std::string not_urdf = message_of([] { load_urdf_string("<html/>", "page.html"); });
  EXPECT_TRUE(contains(not_urdf, "page.html")) << not_urdf;
}

TEST(KdlTreeBuilder, HasEveryLinkAndTheArmsSevenJoints) {
  const auto model = load_urdf_file(kinematics_test::project_urdf());
  const KDL::Tree tree = build_kdl_tree(*model, "project");
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  EXPECT_EQ(tree.getNrOfSegments(), links.size() - 1);  // every link but the root is a segment
  EXPECT_EQ(tree.getNrOfJoints(), 7u);
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base", "stylus_tip", chain));
  EXPECT_EQ(chain.getNrOfJoints(), 7u);
}

TEST(KdlTreeBuilder, KdlsOwnSolverReproducesPinocchiosReferencePoses) {
  // Pinocchio on Rethink's published URDF: right_hand in base at two configurations.
  const auto model = load_urdf_file(kinematics_test::project_urdf());
  const KDL::Tree tree = build_kdl_tree(*model, "project");
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base", "right_hand", chain));
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray q(7);
  KDL::Frame f;
  ASSERT_GE(fk.JntToCart(q, f), 0);
  EXPECT_NEAR(f.p.x(), 0.797461795, 1e-9);
  EXPECT_NEAR(f.p.y(), -0.992464634, 1e-9);
  EXPECT_NEAR(f.p.z(), 0.320976000, 1e-9);
  q.data << 0.3, -0.5, 0.2, 1.0, -0.1, 0.8, 0.4;
  ASSERT_GE(fk.JntToCart(q, f), 0);
  EXPECT_NEAR(f.p.x(), 0.823231113, 1e-9);
  EXPECT_NEAR(f.p.y(), -0.541266892, 1e-9);
  EXPECT_NEAR(f.p.z(), 0.113193115, 1e-9);
}

TEST(KdlTreeBuilder, InertiaIsTheLinksInertialInTheLinkFrame) {
  // A link whose inertial frame is rotated 90 degrees about z: Ixx and Iyy swap in the link frame.
  const auto model = load_urdf_string(
      "<robot name='r'><link name='a'/>"
      "<link name='b'><inertial><origin xyz='0.1 0.2 0.3' rpy='0 0 1.5707963267948966'/>"
      "<mass value='2.0'/><inertia ixx='1' ixy='0' ixz='0' iyy='3' iyz='0' izz='5'/></inertial></link>"
      "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>",
      "inertia.urdf");
  const KDL::Tree tree = build_kdl_tree(*model, "inertia.urdf");
  const KDL::RigidBodyInertia I = tree.getSegment("b")->second.segment.getInertia();
  EXPECT_DOUBLE_EQ(I.getMass(), 2.0);
  EXPECT_NEAR(I.getCOG().x(), 0.1, 1e-12);
  EXPECT_NEAR(I.getCOG().y(), 0.2, 1e-12);
  EXPECT_NEAR(I.getCOG().z(), 0.3, 1e-12);
  // KDL stores the inertia about the segment origin: subtract the parallel-axis term m (c.c I - c c^T).
  const KDL::RotationalInertia about_origin = I.getRotationalInertia();
  const double c[3] = {0.1, 0.2, 0.3};
  const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  const double expected_diag[3] = {3, 1, 5};
  for (int k = 0; k < 3; ++k) {
    const double about_com = about_origin.data[4 * k] - 2.0 * (cc - c[k] * c[k]);
    EXPECT_NEAR(about_com, expected_diag[k], 1e-9) << "axis " << k;
  }
}

TEST(KdlTreeBuilder, FloatingJointIsRefusedByName) {
  const auto model = load_urdf_string(
      "<robot name='r'><link name='a'/><link name='b'/>"
      "<joint name='free_joint' type='floating'><parent link='a'/><child link='b'/></joint></robot>",
      "floating.urdf");
  const std::string msg = message_of([&] { build_kdl_tree(*model, "floating.urdf"); });
  EXPECT_TRUE(contains(msg, "free_joint")) << msg;
  EXPECT_TRUE(contains(msg, "floating")) << msg;
  EXPECT_TRUE(contains(msg, "floating.urdf")) << msg;
}

TEST(UrdfLoader, LoopsOfAnyLengthAreRefusedNamingTheJoint) {
  // A joint whose parent is its own child, and a loop of three, each beside a proper root link: urdfdom
  // accepts both, and walking up the tree would never end.
  const std::string self_loop =
      "<robot name='r'><link name='root'/><link name='a'/><link name='c'/>"
      "<joint name='ok' type='fixed'><parent link='root'/><child link='a'/></joint>"
      "<joint name='self' type='revolute'><parent link='c'/><child link='c'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
  const std::string three =
      "<robot name='r'><link name='root'/><link name='a'/><link name='b'/><link name='c'/><link name='d'/>"
      "<joint name='ok' type='fixed'><parent link='root'/><child link='d'/></joint>"
      "<joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>"
      "<joint name='bc' type='fixed'><parent link='b'/><child link='c'/></joint>"
      "<joint name='ca' type='fixed'><parent link='c'/><child link='a'/></joint></robot>";
  for (const std::string& xml : {self_loop, three}) {
    const std::string msg = message_of([&] { load_urdf_string(xml, "loop.urdf"); });
    EXPECT_TRUE(contains(msg, "loop.urdf")) << msg;
    EXPECT_TRUE(contains(msg, "closes a loop") || contains(msg, "malformed")) << msg;
  }
  const std::string msg = message_of([&] { load_urdf_string(self_loop, "loop.urdf"); });
  EXPECT_TRUE(contains(msg, "joint 'self' closes a loop")) << msg;
}
