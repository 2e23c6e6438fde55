#include "skill/asset.h"

#include <cmath>
#include <set>

#include "core/error.h"
#include "skill/asset_json.h"

namespace saki::skill {

const char* ArmName(ArmChoice arm) {
  switch (arm) {
    case ArmChoice::kLeft:
      return "left";
    case ArmChoice::kRight:
      return "right";
    case ArmChoice::kAny:
      break;
  }
  return "any";
}

using core::json::ChildPath;
using core::json::Problem;

namespace {

std::string Quote(const std::string& s) { return "\"" + s + "\""; }

// What proposals and assets share, checked the same way for both.
struct Structure {
  const std::vector<Role>& roles;
  int transport_first;
  int transport_last;
  const std::vector<Phase>& phases;
  const std::vector<ContactEvent>& events;
  const std::vector<Effect>& effects;
  const std::string& start_anchor;
  const std::string& goal_anchor;
  const std::optional<SupportGrasp>& support;
  int num_samples;
};

void CheckStructure(const Structure& s, std::vector<Problem>* problems) {
  auto add = [&](std::string path, std::string message, std::string value = {}) {
    problems->push_back({"", std::move(path), std::move(message), std::move(value)});
  };
  const int n = s.num_samples;
  // Roles.
  std::set<std::string> roles;
  int manipulated = 0;
  for (std::size_t i = 0; i < s.roles.size(); ++i) {
    if (!roles.insert(s.roles[i].name).second) {
      add(ChildPath("/roles", i) + "/name", "role name is not unique", Quote(s.roles[i].name));
    }
    manipulated += s.roles[i].kind == RoleKind::kManipulated;
  }
  if (manipulated != 1) {
    add("/roles", "exactly one role must be manipulated, found " + std::to_string(manipulated));
  }
  auto need_role = [&](const std::string& path, const std::string& name) {
    if (!roles.contains(name)) add(path, "no role of this name", Quote(name));
  };
  need_role("/adaptation/start_anchor", s.start_anchor);
  need_role("/adaptation/goal_anchor", s.goal_anchor);
  // Transport interval.
  if (s.transport_last >= n) {
    add("/transport_last_sample", "beyond the track's last sample " + std::to_string(n - 1),
        std::to_string(s.transport_last));
  }
  if (s.transport_first >= s.transport_last) {
    add("/transport_first_sample",
        "must come before transport_last_sample (" + std::to_string(s.transport_last) + ")",
        std::to_string(s.transport_first));
  }
  // Phases: ordered, contiguous (sharing junction samples), covering the transport interval.
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.phases.size(); ++i) {
    const Phase& p = s.phases[i];
    const std::string path = ChildPath("/phases", i);
    if (!names.insert(p.name).second)
      add(path + "/name", "phase name is not unique", Quote(p.name));
    if (p.first_sample >= p.last_sample) {
      add(path + "/last_sample",
          "must be after first_sample (" + std::to_string(p.first_sample) + ")",
          std::to_string(p.last_sample));
    }
    if (p.last_sample >= n) {
      add(path + "/last_sample", "outside the track (" + std::to_string(n) + " samples)",
          std::to_string(p.last_sample));
    }
    const int expected_first = i == 0 ? s.transport_first : s.phases[i - 1].last_sample;
    if (p.first_sample != expected_first) {
      add(path + "/first_sample",
          i == 0 ? "the first phase must start at transport_first_sample (" +
                       std::to_string(expected_first) + ")"
                 : "phases must be ordered and contiguous: expected the previous phase's "
                   "last_sample " +
                       std::to_string(expected_first),
          std::to_string(p.first_sample));
    }
    const Motion& m = p.motion;
    if (m.rule == MotionRule::kProtected) {
      if (m.law) add(path + "/motion/law", "must be null for a protected phase");
      if (m.control_points)
        add(path + "/motion/control_points", "must be null for a protected phase");
      if (m.max_deviation)
        add(path + "/motion/max_deviation", "must be null for a protected phase");
    } else {
      if (!m.law) add(path + "/motion/law", "an adjustable phase needs an interpolation law");
      if (!m.max_deviation) {
        add(path + "/motion/max_deviation", "an adjustable phase needs a permitted deviation");
      }
      if (!m.control_points) {
        add(path + "/motion/control_points", "an adjustable phase needs control points");
      } else {
        const auto& cps = *m.control_points;
        for (std::size_t c = 0; c < cps.size(); ++c) {
          const std::string cp = path + "/motion/control_points/" + std::to_string(c) + "/sample";
          if (c > 0 && cps[c].sample <= cps[c - 1].sample) {
            add(cp, "control points must be in increasing sample order",
                std::to_string(cps[c].sample));
          }
          if (cps[c].sample < p.first_sample || cps[c].sample > p.last_sample) {
            add(cp,
                "outside its phase [" + std::to_string(p.first_sample) + ", " +
                    std::to_string(p.last_sample) + "]",
                std::to_string(cps[c].sample));
          }
        }
        if (!cps.empty() &&
            (cps.front().sample != p.first_sample || cps.back().sample != p.last_sample)) {
          add(path + "/motion/control_points",
              "the first and last control points must sit on the phase's first and last samples");
        }
      }
    }
    if (p.requirements.contact_offset) {
      need_role(path + "/requirements/contact_offset/surface_role",
                p.requirements.contact_offset->surface_role);
    }
  }
  if (!s.phases.empty() && s.phases.back().last_sample != s.transport_last) {
    add(ChildPath("/phases", s.phases.size() - 1) + "/last_sample",
        "the last phase must end at transport_last_sample (" + std::to_string(s.transport_last) +
            ")",
        std::to_string(s.phases.back().last_sample));
  }
  // Events and effects.
  bool attach = false;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const ContactEvent& e = s.events[i];
    const std::string path = ChildPath("/contact_events", i);
    need_role(path + "/role", e.role);
    if (e.sample >= n) add(path + "/sample", "outside the track", std::to_string(e.sample));
    attach = attach || e.kind == ContactEventKind::kAttach;
  }
  if (!attach) add("/contact_events", "there must be an attach event");
  // Support: a support grasp and a support_begin ... support_end pair come together.
  int begin = -1, end = -1;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const ContactEvent& e = s.events[i];
    if (e.kind != ContactEventKind::kSupportBegin && e.kind != ContactEventKind::kSupportEnd)
      continue;
    const std::string path = ChildPath("/contact_events", i);
    if (!s.support) {
      add(path + "/kind", "a support event needs a support grasp (/support is null)");
    } else if (e.role != s.support->role) {
      add(path + "/role",
          "support events must name the support grasp's role " + Quote(s.support->role),
          Quote(e.role));
    }
    int& slot = e.kind == ContactEventKind::kSupportBegin ? begin : end;
    if (slot >= 0) add(path + "/kind", "more than one event of this kind");
    slot = e.sample;
  }
  if (s.support) {
    bool supporting = false;
    for (const Role& r : s.roles) {
      supporting = supporting || (r.name == s.support->role && r.kind == RoleKind::kSupporting);
    }
    if (!supporting) add("/support/role", "must name a supporting role", Quote(s.support->role));
    if (begin < 0 || end < 0) {
      add("/contact_events", "a support grasp needs a support_begin and a support_end event");
    } else if (!(begin < end)) {
      add("/contact_events", "support_begin must come before support_end",
          std::to_string(begin) + " >= " + std::to_string(end));
    }
  }
  for (std::size_t i = 0; i < s.effects.size(); ++i) {
    for (std::size_t a = 0; a < s.effects[i].arguments.size(); ++a) {
      need_role(ChildPath("/effects", i) + "/arguments/" + std::to_string(a),
                s.effects[i].arguments[a]);
    }
  }
}

bool IsPhaseBoundary(const std::vector<Phase>& phases, int sample) {
  for (const Phase& p : phases) {
    if (p.first_sample == sample || p.last_sample == sample) return true;
  }
  return false;
}

void Prefix(std::vector<Problem>* problems, const std::string& prefix) {
  for (Problem& p : *problems) p.path = prefix + p.path;
}

template <class T>
T ThrowOrReturn(const std::filesystem::path& file, std::vector<Problem> problems, T value) {
  if (!problems.empty()) {
    for (Problem& p : problems) p.file = file.string();
    throw core::json::FileError(std::move(problems));
  }
  return value;
}

}  // namespace

const Role& SkillAsset::role(std::string_view name) const {
  for (const Role& r : roles) {
    if (r.name == name) return r;
  }
  throw Error("skill \"" + id + "\": no role \"" + std::string(name) + "\"");
}

double SkillAsset::ProgressOf(int sample) const {
  const double t0 = source_track.frames.at(transport_first_sample).t;
  const double t1 = source_track.frames.at(transport_last_sample).t;
  return (source_track.frames.at(sample).t - t0) / (t1 - t0);
}

std::vector<Problem> CheckProposal(const Proposal& p, const perception::ObjectTrack& track) {
  std::vector<Problem> problems;
  CheckStructure({p.roles, p.transport_first_sample, p.transport_last_sample, p.phases,
                  p.contact_events, p.effects, p.adaptation.start_anchor, p.adaptation.goal_anchor,
                  p.support, static_cast<int>(track.frames.size())},
                 &problems);
  const int lift = p.adaptation.lift_end_sample,
            interaction = p.adaptation.interaction_start_sample;
  if (!(lift < interaction)) {
    problems.push_back({"", "/adaptation/lift_end_sample",
                        "s_L must come before s_I: lift_end_sample must be less than "
                        "interaction_start_sample (" +
                            std::to_string(interaction) + ")",
                        std::to_string(lift)});
  }
  if (lift < p.transport_first_sample || interaction > p.transport_last_sample) {
    problems.push_back({"", "/adaptation",
                        "0 <= s_L < s_I <= 1: both must lie in the transport "
                        "interval",
                        ""});
  }
  if (!IsPhaseBoundary(p.phases, lift)) {
    problems.push_back(
        {"", "/adaptation/lift_end_sample", "must be a phase boundary", std::to_string(lift)});
  }
  if (!IsPhaseBoundary(p.phases, interaction)) {
    problems.push_back({"", "/adaptation/interaction_start_sample", "must be a phase boundary",
                        std::to_string(interaction)});
  }
  return problems;
}

std::vector<Problem> CheckSkillAsset(const SkillAsset& a) {
  std::vector<Problem> problems = perception::CheckTrack(a.source_track);
  Prefix(&problems, "/source_track");
  if (!problems.empty()) return problems;  // the rest refers to the track's samples
  const int n = static_cast<int>(a.source_track.frames.size());
  CheckStructure(
      {a.roles, a.transport_first_sample, a.transport_last_sample, a.phases, a.contact_events,
       a.effects, a.adaptation.start_anchor, a.adaptation.goal_anchor, a.support, n},
      &problems);
  auto add = [&](std::string path, std::string message, std::string value = {}) {
    problems.push_back({"", std::move(path), std::move(message), std::move(value)});
  };
  const double sL = a.adaptation.s_lift_end, sI = a.adaptation.s_interaction_start;
  if (!(sL < sI)) {
    add("/adaptation/s_lift_end",
        "0 <= s_L < s_I <= 1 does not hold (s_I = " + std::to_string(sI) + ")", std::to_string(sL));
  }
  // Assessments: one per phase, in order.
  if (a.assessments.size() != a.phases.size()) {
    add("/assessments", "needs one assessment per phase (" + std::to_string(a.phases.size()) +
                            "), has " + std::to_string(a.assessments.size()));
  } else {
    for (std::size_t i = 0; i < a.phases.size(); ++i) {
      if (a.assessments[i].phase != a.phases[i].name) {
        add(ChildPath("/assessments", i) + "/phase",
            "must assess phase " + Quote(a.phases[i].name) + " here",
            Quote(a.assessments[i].phase));
      }
    }
  }
  // Reference: s from 0 to 1, increasing; valid phases and source samples.
  for (std::size_t k = 0; k < a.reference.size(); ++k) {
    const ReferenceSample& r = a.reference[k];
    const std::string path = ChildPath("/reference", k);
    if (k > 0 && !(r.s > a.reference[k - 1].s))
      add(path + "/s", "s must increase", std::to_string(r.s));
    if (r.phase >= static_cast<int>(a.phases.size())) {
      add(path + "/phase", "no such phase", std::to_string(r.phase));
    }
    if (r.source_sample && *r.source_sample >= n) {
      add(path + "/source_sample", "outside the track", std::to_string(*r.source_sample));
    }
  }
  if (!a.reference.empty() && (a.reference.front().s != 0.0 || a.reference.back().s != 1.0)) {
    add("/reference", "must span s = 0 to s = 1 exactly");
  }
  // Acceptance must agree with the assessments.
  if (a.acceptance.status == AcceptanceStatus::kAccepted) {
    if (!a.acceptance.reasons.empty())
      add("/acceptance/reasons", "an accepted asset has no reasons");
    for (std::size_t i = 0; i < a.assessments.size(); ++i) {
      if (!a.assessments[i].passed) {
        add(ChildPath("/assessments", i) + "/passed",
            "an accepted asset needs every assessment passed");
      }
    }
  } else if (a.acceptance.reasons.empty()) {
    add("/acceptance/reasons", "a rejected asset must say why");
  }
  return problems;
}

Proposal ReadProposal(const core::json::Document& doc) {
  return core::json::ReadRoot<Proposal>(doc);
}

Proposal LoadProposal(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  Proposal p = ReadProposal(doc);
  doc.ThrowIfProblems();
  return p;
}

Proposal ParseProposal(std::string_view text, const std::string& label) {
  const auto doc = core::json::Document::Parse(text, label);
  Proposal p = ReadProposal(doc);
  doc.ThrowIfProblems();
  return p;
}

std::string ProposalToJson(const Proposal& proposal) {
  return core::json::ToJson(proposal).dump(2) + "\n";
}

void SaveProposal(const std::filesystem::path& file, const Proposal& proposal) {
  core::json::WriteFile(file, core::json::ToJson(proposal));
}

SkillAsset ReadSkillAsset(const core::json::Document& doc) {
  SkillAsset a = core::json::ReadRoot<SkillAsset>(doc);
  if (doc.ok()) {
    for (Problem& p : CheckSkillAsset(a)) doc.AddProblem(p.path, p.message, p.value);
  }
  return a;
}

SkillAsset LoadSkillAsset(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  SkillAsset a = ReadSkillAsset(doc);
  doc.ThrowIfProblems();
  return a;
}

SkillAsset LoadAcceptedSkillAsset(const std::filesystem::path& file) {
  SkillAsset a = LoadSkillAsset(file);
  if (!a.accepted()) {
    std::string reasons;
    for (const auto& r : a.acceptance.reasons) reasons += "\n  - " + r;
    throw Error(file.string() + ": skill \"" + a.id +
                "\" was rejected at preparation and cannot be invoked:" + reasons);
  }
  return a;
}

void SaveSkillAsset(const std::filesystem::path& file, const SkillAsset& asset) {
  std::vector<Problem> problems = CheckSkillAsset(asset);
  ThrowOrReturn(file, std::move(problems), 0);
  core::json::WriteFile(file, core::json::ToJson(asset));
}

std::string SkillAssetSchema() {
  return core::json::SchemaOf<SkillAsset>("SAKI skill asset (*.skill.json)").dump(2) + "\n";
}

std::string ProposalSchema() {
  return core::json::SchemaOf<Proposal>("SAKI skill proposal (*.proposal.json)").dump(2) + "\n";
}

}  // namespace saki::skill
