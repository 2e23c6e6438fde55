#include "core/json_codec.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace saki::core::json {

enum class Shape { kBox, kCylinder };

struct Part {
  std::string name;
  Shape shape = Shape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

struct Assembly {
  std::string format;
  int count = 0;
  double mass = 0;
  bool rigid = false;
  std::optional<double> stiffness;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  SE3 pose;
  Eigen::VectorXd weights;
  std::vector<Part> parts;
  std::optional<Part> spare;
};

template <>
struct EnumNames<Shape> {
  static constexpr std::array<std::pair<Shape, std::string_view>, 2> kNames{
      {{Shape::kBox, "box"}, {Shape::kCylinder, "cylinder"}}};
};

template <>
struct Fields<Part> {
  static constexpr const char* kName = "Part";
  static constexpr const char* kDoc = "A part.";
  static void Describe(FieldTable<Part>& f) {
    f.Add("name", &Part::name, "part name");
    f.Add("shape", &Part::shape, "primitive");
    f.Add("size", &Part::size, "[m]", Vector3{.each = {.min = 0, .min_exclusive = true}});
  }
};

template <>
struct Fields<Assembly> {
  static constexpr const char* kName = "Assembly";
  static constexpr const char* kDoc = "A test format.";
  static void Describe(FieldTable<Assembly>& f) {
    f.Add("format", &Assembly::format, "format id", Constant{"test-1"});
    f.Add("count", &Assembly::count, "how many", Integer{.min = 1, .max = 9});
    f.Add("mass", &Assembly::mass, "[kg]", Number{.min = 0});
    f.Add("rigid", &Assembly::rigid, "");
    f.Add("stiffness", &Assembly::stiffness, "[N/m] or null",
          Nullable<Number>{.value = {.min = 0}});
    f.Add("axis", &Assembly::axis, "unit axis", Vector3{.unit = true});
    f.Add("q", &Assembly::q, "orientation");
    f.Add("pose", &Assembly::pose, "placement");
    f.Add("weights", &Assembly::weights, "per part", NumberList{.min_items = 1});
    f.Add("parts", &Assembly::parts, "the parts", Array<Object>{.min_items = 1});
    f.Add("spare", &Assembly::spare, "a spare part or null");
  }
};

namespace {

using ::testing::HasSubstr;

Assembly Sample() {
  Assembly a;
  a.format = "test-1";
  a.count = 2;
  a.mass = 1.0 / 3.0;
  a.rigid = true;
  a.axis = Eigen::Vector3d(0, 0.6, 0.8);
  a.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  a.pose = SE3(SO3::RotZ(0.1), Eigen::Vector3d(1, 2, 3));
  a.weights = Eigen::Vector2d(0.1, 0.2);
  a.parts = {{"lid", Shape::kCylinder, {0.1, 0.1, 0.02}}, {"body", Shape::kBox, {0.3, 0.2, 0.1}}};
  return a;
}

std::vector<Problem> AssemblyProblems(const std::string& text) {
  const Document doc = Document::Parse(text, "a.json");
  ReadRoot<Assembly>(doc);
  return doc.problems();
}

std::string Edit(Json j, const std::string& pointer, const Json& value) {
  j[Json::json_pointer(pointer)] = value;
  return j.dump();
}

TEST(JsonCodecTest, RoundTripIsExact) {
  const Assembly a = Sample();
  const Json j = ToJson(a);
  const Document doc = Document::Parse(j.dump(), "a.json");
  const Assembly b = ReadRoot<Assembly>(doc);
  ASSERT_TRUE(doc.ok()) << doc.problems()[0].ToString();
  EXPECT_EQ(b.mass, a.mass);  // bit for bit
  EXPECT_EQ(b.parts[1].size, a.parts[1].size);
  EXPECT_EQ(b.parts[0].shape, Shape::kCylinder);
  EXPECT_FALSE(b.stiffness.has_value());
  EXPECT_FALSE(b.spare.has_value());
  EXPECT_LT((b.pose.translation() - a.pose.translation()).norm(), 1e-15);
  EXPECT_EQ(b.q.coeffs(), a.q.coeffs());
  // Everything but the pose (stored as a rotation matrix) writes back identically.
  Json jb = ToJson(b), ja = j;
  jb.erase("pose");
  ja.erase("pose");
  EXPECT_EQ(jb.dump(), ja.dump());
  // Keys keep the table's order.
  EXPECT_EQ(j.begin().key(), "format");
}

TEST(JsonCodecTest, EveryKeyIsRequiredEvenNullableOnes) {
  Json j = ToJson(Sample());
  j.erase("stiffness");
  const auto problems = AssemblyProblems(j.dump());
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/stiffness");
  EXPECT_THAT(problems[0].message, HasSubstr("missing required key"));
}

TEST(JsonCodecTest, RulesAreEnforcedWithPaths) {
  const Json j = ToJson(Sample());
  struct Case {
    std::string pointer;
    Json value;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"/format", "test-2", "another format or version"},
      {"/count", 10, "[1, 9]"},
      {"/mass", -1.0, "out of range"},
      {"/rigid", 1, "true or false"},
      {"/stiffness", -5.0, "out of range"},
      {"/axis", Json{0, 0, 2}, "unit vector"},
      {"/q", Json{1, 1, 0, 0}, "unit norm"},
      {"/pose/orientation", Json{0.5, 0, 0, 0}, "unit norm"},
      {"/weights", Json::array(), "at least 1"},
      {"/parts/1/shape", "sphere", "expected one of \"box\", \"cylinder\""},
      {"/parts/0/size/2", 0.0, "> 0"},
      {"/parts/0/name", "", "must not be empty"},
      {"/spare", Json{{"name", "x"}}, "missing required key \"shape\""},
  };
  for (const Case& c : cases) {
    const auto problems = AssemblyProblems(Edit(j, c.pointer, c.value));
    ASSERT_GE(problems.size(), 1u) << c.pointer;
    EXPECT_THAT(problems[0].path, ::testing::StartsWith(c.pointer)) << c.pointer;
    EXPECT_THAT(problems[0].ToString(), HasSubstr(c.message)) << problems[0].ToString();
  }
  Json extra = j;
  extra["parts"][0]["colour"] = "red";
  const auto problems = AssemblyProblems(extra.dump());
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/parts/0/colour");
}

TEST(JsonCodecTest, SchemaMirrorsTheTable) {
  const Json s = SchemaOf<Assembly>("Assembly file");
  EXPECT_EQ(s["title"], "Assembly file");
  EXPECT_EQ(s["additionalProperties"], false);
  EXPECT_EQ(s["required"].size(), TableOf<Assembly>().fields().size());
  EXPECT_EQ(s["properties"]["format"]["const"], "test-1");
  EXPECT_EQ(s["properties"]["count"]["maximum"], 9);
  EXPECT_EQ(s["properties"]["mass"]["minimum"], 0.0);
  EXPECT_EQ(s["properties"]["stiffness"]["oneOf"][0]["type"], "null");
  EXPECT_EQ(s["properties"]["parts"]["items"]["$ref"], "#/$defs/Part");
  EXPECT_EQ(s["$defs"]["Part"]["properties"]["shape"]["enum"], (Json{"box", "cylinder"}));
  EXPECT_EQ(s["$defs"]["Part"]["properties"]["size"]["items"]["exclusiveMinimum"], 0.0);
  EXPECT_TRUE(s["$defs"].contains("Pose"));
  EXPECT_EQ(s["properties"]["mass"]["description"], "[kg]");
}

TEST(JsonCodecTest, WriteFileIsAtomicAndRefusesNonFiniteNumbers) {
  const auto dir = std::filesystem::temp_directory_path() / "saki_codec_test";
  const auto file = dir / "a.json";
  WriteFile(file, ToJson(Sample()));
  const Document doc = Document::Load(file);
  ReadRoot<Assembly>(doc);
  EXPECT_TRUE(doc.ok());
  Assembly bad = Sample();
  bad.mass = std::nan("");
  EXPECT_THAT([&] { WriteFile(file, ToJson(bad)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("/mass: refusing to write a non-finite")));
  // The earlier file is untouched.
  EXPECT_TRUE(Document::Load(file).root().IsObject());
  EXPECT_FALSE(std::filesystem::exists(dir / "a.json.tmp"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace saki::core::json
