// Preparation end to end: the external-command proposer protocol, the bundled assets.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/assets.h"
#include "perception/track.h"
#include "skill/demo_track.h"
#include "skill/plots.h"
#include "skill/prepare.h"
#include "skill/test/skill_test_util.h"

namespace saki::skill {
namespace {

using ::testing::HasSubstr;

const std::string kExample =
    "python3 " + core::AssetPath("../scripts/example_proposer.py").string();

PrepareOptions Options(const std::string& task, const std::string& proposer) {
  PrepareOptions o;
  o.task = task;
  o.proposer = proposer;
  o.objects = test::Objects();
  o.command_timeout_s = 30;
  return o;
}

TEST(ExternalProposerTest, ExampleScriptDerivesItsProposalFromTheTrack) {
  const Demo a = GenerateDemo("can_disposal", 11), b = GenerateDemo("tape_placement", 12);
  const Preparation pa = Prepare(a.track, Options("can_disposal", "cmd:" + kExample));
  const Preparation pb = Prepare(b.track, Options("tape_placement", "cmd:" + kExample));
  for (const Preparation* p : {&pa, &pb}) {
    EXPECT_THAT(p->proposal.notes, HasSubstr("example proposer"));
    EXPECT_TRUE(CheckSkillAsset(p->asset).empty());
    EXPECT_TRUE(p->asset.accepted()) << p->asset.acceptance.reasons[0];
  }
  EXPECT_NE(pa.proposal.transport_first_sample, pb.proposal.transport_first_sample);
  EXPECT_EQ(pb.proposal.roles[1].classes[0], "basket");
  // The same track twice gives the same proposal: it is derived, not made up.
  const Preparation again = Prepare(a.track, Options("can_disposal", "cmd:" + kExample));
  EXPECT_EQ(again.proposal.adaptation.interaction_start_sample,
            pa.proposal.adaptation.interaction_start_sample);
}

TEST(ExternalProposerTest, ReviewRoundCanRevise) {
  // A wrapper that answers the propose stage with a too-tight deviation limit; the example's
  // review then revises to a linear transfer with a wider one, which is accepted.
  const auto dir = test::TempDir("review");
  const auto wrapper = dir / "tight.sh";
  std::ofstream(wrapper) << "#!/bin/sh\ninput=$(cat)\n"
                         << "if echo \"$input\" | grep -q '\"stage\":\"propose\"'; then\n"
                         << "  echo \"$input\" | " << kExample
                         << " | sed 's/\"max_deviation\": 0.3/\"max_deviation\": 0.001/'\n"
                         << "else\n  echo \"$input\" | " << kExample << "\nfi\n";
  const Preparation p = Prepare(GenerateDemo("can_disposal", 3).track,
                                Options("can_disposal", "cmd:sh " + wrapper.string()));
  EXPECT_TRUE(p.revised);
  ASSERT_TRUE(p.first_proposal.has_value());
  EXPECT_EQ(*p.first_proposal->phases[1].motion.max_deviation, 0.001);
  EXPECT_EQ(*p.proposal.phases[1].motion.law, InterpolationLaw::kLinear);
  EXPECT_TRUE(p.asset.accepted());
}

TEST(ExternalProposerTest, FailuresAreClearErrors) {
  const auto track = GenerateDemo("can_disposal", 1).track;
  struct Case {
    std::string command, message;
  };
  const std::vector<Case> cases = {
      {"echo broken >&2; exit 3", "exited with status 3: broken"},
      {"cat > /dev/null; sleep 5", "timed out after"},
      {"cat > /dev/null; echo not json", "proposer output (propose): /: parse error"},
      {"cat > /dev/null", "wrote nothing to stdout"},
      {"cat > /dev/null; echo '{\"format\": \"saki.proposal.v1\"}'",
       "proposer output (propose): /task: missing required key"},
  };
  for (const Case& c : cases) {
    PrepareOptions o = Options("can_disposal", "cmd:" + c.command);
    o.command_timeout_s = 0.5;
    EXPECT_THAT([&] { Prepare(track, o); }, ::testing::ThrowsMessage<Error>(HasSubstr(c.message)))
        << c.command;
  }
  EXPECT_THAT([&] { Prepare(track, Options("can_disposal", "magic")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("unknown proposer \"magic\"")));
  EXPECT_THAT(
      [&] { Prepare(track, Options("can_disposal", "file:/nonexistent.proposal.json")); },
      ::testing::ThrowsMessage<Error>(HasSubstr("/nonexistent.proposal.json: /: cannot open")));
}

TEST(BundledSkillsTest, AreAcceptedAndReproducibleFromTheirCommands) {
  for (const std::string& task : DemoTasks()) {
    const auto track_file = core::AssetPath("demos/" + task + ".track.json");
    const auto skill_file = core::AssetPath("skills/" + task + ".skill.json");
    const SkillAsset bundled = LoadAcceptedSkillAsset(skill_file);
    EXPECT_EQ(bundled.task, task);
    // The track is either recovered from a recorded stereo demonstration (`saki record-demo
    // --task TASK --seed 1`, then `saki recover`; that the can's is reproduced exactly is checked
    // by the slow DemoRecordingSlowTest; since 2026-12-23 every bundled track is) or `saki
    // demo-track --task TASK --seed 1` (SCRIPTED=1 scripts/regenerate-assets.sh), reproduced here;
    // the skill is `saki prepare` of it.
    const perception::ObjectTrack track = perception::LoadTrack(track_file);
    const auto dir = test::TempDir("bundled");
    if (track.source.starts_with("saki demo-track")) {
      perception::SaveTrack(dir / "t.track.json", GenerateDemo(task, 1).track);
      EXPECT_EQ(test::ReadText(dir / "t.track.json"), test::ReadText(track_file)) << task;
    } else {
      EXPECT_THAT(track.source, ::testing::StartsWith("saki recover out/recordings/" + task + " "));
    }
    SaveSkillAsset(dir / "s.skill.json", Prepare(track, Options(task, "heuristic")).asset);
    EXPECT_EQ(test::ReadText(dir / "s.skill.json"), test::ReadText(skill_file)) << task;
  }
}

TEST(PlotsTest, WritesAxesAndPaths) {
  const Preparation p = Prepare(GenerateDemo("pouring", 2).track, Options("pouring", "heuristic"));
  const auto files = WriteComparisonPlots(p, test::TempDir("plots"));
  ASSERT_EQ(files.size(), 2u);
  for (const auto& f : files) {
    const std::string svg = test::ReadText(f);
    EXPECT_THAT(svg, HasSubstr("<svg"));
    EXPECT_THAT(svg, HasSubstr("candidate"));
    EXPECT_THAT(svg, HasSubstr("</svg>"));
  }
  EXPECT_THAT(test::ReadText(files[0]), HasSubstr("pour"));  // phase boundary labels
}

}  // namespace
}  // namespace saki::skill
