#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/json.h"
#include "core/se3.h"

namespace saki::skill {

enum class ShapeKind { kCylinder, kBox, kSphere };

/// A prepared grasp: where the end effector (the TCP frame) sits on the object.
struct Grasp {
  std::string name;  ///< "side", "top", ...
  core::SE3 X_OE;    ///< TCP pose in the object frame (the attachment transform ᴼT_E)
  Eigen::Vector3d approach = Eigen::Vector3d::UnitX();  ///< object-frame direction the TCP moves in
};

/// A tool-to-contact transform: a contact face of the object (the eraser's felt face).
struct ContactFace {
  std::string name;
  core::SE3 X_OC;  ///< contact frame in the object frame; z is the face's outward normal
};

/// Geometry and contact model of an object class (`assets/objects/<class>.object.json`): inputs to
/// preparation, as in the paper ("compatible geometry and contact models are preparation inputs").
/// The object frame has its origin at the centre of the shape; a cylinder's axis is z.
/// A cylinder that is a tube (a roll of tape) or an open-topped vessel (a cup): its wall's inner
/// radius and, for a vessel, its bottom's thickness (0: open at both ends).
struct Hollow {
  double inner_radius = 0;      ///< [m]
  double bottom_thickness = 0;  ///< [m]
};

struct ObjectModel {
  std::string format;      ///< "saki.object.v1"
  std::string class_name;  ///< "can", "tape", "eraser", "cup"
  ShapeKind shape = ShapeKind::kBox;
  Eigen::VectorXd size;  ///< cylinder [radius, height], box [x, y, z] extents, sphere [radius]
  std::optional<Eigen::Vector3d> symmetry_axis;  ///< object-frame axis of rotational symmetry
  std::optional<Hollow> hollow;                  ///< cylinders only: null for a solid one
  double mass = 0;                               ///< [kg]
  std::vector<Grasp> grasps;
  std::vector<ContactFace> contacts;

  const Grasp& grasp(const std::string& name) const;          ///< throws if absent
  const ContactFace& contact(const std::string& name) const;  ///< throws if absent
  /// Half the object's extent along world z when upright (for heights above a support).
  double half_height() const;
};

inline constexpr const char* kObjectFormat = "saki.object.v1";

std::vector<core::json::Problem> CheckObjectModel(const ObjectModel& model);
ObjectModel ReadObjectModel(const core::json::Document& doc);
ObjectModel LoadObjectModel(const std::filesystem::path& file);
void SaveObjectModel(const std::filesystem::path& file, const ObjectModel& model);
/// Every `*.object.json` in `dir`, by class; throws on a problem in any of them or a repeated
/// class.
std::map<std::string, ObjectModel> LoadObjectModels(const std::filesystem::path& dir);
std::string ObjectModelSchema();

}  // namespace saki::skill
