#include "grounding/compile.h"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/assets.h"
#include "core/error.h"
#include "grounding/set_down.h"
#include "skill/candidate.h"
#include "skill/prepare.h"

namespace saki::grounding {
namespace {

using Eigen::Vector3d;
using ::testing::HasSubstr;

const std::map<std::string, skill::ObjectModel>& Objects() {
  static const auto objects = skill::LoadObjectModels(core::AssetPath("objects"));
  return objects;
}
scene::Scene SceneOf(const std::string& name) {
  return scene::LoadScene(core::AssetPath("scenes/" + name + ".scene.json"));
}
assembly::Sequence Assembled(const std::string& name, const scene::Scene& scene) {
  return assembly::Assemble(scene,
                            assembly::LoadGoal(core::AssetPath("goals/" + name + ".goal.json")),
                            assembly::LoadSkillDirectory(core::AssetPath("skills")));
}
skill::SkillAsset AssetOf(const assembly::Invocation& inv) {
  return skill::LoadAcceptedSkillAsset(inv.asset_file);
}

skill::ObjectModel ToyModel() {
  skill::ObjectModel toy;
  toy.format = skill::kObjectFormat;
  toy.class_name = "toy";
  toy.shape = skill::ShapeKind::kBox;
  toy.size = Vector3d(0.06, 0.06, 0.06);
  toy.mass = 0.1;
  toy.grasps = {
      {"top", core::SE3(core::SO3::RotX(std::numbers::pi), Vector3d(0, 0, 0.0)), {0, 0, 1}}};
  return toy;
}

// B as the correction defines it, from the reference and the anchors.
Eigen::Matrix3d BOf(const skill::SkillAsset& a, const InvocationTargets& t) {
  const Eigen::Vector2d d_src =
      (a.reference.back().position - a.reference.front().position).head<2>();
  const Eigen::Vector2d d_new = (t.anchors.g - t.anchors.a).head<2>();
  const double yaw = std::atan2(d_new.y(), d_new.x()) - std::atan2(d_src.y(), d_src.x());
  const double k = d_new.norm() / d_src.norm();
  Eigen::Matrix3d B;
  B << k * std::cos(yaw), -k * std::sin(yaw), 0, k * std::sin(yaw), k * std::cos(yaw), 0, 0, 0, 1;
  return B;
}

TEST(CompileTest, CanDisposalEndsOverTheBinAtTheDemonstratedHeight) {
  const scene::Scene scene = SceneOf("s4");
  const assembly::Sequence seq = Assembled("s4", scene);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  const InvocationTargets t = CompileInvocation(seq.invocations[0], asset, scene, Objects());
  EXPECT_EQ(t.kind, TargetKind::kRigidTransport);
  EXPECT_EQ(t.samples.front().s, 0.0);
  EXPECT_EQ(t.samples.back().s, 1.0);
  EXPECT_LT((t.samples.front().position - scene.entity("can_1").estimate.pose.translation()).norm(),
            1e-9);
  EXPECT_LT((t.samples.back().position - t.anchors.g).norm(), 1e-9);
  // The release is over the bin's opening, as high above it as in the demonstration.
  const core::SE3 opening = scene.entity("bin_1").OpeningPose();
  EXPECT_LT((t.anchors.g - opening.translation()).head<2>().norm(), 0.1);
  const auto& src_bin = asset.source_track.entity("bin_0");
  const double src_height = asset.reference.back().position.z() -
                            (src_bin.pose.translation().z() + 0.5 * src_bin.size.z());
  EXPECT_NEAR(t.anchors.g.z() - opening.translation().z(), src_height, 1e-9);
  // TCP: the side grasp holds the can at its centre, approached from the robot's side.
  for (const TargetSample& s : t.samples) {
    ASSERT_EQ(s.tcp.size(), 1u);
    EXPECT_LT((s.tcp[0].position - s.position).norm(), 1e-12);
    EXPECT_TRUE(s.tcp[0].gripper_closed);
    if (s.constrained == Constrained::kAxis) {
      EXPECT_EQ(s.tcp[0].constrained, Constrained::kAxis);
    }
  }
  EXPECT_GT(t.grasp_approach.head<2>().dot(t.anchors.a.head<2>()), 0.0);  // robot at the origin
  EXPECT_EQ(t.schedule.front().kind, skill::ContactEventKind::kAttach);
  EXPECT_EQ(t.schedule.back().kind, skill::ContactEventKind::kRelease);
  EXPECT_EQ(t.schedule.back().s, 1.0);
  EXPECT_EQ(t.consumed.size(), 2u);
}

TEST(CompileTest, EndpointPropertiesOnAThousandRandomLayouts) {
  const scene::Scene base = SceneOf("s4");
  const assembly::Sequence seq = Assembled("s4", base);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<> u(0, 1);
  double worst = 0;
  int compiled = 0, protected_samples = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    std::vector<scene::Entity> entities = base.entities();
    for (scene::Entity& e : entities) {
      if (e.id == "can_1") {
        e.estimate.pose =
            core::SE3::Translation({4 * u(rng) - 2, 4 * u(rng) - 2, 0.4 + 0.6 * u(rng)});
      } else if (e.id == "bin_1") {
        e.estimate.pose =
            core::SE3(core::SO3::RotZ(6.3 * u(rng)),
                      Vector3d(5 * u(rng) - 2.5, 5 * u(rng) - 2.5, 0.1 + 0.3 * u(rng)));
      }
    }
    const scene::Scene scene(entities);
    InvocationTargets t;
    try {
      t = CompileInvocation(seq.invocations[0], asset, scene, Objects());
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("degenerate horizontal separation"));
      continue;
    }
    ++compiled;
    const Eigen::Matrix3d B = BOf(asset, t);
    const auto& ref = asset.reference;
    worst = std::max(worst, (t.samples.front().position - t.anchors.a).norm());
    worst = std::max(worst, (t.samples.back().position - t.anchors.g).norm());
    for (std::size_t k = 0; k < ref.size(); ++k) {
      const double s = ref[k].s;
      if (s <= t.s_lift_end) {  // zero correction: relative to the start, B's displacement
        worst = std::max(
            worst,
            (t.samples[k].position - t.anchors.a - B * (ref[k].position - ref[0].position)).norm());
      }
      if (s >= t.s_interaction_start) {  // constant correction: relative to the end
        worst = std::max(worst, (t.samples[k].position - t.anchors.g -
                                 B * (ref[k].position - ref.back().position))
                                    .norm());
      }
    }
    // Within every protected phase: p*(s) − p*(s₀) = B (p̄(s) − p̄(s₀)).
    for (const PhaseMark& ph : t.phases) {
      if (ph.rule != skill::MotionRule::kProtected) continue;
      std::optional<std::size_t> k0;
      for (std::size_t k = 0; k < ref.size(); ++k) {
        if (ref[k].s < ph.s_begin - 1e-12 || ref[k].s > ph.s_end + 1e-12) continue;
        if (!k0) k0 = k;
        const Vector3d moved = t.samples[k].position - t.samples[*k0].position;
        worst = std::max(worst, (moved - B * (ref[k].position - ref[*k0].position)).norm());
        ++protected_samples;
      }
    }
  }
  EXPECT_GT(compiled, 950);
  EXPECT_GT(protected_samples, 20 * compiled);
  EXPECT_LT(worst, 1e-9);
}

TEST(CompileTest, RetargetChangesOnlyWhatComesAfterTheBoundary) {
  const scene::Scene scene = SceneOf("s4");
  const assembly::Sequence seq = Assembled("s4", scene);
  const InvocationTargets t =
      CompileInvocation(seq.invocations[0], AssetOf(seq.invocations[0]), scene, Objects());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const double s_b = u(rng);
    const Eigen::Vector2d delta(0.2 * u(rng) - 0.1, 0.2 * u(rng) - 0.1);
    const RetargetResult r = Retarget(t, s_b, delta);
    for (std::size_t k = 0; k < t.samples.size(); ++k) {
      const TargetSample &before = t.samples[k], &after = r.targets.samples[k];
      if (before.s <= s_b) {
        EXPECT_EQ(after.position, before.position);  // bit for bit
        EXPECT_EQ(after.tcp[0].position, before.tcp[0].position);
      }
      EXPECT_EQ(after.position.z(), before.position.z());  // height unchanged
      EXPECT_EQ(after.axis.has_value(), before.axis.has_value());
      if (after.axis) {
        EXPECT_EQ(*after.axis, *before.axis);  // orientation unchanged
      }
    }
    if (s_b < 1.0) {
      const Vector3d moved = r.targets.samples.back().position - t.samples.back().position;
      EXPECT_LT((moved.head<2>() - delta).norm(), 1e-12);
    }
  }
  // Inside the final interaction the shift is blended in over what is left.
  const RetargetResult late = Retarget(t, 0.5 * (t.s_interaction_start + 1.0), {0.07, 0});
  EXPECT_TRUE(late.inside_final_interaction);
  EXPECT_NEAR(late.targets.samples.back().position.x() - t.samples.back().position.x(), 0.07,
              1e-12);
}

TEST(CompileTest, PouringTiltsTowardTheVesselAndReturnsUpright) {
  const scene::Scene scene = SceneOf("s5");
  const assembly::Sequence seq = Assembled("s5", scene);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  const InvocationTargets t = CompileInvocation(seq.invocations[0], asset, scene, Objects());
  const Vector3d tray = scene.entity("tray_1").estimate.pose.translation();
  double max_tilt = 0;
  const TargetSample* most = nullptr;
  for (const TargetSample& s : t.samples) {
    if (!s.axis) continue;
    const double tilt = std::acos(std::clamp(s.axis->z(), -1.0, 1.0));
    if (tilt > max_tilt) {
      max_tilt = tilt;
      most = &s;
    }
  }
  ASSERT_NE(most, nullptr);
  EXPECT_GT(max_tilt, 1.5);                                                      // tipped well over
  EXPECT_GT(most->axis->head<2>().dot((tray - most->position).head<2>()), 0.0);  // toward the tray
  // Upright again: the last sample with an axis (the bundled skill's track, recovered from video,
  // did not observe the cup in the frame it stopped in), after the tilt.
  const TargetSample* last = nullptr;
  for (const TargetSample& s : t.samples) {
    if (s.axis) last = &s;
  }
  ASSERT_NE(last, nullptr);
  EXPECT_GT(last->s, most->s);
  EXPECT_GT(last->s, 0.95);
  EXPECT_LT(std::acos(last->axis->z()), 0.26);
  // The grasp is fixed: the object axis keeps one direction in the TCP frame.
  for (const TargetSample& s : t.samples) {
    if (s.tcp[0].axis_in_tcp) {
      EXPECT_LT((*s.tcp[0].axis_in_tcp - *t.samples.front().tcp[0].axis_in_tcp).norm(), 1e-9);
    }
  }
}

// The layout map can carry a set-down beside the tray onto it (the cup starts near the tray, so
// the map shrinks the demonstration): the set-down keeps the demonstrated gap (up to 0.1 m) to
// the tray and stays on the table, and only the samples after the pour move.
TEST(CompileTest, PouringSetsTheCupDownClearOfTheTray) {
  const scene::Scene base = SceneOf("s5");
  const assembly::Sequence seq = Assembled("s5", base);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  const double r = Objects().at("cup").size[0];
  const perception::TrackEntity& tray_src = asset.source_track.entity("tray_0");
  const double required =
      std::min(0.1, Footprint::Of(tray_src).Gap(asset.reference.back().position.head<2>()) - r);
  ASSERT_GT(required, 0.01);  // the demonstration set the cup down beside the tray
  int pushed = 0;
  for (double yaw : {0.0, 0.5, 1.0, 1.6, 2.4}) {
    for (double apart : {0.25, 0.3, 0.35}) {
      std::vector<scene::Entity> entities = base.entities();
      for (scene::Entity& e : entities) {
        if (e.id != "tray_1") continue;
        const Vector3d cup = base.entity("cup_1").estimate.pose.translation();
        e.estimate.pose =
            core::SE3(core::SO3::RotZ(yaw), Vector3d(cup.x() + apart, cup.y() - 0.05, 0.77));
      }
      const scene::Scene scene(entities);
      const InvocationTargets t = CompileInvocation(seq.invocations[0], asset, scene, Objects());
      EXPECT_TRUE(t.set_down);
      const Footprint tray = Footprint::Of(scene.entity("tray_1"));
      const Footprint table = Footprint::Of(scene.entity("table_1"));
      const Eigen::Vector2d end = t.samples.back().position.head<2>();
      EXPECT_GE(tray.Gap(end) - r, required - 1e-6) << "yaw " << yaw << ", apart " << apart;
      EXPECT_GE(table.Depth(end), r - 1e-9);
      EXPECT_NEAR((t.anchors.g - t.samples.back().position).norm(), 0.0, 1e-12);
      // The pour itself still happens over the tray.
      const TargetSample* most = &t.samples.front();
      for (const TargetSample& k : t.samples) {
        if (k.axis && most->axis && k.axis->z() < most->axis->z()) most = &k;
      }
      EXPECT_LT(tray.Gap(most->position.head<2>()), 0.03);
      pushed += tray.Gap(end) - r < required + 1e-3;  // moved onto the required gap exactly
    }
  }
  EXPECT_GT(pushed, 0);  // some of these layouts needed the push
}

// A side grasp approaches a symmetric object from the robot's side; when another entity as high
// as the grasp (the tray beside the cup) stands in the hand's way in, the approach turns to the
// smallest turn that clears it by 8 cm, and not at all when nothing is in the way.
TEST(CompileTest, SideGraspsApproachClearOfNeighbours) {
  const scene::Scene base = SceneOf("s5");
  const assembly::Sequence seq = Assembled("s5", base);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  const double r = Objects().at("cup").size[0];
  const Vector3d cup = base.entity("cup_1").estimate.pose.translation();
  GroundingOptions options;
  options.robot_position = cup.head<2>() - Eigen::Vector2d(1.0, 0.0);  // the robot toward −x
  auto approach_of = [&](const scene::Scene& scene) {
    const InvocationTargets t =
        CompileInvocation(seq.invocations[0], asset, scene, Objects(), options);
    return Eigen::Vector2d(t.grasp_approach.head<2>().normalized());
  };
  auto with_tray_at = [&](const Vector3d& at) {
    std::vector<scene::Entity> entities = base.entities();
    for (scene::Entity& e : entities) {
      if (e.id == "tray_1") e.estimate.pose = core::SE3(core::SO3::RotZ(0.3), at);
    }
    return scene::Scene(entities);
  };
  // Nothing in the way (the tray behind the cup): straight from the robot.
  const Eigen::Vector2d free = approach_of(with_tray_at(cup + Vector3d(0.3, 0, -0.03)));
  EXPECT_GT(free.x(), 0.999) << free.transpose();
  // The tray between the robot and the cup: turned, and the way in clears it.
  const scene::Scene blocked = with_tray_at(cup + Vector3d(-0.27, 0.03, -0.03));
  const Eigen::Vector2d turned = approach_of(blocked);
  EXPECT_LT(turned.x(), 0.95) << turned.transpose();
  const Footprint tray = Footprint::Of(blocked.entity("tray_1"));
  for (double back = r; back <= r + 0.25; back += 0.025) {
    EXPECT_GE(tray.Gap(cup.head<2>() - back * turned), 0.08 - 1e-9) << "back " << back;
  }
}

// The ablation and the baseline use the raw reconstructed samples of the transport: `direct`
// with the same endpoint correction (it starts at a and ends at g), `ditto` moved rigidly (every
// distance between samples as demonstrated, so it ends where the demonstration's length takes
// it, not at g).
TEST(CompileTest, DirectAndDittoReferencesUseTheRawTrack) {
  const scene::Scene scene = SceneOf("s4");
  const assembly::Sequence seq = Assembled("s4", scene);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  const InvocationTargets prepared = CompileInvocation(seq.invocations[0], asset, scene, Objects());
  GroundingOptions options;
  options.reference = ReferenceMode::kDirect;
  const InvocationTargets direct =
      CompileInvocation(seq.invocations[0], asset, scene, Objects(), options);
  options.reference = ReferenceMode::kDitto;
  const InvocationTargets ditto =
      CompileInvocation(seq.invocations[0], asset, scene, Objects(), options);
  const int raw = asset.transport_last_sample - asset.transport_first_sample + 1;
  ASSERT_EQ(static_cast<int>(direct.samples.size()), raw);
  ASSERT_EQ(static_cast<int>(ditto.samples.size()), raw);
  const Vector3d a = scene.entity("can_1").estimate.pose.translation();
  EXPECT_LT((direct.samples.front().position - a).norm(), 1e-9);
  EXPECT_LT((direct.samples.back().position - prepared.anchors.g).norm(), 1e-9);
  EXPECT_LT((ditto.samples.front().position - a).norm(), 1e-9);
  for (int k = 1; k < raw; ++k) {
    const Vector3d demo = asset.source_track.frames[asset.transport_first_sample + k].position -
                          asset.source_track.frames[asset.transport_first_sample].position;
    EXPECT_NEAR((ditto.samples[k].position - a).norm(), demo.norm(), 1e-9) << k;
  }
  // Turned toward g: the end lies on the line from a to g.
  const Eigen::Vector2d to_g = (prepared.anchors.g - a).head<2>().normalized();
  const Eigen::Vector2d to_end = (ditto.samples.back().position - a).head<2>().normalized();
  EXPECT_NEAR(to_g.dot(to_end), 1.0, 1e-9);
  EXPECT_EQ(ParseReferenceMode("ditto"), ReferenceMode::kDitto);
  EXPECT_THROW(ParseReferenceMode("raw"), Error);
}

TEST(CompileTest, RawReferencesAreRefusedForWiping) {
  const scene::Scene scene = SceneOf("l1");
  const assembly::Sequence seq = Assembled("l1", scene);
  GroundingOptions options;
  options.reference = ReferenceMode::kDirect;
  EXPECT_THAT(
      [&] {
        CompileInvocation(seq.invocations[2], AssetOf(seq.invocations[2]), scene, Objects(),
                          options);
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("rigid transports only")));
}

TEST(CompileTest, WipingStrokesStayInTheRegionOnTheBoardPlane) {
  const scene::Scene scene = SceneOf("l1");
  const assembly::Sequence seq = Assembled("l1", scene);
  const assembly::Invocation& inv = seq.invocations[2];
  const skill::SkillAsset asset = AssetOf(inv);
  const InvocationTargets t = CompileInvocation(inv, asset, scene, Objects());
  EXPECT_EQ(t.kind, TargetKind::kWiping);
  const scene::Entity& board = scene.entity("board_1");
  const core::SE3 S = board.SurfacePose();
  const scene::Region& region = board.geometry.surface->region("region_a");
  const skill::ContactFace& felt = Objects().at("eraser").contact("felt");
  const Vector3d n = S.rotation().matrix().col(2);
  double s_c0 = 0, s_c1 = 0;
  for (const PhaseMark& p : t.phases) {
    if (p.name == "wipe") s_c0 = p.s_begin, s_c1 = p.s_end;
  }
  int in_contact = 0;
  std::vector<Eigen::Vector2d> centres;
  for (const TargetSample& s : t.samples) {
    if (s.s < t.s_interaction_start) continue;
    ASSERT_EQ(s.constrained, Constrained::kFull);
    const Eigen::Matrix3d R = s.orientation->toRotationMatrix();
    const Vector3d face = s.position + R * felt.X_OC.translation();
    const Vector3d face_normal = R * felt.X_OC.rotation().matrix().col(2);
    EXPECT_LT((face_normal + n).norm(), 1e-9) << "felt normal against the board normal";
    const Vector3d local = S.Inverse() * face;
    if (s.s >= s_c0 && s.s <= s_c1) {
      EXPECT_NEAR(local.z(), 0.0, 1e-9) << "on the board plane";
      EXPECT_LE(std::abs(local.x() - region.center.x()), 0.5 * region.size.x() + 1e-9);
      EXPECT_LE(std::abs(local.y() - region.center.y()), 0.5 * region.size.y() + 1e-9);
      centres.push_back(local.head<2>());
      ++in_contact;
    } else {
      EXPECT_GT(local.z(), -1e-9) << "engagement and withdrawal stay in front of the board";
    }
  }
  EXPECT_GT(in_contact, 20);
  // The strokes sweep the region: most of it is under the tool's footprint at some sample.
  const double half_u = 0.5 * Objects().at("eraser").size[1],
               half_v = 0.5 * Objects().at("eraser").size[0];
  int covered = 0, cells = 0;
  for (double x = -0.5; x <= 0.5; x += 0.05) {
    for (double y = -0.5; y <= 0.5; y += 0.05) {
      const Eigen::Vector2d p =
          region.center + Eigen::Vector2d(x * region.size.x(), y * region.size.y());
      ++cells;
      for (std::size_t i = 1; i < centres.size(); ++i) {
        // Between consecutive samples the tool sweeps the segment joining them.
        const Eigen::Vector2d a = centres[i - 1], b = centres[i];
        const double w =
            std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-12), 0.0, 1.0);
        const Eigen::Vector2d q = a + w * (b - a);
        if (std::abs(p.x() - q.x()) <= half_u + 1e-9 && std::abs(p.y() - q.y()) <= half_v + 1e-9) {
          ++covered;
          break;
        }
      }
    }
  }
  EXPECT_GE(covered, 0.95 * cells) << covered << "/" << cells;
  // Engagement approaches along the normal, from the demonstrated gap (3 cm at least) in front.
  const TargetSample* engage_start = nullptr;
  for (const TargetSample& s : t.samples) {
    if (std::abs(s.s - t.s_interaction_start) < 1e-12) engage_start = &s;
  }
  ASSERT_NE(engage_start, nullptr);
  auto felt_local = [&](const TargetSample& s) {
    return Vector3d(S.Inverse() * (s.position + *s.orientation * felt.X_OC.translation()));
  };
  const Vector3d engage_local = felt_local(*engage_start);
  EXPECT_GT(engage_local.z(), 0.03 - 1e-9);
  for (const TargetSample& s : t.samples) {
    if (s.s < t.s_interaction_start || s.s > s_c0) continue;
    EXPECT_LT((felt_local(s).head<2>() - engage_local.head<2>()).norm(), 1e-9) << "s = " << s.s;
  }
  EXPECT_EQ(t.terminal_gripper, skill::GripperIntent::kHold);
}

// A synthetic door: a handle demonstrated swinging 80° about a vertical hinge.
skill::SkillAsset DoorAsset(const std::filesystem::path& dir) {
  perception::ObjectTrack track;
  track.format = perception::kTrackFormat;
  track.object_id = "handle_0";
  track.object_class = "handle";
  track.source = "synthetic door";
  const Vector3d hinge(2.0, 0.0, 1.0);
  const double radius = 0.7;
  for (int k = 0; k <= 60; ++k) {
    const double u = k / 60.0, theta = 80.0 * std::numbers::pi / 180 * u * u * (3 - 2 * u);
    perception::TrackFrame f;
    f.t = k / 30.0;
    f.position = hinge + Vector3d(-radius * std::sin(theta), radius * std::cos(theta), 0);
    f.rotation = perception::RotationObserved::kFull;
    f.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(theta, Vector3d::UnitZ()));
    f.axis = *f.orientation * Vector3d::UnitZ();
    track.frames.push_back(f);
  }
  track.entities.push_back(
      {"door_0", "door", core::SE3::Translation({2.0, 0.35, 1.0}), {0.04, 0.8, 2.0}});
  skill::ObjectModel handle;
  handle.format = skill::kObjectFormat;
  handle.class_name = "handle";
  handle.shape = skill::ShapeKind::kBox;
  handle.size = Vector3d(0.03, 0.12, 0.03);
  handle.mass = 0.1;
  handle.grasps = {
      {"wrap", core::SE3(core::SO3::RotY(std::numbers::pi / 2), Vector3d(-0.05, 0, 0)), {1, 0, 0}}};
  skill::Proposal p;
  p.format = skill::kProposalFormat;
  p.task = "door_opening";
  p.object_class = "handle";
  p.grasp = "wrap";
  p.roles = {{"handle", skill::RoleKind::kManipulated, {"handle"}, "handle_0"},
             {"door", skill::RoleKind::kReference, {"door"}, "door_0"}};
  p.transport_first_sample = 0;
  p.transport_last_sample = 60;
  auto phase = [](std::string name, int a, int b) {
    skill::Phase ph;
    ph.name = std::move(name);
    ph.first_sample = a;
    ph.last_sample = b;
    return ph;
  };
  p.phases = {phase("pull", 0, 5), phase("swing", 5, 55), phase("settle", 55, 60)};
  p.contact_events = {{skill::ContactEventKind::kAttach, "handle", skill::ArmChoice::kAny, 0},
                      {skill::ContactEventKind::kRelease, "handle", skill::ArmChoice::kAny, 60}};
  p.adaptation = {5, 55, "handle", "door", false};
  p.effects = {{skill::Predicate::kOpen, {"door"}}};
  skill::SaveProposal(dir / "door.proposal.json", p);
  skill::PrepareOptions o;
  o.task = "door_opening";
  o.proposer = "file:" + (dir / "door.proposal.json").string();
  o.objects = {{"handle", handle}};
  const skill::SkillAsset asset = skill::Prepare(track, o).asset;
  EXPECT_TRUE(asset.accepted());
  return asset;
}

TEST(CompileTest, ArticulatedTargetsFollowTheArcAtTheHandlesRadius) {
  const auto dir = std::filesystem::temp_directory_path() / "saki_door";
  std::filesystem::create_directories(dir);
  const skill::SkillAsset asset = DoorAsset(dir);
  // The scene's door is elsewhere, turned, with its own hinge and a 100° open stop.
  scene::Entity door;
  door.id = "door_1";
  door.class_name = "door";
  door.geometry.size = Vector3d(0.04, 0.9, 2.0);
  door.geometry.handle =
      scene::Handle{core::SE3::Translation({-0.03, 0.38, 0.0}),
                    scene::Hinge{{0, -0.45, 0}, {0, 0, 1}, 100.0 * std::numbers::pi / 180}};
  door.estimate.pose = core::SE3(core::SO3::RotZ(0.7), Vector3d(-1.0, 2.0, 1.0));
  scene::Entity handle;
  handle.id = "handle_1";
  handle.class_name = "handle";
  handle.geometry.size = Vector3d(0.03, 0.12, 0.03);
  handle.estimate.pose = door.estimate.pose * door.geometry.handle->X_EH;
  const scene::Scene scene({door, handle});
  assembly::Invocation inv;
  inv.id = "1-door";
  inv.asset = asset.id;
  inv.bindings = {{"handle", "handle_1", std::nullopt}, {"door", "door_1", std::nullopt}};
  std::map<std::string, skill::ObjectModel> objects = Objects();
  skill::ObjectModel model;
  model.class_name = "handle";
  model.shape = skill::ShapeKind::kBox;
  model.size = Vector3d(0.03, 0.12, 0.03);
  model.grasps = {{"wrap", asset.grasp_X_OE, asset.grasp_approach}};
  objects["handle"] = model;
  const InvocationTargets t = CompileInvocation(inv, asset, scene, objects);
  EXPECT_EQ(t.kind, TargetKind::kArticulated);
  const Vector3d pivot = door.estimate.pose * door.geometry.handle->hinge.point;
  const Vector3d axis = door.estimate.pose.rotation() * door.geometry.handle->hinge.axis;
  auto radial = [&](const Vector3d& p) {
    const Vector3d d = p - pivot;
    return Vector3d(d - d.dot(axis) * axis);
  };
  const double radius = radial(handle.estimate.pose.translation()).norm();
  for (const TargetSample& s : t.samples) {
    EXPECT_NEAR(radial(s.position).norm(), radius, 1e-9) << "the arc keeps its radius";
    EXPECT_NEAR((s.position - pivot).dot(axis),
                (handle.estimate.pose.translation() - pivot).dot(axis), 1e-9);
  }
  const Vector3d r0 = radial(t.samples.front().position), r1 = radial(t.samples.back().position);
  EXPECT_NEAR(std::atan2(axis.dot(r0.cross(r1)), r0.dot(r1)),
              door.geometry.handle->hinge.open_angle, 1e-6);
  std::filesystem::remove_all(dir);
}

// A synthetic bimanual packing skill: one arm lowers a toy into a box while the other holds the
// box's lid open from before the insertion until after the release.
skill::SkillAsset PackingAsset(const std::filesystem::path& dir) {
  perception::ObjectTrack track;
  track.format = perception::kTrackFormat;
  track.object_id = "toy_0";
  track.object_class = "toy";
  track.source = "synthetic packing";
  const Vector3d start(0.3, 0.4, 0.8), over(0.5, -0.1, 0.95), inside(0.5, -0.1, 0.75);
  for (int k = 0; k <= 60; ++k) {
    perception::TrackFrame f;
    f.t = k / 30.0;
    if (k <= 10) {
      f.position = start + Vector3d(0, 0, 0.15 * Smoothstep(k / 10.0));
    } else if (k <= 40) {
      const Vector3d lifted = start + Vector3d(0, 0, 0.15);
      f.position = lifted + Smoothstep((k - 10) / 30.0) * (over - lifted);
    } else {
      f.position = over + Smoothstep((k - 40) / 20.0) * (inside - over);
    }
    f.rotation = perception::RotationObserved::kNone;
    track.frames.push_back(f);
  }
  track.entities.push_back(
      {"box_0", "box", core::SE3::Translation({0.5, -0.1, 0.6}), {0.4, 0.3, 0.3}});
  track.entities.push_back(
      {"lid_0", "lid", core::SE3::Translation({0.5, -0.27, 0.9}), {0.4, 0.02, 0.3}});
  skill::Proposal p;
  p.format = skill::kProposalFormat;
  p.task = "packing";
  p.object_class = "toy";
  p.grasp = "top";
  p.roles = {{"toy", skill::RoleKind::kManipulated, {"toy"}, "toy_0"},
             {"box", skill::RoleKind::kReference, {"box"}, "box_0"},
             {"lid", skill::RoleKind::kSupporting, {"lid"}, "lid_0"}};
  p.transport_first_sample = 0;
  p.transport_last_sample = 60;
  auto phase = [](std::string name, int a, int b) {
    skill::Phase ph;
    ph.name = std::move(name);
    ph.first_sample = a;
    ph.last_sample = b;
    return ph;
  };
  p.phases = {phase("lift", 0, 10), phase("transfer", 10, 40), phase("insert", 40, 60)};
  p.contact_events = {{skill::ContactEventKind::kSupportBegin, "lid", skill::ArmChoice::kAny, 5},
                      {skill::ContactEventKind::kAttach, "toy", skill::ArmChoice::kAny, 0},
                      {skill::ContactEventKind::kRelease, "toy", skill::ArmChoice::kAny, 60},
                      {skill::ContactEventKind::kSupportEnd, "lid", skill::ArmChoice::kAny, 60}};
  p.adaptation = {10, 40, "toy", "box", true};
  p.effects = {{skill::Predicate::kPlaced, {"toy", "box"}}};
  // The supporting TCP grips the lid's top edge from above.
  p.support = skill::SupportGrasp{
      "lid", core::SE3(core::SO3::RotX(std::numbers::pi), Vector3d(0, 0, 0.14))};
  skill::SaveProposal(dir / "packing.proposal.json", p);
  skill::PrepareOptions o;
  o.task = "packing";
  o.proposer = "file:" + (dir / "packing.proposal.json").string();
  o.objects = {{"toy", ToyModel()}};
  const skill::SkillAsset asset = skill::Prepare(track, o).asset;
  EXPECT_TRUE(asset.accepted());
  return asset;
}

TEST(CompileTest, BimanualSupportHoldsThroughInsertionAndRelease) {
  const auto dir = std::filesystem::temp_directory_path() / "saki_packing";
  std::filesystem::create_directories(dir);
  const skill::SkillAsset asset = PackingAsset(dir);
  skill::SaveSkillAsset(dir / "packing.skill.json", asset);
  // The scene: the box turned and elsewhere, its lid standing at the box's far side.
  scene::Entity box, lid, toy;
  box.id = "box_1";
  box.class_name = "box";
  box.geometry.size = Vector3d(0.4, 0.3, 0.3);
  box.geometry.opening = scene::Opening{core::SE3::Translation({0, 0, 0.15}), {0.38, 0.28}};
  box.estimate.pose = core::SE3(core::SO3::RotZ(0.4), Vector3d(1.2, 0.5, 0.3));
  lid.id = "lid_1";
  lid.class_name = "lid";
  lid.geometry.size = Vector3d(0.4, 0.02, 0.3);
  lid.estimate.pose = box.estimate.pose * core::SE3::Translation({0, 0.17, 0.3});
  toy.id = "toy_1";
  toy.class_name = "toy";
  toy.geometry.size = Vector3d(0.06, 0.06, 0.06);
  toy.estimate.pose = core::SE3::Translation({0.6, -0.3, 0.5});
  const scene::Scene scene({box, lid, toy});
  assembly::Goal goal;
  goal.format = assembly::kGoalFormat;
  goal.predicates = {{"pack", skill::Predicate::kPlaced, {"toy_1", "box_1"}, std::nullopt}};
  const assembly::Sequence seq = assembly::Assemble(scene, goal, assembly::LoadSkillDirectory(dir));
  ASSERT_EQ(seq.invocations.size(), 1u);
  const assembly::Invocation& inv = seq.invocations[0];
  ASSERT_TRUE(inv.supporting_arm.has_value());
  EXPECT_NE(*inv.supporting_arm, inv.arm);
  EXPECT_EQ(inv.binding("lid").entity, "lid_1");
  std::map<std::string, skill::ObjectModel> objects = Objects();
  objects["toy"] = ToyModel();
  const InvocationTargets t = CompileInvocation(inv, asset, scene, objects);
  double s_begin = -1, s_end = -1, s_release = -1;
  for (const ScheduleEvent& e : t.schedule) {
    if (e.kind == skill::ContactEventKind::kSupportBegin) s_begin = e.s;
    if (e.kind == skill::ContactEventKind::kSupportEnd) s_end = e.s;
    if (e.kind == skill::ContactEventKind::kRelease) s_release = e.s;
    const bool support = e.kind == skill::ContactEventKind::kSupportBegin ||
                         e.kind == skill::ContactEventKind::kSupportEnd;
    EXPECT_EQ(e.arm, support ? *inv.supporting_arm : inv.arm);
  }
  ASSERT_GE(s_begin, 0.0);
  EXPECT_LE(s_begin, t.s_interaction_start);
  EXPECT_GE(s_end, s_release);
  const core::SE3 support = lid.estimate.pose * asset.support->X_SE;
  int supported = 0;
  for (const TargetSample& s : t.samples) {
    const ArmTarget* other = nullptr;
    for (const ArmTarget& a : s.tcp) {
      if (a.arm == *inv.supporting_arm) other = &a;
    }
    if (s.s >= s_begin && s.s <= s_end) {
      ASSERT_NE(other, nullptr) << "support missing at s = " << s.s;
      EXPECT_TRUE(other->gripper_closed);
      EXPECT_LT((other->position - support.translation()).norm(), 1e-12);
      EXPECT_EQ(other->constrained, Constrained::kFull);
      ++supported;
    } else {
      EXPECT_EQ(other, nullptr);
    }
  }
  EXPECT_GT(supported, 40);
  // The support persists across the whole insertion, on the same progress axis as the placing arm.
  EXPECT_LE(s_begin, t.s_interaction_start);
  EXPECT_EQ(s_end, 1.0);
  // Retarget moves the placing arm, never the supporting one.
  const RetargetResult r = Retarget(t, 0.3, {0.05, 0.0});
  for (std::size_t k = 0; k < t.samples.size(); ++k) {
    for (std::size_t j = 0; j < t.samples[k].tcp.size(); ++j) {
      if (t.samples[k].tcp[j].arm == *inv.supporting_arm) {
        EXPECT_EQ(r.targets.samples[k].tcp[j].position, t.samples[k].tcp[j].position);
      }
    }
  }
  // Support that only begins after the insertion has started is refused at assembly.
  skill::SkillAsset late = asset;
  for (skill::ContactEvent& e : late.contact_events) {
    if (e.kind == skill::ContactEventKind::kSupportBegin) e.sample = 50;
  }
  skill::SaveSkillAsset(dir / "packing.skill.json", late);
  EXPECT_THAT([&] { assembly::Assemble(scene, goal, assembly::LoadSkillDirectory(dir)); },
              ::testing::ThrowsMessage<Error>(
                  HasSubstr("support must be in place when the final interaction")));
  std::filesystem::remove_all(dir);
}

TEST(CompileTest, ErrorsNameTheInvocation) {
  const scene::Scene base = SceneOf("s4");
  const assembly::Sequence seq = Assembled("s4", base);
  const skill::SkillAsset asset = AssetOf(seq.invocations[0]);
  // The bin right under the can: no horizontal transfer to orient.
  std::vector<scene::Entity> entities = base.entities();
  for (scene::Entity& e : entities) {
    if (e.id == "bin_1")
      e.estimate.pose = core::SE3::Translation(base.entity("can_1").estimate.pose.translation() -
                                               Vector3d(0, 0, 0.6));
  }
  EXPECT_THAT(
      [&] { CompileInvocation(seq.invocations[0], asset, scene::Scene(entities), Objects()); },
      ::testing::ThrowsMessage<Error>(HasSubstr("degenerate horizontal separation")));
  assembly::Invocation unbound = seq.invocations[0];
  unbound.bindings.pop_back();
  EXPECT_THAT([&] { CompileInvocation(unbound, asset, base, Objects()); },
              ::testing::ThrowsMessage<Error>(HasSubstr("role \"container\" is not bound")));
  EXPECT_THAT([&] { CompileInvocation(seq.invocations[0], asset, base, {}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no object model for \"can\"")));
}

}  // namespace
}  // namespace saki::grounding
