#include "execution/estimator.h"

#include <gtest/gtest.h>

namespace saki::execution {
namespace {

scene::Observation Seen(const std::string& cls, const Eigen::Vector3d& p, double time) {
  scene::Observation o;
  o.time = time;
  o.source = "test";
  o.class_name = cls;
  o.geometry.shape = scene::Shape::kBox;
  o.geometry.size = Eigen::Vector3d(0.3, 0.3, 0.4);
  o.pose = core::SE3::Translation(p);
  o.covariance = scene::Matrix6d::Identity() * 1e-4;
  o.covariance(5, 5) = scene::kUnobservedVariance;
  o.distance = 1.5;
  return o;
}

// Three consistent sightings make entity bin_1.
SceneEstimator WithBin(const Eigen::Vector3d& p) {
  SceneEstimator est;
  for (int i = 0; i < 3; ++i) est.Ingest(Seen("bin", p, 0.1 * i));
  return est;
}

TEST(SceneEstimatorTest, ConfirmsAnObjectAfterConsistentSightings) {
  SceneEstimator est;
  const Eigen::Vector3d p(2.0, -0.5, 0.2);
  EXPECT_EQ(est.Ingest(Seen("bin", p, 0.0)).verdict, Verdict::kTentative);
  EXPECT_EQ(est.Ingest(Seen("bin", p, 0.1)).verdict, Verdict::kTentative);
  const Decision d = est.Ingest(Seen("bin", p, 0.2));
  EXPECT_EQ(d.verdict, Verdict::kConfirmed);
  EXPECT_EQ(d.entity, "bin_1");
  EXPECT_LT((est.scene().entity("bin_1").estimate.pose.translation() - p).norm(), 1e-12);
}

TEST(SceneEstimatorTest, AConsistentObservationUpdatesPoseAndRevision) {
  SceneEstimator est = WithBin({2.0, -0.5, 0.2});
  const int revision = est.scene().entity("bin_1").estimate.revision;
  const Decision d = est.Ingest(Seen("bin", {2.05, -0.5, 0.2}, 1.0));
  EXPECT_EQ(d.verdict, Verdict::kAccepted);
  const scene::Estimate& e = est.scene().entity("bin_1").estimate;
  EXPECT_GT(e.revision, revision);
  EXPECT_GT(e.pose.translation().x(), 2.0);
  EXPECT_LT(e.pose.translation().x(), 2.05);
}

TEST(SceneEstimatorTest, AHalfMetreJumpIsRejectedAndRecorded) {
  SceneEstimator est = WithBin({2.0, -0.5, 0.2});
  const scene::Estimate before = est.scene().entity("bin_1").estimate;
  const Decision d = est.Ingest(Seen("bin", {2.5, -0.5, 0.2}, 1.0));
  EXPECT_EQ(d.verdict, Verdict::kOutlier);
  EXPECT_NEAR(d.distance, 0.5, 1e-9);
  const scene::Estimate& after = est.scene().entity("bin_1").estimate;
  EXPECT_EQ(after.revision, before.revision);
  EXPECT_EQ(after.pose.translation(), before.pose.translation());
  ASSERT_FALSE(after.observations.empty());
  EXPECT_FALSE(after.observations.back().accepted);
  EXPECT_NE(after.observations.back().note.find("outlier"), std::string::npos);
  EXPECT_EQ(est.scene().OfClass("bin").size(), 1u) << "a single outlier makes no new entity";
}

TEST(SceneEstimatorTest, AnUnobservedEntityKeepsItsEstimate) {
  SceneEstimator est = WithBin({2.0, -0.5, 0.2});
  const scene::Estimate before = est.scene().entity("bin_1").estimate;
  // Occluded or out of view: no observation of it, only of something else.
  for (int i = 0; i < 10; ++i) est.Ingest(Seen("table", {1.0, 0.0, 0.375}, 1.0 + 0.1 * i));
  const scene::Estimate& after = est.scene().entity("bin_1").estimate;
  EXPECT_EQ(after.revision, before.revision);
  EXPECT_EQ(after.pose.translation(), before.pose.translation());
}

TEST(SceneEstimatorTest, AnObservationBetweenTwoSimilarEstimatesIsAmbiguous) {
  SceneEstimator est = WithBin({2.0, -0.5, 0.2});
  for (int i = 0; i < 3; ++i) est.Ingest(Seen("bin", {2.0, -0.3, 0.2}, 0.5 + 0.1 * i));
  ASSERT_EQ(est.scene().OfClass("bin").size(), 2u);
  const Decision d = est.Ingest(Seen("bin", {2.0, -0.4, 0.2}, 1.0));
  EXPECT_EQ(d.verdict, Verdict::kAmbiguous);
}

TEST(SceneEstimatorTest, AHeldEntityIgnoresObservationsAndFollowsTheGripper) {
  SceneEstimator est = WithBin({2.0, -0.5, 0.2});
  est.Attach("bin_1");
  EXPECT_EQ(est.Ingest(Seen("bin", {2.01, -0.5, 0.2}, 1.0)).verdict, Verdict::kIgnored);
  est.SetAttachedPose("bin_1", core::SE3::Translation({1.0, 1.0, 1.0}), 1.1);
  EXPECT_EQ(est.scene().entity("bin_1").estimate.pose.translation(), Eigen::Vector3d(1, 1, 1));
  est.Detach("bin_1");
  EXPECT_FALSE(est.attached("bin_1"));
}

}  // namespace
}  // namespace saki::execution
