// Every input the fuzzers found (tests/data/fuzz/, scripts/fuzz.sh) run through the same harness
// function again: each must end in a result or an apnav error, and the known ones with the message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "../fuzz/mesh_input.hpp"
#include "../fuzz/scenario_input.hpp"
#include "../fuzz/urdf_input.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/world.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
std::vector<fs::path> findings(const char* harness) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(APNAV_TEST_DATA) / "fuzz" / harness)) out.push_back(e.path());
  return out;
}
}  // namespace

TEST(FuzzFindings, EveryKeptInputEndsInAResultOrAnError) {
  for (const char* h : {"scenario", "mesh", "urdf"}) {
    const auto files = findings(h);
    EXPECT_FALSE(files.empty()) << h;
    for (const auto& f : files) {
      SCOPED_TRACE(f.string());
      const std::string bytes = read(f);
      if (std::string(h) == "scenario") apnav::fuzz::scenario_input(bytes);
      if (std::string(h) == "mesh") apnav::fuzz::mesh_input(bytes);
      if (std::string(h) == "urdf") apnav::fuzz::urdf_input(bytes);
    }
  }
}

TEST(FuzzFindings, YamlCppsEndlessLoopIsASyntaxError) {
  EXPECT_THAT([] { apnav::config::parse_yaml(",", "comma.yaml"); },
              ::testing::ThrowsMessage<apnav::ConfigError>(HasSubstr("comma.yaml:")));
  EXPECT_THAT([] { apnav::config::parse_yaml("a: 1\n---\nb: 2\n", "two.yaml"); },
              ::testing::ThrowsMessage<apnav::ConfigError>(HasSubstr("two.yaml: expected one YAML document, found more")));
  EXPECT_EQ(apnav::config::parse_yaml("a: 1\n", "one.yaml").find("a")->value(), "1");
}

TEST(FuzzFindings, AMeshThatHangsTheImporterIsRefusedAndTheCallerGoesOn) {
  const std::string bytes = read(fs::path(APNAV_TEST_DATA) / "fuzz/mesh/ply_without_elements");
  const auto file = apnav::fuzz::write_scratch("hang.ply", std::string_view(bytes).substr(1));
  EXPECT_THAT([&] { (void)apnav::load_mesh(file, 1.0, "auto"); },
              ::testing::ThrowsMessage<apnav::ModelError>(HasSubstr("hang.ply: cannot read mesh")));
  // The process is fine: a good mesh loads after it.
  const auto good = apnav::fuzz::write_scratch("good.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(apnav::load_mesh(good, 1.0, "auto")->triangles.size(), 1u);
}
