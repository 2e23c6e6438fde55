#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "assembly/assembly.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/format.h"
#include "core/json.h"
#include "grounding/targets.h"
#include "perception/demonstration.h"
#include "perception/track.h"
#include "robot/start_file.h"
#include "scene/scene.h"
#include "skill/asset.h"
#include "skill/object_model.h"
#include "skill/prepare.h"
#include "wholebody/plan_file.h"

// `saki schema` and `saki validate`: every SAKI file format, by name, suffix and "format" key.
namespace saki::cli {
namespace {

struct Format {
  std::string name;        // for `saki schema NAME`
  std::string suffix;      // file suffix that identifies it
  std::string identifier;  // value of the "format" key
  std::function<std::string()> schema;
  // Reads a parsed document, recording problems in it; returns a one-line description when valid.
  std::function<std::string(const core::json::Document&)> validate;
};

const std::vector<Format>& Formats() {
  static const std::vector<Format> formats = {
      {"track", ".track.json", perception::kTrackFormat, perception::TrackSchema,
       [](const core::json::Document& doc) {
         const auto t = perception::ReadTrack(doc);
         return std::to_string(t.frames.size()) + " frames of " + t.object_id;
       }},
      {"stereo_calibration", "calibration.json", perception::kStereoCalibrationFormat,
       perception::StereoCalibrationSchema,
       [](const core::json::Document& doc) {
         const auto c = perception::ReadStereoCalibration(doc);
         return core::Format("stereo calibration %dx%d, baseline %.3f m", c.width, c.height,
                             c.baseline);
       }},
      {"skill", ".skill.json", skill::kSkillFormat, skill::SkillAssetSchema,
       [](const core::json::Document& doc) {
         const auto a = skill::ReadSkillAsset(doc);
         return "skill \"" + a.id + "\", " + (a.accepted() ? "accepted" : "REJECTED") + ", " +
                std::to_string(a.phases.size()) + " phases";
       }},
      {"object", ".object.json", skill::kObjectFormat, skill::ObjectModelSchema,
       [](const core::json::Document& doc) {
         return "object model \"" + skill::ReadObjectModel(doc).class_name + "\"";
       }},
      {"proposal", ".proposal.json", skill::kProposalFormat, skill::ProposalSchema,
       [](const core::json::Document& doc) {
         return "proposal for \"" + skill::ReadProposal(doc).task +
                "\" (its meaning depends on a track: checked by saki prepare)";
       }},
      {"scene", ".scene.json", scene::kSceneFormat, scene::SceneSchema,
       [](const core::json::Document& doc) {
         return "scene of " + std::to_string(scene::ReadScene(doc).entities().size()) + " entities";
       }},
      {"goal", ".goal.json", assembly::kGoalFormat, assembly::GoalSchema,
       [](const core::json::Document& doc) {
         return "goal of " + std::to_string(assembly::ReadGoal(doc).predicates.size()) +
                " predicates";
       }},
      {"sequence", ".sequence.json", assembly::kSequenceFormat, assembly::SequenceSchema,
       [](const core::json::Document& doc) {
         return "sequence of " + std::to_string(assembly::ReadSequence(doc).invocations.size()) +
                " invocations";
       }},
      {"targets", ".targets.json", grounding::kTargetsFormat, grounding::TargetsSchema,
       [](const core::json::Document& doc) {
         return "targets of " + std::to_string(grounding::ReadTargets(doc).invocations.size()) +
                " invocations";
       }},
      {"robot-state", ".robot-state.json", robot::kRobotStartFormat, robot::RobotStartSchema,
       [](const core::json::Document& doc) {
         const robot::RobotStart r = robot::ReadRobotStart(doc);
         return "robot start at (" + std::to_string(r.x) + ", " + std::to_string(r.y) + ")";
       }},
      {"plan", ".plan.json", wholebody::kPlanFormat, wholebody::PlanSchema,
       [](const core::json::Document& doc) {
         return "plan of " + std::to_string(wholebody::ReadPlanFile(doc).invocations.size()) +
                " invocations";
       }},
      {"proposer-request", "", skill::kProposerProtocol, skill::ProposerRequestSchema, nullptr},
      {"review-request", "", "", skill::ReviewRequestSchema, nullptr},
      {"review-reply", "", "", skill::ReviewReplySchema, nullptr},
  };
  return formats;
}

// The format a file declares in its "format" key. `peek` is a parse of its own: reading one key
// leaves the others unread, which it records as problems, so it must not be the document checked.
const Format* DeclaredFormat(const core::json::Document& peek) {
  if (!peek.root().IsObject()) return nullptr;
  core::json::ObjectReader r = peek.root().Object();
  const auto key = r.Optional("format");
  if (!key || !key->IsString()) return nullptr;
  const std::string id = key->String();
  for (const Format& f : Formats()) {
    if (f.identifier == id && f.validate) return &f;
  }
  return nullptr;
}

void AddSchema(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("schema", "Print the JSON Schema of a SAKI file format");
  auto name = std::make_shared<std::string>();
  auto list = std::make_shared<bool>(false);
  std::vector<std::string> names;
  for (const Format& f : Formats()) names.push_back(f.name);
  cmd->add_option("format", *name, "Format")->check(CLI::IsMember(names));
  cmd->add_flag("--list", *list, "Print the format names, one per line");
  cmd->callback([name, list] {
    if (*list) {
      for (const Format& f : Formats()) std::printf("%s\n", f.name.c_str());
      return;
    }
    if (name->empty()) throw CLI::RequiredError("format");
    for (const Format& f : Formats()) {
      if (f.name == *name) std::fputs(f.schema().c_str(), stdout);
    }
  });
}

void AddValidate(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Check SAKI files (tracks, skills, object models, proposals, scenes, goals, sequences, "
      "targets, robot states) in shape and meaning; print "
      "`file: /json/path: what is wrong (value)` per problem and exit 1 if there is any");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("files", *files, "Files to check")->required();
  cmd->callback([files] {
    int bad = 0;
    for (const std::string& file : *files) {
      try {
        const auto doc = core::json::Document::Load(file);
        // Identify the format by suffix, else by the "format" key (peeked on a separate parse).
        const Format* format = nullptr;
        for (const Format& f : Formats()) {
          if (!f.suffix.empty() && file.ends_with(f.suffix)) format = &f;
        }
        if (format == nullptr) format = DeclaredFormat(core::json::Document::Load(file));
        if (format == nullptr) {
          std::printf("%s: /: not a SAKI file (unknown suffix and no known \"format\" key)\n",
                      file.c_str());
          ++bad;
          continue;
        }
        const std::string description = format->validate(doc);
        if (doc.ok()) {
          std::printf("%s: OK (%s)\n", file.c_str(), description.c_str());
        } else {
          for (const auto& p : doc.problems()) std::printf("%s\n", p.ToString().c_str());
          ++bad;
        }
      } catch (const core::json::FileError& e) {
        for (const auto& p : e.problems()) std::printf("%s\n", p.ToString().c_str());
        ++bad;
      } catch (const Error& e) {
        std::printf("%s: /: %s\n", file.c_str(), e.what());
        ++bad;
      }
    }
    if (bad > 0) {
      std::fprintf(stderr, "saki validate: %d of %zu files have problems\n", bad, files->size());
      throw CLI::RuntimeError(1);
    }
  });
}

}  // namespace

void AddFormatCommands(CLI::App& app) {
  AddSchema(app);
  AddValidate(app);
}

}  // namespace saki::cli
