#include "skill/object_model.h"

#include <set>

#include "core/error.h"
#include "skill/object_model_json.h"

namespace saki::skill {

using core::json::ChildPath;
using core::json::Problem;

const Grasp& ObjectModel::grasp(const std::string& name) const {
  for (const Grasp& g : grasps) {
    if (g.name == name) return g;
  }
  throw Error("object model \"" + class_name + "\": no grasp \"" + name + "\"");
}

const ContactFace& ObjectModel::contact(const std::string& name) const {
  for (const ContactFace& c : contacts) {
    if (c.name == name) return c;
  }
  throw Error("object model \"" + class_name + "\": no contact face \"" + name + "\"");
}

double ObjectModel::half_height() const {
  switch (shape) {
    case ShapeKind::kCylinder:
      return 0.5 * size[1];
    case ShapeKind::kBox:
      return 0.5 * size[2];
    case ShapeKind::kSphere:
      return size[0];
  }
  return 0;
}

std::vector<Problem> CheckObjectModel(const ObjectModel& model) {
  std::vector<Problem> problems;
  const int expected = model.shape == ShapeKind::kCylinder ? 2
                       : model.shape == ShapeKind::kBox    ? 3
                                                           : 1;
  if (model.size.size() != expected) {
    problems.push_back({"", "/size",
                        "this shape needs " + std::to_string(expected) + " size values, has " +
                            std::to_string(model.size.size()),
                        ""});
  }
  if (model.hollow) {
    if (model.shape != ShapeKind::kCylinder) {
      problems.push_back({"", "/hollow", "only a cylinder can be hollow", ""});
    } else if (model.size.size() == 2 && !(model.hollow->inner_radius < model.size[0])) {
      problems.push_back({"", "/hollow/inner_radius", "must be smaller than the radius",
                          std::to_string(model.hollow->inner_radius)});
    } else if (model.size.size() == 2 && !(model.hollow->bottom_thickness < model.size[1])) {
      problems.push_back({"", "/hollow/bottom_thickness", "must be smaller than the height",
                          std::to_string(model.hollow->bottom_thickness)});
    }
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < model.grasps.size(); ++i) {
    if (!names.insert(model.grasps[i].name).second) {
      problems.push_back({"", ChildPath("/grasps", i) + "/name", "grasp name is not unique",
                          "\"" + model.grasps[i].name + "\""});
    }
  }
  names.clear();
  for (std::size_t i = 0; i < model.contacts.size(); ++i) {
    if (!names.insert(model.contacts[i].name).second) {
      problems.push_back({"", ChildPath("/contacts", i) + "/name", "contact name is not unique",
                          "\"" + model.contacts[i].name + "\""});
    }
  }
  return problems;
}

ObjectModel ReadObjectModel(const core::json::Document& doc) {
  ObjectModel model = core::json::ReadRoot<ObjectModel>(doc);
  if (doc.ok()) {
    for (Problem& p : CheckObjectModel(model)) doc.AddProblem(p.path, p.message, p.value);
  }
  return model;
}

ObjectModel LoadObjectModel(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  ObjectModel model = ReadObjectModel(doc);
  doc.ThrowIfProblems();
  return model;
}

void SaveObjectModel(const std::filesystem::path& file, const ObjectModel& model) {
  std::vector<Problem> problems = CheckObjectModel(model);
  if (!problems.empty()) {
    for (Problem& p : problems) p.file = file.string();
    throw core::json::FileError(std::move(problems));
  }
  core::json::WriteFile(file, core::json::ToJson(model));
}

std::map<std::string, ObjectModel> LoadObjectModels(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) {
    throw Error(dir.string() + ": not a directory of object models");
  }
  std::map<std::string, ObjectModel> models;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 12 && name.ends_with(".object.json")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    ObjectModel model = LoadObjectModel(file);
    const std::string cls = model.class_name;
    if (!models.emplace(cls, std::move(model)).second) {
      throw Error(file.string() + ": object class \"" + cls + "\" is defined twice in " +
                  dir.string());
    }
  }
  if (models.empty()) throw Error(dir.string() + ": no *.object.json files");
  return models;
}

std::string ObjectModelSchema() {
  return core::json::SchemaOf<ObjectModel>("SAKI object model (*.object.json)").dump(2) + "\n";
}

}  // namespace saki::skill
