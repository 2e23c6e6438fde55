#include "grounding/targets.h"

#include <cmath>

#include "assembly/assembly_json.h"
#include "core/json_codec.h"
#include "skill/asset_json.h"

namespace saki::core::json {

template <>
struct EnumNames<grounding::Constrained> {
  static constexpr std::array<std::pair<grounding::Constrained, std::string_view>, 3> kNames{
      {{grounding::Constrained::kNone, "none"},
       {grounding::Constrained::kAxis, "axis"},
       {grounding::Constrained::kFull, "full"}}};
};
template <>
struct EnumNames<grounding::TargetKind> {
  static constexpr std::array<std::pair<grounding::TargetKind, std::string_view>, 3> kNames{
      {{grounding::TargetKind::kRigidTransport, "rigid_transport"},
       {grounding::TargetKind::kWiping, "wiping"},
       {grounding::TargetKind::kArticulated, "articulated"}}};
};

constexpr Vector3 kUnitVector{.unit = true};

template <>
struct Fields<grounding::ArmTarget> {
  static constexpr const char* kName = "ArmTarget";
  static constexpr const char* kDoc = "The TCP target of one arm.";
  static void Describe(FieldTable<grounding::ArmTarget>& f) {
    using A = grounding::ArmTarget;
    f.Add("arm", &A::arm, "left or right");
    f.Add("position", &A::position, "[m] TCP origin, world");
    f.Add("constrained", &A::constrained, "orientation components constrained: none, axis, full");
    f.Add("orientation", &A::orientation, "R_WE when full, else null");
    f.Add("axis_in_tcp", &A::axis_in_tcp, "TCP-frame direction to align (axis), else null",
          Nullable<Vector3>{.value = kUnitVector});
    f.Add("axis_world", &A::axis_world, "world direction to align it with (axis), else null",
          Nullable<Vector3>{.value = kUnitVector});
    f.Add("gripper_closed", &A::gripper_closed, "gripper closed at this sample");
  }
};

template <>
struct Fields<grounding::TargetSample> {
  static constexpr const char* kName = "TargetSample";
  static constexpr const char* kDoc = "One sample of an invocation's targets.";
  static void Describe(FieldTable<grounding::TargetSample>& f) {
    using S = grounding::TargetSample;
    f.Add("s", &S::s, "progress in [0, 1]", Number{.min = 0, .max = 1});
    f.Add("t_source", &S::t_source, "[s] demonstration time of its reference sample");
    f.Add("phase", &S::phase, "phase index", Integer{.min = 0});
    f.Add("position", &S::position, "[m] object frame origin, world");
    f.Add("constrained", &S::constrained, "orientation components constrained: none, axis, full");
    f.Add("axis", &S::axis, "world direction of the object axis (axis, full), else null",
          Nullable<Vector3>{.value = kUnitVector});
    f.Add("orientation", &S::orientation, "R_WO when full, else null");
    f.Add("tcp", &S::tcp, "TCP targets per arm");
  }
};

template <>
struct Fields<grounding::ScheduleEvent> {
  static constexpr const char* kName = "ScheduleEvent";
  static constexpr const char* kDoc = "A contact event at a progress.";
  static void Describe(FieldTable<grounding::ScheduleEvent>& f) {
    f.Add("kind", &grounding::ScheduleEvent::kind, "attach, release, support_begin, support_end");
    f.Add("role", &grounding::ScheduleEvent::role, "role concerned");
    f.Add("arm", &grounding::ScheduleEvent::arm, "arm");
    f.Add("s", &grounding::ScheduleEvent::s, "progress", Number{.min = 0, .max = 1});
  }
};

template <>
struct Fields<grounding::PhaseMark> {
  static constexpr const char* kName = "PhaseMark";
  static constexpr const char* kDoc = "Where a phase lies on the progress axis.";
  static void Describe(FieldTable<grounding::PhaseMark>& f) {
    f.Add("name", &grounding::PhaseMark::name, "phase name");
    f.Add("s_begin", &grounding::PhaseMark::s_begin, "", Number{.min = 0, .max = 1});
    f.Add("s_end", &grounding::PhaseMark::s_end, "", Number{.min = 0, .max = 1});
    f.Add("rule", &grounding::PhaseMark::rule, "protected or adjustable");
  }
};

template <>
struct Fields<grounding::Anchors> {
  static constexpr const char* kName = "Anchors";
  static constexpr const char* kDoc = "Start and release anchors.";
  static void Describe(FieldTable<grounding::Anchors>& f) {
    f.Add("a", &grounding::Anchors::a, "[m] p*(0), the manipulated object now");
    f.Add("g", &grounding::Anchors::g, "[m] p*(1), the release anchor");
  }
};

template <>
struct Fields<std::pair<std::string, int>> {
  static constexpr const char* kName = "Revision";
  static constexpr const char* kDoc = "An entity and the revision of its estimate.";
  static void Describe(FieldTable<std::pair<std::string, int>>& f) {
    f.Add("entity", &std::pair<std::string, int>::first, "entity id");
    f.Add("revision", &std::pair<std::string, int>::second, "estimate revision", Integer{.min = 0});
  }
};

template <>
struct Fields<grounding::InvocationTargets> {
  static constexpr const char* kName = "InvocationTargets";
  static constexpr const char* kDoc = "The targets of one invocation.";
  static void Describe(FieldTable<grounding::InvocationTargets>& f) {
    using I = grounding::InvocationTargets;
    f.Add("invocation", &I::invocation, "invocation id");
    f.Add("asset", &I::asset, "skill asset id");
    f.Add("kind", &I::kind, "rigid_transport, wiping or articulated");
    f.Add("bindings", &I::bindings, "role bindings");
    f.Add("arm", &I::arm, "manipulating arm");
    f.Add("supporting_arm", &I::supporting_arm, "supporting arm, or null");
    f.Add("anchors", &I::anchors, "start and release anchors");
    f.Add("s_lift_end", &I::s_lift_end, "s_L", Number{.min = 0, .max = 1});
    f.Add("s_interaction_start", &I::s_interaction_start, "s_I", Number{.min = 0, .max = 1});
    f.Add("grasp_approach", &I::grasp_approach, "world approach direction of the TCP at s = 0",
          kUnitVector);
    f.Add("grasp_object_to_end_effector", &I::grasp_X_OE,
          "the prepared attachment: TCP pose in the object frame");
    f.Add("object_axis", &I::object_axis, "object-frame axis that axis targets refer to",
          kUnitVector);
    f.Add("phases", &I::phases, "phases on the progress axis");
    f.Add("samples", &I::samples, "targets from s = 0 to s = 1", Array<Object>{.min_items = 2});
    f.Add("schedule", &I::schedule, "contact schedule");
    f.Add("terminal_gripper", &I::terminal_gripper, "release or hold at the end");
    f.Add("consumed", &I::consumed, "scene estimates (entity, revision) compiled from");
    f.Add("horizontal_correction_only", &I::horizontal_correction_only,
          "online corrections shift only horizontally");
    f.Add("set_down", &I::set_down,
          "the release sets the object down beside its reference (the gripper backs off along "
          "its approach before lifting)");
  }
};

template <>
struct Fields<grounding::Targets> {
  static constexpr const char* kName = "Targets";
  static constexpr const char* kDoc = "Grounded targets of a sequence.";
  static void Describe(FieldTable<grounding::Targets>& f) {
    f.Add("format", &grounding::Targets::format, "format and version",
          Constant{grounding::kTargetsFormat});
    f.Add("invocations", &grounding::Targets::invocations, "per invocation, in order",
          Array<Object>{.min_items = 1});
  }
};

}  // namespace saki::core::json

namespace saki::grounding {

using core::json::ChildPath;
using core::json::Problem;

std::vector<Problem> CheckTargets(const Targets& targets) {
  std::vector<Problem> problems;
  for (std::size_t i = 0; i < targets.invocations.size(); ++i) {
    const InvocationTargets& inv = targets.invocations[i];
    const std::string path = ChildPath("/invocations", i);
    const auto& s = inv.samples;
    if (s.empty() || s.front().s != 0.0 || s.back().s != 1.0) {
      problems.push_back({"", path + "/samples", "samples must span s = 0 to s = 1 exactly", ""});
    }
    for (std::size_t k = 1; k < s.size(); ++k) {
      if (!(s[k].s > s[k - 1].s)) {
        problems.push_back({"", path + "/samples/" + std::to_string(k) + "/s", "s must increase",
                            std::to_string(s[k].s)});
      }
    }
    if (!(inv.s_lift_end < inv.s_interaction_start)) {
      problems.push_back({"", path + "/s_lift_end", "s_L must be less than s_I", ""});
    }
  }
  return problems;
}

Targets ReadTargets(const core::json::Document& doc) {
  Targets t = core::json::ReadRoot<Targets>(doc);
  if (doc.ok()) {
    for (Problem& p : CheckTargets(t)) doc.AddProblem(p.path, p.message, p.value);
  }
  return t;
}

Targets LoadTargets(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  Targets t = ReadTargets(doc);
  doc.ThrowIfProblems();
  return t;
}

void SaveTargets(const std::filesystem::path& file, const Targets& targets) {
  std::vector<Problem> problems = CheckTargets(targets);
  if (!problems.empty()) {
    for (Problem& p : problems) p.file = file.string();
    throw core::json::FileError(std::move(problems));
  }
  core::json::WriteFile(file, core::json::ToJson(targets));
}

std::string TargetsSchema() {
  return core::json::SchemaOf<Targets>("SAKI grounded targets (*.targets.json)").dump(2) + "\n";
}

}  // namespace saki::grounding
