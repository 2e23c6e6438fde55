#include "assembly/assembly.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>

#include "assembly/assembly_json.h"
#include "core/error.h"

namespace saki::assembly {
namespace {

using core::json::ChildPath;
using core::json::Problem;
using skill::ArmChoice;
using skill::ContactEventKind;
using skill::RoleKind;

std::string PredicateName(skill::Predicate p) {
  for (const auto& [value, name] : core::json::EnumNames<skill::Predicate>::kNames) {
    if (value == p) return std::string(name);
  }
  return "?";
}

std::string Describe(const GoalPredicate& p) {
  std::string s = PredicateName(p.predicate) + "(";
  for (std::size_t i = 0; i < p.arguments.size(); ++i) s += (i ? ", " : "") + p.arguments[i];
  return s + ")";
}

std::string Join(const std::vector<std::string>& items, const std::string& sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

// "board_1.region_a" → ("board_1", "region_a").
std::pair<std::string, std::optional<std::string>> SplitRef(const std::string& ref) {
  const auto dot = ref.find('.');
  if (dot == std::string::npos) return {ref, std::nullopt};
  return {ref.substr(0, dot), ref.substr(dot + 1)};
}

// The arm the asset's events ask for on its manipulated object (any if they do not say).
ArmChoice PreferredArm(const skill::SkillAsset& a, const std::string& role) {
  for (const auto& e : a.contact_events) {
    if (e.kind == ContactEventKind::kAttach && e.role == role) return e.arm;
  }
  return ArmChoice::kAny;
}

// Contact events of the asset itself must make sense: the held object stays held through transport
// (attached at its start, released only at its end), support spans the other arm's release.
void CheckAssetEvents(const skill::SkillAsset& a, const std::string& manipulated,
                      const std::filesystem::path& file) {
  std::optional<int> attach, release, support_begin, support_end;
  for (const auto& e : a.contact_events) {
    if (e.role == manipulated && e.kind == ContactEventKind::kAttach) attach = e.sample;
    if (e.role == manipulated && e.kind == ContactEventKind::kRelease) release = e.sample;
    if (e.kind == ContactEventKind::kSupportBegin) support_begin = e.sample;
    if (e.kind == ContactEventKind::kSupportEnd) support_end = e.sample;
  }
  const std::string where = file.string() + ": skill \"" + a.id + "\": ";
  if (!attach || *attach > a.transport_first_sample) {
    throw Error(where + "the manipulated object is not attached when transport starts");
  }
  if (release && *release < a.transport_last_sample) {
    throw Error(where + "the manipulated object is released at sample " + std::to_string(*release) +
                ", before transport ends at " + std::to_string(a.transport_last_sample));
  }
  if (support_begin.has_value() != support_end.has_value() ||
      (support_begin && (*support_begin > *support_end ||
                         (release && (*release < *support_begin || *release > *support_end))))) {
    throw Error(where + "support must begin before and end after the other arm's release");
  }
  if (support_begin && a.ProgressOf(*support_begin) > a.adaptation.s_interaction_start + 1e-12) {
    throw Error(where +
                "support must be in place when the final interaction (insertion) begins: it begins "
                "at sample " +
                std::to_string(*support_begin) +
                ", after s_I = " + std::to_string(a.adaptation.s_interaction_start));
  }
}

struct Candidate {
  const AssetEntry* entry = nullptr;
  std::vector<Binding> bindings;
};

// Binds `asset` to predicate `p`, or says why it cannot.
std::optional<Candidate> Bind(const AssetEntry& entry, const GoalPredicate& p,
                              const scene::Scene& scene, std::string* why) {
  const skill::SkillAsset& a = entry.asset;
  if (!a.accepted()) {
    *why = "rejected at preparation";
    return std::nullopt;
  }
  const skill::Effect* effect = nullptr;
  for (const skill::Effect& e : a.effects) {
    if (e.predicate == p.predicate && e.arguments.size() == p.arguments.size()) effect = &e;
  }
  if (effect == nullptr) {
    *why = "declares no effect " + PredicateName(p.predicate) + " with " +
           std::to_string(p.arguments.size()) + " argument(s)";
    return std::nullopt;
  }
  Candidate c{&entry, {}};
  for (std::size_t i = 0; i < p.arguments.size(); ++i) {
    const auto [id, part] = SplitRef(p.arguments[i]);
    const scene::Entity& entity = scene.entity(id);  // missing: an error, not a skip
    const skill::Role& role = a.role(effect->arguments[i]);
    if (std::find(role.classes.begin(), role.classes.end(), entity.class_name) ==
        role.classes.end()) {
      *why = "role \"" + role.name + "\" binds to " + Join(role.classes, " or ") + ", \"" + id +
             "\" is a " + entity.class_name;
      return std::nullopt;
    }
    if (part) {
      if (!entity.geometry.surface) {
        throw Error("goal predicate \"" + p.id + "\": \"" + id + "\" has no surface with regions");
      }
      entity.geometry.surface->region(*part);  // throws naming the regions there are
    }
    c.bindings.push_back({role.name, id, part});
  }
  // Roles the effect does not name bind to the scene's single entity of an allowed class.
  for (const skill::Role& role : a.roles) {
    if (std::any_of(c.bindings.begin(), c.bindings.end(),
                    [&](const Binding& b) { return b.role == role.name; })) {
      continue;
    }
    std::vector<std::string> found;
    for (const std::string& cls : role.classes) {
      for (const scene::Entity* e : scene.OfClass(cls)) found.push_back(e->id);
    }
    if (found.empty()) {
      *why = "role \"" + role.name + "\" needs a " + Join(role.classes, " or ") +
             ", and the scene has none";
      return std::nullopt;
    }
    if (found.size() > 1) {
      throw Error("goal predicate \"" + p.id + "\" (" + Describe(p) + "): skill \"" + a.id +
                  "\" needs one " + Join(role.classes, " or ") + " for its role \"" + role.name +
                  "\", and the scene has " + std::to_string(found.size()) + " (" + Join(found) +
                  "); name the entity in the goal");
    }
    c.bindings.push_back({role.name, found[0], std::nullopt});
  }
  return c;
}

Eigen::Vector2d Where(const scene::Scene& scene, const std::string& id) {
  return scene.entity(id).estimate.pose.translation().head<2>();
}

}  // namespace

const Binding& Invocation::binding(const std::string& role) const {
  for (const Binding& b : bindings) {
    if (b.role == role) return b;
  }
  throw Error("invocation \"" + id + "\": role \"" + role + "\" is not bound");
}

std::vector<Problem> CheckGoal(const Goal& goal) {
  std::vector<Problem> problems;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < goal.predicates.size(); ++i) {
    if (!ids.insert(goal.predicates[i].id).second) {
      problems.push_back({"", ChildPath("/predicates", i) + "/id", "predicate id is not unique",
                          "\"" + goal.predicates[i].id + "\""});
    }
  }
  for (std::size_t i = 0; i < goal.dependencies.size(); ++i) {
    const Dependency& d = goal.dependencies[i];
    for (const auto& [key, value] : {std::pair{"before", d.before}, std::pair{"after", d.after}}) {
      if (!ids.contains(value)) {
        problems.push_back({"", ChildPath("/dependencies", i) + "/" + key,
                            "no predicate of this id", "\"" + value + "\""});
      }
    }
    if (d.before == d.after) {
      problems.push_back(
          {"", ChildPath("/dependencies", i), "a predicate cannot precede itself", ""});
    }
  }
  return problems;
}

Sequence Assemble(const scene::Scene& scene, const Goal& goal,
                  const std::vector<AssetEntry>& assets, const AssemblyOptions& options) {
  {
    std::vector<Problem> problems = CheckGoal(goal);
    if (!problems.empty()) {
      for (Problem& p : problems) p.file = "goal";
      throw core::json::FileError(std::move(problems));
    }
  }
  // Every entity the goal names must be in the scene.
  for (const GoalPredicate& p : goal.predicates) {
    for (const std::string& argument : p.arguments) {
      const std::string id = SplitRef(argument).first;
      if (!scene.has(id)) {
        try {
          scene.entity(id);
        } catch (const Error& e) {
          throw Error("goal predicate \"" + p.id + "\" (" + Describe(p) + "): " + e.what());
        }
      }
    }
  }
  std::string notes;
  // 1. An asset per predicate.
  std::map<std::string, Candidate> chosen;
  for (const GoalPredicate& p : goal.predicates) {
    std::vector<std::string> reasons;
    for (const AssetEntry& entry : assets) {
      std::string why;
      if (auto c = Bind(entry, p, scene, &why)) {
        chosen[p.id] = *c;
        if (!reasons.empty()) notes += p.id + ": skipped " + Join(reasons, "; ") + ". ";
        break;
      }
      reasons.push_back("\"" + entry.asset.id + "\" (" + entry.file.filename().string() +
                        "): " + why);
    }
    if (!chosen.contains(p.id)) {
      throw Error("goal predicate \"" + p.id + "\" (" + Describe(p) + ") cannot be achieved: " +
                  (reasons.empty() ? std::string("there are no skills") : Join(reasons, "; ")));
    }
  }
  // 2. Order: dependencies first, then the nearest ready predicate from where the robot is.
  std::map<std::string, std::set<std::string>> waiting;  // predicate → predicates it waits for
  for (const GoalPredicate& p : goal.predicates) waiting[p.id];
  for (const Dependency& d : goal.dependencies) waiting[d.after].insert(d.before);
  std::vector<const GoalPredicate*> order;
  Eigen::Vector2d here = options.start;
  std::set<std::string> done;
  while (order.size() < goal.predicates.size()) {
    const GoalPredicate* next = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const GoalPredicate& p : goal.predicates) {
      if (done.contains(p.id)) continue;
      const bool ready = std::all_of(waiting[p.id].begin(), waiting[p.id].end(),
                                     [&](const std::string& b) { return done.contains(b); });
      if (!ready) continue;
      const Candidate& c = chosen.at(p.id);
      const std::string start = c.bindings.empty() ? "" : [&] {
        const auto& anchor = c.entry->asset.adaptation.start_anchor;
        for (const Binding& b : c.bindings) {
          if (b.role == anchor) return b.entity;
        }
        return c.bindings[0].entity;
      }();
      const double d = (Where(scene, start) - here).norm();
      if (d < best - 1e-12 || (std::abs(d - best) <= 1e-12 && next && p.id < next->id)) {
        best = d;
        next = &p;
      }
    }
    if (next == nullptr) {
      std::vector<std::string> stuck;
      for (const GoalPredicate& p : goal.predicates) {
        if (!done.contains(p.id)) stuck.push_back(p.id);
      }
      throw Error("the goal's dependencies form a cycle among: " + Join(stuck));
    }
    order.push_back(next);
    done.insert(next->id);
    const Candidate& c = chosen.at(next->id);
    for (const Binding& b : c.bindings) {
      if (b.role == c.entry->asset.adaptation.goal_anchor) here = Where(scene, b.entity);
    }
  }
  // 3. Arms, terminal intents and compatibility across invocations.
  std::map<ArmChoice, std::string> holding;  // arm → entity held
  Sequence seq;
  seq.format = kSequenceFormat;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const GoalPredicate& p = *order[k];
    const Candidate& c = chosen.at(p.id);
    const skill::SkillAsset& a = c.entry->asset;
    std::string manipulated_role, supporting_role;
    for (const skill::Role& r : a.roles) {
      if (r.kind == RoleKind::kManipulated) manipulated_role = r.name;
      if (r.kind == RoleKind::kSupporting) supporting_role = r.name;
    }
    CheckAssetEvents(a, manipulated_role, c.entry->file);
    Invocation inv;
    inv.id = std::to_string(k + 1) + "-" + a.id;
    inv.predicate = p.id;
    inv.asset = a.id;
    inv.asset_file = c.entry->file.string();
    inv.bindings = c.bindings;
    const std::string object = inv.binding(manipulated_role).entity;
    // The arm: the one already holding the object, else the preferred free arm.
    std::optional<ArmChoice> arm;
    for (const auto& [which, held] : holding) {
      if (held == object) arm = which;
    }
    if (!arm) {
      const ArmChoice preferred = PreferredArm(a, manipulated_role);
      std::vector<ArmChoice> options_ = preferred == ArmChoice::kAny
                                            ? std::vector{ArmChoice::kLeft, ArmChoice::kRight}
                                            : std::vector{preferred};
      for (ArmChoice choice : options_) {
        if (!holding.contains(choice)) {
          arm = choice;
          break;
        }
      }
      if (!arm) {
        std::vector<std::string> held;
        for (const auto& [which, e] : holding)
          held.push_back(std::string(ArmName(which)) + " holds " + e);
        throw Error("invocation " + inv.id + " (" + Describe(p) + ") needs a free arm to grasp \"" +
                    object + "\", but " + Join(held, " and ") +
                    ": an arm must release before it grasps again");
      }
    }
    inv.arm = *arm;
    if (!supporting_role.empty()) {
      const ArmChoice other = *arm == ArmChoice::kLeft ? ArmChoice::kRight : ArmChoice::kLeft;
      if (holding.contains(other)) {
        throw Error("invocation " + inv.id + " needs the " + ArmName(other) +
                    " arm free to support, but it holds " + holding.at(other));
      }
      inv.supporting_arm = other;
    }
    inv.terminal_gripper = p.terminal_gripper.value_or(a.terminal_gripper);
    if (inv.terminal_gripper == skill::GripperIntent::kHold) {
      holding[*arm] = object;
    } else {
      holding.erase(*arm);
    }
    seq.invocations.push_back(inv);
  }
  std::vector<std::string> ids;
  for (const auto* p : order) ids.push_back(p->id);
  seq.notes = notes + "order: " + Join(ids, ", ") + " (dependencies, then nearest first)";
  return seq;
}

std::vector<AssetEntry> LoadSkillDirectory(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir))
    throw Error(dir.string() + ": not a directory of skills");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().ends_with(".skill.json")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<AssetEntry> out;
  for (const auto& f : files) out.push_back({f, skill::LoadSkillAsset(f)});
  if (out.empty()) throw Error(dir.string() + ": no *.skill.json files");
  return out;
}

Goal ReadGoal(const core::json::Document& doc) {
  Goal g = core::json::ReadRoot<Goal>(doc);
  if (doc.ok()) {
    for (Problem& p : CheckGoal(g)) doc.AddProblem(p.path, p.message, p.value);
  }
  return g;
}

Goal LoadGoal(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  Goal g = ReadGoal(doc);
  doc.ThrowIfProblems();
  return g;
}

void SaveGoal(const std::filesystem::path& file, const Goal& goal) {
  core::json::WriteFile(file, core::json::ToJson(goal));
}

Sequence ReadSequence(const core::json::Document& doc) {
  return core::json::ReadRoot<Sequence>(doc);
}

Sequence LoadSequence(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  Sequence s = ReadSequence(doc);
  doc.ThrowIfProblems();
  return s;
}

void SaveSequence(const std::filesystem::path& file, const Sequence& sequence) {
  core::json::WriteFile(file, core::json::ToJson(sequence));
}

std::string GoalSchema() {
  return core::json::SchemaOf<Goal>("SAKI goal (*.goal.json)").dump(2) + "\n";
}
std::string SequenceSchema() {
  return core::json::SchemaOf<Sequence>("SAKI skill sequence (*.sequence.json)").dump(2) + "\n";
}

}  // namespace saki::assembly
