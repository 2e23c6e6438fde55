// The heuristic proposer finds phase boundaries within 0.1 s of the generator's true ones.
#include <cmath>

#include <gtest/gtest.h>

#include "skill/demo_track.h"
#include "skill/heuristic_proposer.h"
#include "skill/test/skill_test_util.h"

namespace saki::skill {
namespace {

struct Boundary {
  const char* name;
  int sample;
  double truth;
};

std::vector<Boundary> Boundaries(const Proposal& p, const DemoTruth& truth) {
  std::vector<Boundary> b = {
      {"attach", p.transport_first_sample, truth.attach},
      {"lift end", p.adaptation.lift_end_sample, truth.lift_end},
      {"interaction start", p.adaptation.interaction_start_sample, truth.interaction_start},
      {"stop", p.transport_last_sample, truth.stop}};
  for (const Phase& ph : p.phases) {
    if (ph.name == "wipe") {
      b.push_back({"contact begin", ph.first_sample, *truth.contact_begin});
      b.push_back({"contact end", ph.last_sample, *truth.contact_end});
    }
    if (ph.name == "pour") b.push_back({"upright", ph.last_sample, *truth.upright});
  }
  return b;
}

TEST(HeuristicProposerTest, FindsPhaseBoundariesWithinATenthOfASecond) {
  for (const std::string& task : DemoTasks()) {
    double worst = 0;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      const Demo demo = GenerateDemo(task, seed);
      const Proposal p = ProposeHeuristic(demo.track, task, test::Objects());
      EXPECT_TRUE(CheckProposal(p, demo.track).empty()) << task << " seed " << seed;
      for (const Boundary& b : Boundaries(p, demo.truth)) {
        const double error = std::abs(demo.track.frames[b.sample].t - b.truth);
        worst = std::max(worst, error);
        EXPECT_LE(error, 0.1) << task << " seed " << seed << ": " << b.name << " at "
                              << demo.track.frames[b.sample].t << " s, truly " << b.truth << " s";
      }
    }
    std::cout << "  " << task << ": largest boundary error " << worst << " s over 20 seeds\n";
  }
}

// Recovery bridges a drop it could not see (the object fell behind the container's wall) by
// interpolation, too slow to read as a fall: the unmeasured descent after the hold still ends the
// transport. And a recovered cup's axis flickering past 5° during the transfer does not start
// the pour early.
TEST(HeuristicProposerTest, UnseenDropsAndAxisFlickerKeepTheBoundaries) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    Demo demo = GenerateDemo("tape_placement", seed);
    auto& frames = demo.track.frames;
    std::size_t a = 0;  // the first frame after the release, and the first one down (within 1 cm)
    while (a < frames.size() && frames[a].t < *demo.truth.release) ++a;
    const double rest = frames.back().position.z();
    std::size_t b = a;
    while (b < frames.size() && frames[b].position.z() > rest + 0.01) ++b;
    ASSERT_TRUE(a > 0 && b > a + 2 && b < frames.size()) << "seed " << seed << ": no fall";
    for (std::size_t k = a; k < b; ++k) {
      const double w = static_cast<double>(k - a + 1) / static_cast<double>(b - a + 1);
      frames[k].position = (1 - w) * frames[a - 1].position + w * frames[b].position;
      frames[k].measured = false;
    }
    const Proposal p = ProposeHeuristic(demo.track, "tape_placement", test::Objects());
    EXPECT_LE(std::abs(frames[p.transport_last_sample].t - demo.truth.stop), 0.1)
        << "tape_placement seed " << seed;
  }
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    Demo demo = GenerateDemo("pouring", seed);
    auto& frames = demo.track.frames;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const double t = frames[k].t;
      if (t > demo.truth.lift_end + 0.3 && t < demo.truth.interaction_start - 0.4 &&
          frames[k].axis) {
        frames[k].axis = Eigen::Vector3d(0.14, 0.0, 0.99).normalized();  // 8° for a moment
        if (t > demo.truth.lift_end + 0.4) break;
      }
    }
    const Proposal p = ProposeHeuristic(demo.track, "pouring", test::Objects());
    EXPECT_LE(
        std::abs(frames[p.adaptation.interaction_start_sample].t - demo.truth.interaction_start),
        0.1)
        << "pouring seed " << seed;
  }
}

TEST(HeuristicProposerTest, ProposesWhatEachTaskNeeds) {
  const Demo wiping = GenerateDemo("wiping", 3);
  const Proposal w = ProposeHeuristic(wiping.track, "wiping", test::Objects());
  ASSERT_EQ(w.phases.size(), 5u);
  EXPECT_EQ(w.phases[3].name, "wipe");
  ASSERT_TRUE(w.phases[3].requirements.contact_offset.has_value());
  EXPECT_TRUE(w.phases[3].requirements.follow_source_orientation);
  EXPECT_EQ(w.terminal_gripper, GripperIntent::kHold);
  EXPECT_EQ(w.effects[0].predicate, Predicate::kWiped);

  const Demo pouring = GenerateDemo("pouring", 3);
  const Proposal p = ProposeHeuristic(pouring.track, "pouring", test::Objects());
  EXPECT_EQ(p.phases[2].name, "pour");
  EXPECT_TRUE(p.phases[2].requirements.follow_source_orientation);
  EXPECT_EQ(p.effects[0].predicate, Predicate::kPoured);

  const Demo can = GenerateDemo("can_disposal", 3);
  const Proposal c = ProposeHeuristic(can.track, "can_disposal", test::Objects());
  EXPECT_EQ(c.phases[1].motion.rule, MotionRule::kAdjustable);
  EXPECT_EQ(*c.phases[1].motion.law, InterpolationLaw::kPchip);
  EXPECT_GE(c.phases[1].motion.control_points->size(), 3u);
  EXPECT_EQ(c.roles[1].source_entity, "bin_0");
  EXPECT_EQ(c.contact_events.back().kind, ContactEventKind::kRelease);
}

TEST(HeuristicProposerTest, DifferentTracksGiveDifferentProposals) {
  const Demo a = GenerateDemo("can_disposal", 5), b = GenerateDemo("can_disposal", 6);
  const Proposal pa = ProposeHeuristic(a.track, "can_disposal", test::Objects());
  const Proposal pb = ProposeHeuristic(b.track, "can_disposal", test::Objects());
  EXPECT_NE(pa.adaptation.interaction_start_sample, pb.adaptation.interaction_start_sample);
}

TEST(HeuristicProposerTest, RefusesTracksThatDoNotShowTheTask) {
  Demo demo = GenerateDemo("can_disposal", 1);
  EXPECT_THROW(ProposeHeuristic(demo.track, "tape_placement", test::Objects()), Error);
  EXPECT_THROW(ProposeHeuristic(demo.track, "juggling", test::Objects()), Error);
  demo.track.entities.clear();  // no bin
  try {
    ProposeHeuristic(demo.track, "can_disposal", test::Objects());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no static entity of class bin"), std::string::npos);
  }
  Demo still = GenerateDemo("can_disposal", 1);
  for (auto& f : still.track.frames) f.position = still.track.frames[0].position;
  EXPECT_THROW(ProposeHeuristic(still.track, "can_disposal", test::Objects()), Error);
}

}  // namespace
}  // namespace saki::skill

namespace saki::skill {
namespace {

// Where the eraser's felt face is in each frame with an orientation (the contact point).
std::vector<Eigen::Vector3d> FeltPoints(const perception::ObjectTrack& track) {
  const Eigen::Vector3d c_O = test::Objects().at("eraser").contact("felt").X_OC.translation();
  std::vector<Eigen::Vector3d> points;
  for (const perception::TrackFrame& f : track.frames) {
    if (f.orientation) points.push_back(f.position + *f.orientation * c_O);
  }
  return points;
}

// A box's half turns are not observable: after a stretch the camera did not see, a recovery may
// carry the eraser on the board with its felt facing away. The run after the gap is turned back
// (the felt where it truly was), the run before it and a track that needs nothing stay as they
// are, and other tasks are never touched.
TEST(TurnContactFaceTest, TurnsARunWhoseFeltFacesAwayFromTheBoard) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    Demo demo = GenerateDemo("wiping", seed);
    auto& frames = demo.track.frames;
    // An unseen stretch 0.3 s before the contact: no orientation there.
    std::size_t gap = 0;
    while (frames[gap].t < *demo.truth.contact_begin - 0.3) ++gap;
    for (std::size_t k = gap; k < gap + 5; ++k) {
      frames[k].rotation = perception::RotationObserved::kNone;
      frames[k].orientation.reset();
      frames[k].axis.reset();
    }
    const std::vector<Eigen::Vector3d> truth = FeltPoints(demo.track);
    std::string notes;
    const perception::ObjectTrack same =
        TurnContactFaceToDestination(demo.track, "wiping", test::Objects(), &notes);
    EXPECT_TRUE(notes.empty()) << notes;
    ASSERT_EQ(FeltPoints(same).size(), truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_LT((FeltPoints(same)[i] - truth[i]).norm(), 1e-9);
    }
    // The mirror guess: every frame after the gap turned half about the eraser's long axis.
    perception::ObjectTrack mirrored = demo.track;
    for (std::size_t k = gap + 5; k < frames.size(); ++k) {
      auto& q = mirrored.frames[k].orientation;
      if (q) q = *q * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    }
    EXPECT_THROW(ProposeHeuristic(mirrored, "wiping", test::Objects()), Error)
        << "seed " << seed << ": the mirrored track should not touch the board";
    const perception::ObjectTrack turned =
        TurnContactFaceToDestination(mirrored, "wiping", test::Objects(), &notes);
    EXPECT_NE(notes.find("turned by a half turn"), std::string::npos) << notes;
    const std::vector<Eigen::Vector3d> felt = FeltPoints(turned);
    ASSERT_EQ(felt.size(), truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_LT((felt[i] - truth[i]).norm(), 1e-9) << "seed " << seed << ", frame " << i;
    }
    const Proposal p = ProposeHeuristic(turned, "wiping", test::Objects());
    EXPECT_TRUE(CheckProposal(p, turned).empty());
  }
  const Demo can = GenerateDemo("can_disposal", 0);
  std::string notes;
  const perception::ObjectTrack same =
      TurnContactFaceToDestination(can.track, "can_disposal", test::Objects(), &notes);
  EXPECT_TRUE(notes.empty());
  EXPECT_EQ(same.frames.size(), can.track.frames.size());
}

}  // namespace
}  // namespace saki::skill
