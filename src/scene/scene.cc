#include "scene/scene.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <set>

#include "core/error.h"
#include "core/json_codec.h"

namespace saki::scene {
struct SceneFile {
  std::string format;
  std::vector<Entity> entities;
};
}  // namespace saki::scene

namespace saki::core::json {

/// A 6×6 covariance as 36 numbers, row-major.
struct Covariance6 {};

template <>
struct Codec<scene::Matrix6d, Covariance6> {
  static void Read(const Node& n, const Covariance6&, scene::Matrix6d* v) {
    const Eigen::VectorXd x = n.Vector(36);
    for (int i = 0; i < 36; ++i) (*v)(i / 6, i % 6) = x[i];
  }
  static Json Write(const scene::Matrix6d& v, const Covariance6&) {
    Json a = Json::array();
    for (int i = 0; i < 36; ++i) a.push_back(v(i / 6, i % 6));
    return a;
  }
  static Json Schema(const Covariance6&, SchemaBuilder&) {
    return Json{{"type", "array"},
                {"description", "6x6 covariance, row-major, of [x, y, z, rx, ry, rz]"},
                {"items", Json{{"type", "number"}}},
                {"minItems", 36},
                {"maxItems", 36}};
  }
};

template <>
struct EnumNames<scene::Shape> {
  static constexpr std::array<std::pair<scene::Shape, std::string_view>, 3> kNames{
      {{scene::Shape::kBox, "box"},
       {scene::Shape::kCylinder, "cylinder"},
       {scene::Shape::kSphere, "sphere"}}};
};

constexpr Vector3 kUnit{.unit = true};
constexpr NumberList kPositiveSize{
    .each = {.min = 0, .min_exclusive = true}, .min_items = 1, .max_items = 3};

template <>
struct Fields<scene::Opening> {
  static constexpr const char* kName = "Opening";
  static constexpr const char* kDoc = "A container's opening.";
  static void Describe(FieldTable<scene::Opening>& f) {
    f.Add("pose", &scene::Opening::X_EO, "opening frame in the entity frame (z out of it)");
    f.Add("size", &scene::Opening::size, "[m] extents along the opening frame's x and y",
          NumberList{.each = {.min = 0, .min_exclusive = true}, .min_items = 2, .max_items = 2});
  }
};

template <>
struct Codec<Eigen::Vector2d, NumberList> {
  static void Read(const Node& n, const NumberList& r, Eigen::Vector2d* v) {
    Eigen::VectorXd x;
    Codec<Eigen::VectorXd, NumberList>::Read(n, r, &x);
    if (x.size() == 2) *v = x;
  }
  static Json Write(const Eigen::Vector2d& v, const NumberList&) { return Json{v.x(), v.y()}; }
  static Json Schema(const NumberList& r, SchemaBuilder& b) {
    return Codec<Eigen::VectorXd, NumberList>::Schema(r, b);
  }
};

template <>
struct Fields<scene::Region> {
  static constexpr const char* kName = "Region";
  static constexpr const char* kDoc = "A named region of a surface.";
  static void Describe(FieldTable<scene::Region>& f) {
    f.Add("name", &scene::Region::name, "region name, e.g. region_a");
    f.Add("center", &scene::Region::center, "[m] centre in the surface frame (x, y)",
          NumberList{.min_items = 2, .max_items = 2});
    f.Add("size", &scene::Region::size, "[m] extents along the surface frame's x and y",
          NumberList{.each = {.min = 0, .min_exclusive = true}, .min_items = 2, .max_items = 2});
  }
};

template <>
struct Fields<scene::Surface> {
  static constexpr const char* kName = "Surface";
  static constexpr const char* kDoc = "A board's working surface.";
  static void Describe(FieldTable<scene::Surface>& f) {
    f.Add("pose", &scene::Surface::X_ES, "surface frame in the entity frame (z outward normal)");
    f.Add("size", &scene::Surface::size, "[m] extents along the surface frame's x and y",
          NumberList{.each = {.min = 0, .min_exclusive = true}, .min_items = 2, .max_items = 2});
    f.Add("regions", &scene::Surface::regions, "marked regions");
  }
};

template <>
struct Fields<scene::Hinge> {
  static constexpr const char* kName = "Hinge";
  static constexpr const char* kDoc = "A revolute joint, in the entity frame.";
  static void Describe(FieldTable<scene::Hinge>& f) {
    f.Add("point", &scene::Hinge::point, "[m] a point on the axis");
    f.Add("axis", &scene::Hinge::axis, "unit axis; opening turns positively about it", kUnit);
    f.Add("open_angle", &scene::Hinge::open_angle, "[rad] fully open",
          Number{.min = -6.3, .max = 6.3});
  }
};

template <>
struct Fields<scene::Handle> {
  static constexpr const char* kName = "Handle";
  static constexpr const char* kDoc = "A handle and the hinge it turns about.";
  static void Describe(FieldTable<scene::Handle>& f) {
    f.Add("pose", &scene::Handle::X_EH, "handle frame in the entity frame");
    f.Add("hinge", &scene::Handle::hinge, "the hinge");
  }
};

template <>
struct Fields<scene::Geometry> {
  static constexpr const char* kName = "Geometry";
  static constexpr const char* kDoc = "Primitive shape and the frames skills need.";
  static void Describe(FieldTable<scene::Geometry>& f) {
    using G = scene::Geometry;
    f.Add("shape", &G::shape, "box, cylinder or sphere, centred on the entity frame");
    f.Add("size", &G::size, "[m] box [x, y, z] extents, cylinder [radius, height], sphere [radius]",
          kPositiveSize);
    f.Add("opening", &G::opening, "a container's opening, or null");
    f.Add("surface", &G::surface, "a board's surface, or null");
    f.Add("handle", &G::handle, "a door's handle and hinge, or null");
    f.Add("lid_hinge", &G::lid_hinge, "a lid's hinge, or null");
  }
};

template <>
struct Fields<scene::ObservationRecord> {
  static constexpr const char* kName = "ObservationRecord";
  static constexpr const char* kDoc = "An observation and what the estimator did with it.";
  static void Describe(FieldTable<scene::ObservationRecord>& f) {
    using O = scene::ObservationRecord;
    f.Add("time", &O::time, "[s]");
    f.Add("source", &O::source, "where it came from (camera name, initial)");
    f.Add("pose", &O::pose, "observed X_WE");
    f.Add("accepted", &O::accepted, "whether it changed the estimate");
    f.Add("note", &O::note, "why, when not accepted", Text{.allow_empty = true});
  }
};

template <>
struct Fields<scene::Estimate> {
  static constexpr const char* kName = "Estimate";
  static constexpr const char* kDoc = "The pose estimate of an entity.";
  static void Describe(FieldTable<scene::Estimate>& f) {
    f.Add("pose", &scene::Estimate::pose, "X_WE, the entity frame in the world");
    f.Add("covariance", &scene::Estimate::covariance, "of [x, y, z, rx, ry, rz]", Covariance6{});
    f.Add("revision", &scene::Estimate::revision, "changes whenever the estimate does",
          Integer{.min = 0});
    f.Add("observations", &scene::Estimate::observations, "the observations behind it");
  }
};

template <>
struct Fields<scene::Entity> {
  static constexpr const char* kName = "Entity";
  static constexpr const char* kDoc = "A scene entity.";
  static void Describe(FieldTable<scene::Entity>& f) {
    f.Add("id", &scene::Entity::id, "unique id");
    f.Add("class", &scene::Entity::class_name, "entity class");
    f.Add("geometry", &scene::Entity::geometry, "shape and frames");
    f.Add("estimate", &scene::Entity::estimate, "pose estimate");
  }
};

template <>
struct Fields<scene::SceneFile> {
  static constexpr const char* kName = "Scene";
  static constexpr const char* kDoc = "Everything later stages know about the world.";
  static void Describe(FieldTable<scene::SceneFile>& f) {
    f.Add("format", &scene::SceneFile::format, "format and version", Constant{scene::kSceneFormat});
    f.Add("entities", &scene::SceneFile::entities, "the entities");
  }
};

}  // namespace saki::core::json

namespace saki::scene {

using core::json::ChildPath;
using core::json::Problem;

const Region& Surface::region(std::string_view name) const {
  for (const Region& r : regions) {
    if (r.name == name) return r;
  }
  std::string known;
  for (const Region& r : regions) known += (known.empty() ? "" : ", ") + r.name;
  throw Error("no region \"" + std::string(name) +
              "\" on this surface (regions: " + (known.empty() ? "none" : known) + ")");
}

core::SE3 Entity::OpeningPose() const {
  SAKI_THROW_UNLESS(geometry.opening.has_value(), "entity \"" + id + "\" has no opening");
  return estimate.pose * geometry.opening->X_EO;
}

core::SE3 Entity::SurfacePose() const {
  SAKI_THROW_UNLESS(geometry.surface.has_value(), "entity \"" + id + "\" has no surface");
  return estimate.pose * geometry.surface->X_ES;
}

Scene::Scene(std::vector<Entity> entities) : entities_(std::move(entities)) {}

bool Scene::has(std::string_view id) const {
  return std::any_of(entities_.begin(), entities_.end(),
                     [&](const Entity& e) { return e.id == id; });
}

const Entity& Scene::entity(std::string_view id) const {
  for (const Entity& e : entities_) {
    if (e.id == id) return e;
  }
  std::string known;
  for (const Entity& e : entities_) known += (known.empty() ? "" : ", ") + e.id;
  throw Error("the scene has no entity \"" + std::string(id) +
              "\" (entities: " + (known.empty() ? "none" : known) + ")");
}

Entity& Scene::Mutable(std::string_view id) {
  return const_cast<Entity&>(static_cast<const Scene&>(*this).entity(id));
}

std::vector<const Entity*> Scene::OfClass(std::string_view class_name) const {
  std::vector<const Entity*> out;
  for (const Entity& e : entities_) {
    if (e.class_name == class_name) out.push_back(&e);
  }
  return out;
}

void Scene::Add(Entity entity) {
  SAKI_THROW_UNLESS(!has(entity.id), "Scene::Add: an entity \"" + entity.id + "\" exists already");
  entities_.push_back(std::move(entity));
}

void Scene::Update(std::string_view id, const core::SE3& pose, const Matrix6d& covariance,
                   ObservationRecord record) {
  SAKI_THROW_UNLESS(
      pose.translation().allFinite() && covariance.allFinite(),
      "Scene::Update: \"" + std::string(id) + "\": pose and covariance must be finite");
  Entity& e = Mutable(id);
  e.estimate.pose = pose;
  e.estimate.covariance = covariance;
  ++e.estimate.revision;
  record.accepted = true;
  e.estimate.observations.push_back(std::move(record));
}

void Scene::Record(std::string_view id, ObservationRecord record) {
  record.accepted = false;
  Mutable(id).estimate.observations.push_back(std::move(record));
}

std::vector<std::pair<std::string, int>> Scene::Revisions() const {
  std::vector<std::pair<std::string, int>> out;
  for (const Entity& e : entities_) out.emplace_back(e.id, e.estimate.revision);
  return out;
}

std::vector<Problem> CheckScene(const Scene& scene) {
  std::vector<Problem> problems;
  auto add = [&](std::string path, std::string message, std::string value = {}) {
    problems.push_back({"", std::move(path), std::move(message), std::move(value)});
  };
  std::set<std::string> ids;
  for (std::size_t i = 0; i < scene.entities().size(); ++i) {
    const Entity& e = scene.entities()[i];
    const std::string path = ChildPath("/entities", i);
    if (!ids.insert(e.id).second) add(path + "/id", "entity id is not unique", "\"" + e.id + "\"");
    const int expected = e.geometry.shape == Shape::kBox        ? 3
                         : e.geometry.shape == Shape::kCylinder ? 2
                                                                : 1;
    if (e.geometry.size.size() != expected) {
      add(path + "/geometry/size", "this shape needs " + std::to_string(expected) +
                                       " size values, has " +
                                       std::to_string(e.geometry.size.size()));
    }
    const Matrix6d& c = e.estimate.covariance;
    if ((c - c.transpose()).cwiseAbs().maxCoeff() >
        1e-12 * std::max(1.0, c.cwiseAbs().maxCoeff())) {
      add(path + "/estimate/covariance", "covariance must be symmetric");
    }
    if ((c.diagonal().array() < 0).any()) {
      add(path + "/estimate/covariance", "covariance diagonal must be non-negative");
    } else {
      const double smallest =
          Eigen::SelfAdjointEigenSolver<Matrix6d>(0.5 * (c + c.transpose()), Eigen::EigenvaluesOnly)
              .eigenvalues()
              .minCoeff();
      if (smallest < -1e-12 * std::max(1.0, c.cwiseAbs().maxCoeff())) {
        add(path + "/estimate/covariance", "covariance must be positive semi-definite",
            "smallest eigenvalue " + std::to_string(smallest));
      }
    }
    if (e.geometry.surface) {
      const Surface& surface = *e.geometry.surface;
      std::set<std::string> names;
      for (std::size_t r = 0; r < surface.regions.size(); ++r) {
        const Region& region = surface.regions[r];
        const std::string rpath = path + "/geometry/surface/regions/" + std::to_string(r);
        if (!names.insert(region.name).second) add(rpath + "/name", "region name is not unique");
        const Eigen::Vector2d reach = region.center.cwiseAbs() + 0.5 * region.size;
        if ((reach.array() > 0.5 * surface.size.array() + 1e-9).any()) {
          add(rpath,
              "region reaches outside its surface (" + std::to_string(surface.size.x()) + " x " +
                  std::to_string(surface.size.y()) + " m, centred)",
              "\"" + region.name + "\"");
        }
      }
    }
  }
  return problems;
}

Scene ReadScene(const core::json::Document& doc) {
  Scene scene(core::json::ReadRoot<SceneFile>(doc).entities);
  if (doc.ok()) {
    for (Problem& p : CheckScene(scene)) doc.AddProblem(p.path, p.message, p.value);
  }
  return scene;
}

Scene LoadScene(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  Scene scene = ReadScene(doc);
  doc.ThrowIfProblems();
  return scene;
}

void SaveScene(const std::filesystem::path& file, const Scene& scene) {
  std::vector<Problem> problems = CheckScene(scene);
  if (!problems.empty()) {
    for (Problem& p : problems) p.file = file.string();
    throw core::json::FileError(std::move(problems));
  }
  core::json::WriteFile(file, core::json::ToJson(SceneFile{kSceneFormat, scene.entities()}));
}

std::string SceneSchema() {
  return core::json::SchemaOf<SceneFile>("SAKI scene (*.scene.json)").dump(2) + "\n";
}

}  // namespace saki::scene
