#include "skill/prepare.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/subprocess.h"
#include "core/version.h"
#include "skill/asset_json.h"
#include "skill/demo_track.h"
#include "skill/heuristic_proposer.h"
#include "skill/object_model_json.h"

namespace saki::skill {

// --- the proposer protocol's messages ---------------------------------------------------------

struct ProposerRequest {
  std::string protocol = kProposerProtocol;
  std::string stage = "propose";
  std::string task;
  double clearance = 0;  ///< the task's default lift clearance [m], a hint
  perception::ObjectTrack track;
  std::vector<ObjectModel> objects;
};

struct ComparisonSample {
  std::string phase;
  double t = 0;
  Eigen::Vector3d source = Eigen::Vector3d::Zero();
  Eigen::Vector3d candidate = Eigen::Vector3d::Zero();
};

struct ReviewRequest {
  std::string protocol = kProposerProtocol;
  std::string stage = "review";
  std::string task;
  Proposal proposal;
  std::vector<std::string> problems;  ///< why the proposal is meaningless for the track, if it is
  std::vector<Assessment> assessments;
  std::optional<Acceptance> acceptance;
  std::vector<ComparisonSample> comparison;
};

struct ReviewReply {
  bool revise = false;
  std::optional<Proposal> proposal;
};

}  // namespace saki::skill

namespace saki::core::json {

template <>
struct Fields<skill::ProposerRequest> {
  static constexpr const char* kName = "ProposerRequest";
  static constexpr const char* kDoc = "What SAKI sends a cmd: proposer first (stage propose).";
  static void Describe(FieldTable<skill::ProposerRequest>& f) {
    using R = skill::ProposerRequest;
    f.Add("protocol", &R::protocol, "protocol and version", Constant{skill::kProposerProtocol});
    f.Add("stage", &R::stage, "propose", Constant{"propose"});
    f.Add("task", &R::task, "the demonstrated task");
    f.Add("clearance", &R::clearance, "[m] the task's default lift clearance (a hint)");
    f.Add("track", &R::track, "the demonstration's object track");
    f.Add("objects", &R::objects, "object models available (--objects)");
  }
};

template <>
struct Fields<skill::ComparisonSample> {
  static constexpr const char* kName = "ComparisonSample";
  static constexpr const char* kDoc = "A source and a candidate position at one time.";
  static void Describe(FieldTable<skill::ComparisonSample>& f) {
    f.Add("phase", &skill::ComparisonSample::phase, "phase name");
    f.Add("t", &skill::ComparisonSample::t, "[s] source time");
    f.Add("source", &skill::ComparisonSample::source, "[m] demonstrated position");
    f.Add("candidate", &skill::ComparisonSample::candidate, "[m] candidate position");
  }
};

template <>
struct Fields<skill::ReviewRequest> {
  static constexpr const char* kName = "ReviewRequest";
  static constexpr const char* kDoc = "What SAKI sends a cmd: proposer to review (stage review).";
  static void Describe(FieldTable<skill::ReviewRequest>& f) {
    using R = skill::ReviewRequest;
    f.Add("protocol", &R::protocol, "protocol and version", Constant{skill::kProposerProtocol});
    f.Add("stage", &R::stage, "review", Constant{"review"});
    f.Add("task", &R::task, "the demonstrated task");
    f.Add("proposal", &R::proposal, "the proposal under review");
    f.Add("problems", &R::problems, "why the proposal cannot be used as is (else empty)");
    f.Add("assessments", &R::assessments, "the checks of its candidate (empty if unusable)");
    f.Add("acceptance", &R::acceptance, "the decision they lead to, or null if unusable");
    f.Add("comparison", &R::comparison, "source and candidate positions, about every 0.1 s");
  }
};

template <>
struct Fields<skill::ReviewReply> {
  static constexpr const char* kName = "ReviewReply";
  static constexpr const char* kDoc = "A cmd: proposer's answer to a review.";
  static void Describe(FieldTable<skill::ReviewReply>& f) {
    f.Add("revise", &skill::ReviewReply::revise, "true to replace the proposal");
    f.Add("proposal", &skill::ReviewReply::proposal, "the revised proposal, or null");
  }
};

}  // namespace saki::core::json

namespace saki::skill {
namespace {

std::string Tool() { return std::string("saki prepare ") + kVersion; }

// Runs the external proposer with one JSON message; returns its stdout.
std::string Call(const std::string& command, const core::json::Json& message, double timeout_s,
                 const std::string& stage) {
  const core::CommandResult r = core::RunCommand(command, message.dump() + "\n", timeout_s);
  auto tail = [](const std::string& text) {
    return text.size() > 600 ? "..." + text.substr(text.size() - 600) : text;
  };
  if (r.timed_out) {
    throw Error("proposer command '" + command + "' (" + stage + ") timed out after " +
                std::to_string(timeout_s) + " s");
  }
  if (r.exit_status != 0) {
    throw Error("proposer command '" + command + "' (" + stage + ") exited with status " +
                std::to_string(r.exit_status) + (r.errors.empty() ? "" : ": " + tail(r.errors)));
  }
  if (r.output.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw Error("proposer command '" + command + "' (" + stage + ") wrote nothing to stdout" +
                (r.errors.empty() ? "" : "; stderr: " + tail(r.errors)));
  }
  return r.output;
}

std::vector<std::string> ProblemStrings(const std::vector<core::json::Problem>& problems) {
  std::vector<std::string> out;
  for (const auto& p : problems)
    out.push_back((p.path.empty() ? "/" : p.path) + ": " + p.message +
                  (p.value.empty() ? "" : " (found " + p.value + ")"));
  return out;
}

[[noreturn]] void Unusable(const std::string& source,
                           const std::vector<core::json::Problem>& problems) {
  std::vector<core::json::Problem> named = problems;
  for (auto& p : named) p.file = source;
  throw core::json::FileError(std::move(named));
}

struct Checked {
  Candidate candidate;
  std::vector<Assessment> assessments;
  Acceptance acceptance;
};

Checked Check(const Proposal& p, const perception::ObjectTrack& track, const ObjectModel& object,
              const CheckOptions& options) {
  Checked c;
  c.candidate = GenerateCandidate(p, track);
  c.assessments = AssessCandidate(p, track, c.candidate, object, options);
  c.acceptance = Decide(p.phases, c.assessments, Tool());
  return c;
}

std::vector<ComparisonSample> Compare(const Proposal& p, const perception::ObjectTrack& track,
                                      const Candidate& candidate) {
  std::vector<ComparisonSample> out;
  double next = -1;
  for (std::size_t r = 0; r < candidate.samples.size(); ++r) {
    const ReferenceSample& s = candidate.samples[r];
    if (s.t < next && r + 1 < candidate.samples.size()) continue;
    next = s.t + 0.1;
    const int k = p.transport_first_sample + static_cast<int>(r);
    out.push_back({p.phases[s.phase].name, s.t, track.frames[k].position, s.position});
  }
  return out;
}

const ObjectModel& ObjectFor(const Proposal& p, const PrepareOptions& options) {
  const auto it = options.objects.find(p.object_class);
  if (it == options.objects.end()) {
    std::string known;
    for (const auto& [cls, m] : options.objects) known += (known.empty() ? "" : ", ") + cls;
    throw Error("preparation: no object model for class \"" + p.object_class +
                "\" (object models: " + (known.empty() ? "none" : known) + ")");
  }
  return it->second;
}

SkillAsset Assemble(const perception::ObjectTrack& track, const Proposal& p, const Checked& c,
                    const ObjectModel& object, const PrepareOptions& options) {
  SkillAsset a;
  a.format = kSkillFormat;
  a.id = options.asset_id.empty() ? p.task : options.asset_id;
  a.task = p.task;
  a.proposer = options.proposer;
  a.source_track = track;
  a.object_class = p.object_class;
  a.roles = p.roles;
  a.transport_first_sample = p.transport_first_sample;
  a.transport_last_sample = p.transport_last_sample;
  a.phases = p.phases;
  a.contact_events = p.contact_events;
  a.adaptation.start_anchor = p.adaptation.start_anchor;
  a.adaptation.goal_anchor = p.adaptation.goal_anchor;
  a.adaptation.online_correction_horizontal_only = p.adaptation.online_correction_horizontal_only;
  a.adaptation.s_lift_end = a.ProgressOf(p.adaptation.lift_end_sample);
  a.adaptation.s_interaction_start = a.ProgressOf(p.adaptation.interaction_start_sample);
  const Grasp& grasp = object.grasp(p.grasp);
  a.grasp_name = grasp.name;
  a.grasp_X_OE = grasp.X_OE;
  a.grasp_approach = grasp.approach;
  a.effects = p.effects;
  a.terminal_gripper = p.terminal_gripper;
  a.support = p.support;
  a.reference = c.candidate.samples;
  a.assessments = c.assessments;
  a.acceptance = c.acceptance;
  a.notes = p.notes;
  return a;
}

}  // namespace

Preparation Prepare(const perception::ObjectTrack& input, const PrepareOptions& options) {
  {
    std::vector<core::json::Problem> problems = perception::CheckTrack(input);
    if (!problems.empty()) Unusable("track", problems);
  }
  std::string turned;
  const perception::ObjectTrack track =
      TurnContactFaceToDestination(input, options.task, options.objects, &turned);
  const bool is_cmd = options.proposer.rfind("cmd:", 0) == 0;
  Proposal proposal;
  std::string command;
  if (options.proposer == "heuristic") {
    proposal = ProposeHeuristic(track, options.task, options.objects);
  } else if (options.proposer.rfind("file:", 0) == 0) {
    proposal = LoadProposal(options.proposer.substr(5));
  } else if (is_cmd) {
    command = options.proposer.substr(4);
    ProposerRequest request;
    request.task = options.task;
    request.clearance = TaskClearanceOr(options.task, 0.08);
    request.track = track;
    for (const auto& [cls, m] : options.objects) request.objects.push_back(m);
    proposal = ParseProposal(
        Call(command, core::json::ToJson(request), options.command_timeout_s, "propose"),
        "proposer output (propose)");
  } else {
    throw Error("unknown proposer \"" + options.proposer +
                "\" (use heuristic, file:PROPOSAL.json or cmd:'COMMAND')");
  }
  if (proposal.task != options.task) {
    throw Error("the proposal is for task \"" + proposal.task + "\", not \"" + options.task + "\"");
  }
  const std::string label = is_cmd ? "proposer output (propose)" : options.proposer;
  std::vector<core::json::Problem> problems = CheckProposal(proposal, track);
  if (!problems.empty() && !is_cmd) Unusable(label, problems);

  Preparation result;
  std::optional<Checked> checked;
  if (problems.empty())
    checked = Check(proposal, track, ObjectFor(proposal, options), options.checks);
  if (is_cmd) {
    // The review round: the proposer sees the checks and sampled comparisons, and may revise once.
    ReviewRequest review;
    review.task = options.task;
    review.proposal = proposal;
    review.problems = ProblemStrings(problems);
    if (checked) {
      review.assessments = checked->assessments;
      review.acceptance = checked->acceptance;
      review.comparison = Compare(proposal, track, checked->candidate);
    }
    const auto doc = core::json::Document::Parse(
        Call(command, core::json::ToJson(review), options.command_timeout_s, "review"),
        "proposer output (review)");
    const ReviewReply reply = core::json::ReadRoot<ReviewReply>(doc);
    doc.ThrowIfProblems();
    if (reply.revise) {
      if (!reply.proposal) {
        throw Error("proposer output (review): \"revise\" is true but \"proposal\" is null");
      }
      result.first_proposal = proposal;
      result.revised = true;
      proposal = *reply.proposal;
      problems = CheckProposal(proposal, track);
      if (!problems.empty()) Unusable("proposer output (review)", problems);
      checked = Check(proposal, track, ObjectFor(proposal, options), options.checks);
    } else if (!checked) {
      Unusable(label, problems);  // unusable and not revised
    }
  }
  result.proposal = proposal;
  result.candidate = checked->candidate;
  result.asset = Assemble(track, proposal, *checked, ObjectFor(proposal, options), options);
  if (!turned.empty()) {
    result.asset.notes += (result.asset.notes.empty() ? "track: " : "; track: ") + turned;
  }
  return result;
}

std::string ProposerRequestSchema() {
  return core::json::SchemaOf<ProposerRequest>("SAKI proposer protocol: request").dump(2) + "\n";
}
std::string ReviewRequestSchema() {
  return core::json::SchemaOf<ReviewRequest>("SAKI proposer protocol: review request").dump(2) +
         "\n";
}
std::string ReviewReplySchema() {
  return core::json::SchemaOf<ReviewReply>("SAKI proposer protocol: review reply").dump(2) + "\n";
}

}  // namespace saki::skill
