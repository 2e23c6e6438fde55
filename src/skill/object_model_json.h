#pragma once

// Field tables of the object-model format. Include only from .cc files.
#include "core/json_codec.h"
#include "skill/object_model.h"

namespace saki::core::json {

template <>
struct EnumNames<skill::ShapeKind> {
  static constexpr std::array<std::pair<skill::ShapeKind, std::string_view>, 3> kNames{
      {{skill::ShapeKind::kCylinder, "cylinder"},
       {skill::ShapeKind::kBox, "box"},
       {skill::ShapeKind::kSphere, "sphere"}}};
};

template <>
struct Fields<skill::Grasp> {
  static constexpr const char* kName = "Grasp";
  static constexpr const char* kDoc = "A prepared grasp: the TCP pose on the object.";
  static void Describe(FieldTable<skill::Grasp>& f) {
    f.Add("name", &skill::Grasp::name, "grasp name");
    f.Add("object_to_end_effector", &skill::Grasp::X_OE,
          "TCP pose in the object frame (the attachment transform)");
    f.Add("approach", &skill::Grasp::approach, "object-frame direction the TCP approaches along",
          Vector3{.unit = true});
  }
};

template <>
struct Fields<skill::ContactFace> {
  static constexpr const char* kName = "ContactFace";
  static constexpr const char* kDoc = "A contact face: its frame in the object frame, z outward.";
  static void Describe(FieldTable<skill::ContactFace>& f) {
    f.Add("name", &skill::ContactFace::name, "face name");
    f.Add("object_to_contact", &skill::ContactFace::X_OC,
          "contact frame in the object frame; z is the outward normal");
  }
};

template <>
struct Fields<skill::Hollow> {
  static constexpr const char* kName = "Hollow";
  static constexpr const char* kDoc = "A tube or open-topped vessel: its wall and bottom.";
  static void Describe(FieldTable<skill::Hollow>& f) {
    f.Add("inner_radius", &skill::Hollow::inner_radius, "[m] inner radius of the wall",
          Number{.min = 0, .min_exclusive = true});
    f.Add("bottom_thickness", &skill::Hollow::bottom_thickness,
          "[m] thickness of the bottom; 0 for a tube open at both ends", Number{.min = 0});
  }
};

template <>
struct Fields<skill::ObjectModel> {
  static constexpr const char* kName = "ObjectModel";
  static constexpr const char* kDoc =
      "Geometry, grasps and contact faces of an object class (a preparation input).";
  static void Describe(FieldTable<skill::ObjectModel>& f) {
    using M = skill::ObjectModel;
    f.Add("format", &M::format, "format and version", Constant{skill::kObjectFormat});
    f.Add("class", &M::class_name, "object class");
    f.Add("shape", &M::shape, "primitive shape; the object frame is at its centre");
    f.Add("size", &M::size,
          "[m] cylinder [radius, height] (axis z), box [x, y, z] extents, sphere [radius]",
          NumberList{.each = {.min = 0, .min_exclusive = true}, .min_items = 1, .max_items = 3});
    f.Add("symmetry_axis", &M::symmetry_axis, "object-frame axis of rotational symmetry, or null",
          Nullable<Vector3>{.value = {.unit = true}});
    f.Add("hollow", &M::hollow, "cylinders: a tube or open vessel (wall, bottom); null if solid",
          Nullable<Object>{});
    f.Add("mass", &M::mass, "[kg]", Number{.min = 0, .min_exclusive = true});
    f.Add("grasps", &M::grasps, "prepared grasps", Array<Object>{.min_items = 1});
    f.Add("contacts", &M::contacts, "contact faces (tools), possibly none");
  }
};

}  // namespace saki::core::json
