#include "robot/model.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "robot/check.h"
#include "testing/allocation_counter.h"
#include "testing/bundled.h"

namespace saki::robot {
namespace {

using ::testing::HasSubstr;

Eigen::VectorXd RandomConfiguration(const Model& model, std::mt19937_64& rng) {
  std::uniform_real_distribution<> u(0.0, 1.0);
  Eigen::VectorXd z(model.nz());
  z[0] = -5 + 10 * u(rng);
  z[1] = -5 + 10 * u(rng);
  z[2] = -M_PI + 2 * M_PI * u(rng);
  for (int i = 3; i < model.nz(); ++i) {
    z[i] = model.lower()[i] + (model.upper()[i] - model.lower()[i]) * u(rng);
  }
  return z;
}

TEST(ModelTest, DescribesTheRobot) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  EXPECT_EQ(model.nz(), 17);
  EXPECT_EQ(model.config_names()[0], "base_x");
  EXPECT_EQ(model.config_names()[2], "base_yaw");
  ASSERT_EQ(model.arms().size(), 2u);
  EXPECT_EQ(model.arm("left").first_index, 3);
  EXPECT_EQ(model.arm("right").first_index, 10);
  EXPECT_EQ(model.arm("left").dof(), 7);
  EXPECT_NEAR(model.arm("left").max_opening, 0.1, 1e-12);
  EXPECT_EQ(model.frame_dofs(model.arm("right").tcp).size(), 10u);
  EXPECT_EQ(model.frame_dofs(model.arm("right").tcp)[3], 10);
  EXPECT_EQ(model.cameras().size(), 2u);
  EXPECT_EQ(model.stereo_pair()[1], "head_right");
  EXPECT_TRUE(std::isinf(model.lower()[2]));
  EXPECT_DOUBLE_EQ(model.lower()[model.config_index("left_j4")], -1.01);
  EXPECT_DOUBLE_EQ(model.upper()[model.config_index("left_j6")], 0.95);
  const Eigen::VectorXd home = model.HomeConfiguration(core::SE2(1, 2, 0.5));
  EXPECT_EQ(home[0], 1.0);
  EXPECT_TRUE((home.array() >= model.lower().array()).all());
  EXPECT_TRUE((home.array() <= model.upper().array()).all());
  EXPECT_TRUE((model.max_velocity().array() > 0).all());
}

TEST(ModelTest, EqualsMuJoCoAndFiniteDifferencesOnRandomConfigurations) {
  // Every body, site, geom and camera the model can compute, at 1,000 random configurations.
  const KinematicsCheck check = CheckKinematics(testing::BundledRobotPath(), 1000, 42);
  EXPECT_GE(check.frames, 30);  // every named body, site, geom and camera of the robot
  EXPECT_LT(check.pose_vs_mujoco, 1e-9) << "at " << check.pose_frame;
  EXPECT_LT(check.jacobian_vs_mujoco, 1e-9) << "at " << check.jacobian_frame;
  EXPECT_LT(check.jacobian_vs_finite_differences, 1e-8) << "at " << check.finite_difference_frame;
  EXPECT_LT(check.collision_vs_mujoco, 1e-9) << "at " << check.collision_geom;
}

// The finger pads slide on joints outside z: they are collision geometry of the gripper body
// they slide on, with their travel (planning used to leave them out: an idle arm's open fingers
// caught a table's edge the plan never saw).
TEST(ModelTest, FingerPadsAreCollisionGeometryWithTheirTravel) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  int pads = 0;
  for (const CollisionGeom& g : model.collision_geoms()) {
    if (g.slide_joint.empty()) continue;
    ++pads;
    const std::string arm = g.slide_joint.substr(0, g.slide_joint.find('_'));
    EXPECT_EQ(model.frame_name(g.body), arm + "_gripper") << g.name;
    EXPECT_NEAR(g.slide_axis.norm(), 1.0, 1e-12) << g.name;
    EXPECT_EQ(g.slide_min, 0.0) << g.name;
    EXPECT_NEAR(g.slide_max, 0.05, 1e-12) << g.name;  // half the opening each
    EXPECT_EQ(g.shape, CollisionGeom::Shape::kBox) << g.name;
  }
  EXPECT_EQ(pads, 4);
  EXPECT_EQ(CheckKinematics(testing::BundledRobotPath(), 20, 7).collision_geoms,
            static_cast<int>(model.collision_geoms().size()));
}

TEST(ModelTest, CompactJacobianIsTheFullOnesColumns) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  std::mt19937_64 rng(9);
  const Eigen::VectorXd z = RandomConfiguration(model, rng);
  const FrameIndex tcp = model.arm("right").tcp;
  Jacobian full(6, model.nz()), compact(6, 10);
  core::SE3 X;
  model.FullJacobian(tcp, z, full);
  model.PoseAndJacobian(tcp, z, &X, compact);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(compact.col(k), full.col(model.frame_dofs(tcp)[k]));
  EXPECT_EQ(X.translation(), model.Pose(tcp, z).translation());
  // Left-arm joints do not move the right TCP.
  for (int i = 3; i < 10; ++i) EXPECT_TRUE(full.col(i).isZero());
}

TEST(ModelTest, KinematicsDoNotAllocate) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  std::mt19937_64 rng(3);
  const Eigen::VectorXd z = RandomConfiguration(model, rng);
  Eigen::Matrix<double, 6, 10> J;
  Jacobian full(6, model.nz());
  core::SE3 X;
  const FrameIndex tcp = model.arm("left").tcp;
  const FrameIndex cam = model.camera("head_left").frame;
  const long before = saki::testing::AllocationCount();
  for (int i = 0; i < 100; ++i) {
    X = model.Pose(tcp, z);
    model.PoseAndJacobian(tcp, z, &X, J);
    model.FullJacobian(cam, z, full);
  }
  EXPECT_EQ(saki::testing::AllocationCount() - before, 0);
}

// Poses of a list of frames, chain order or not, equal Pose of each (the shared chain prefix is
// reused, never wrongly), and allocate nothing.
TEST(ModelTest, BatchPosesEqualSinglePoses) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  std::mt19937_64 rng(5);
  std::vector<FrameIndex> frames;
  for (const char* body : {"base", "left_link1", "left_link3", "left_link5", "left_gripper",
                           "right_link2", "right_link4", "left_link2", "torso"}) {
    frames.push_back(model.frame(body, FrameKind::kBody));
  }
  frames.push_back(model.arm("right").tcp);
  frames.push_back(model.camera("head_left").frame);
  std::vector<core::SE3> X(frames.size());
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd z = RandomConfiguration(model, rng);
    const long before = saki::testing::AllocationCount();
    model.Poses(frames, z, X.data());
    EXPECT_EQ(saki::testing::AllocationCount() - before, 0);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const core::SE3 single = model.Pose(frames[i], z);
      EXPECT_LT((X[i].translation() - single.translation()).norm(), 1e-15) << i;
      EXPECT_LT((X[i].rotation().matrix() - single.rotation().matrix()).norm(), 1e-15) << i;
    }
  }
}

TEST(ModelTest, RefusesFramesOutsideTheConfiguration) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  try {
    model.frame("left_finger_a", FrameKind::kBody);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("moves with joint \"left_finger_a\""));
  }
  EXPECT_FALSE(model.has_frame("left_finger_a", FrameKind::kBody));
  EXPECT_THAT([&] { model.frame("no_such_site"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no site named \"no_such_site\"")));
  EXPECT_THROW(model.arm("middle"), Error);
  EXPECT_THROW(model.camera("overview"), Error);
  EXPECT_THROW(model.config_index("left_finger_a"), Error);
  const Eigen::VectorXd short_z = Eigen::VectorXd::Zero(5);
  EXPECT_THROW(model.Pose(model.arm("left").tcp, short_z), Error);
}

// Writes a copy of the robot MJCF with one substitution, for error-path tests.
std::filesystem::path Variant(const std::string& from, const std::string& to) {
  std::ifstream in(testing::BundledRobotPath());
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const auto pos = xml.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  xml.replace(pos, from.size(), to);
  const auto path = std::filesystem::path(SAKI_ASSET_DIR) / "robots" / "variant_test.xml";
  std::ofstream(path) << xml;
  return path;
}

TEST(ModelTest, BadDescriptionsNameFileAndEntry) {
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {R"(<text name="saki:arm:left:tcp" data="left_tcp"/>)", "", "saki:arm:left:tcp"},
      {R"(data="0.25 1.2 0 2.0 0 0.9 0")", R"(data="0.25 1.2")",
       "saki:arm:left:home\" must have 7"},
      {R"(data="0 1.55 0 0.65 0 0.8 1.57")", R"(data="0 1.55 0 0.65 0 2.0 1.57")",
       "saki:arm:left:stow: joint \"left_j6\" value 2.0"},
      {R"(data="base_x base_y base_yaw")", R"(data="base_x base_yaw base_y")",
       "must be a slide joint"},
      {R"(<numeric name="saki:base:max_velocity" data="1.0 1.0 1.5"/>)",
       R"(<numeric name="saki:base:max_velocity" data="1.0 0 1.5"/>)", "must be positive"},
      {R"(<text name="saki:cameras" data="head_left head_right"/>)",
       R"(<text name="saki:cameras" data="head_left head_middle"/>)",
       "camera \"head_middle\" does not exist"},
  };
  for (const Case& c : cases) {
    const auto path = Variant(c.from, c.to);
    try {
      Model::LoadMjcf(path);
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("variant_test.xml")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(c.expected)) << e.what();
    }
    std::filesystem::remove(path);
  }
  EXPECT_THAT([] { Model::LoadMjcf("/nonexistent.xml"); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/nonexistent.xml: MuJoCo could not")));
}

}  // namespace
}  // namespace saki::robot
