#include <gtest/gtest.h>

#include <vacgrasp/params.hpp>

using vacgrasp::Bounds;
using vacgrasp::ConfigError;
using vacgrasp::Params;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kYaml =
    "leaf_size_m: -1\n"
    "name: seg\n"
    "crop: [1, 2, 3]\n"
    "nested:\n"
    "  a: 1\n"
    "  b: 2\n"
    "levels:\n"
    "  - {name: I, force_n: 4}\n"
    "flag: maybe\n";

TEST(Params, OutOfBoundsValueNamesFileLineFieldAndValue) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  EXPECT_EQ(error_of([&] { p.get_double("leaf_size_m", 0.005, Bounds::positive()); }),
            "seg.yaml:1:14: component 'seg': leaf_size_m: expected > 0, got -1");
}

TEST(Params, DefaultAppliesWhenKeyAbsentAndIsStillChecked) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  EXPECT_DOUBLE_EQ(p.get_double("absent_m", 0.25, Bounds::positive()), 0.25);
  EXPECT_NE(error_of([&] { p.get_double("absent2_m", -3, Bounds::positive()); }).find("expected > 0, got -3"),
            std::string::npos);
}

TEST(Params, WrongTypeIsReported) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  EXPECT_EQ(error_of([&] { p.get_double("name", 1.0); }), "seg.yaml:2:7: component 'seg': name: expected a number, got 'seg'");
  EXPECT_EQ(error_of([&] { p.get_bool("flag", false); }),
            "seg.yaml:9:7: component 'seg': flag: expected true or false, got 'maybe'");
  EXPECT_NE(error_of([&] { p.get_double("crop", 1.0); }).find("expected a number, got a list"), std::string::npos);
}

TEST(Params, MissingRequiredParameterIsNamed) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  EXPECT_NE(error_of([&] { p.require_string("path"); }).find("missing required parameter 'path'"), std::string::npos);
}

TEST(Params, ListLengthAndChoicesAreChecked) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  EXPECT_NE(error_of([&] { p.get_doubles("crop", {}, 2); }).find("crop: expected 2 numbers, got 3"), std::string::npos);
  EXPECT_EQ(p.get_doubles("crop", {}, 3), (std::vector<double>{1, 2, 3}));
  EXPECT_NE(error_of([&] { p.get_string("name", "", {"a", "b"}); }).find("expected one of a, b, got 'seg'"),
            std::string::npos);
}

TEST(Params, UnreadKeysAreReportedIncludingNestedOnes) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  p.get_double("leaf_size_m", 1.0);
  p.child("nested").get_int("a", 0);
  for (auto& l : p.children("levels")) l.get_string("name", "");
  const auto unread = p.unread_keys();
  EXPECT_EQ(unread, (std::vector<std::string>{"name", "crop", "nested.b", "levels[0].force_n", "flag"}));
}

TEST(Params, NestedErrorsCarryTheDottedPath) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  auto levels = p.children("levels");
  ASSERT_EQ(levels.size(), 1u);
  EXPECT_NE(error_of([&] { levels[0].get_double("force_n", 0, Bounds::at_least(10)); })
                .find("levels[0].force_n: expected >= 10, got 4"),
            std::string::npos);
}

TEST(Params, CommandLineOverridesReplaceValues) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  p.set_from_text("leaf_size_m", "0.01");
  p.set_from_text("nested.c", "[1, 2]");
  EXPECT_DOUBLE_EQ(p.get_double("leaf_size_m", 0, Bounds::positive()), 0.01);
  EXPECT_EQ(p.child("nested").get_doubles("c", {}), (std::vector<double>{1, 2}));
}

TEST(Params, InvalidYamlReportsTheLine) {
  const std::string e = error_of([] { Params::from_yaml_text("a: 1\nb: [1, 2\n", "x.yaml", "test"); });
  EXPECT_NE(e.find("x.yaml:"), std::string::npos);
  EXPECT_NE(e.find("invalid YAML"), std::string::npos);
}

TEST(Params, ConfigErrorKeepsLocationKeyAndMessageApart) {
  Params p = Params::from_yaml_text(kYaml, "seg.yaml", "component 'seg'");
  try {
    p.children("levels")[0].get_double("force_n", 0, Bounds::at_least(10));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.location(), "seg.yaml:8:24");
    EXPECT_EQ(e.key(), "levels[0].force_n");
    EXPECT_EQ(e.message(), "expected >= 10, got 4");
    EXPECT_EQ(std::string(e.what()), "seg.yaml:8:24: component 'seg': levels[0].force_n: expected >= 10, got 4");
  }
  try {
    p.child("nested").require_string("path");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "nested.path");
    EXPECT_EQ(e.location(), "seg.yaml:5:3");
    EXPECT_EQ(std::string(e.what()),
              "seg.yaml:5:3: component 'seg': nested: missing required parameter 'path' (a string)");
  }
  const ConfigError plain("something is wrong");
  EXPECT_EQ(plain.location(), "");
  EXPECT_EQ(plain.key(), "");
  EXPECT_EQ(plain.message(), "something is wrong");
}

TEST(Params, DescribingRecordsEveryReadWithDefaultsBoundsAndPlaceholders) {
  Params d = Params::describing(Params("component 'x'"));
  EXPECT_DOUBLE_EQ(d.get_double("rate_hz", 20.0, Bounds{0.0, 1000.0, true, false}), 20.0);
  EXPECT_EQ(d.get_string("mode", "fast", {"fast", "slow"}), "fast");
  EXPECT_EQ(d.require_path("file"), "<file>");  // a placeholder, not an error
  EXPECT_DOUBLE_EQ(d.require_double("mass_kg", Bounds::positive()), 1.0);
  const auto levels = d.children("levels");
  ASSERT_EQ(levels.size(), 1u);  // one placeholder element
  levels[0].get_int("count", 3, Bounds::at_least(1));
  const auto r = d.described();
  ASSERT_EQ(r.size(), 6u);
  EXPECT_EQ(r[0].name, "rate_hz");
  EXPECT_EQ(r[0].type, "double");
  EXPECT_EQ(r[0].default_text, "20");
  EXPECT_EQ(r[0].bounds, "> 0 and <= 1000");
  EXPECT_EQ(r[1].one_of, (std::vector<std::string>{"fast", "slow"}));
  EXPECT_TRUE(r[2].required);
  EXPECT_EQ(r[2].type, "path");
  EXPECT_EQ(r[3].bounds, "> 0");
  EXPECT_EQ(r[4].type, "list of maps");
  EXPECT_EQ(r[5].name, "levels[].count");
  EXPECT_EQ(r[5].default_text, "3");
  EXPECT_TRUE(Params("plain").described().empty());
}

}  // namespace
