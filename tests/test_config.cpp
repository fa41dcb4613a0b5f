// Config tree, YAML, strict typed parsing, overlays and overrides.
#include <gmock/gmock.h>
#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <gtest/gtest.h>

#include "apnav/config/archive.hpp"
#include "apnav/config/compose.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "plugins/sample_config.hpp"
#include "test_support.hpp"

using apnav::ConfigError;
using apnav::config::Node;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {

using Sample = apnav::test::GoodConfig;

Sample parse_text(const std::string& yaml) {
  return apnav::config::parse<Sample>(apnav::config::parse_yaml(yaml, "test.yaml"), "plugin");
}

std::string error_of(const std::string& yaml) {
  try {
    parse_text(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Yaml, NodesRememberFileLineAndColumn) {
  Node n = apnav::config::parse_yaml("a: 1\nb:\n  c: hello\n  d: [1, 2]\n", "f.yaml");
  ASSERT_TRUE(n.is_map());
  const Node* c = n.find("b")->find("c");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->value(), "hello");
  EXPECT_EQ(c->origin().str(), "f.yaml:3:6");
  EXPECT_EQ(n.find("b")->find("d")->items().size(), 2u);
}

TEST(Yaml, SyntaxErrorNamesFileAndLine) {
  try {
    apnav::config::parse_yaml("a: 1\nb: [1, 2\n", "broken.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("broken.yaml:"), HasSubstr("YAML syntax error")));
  }
}

TEST(Yaml, DuplicateKeyIsAnError) {
  EXPECT_THROW(apnav::config::parse_yaml("a: 1\na: 2\n", "dup.yaml"), ConfigError);
}

TEST(Yaml, MissingFileIsNamed) {
  try {
    apnav::config::load_yaml_file("/nonexistent/dir/scenario.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/scenario.yaml: YAML file not found"));
  }
}

// Hostile inputs end in a message naming the file and the limit, in bounded memory and time.
TEST(Yaml, AnAliasBombIsRefusedWithTheLimit) {
  // Nine levels of ten aliases each: a billion leaves if expanded.
  std::string yaml = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 9; ++i) {
    yaml += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) yaml += (k ? ", *l" : "*l") + std::to_string(i - 1);
    yaml += "]\n";
  }
  EXPECT_THAT([&] { apnav::config::parse_yaml(yaml, "bomb.yaml"); },
              ::testing::ThrowsMessage<ConfigError>(AllOf(HasSubstr("bomb.yaml:"), HasSubstr("more than 200000 nodes"),
                                                          HasSubstr("aliases"))));
  // Collections nested 50,000 deep stop at yaml-cpp's depth guard, with what happened.
  const std::string deep = "a: " + std::string(50000, '[') + std::string(50000, ']');
  EXPECT_THAT([&] { apnav::config::parse_yaml(deep, "deep.yaml"); },
              ::testing::ThrowsMessage<ConfigError>(AllOf(HasSubstr("deep.yaml:1:"), HasSubstr("levels deep; apnav reads documents nested less deep"))));
  // Aliases within the limit are ordinary YAML and still expand.
  Node n = apnav::config::parse_yaml("a: &v {x: 1}\nb: *v\n", "ok.yaml");
  EXPECT_EQ(n.find("b")->find("x")->value(), "1");
}

TEST(Yaml, DevicesAndOversizedFilesAreRefusedBeforeReading) {
  EXPECT_THAT([] { apnav::config::load_yaml_file("/dev/zero"); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("/dev/zero: not a regular file")));
  apnav::test::TempDir d;
  auto big = d.write("big.yaml", "a: 1\n");
  std::filesystem::resize_file(big, (4u << 20) + 1);  // sparse: no 4 MiB written
  EXPECT_THAT([&] { apnav::config::load_yaml_file(big); },
              ::testing::ThrowsMessage<ConfigError>(AllOf(HasSubstr("big.yaml: YAML file is 4.0 MiB"),
                                                          HasSubstr("at most 4.0 MiB"))));
  EXPECT_THAT([&] { apnav::config::load_yaml_file(d.path()); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("is a directory")));
}

TEST(Yaml, EmitThenParseIsIdentity) {
  Node n = apnav::config::parse_yaml(
      "s: \"1.5\"\nt: plain\nn: 2.5\nb: true\nq: \"true\"\nl: [1, 2]\nm: {x: {y: ~}}\ne: \"\"\n", "a.yaml");
  Node back = apnav::config::parse_yaml(apnav::config::to_yaml(n), "b.yaml");
  EXPECT_EQ(n, back);
  EXPECT_TRUE(back.find("s")->quoted());
  EXPECT_TRUE(back.find("q")->quoted());
}

TEST(TypedConfig, ParsesEveryFieldTypeAndKeepsDefaults) {
  Sample s = parse_text(
      "count: 3\nflag: true\nmode: reference\nlevels: [1, 2.5]\noffset: [1, 2, 3]\nlimit: 4\ngains: {kp: 2}\n");
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.weight, 0.5);  // default kept
  EXPECT_TRUE(s.flag);
  EXPECT_EQ(s.mode, "reference");
  EXPECT_EQ(s.levels, (std::vector<double>{1.0, 2.5}));
  EXPECT_DOUBLE_EQ(s.offset[2], 3.0);
  ASSERT_TRUE(s.limit.has_value());
  EXPECT_DOUBLE_EQ(*s.limit, 4.0);
  EXPECT_DOUBLE_EQ(s.gains.kp, 2.0);
  EXPECT_DOUBLE_EQ(s.gains.kd, 0.1);
}

TEST(TypedConfig, UnknownKeyNamesLineKeyPathAndSuggestion) {
  EXPECT_THAT(error_of("count: 1\nwieght: 0.2\n"),
              AllOf(HasSubstr("test.yaml:2:9"), HasSubstr("plugin.wieght"), HasSubstr("unknown key"),
                    HasSubstr("did you mean 'weight'")));
  EXPECT_THAT(error_of("count: 1\ngains:\n  kq: 1\n"), AllOf(HasSubstr("test.yaml:3:7"), HasSubstr("plugin.gains.kq"),
                                                          HasSubstr("did you mean 'kp'")));
}

TEST(TypedConfig, WrongTypesAreNamed) {
  EXPECT_THAT(error_of("count: many\n"), AllOf(HasSubstr("test.yaml:1:8"), HasSubstr("plugin.count"),
                                               HasSubstr("expected an integer"), HasSubstr("'many'")));
  EXPECT_THAT(error_of("count: 1\nweight: \"0.5\"\n"), AllOf(HasSubstr("plugin.weight"), HasSubstr("expected a number"),
                                                            HasSubstr("the string \"0.5\"")));
  EXPECT_THAT(error_of("count: 1\nflag: 1\n"), AllOf(HasSubstr("plugin.flag"), HasSubstr("true or false")));
  EXPECT_THAT(error_of("count: 1\nlevels: 3\n"), AllOf(HasSubstr("plugin.levels"), HasSubstr("expected a list")));
  EXPECT_THAT(error_of("count: 1\nlevels: [1, x]\n"), HasSubstr("plugin.levels[1]"));
  EXPECT_THAT(error_of("count: 1\noffset: [1, 2]\n"), AllOf(HasSubstr("plugin.offset"), HasSubstr("list of 3")));
  EXPECT_THAT(error_of("count: 1\ngains: 5\n"), AllOf(HasSubstr("plugin.gains"), HasSubstr("a map")));
  EXPECT_THAT(error_of("count: 2.5\n"), HasSubstr("expected an integer"));
}

TEST(TypedConfig, OutOfRangeValuesAreNamed) {
  EXPECT_THAT(error_of("count: 1\nweight: 1.5\n"),
              AllOf(HasSubstr("test.yaml:2:9"), HasSubstr("plugin.weight"), HasSubstr("in [0, 1]"), HasSubstr("1.5")));
  EXPECT_THAT(error_of("count: 101\n"), AllOf(HasSubstr("plugin.count"), HasSubstr("in [0, 100]")));
  EXPECT_THAT(error_of("count: -3\n"), AllOf(HasSubstr("plugin.count"), HasSubstr("in [0, 100]"), HasSubstr("'-3'")));
  EXPECT_THAT(error_of("count: 1\ngains: {kp: -1}\n"), AllOf(HasSubstr("plugin.gains.kp"), HasSubstr(">= 0")));
  EXPECT_THAT(error_of("count: 1\nmode: fancy\n"), AllOf(HasSubstr("plugin.mode"), HasSubstr("one of: paper, reference")));
}

TEST(TypedConfig, MissingRequiredKeyIsNamed) {
  EXPECT_THAT(error_of("weight: 0.2\n"), AllOf(HasSubstr("test.yaml:1:1"), HasSubstr("plugin"),
                                              HasSubstr("missing required key 'count'")));
}

TEST(TypedConfig, CrossFieldValidation) {
  EXPECT_THAT(error_of("count: 1\ngains: {kp: 0.1, kd: 0.5}\n"), HasSubstr("gains.kd must not exceed gains.kp"));
}

TEST(TypedConfig, RelativePathsResolveAgainstTheirFile) {
  apnav::test::TempDir dir;
  auto file = dir.write("sub/cfg.yaml", "count: 1\ndata_file: ../data/x.bin\n");
  Sample s = apnav::config::parse<Sample>(apnav::config::load_yaml_file(file), "");
  EXPECT_EQ(s.data_file, (dir.path() / "data/x.bin").lexically_normal());
}

TEST(TypedConfig, WriterRoundTrip) {
  Sample s = parse_text("count: 7\nweight: 0.125\nmode: reference\nlimit: 3\nlevels: [0.1, 0.2]\n");
  Node written = apnav::config::to_node(s);
  Node reparsed = apnav::config::parse_yaml(apnav::config::to_yaml(written), "round.yaml");
  Sample t = apnav::config::parse<Sample>(reparsed, "");
  EXPECT_EQ(apnav::config::to_node(t), written);
  EXPECT_EQ(t.count, 7);
  EXPECT_DOUBLE_EQ(t.levels[1], 0.2);
}

TEST(TypedConfig, SchemaListsKeysDefaultsDocsAndSurvivesJson) {
  auto schema = apnav::config::SchemaWriter::of(Sample{});
  auto back = apnav::config::schema_from_json(apnav::config::schema_to_json(schema));
  ASSERT_EQ(back.size(), schema.size());
  EXPECT_EQ(back[0].key, "count");
  EXPECT_TRUE(back[0].required);
  EXPECT_EQ(back[1].key, "weight");
  EXPECT_EQ(back[1].default_yaml, "0.5");
  EXPECT_EQ(back[1].constraint, "in [0, 1]");
  EXPECT_EQ(back[3].constraint, "one of: paper reference");
  EXPECT_EQ(back.back().fields.size(), 2u);
}

// ------------------------------------------------------------------ overlays and overrides
TEST(Compose, ExtendsMergesBasesThenSelf) {
  apnav::test::TempDir d;
  d.write("base.yaml", "a: 1\nm: {x: 1, y: 2}\nkeep: yes\n");
  d.write("mid.yaml", "extends: base.yaml\nm: {y: 20, z: 30}\n");
  auto top = d.write("variants/top.yaml", "extends: ../mid.yaml\na: 3\nkeep: ~\n");
  std::vector<std::string> files;
  Node n = apnav::config::load_composed(top, &files);
  EXPECT_EQ(n.find("a")->value(), "3");
  EXPECT_EQ(n.find("m")->find("x")->value(), "1");
  EXPECT_EQ(n.find("m")->find("y")->value(), "20");
  EXPECT_EQ(n.find("m")->find("z")->value(), "30");
  EXPECT_EQ(n.find("keep"), nullptr);  // "~" removes an inherited key
  EXPECT_EQ(n.find("extends"), nullptr);
  EXPECT_EQ(files.size(), 3u);
  // Origins point at the file that wrote each value.
  EXPECT_THAT(n.find("m")->find("y")->origin().source, HasSubstr("mid.yaml"));
}

TEST(Compose, ABaseNotBesideTheFileIsLookedUpInTheDataDirectories) {
  // Relative to the file first, then APNAV_DATA_PATH, then the share directory beside the library
  // (in this build tree: linked to the checkout).
  apnav::test::TempDir d, data;
  data.write("configs/lab.yaml", "v: from_data\nonly_data: 1\n");
  auto top = d.write("mine.yaml", "extends: configs/lab.yaml\nv: mine\n");
  ::setenv("APNAV_DATA_PATH", data.path().c_str(), 1);
  Node n = apnav::config::load_composed(top);
  EXPECT_EQ(n.find("v")->value(), "mine");
  EXPECT_EQ(n.find("only_data")->value(), "1");
  d.write("configs/lab.yaml", "only_beside: 1\n");  // beside the file wins
  n = apnav::config::load_composed(top);
  EXPECT_NE(n.find("only_beside"), nullptr);
  EXPECT_EQ(n.find("only_data"), nullptr);
  // The shipped base is found from anywhere through the share directory.
  auto shipped = d.write("other/overlay.yaml", "extends: configs/base.yaml\nname: overlay\n");
  EXPECT_NE(apnav::config::load_composed(shipped).find("rewards"), nullptr);
  auto missing = d.write("other/missing.yaml", "extends: configs/nope.yaml\n");
  EXPECT_THAT([&] { apnav::config::load_composed(missing); },
              ::testing::ThrowsMessage<ConfigError>(AllOf(HasSubstr("configs/nope.yaml"), HasSubstr("data directories"),
                                                          HasSubstr(data.path().string()))));
  ::unsetenv("APNAV_DATA_PATH");
}

TEST(Compose, ListOfBasesAppliesInOrder) {
  apnav::test::TempDir d;
  d.write("a.yaml", "v: a\nonly_a: 1\n");
  d.write("b.yaml", "v: b\n");
  auto top = d.write("top.yaml", "extends: [a.yaml, b.yaml]\n");
  Node n = apnav::config::load_composed(top);
  EXPECT_EQ(n.find("v")->value(), "b");
  EXPECT_EQ(n.find("only_a")->value(), "1");
}

TEST(Compose, CycleIsAnErrorShowingTheChain) {
  apnav::test::TempDir d;
  d.write("a.yaml", "extends: b.yaml\n");
  auto b = d.write("b.yaml", "extends: a.yaml\n");
  try {
    apnav::config::load_composed(b);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("cycle"), HasSubstr("a.yaml"), HasSubstr("b.yaml ->")));
  }
}

TEST(Compose, ExtendsChainsAreBoundedInDepthAndInFiles) {
  apnav::test::TempDir d;
  // A chain 40 deep: refused at the 32nd with the limit and the file it started from.
  for (int i = 0; i < 40; ++i) d.write("c" + std::to_string(i) + ".yaml", "extends: c" + std::to_string(i + 1) + ".yaml\n");
  d.write("c40.yaml", "name: end\n");
  EXPECT_THAT([&] { apnav::config::load_composed(d.path() / "c0.yaml"); },
              ::testing::ThrowsMessage<ConfigError>(AllOf(HasSubstr("nested more than 32 files deep"),
                                                          HasSubstr("c0.yaml"))));
  // 32 files deep is fine.
  EXPECT_EQ(apnav::config::load_composed(d.path() / "c9.yaml").find("name")->value(), "end");
  // A diamond of lists: each level extends the next four times (4^5 loads).
  for (int i = 0; i < 5; ++i) {
    const std::string next = "m" + std::to_string(i + 1) + ".yaml";
    d.write("m" + std::to_string(i) + ".yaml", "extends: [" + next + ", " + next + ", " + next + ", " + next + "]\n");
  }
  d.write("m5.yaml", "name: leaf\n");
  EXPECT_THAT([&] { apnav::config::load_composed(d.path() / "m0.yaml"); },
              ::testing::ThrowsMessage<ConfigError>(AllOf(HasSubstr("m0.yaml: the scenario extends more than 256 files"))));
  // A device as a base.
  auto dev = d.write("dev.yaml", "extends: /dev/zero\n");
  EXPECT_THAT([&] { apnav::config::load_composed(dev); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("/dev/zero: not a regular file")));
}

TEST(Compose, MissingBaseNamesTheExtendingFile) {
  apnav::test::TempDir d;
  auto t = d.write("t.yaml", "name: x\nextends: nothere.yaml\n");
  try {
    apnav::config::load_composed(t);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("t.yaml:2:10"), HasSubstr("nothere.yaml"), HasSubstr("not found")));
  }
}

TEST(Compose, OverridesSetCreateAndReplace) {
  Node n = apnav::config::parse_yaml("a: {b: 1}\n", "f.yaml");
  apnav::config::apply_override(n, "a.b=2.5");
  apnav::config::apply_override(n, "a.c.d=[1, 2]");
  apnav::config::apply_override(n, "e=hello world");
  EXPECT_EQ(n.find("a")->find("b")->value(), "2.5");
  EXPECT_EQ(n.find("a")->find("c")->find("d")->items().size(), 2u);
  EXPECT_EQ(n.find("e")->value(), "hello world");
  EXPECT_EQ(n.find("a")->find("b")->origin().str(), "--set a.b=2.5");
  apnav::config::apply_override(n, "a.b=~");
  EXPECT_EQ(n.find("a")->find("b"), nullptr);
}

TEST(Compose, BadOverridesAreNamed) {
  Node n = apnav::config::parse_yaml("a: 1\n", "f.yaml");
  EXPECT_THAT(
      [&] {
        try {
          apnav::config::apply_override(n, "novalue");
        } catch (const ConfigError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      AllOf(HasSubstr("--set novalue"), HasSubstr("KEY.PATH=VALUE")));
  try {
    apnav::config::apply_override(n, "a.b=1");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("'a' is a scalar"), HasSubstr("f.yaml:1:4")));
  }
  EXPECT_THROW(apnav::config::apply_override(n, "a..b=1"), ConfigError);
}

TEST(Compose, OverrideErrorsSurfaceWithTheirOrigin) {
  apnav::test::TempDir d;
  auto f = d.write("s.yaml", "count: 1\n");
  Node n = apnav::config::load_scenario_tree(f, {"weight=2"});
  try {
    apnav::config::parse<Sample>(n, "");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("--set weight=2"), HasSubstr("in [0, 1]")));
  }
}

// ------------------------------------------------------------------ files
namespace {
// A file-size limit makes a write fail as a full disk would; run in a child so the limit stays there.
[[noreturn]] void write_under_a_file_size_limit(const std::filesystem::path& file) {
  ::signal(SIGXFSZ, SIG_IGN);
  const rlimit lim{16, 16};
  ::setrlimit(RLIMIT_FSIZE, &lim);
  try {
    apnav::write_file_atomically(file, std::string(4096, 'x'));
  } catch (const apnav::Error& e) {
    // Its exit code tells: stderr is a file that the limit cuts short too.
    const std::string what = e.what();
    std::exit(what.find("checkpoint.pt: cannot write (File too large); the previous file, if any, is left as it was") !=
                      std::string::npos
                  ? 0
                  : 2);
  }
  std::exit(1);
}
}  // namespace

TEST(Files, AFailedWriteNamesTheFileAndLeavesThePreviousOneWhole) {
  apnav::test::TempDir d;
  const auto file = d.path() / "checkpoint.pt";
  apnav::write_file_atomically(file, "old contents");
  EXPECT_EXIT(write_under_a_file_size_limit(file), ::testing::ExitedWithCode(0), "");
  std::ifstream in(file);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "old contents");
  EXPECT_FALSE(std::filesystem::exists(d.path() / "checkpoint.pt.tmp"));
  // A directory that cannot be made: a file stands in its way.
  EXPECT_THAT([&] { apnav::make_directories(file / "run"); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("checkpoint.pt/run: cannot create the directory"),
                                                           HasSubstr("Not a directory"))));
  EXPECT_THAT([&] { apnav::write_file_atomically(file / "x.txt", "x"); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("x.txt: cannot write (Not a directory")));
}
