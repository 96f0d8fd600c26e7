// The one bounded config reader and the duplicate-key check every YAML loader
// uses (libs/params/include/vacgrasp/config_file.hpp).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include <vacgrasp/config_file.hpp>
#include <vacgrasp/params.hpp>

using vacgrasp::ConfigError;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("vacgrasp_config_file_" + std::to_string(getpid()) + "_" + name))
      .string();
}

}  // namespace

TEST(ConfigFile, EndlessDeviceIsRefusedWithoutReading) {
  const std::string e = error_of([] { vacgrasp::read_config_file("/dev/zero"); });
  EXPECT_NE(e.find("/dev/zero"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a regular file, got a device"), std::string::npos) << e;
}

TEST(ConfigFile, FifoAndFolderAreRefused) {
  const std::string fifo = temp_path("fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // A writer keeps the open from blocking; the reader must refuse it anyway.
  const int fd = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  const std::string e = error_of([&] { vacgrasp::read_config_file(fifo); });
  ::close(fd);
  std::filesystem::remove(fifo);
  EXPECT_NE(e.find("got a FIFO"), std::string::npos) << e;
  const std::string d = error_of([] { vacgrasp::read_config_file(std::filesystem::temp_directory_path().string()); });
  EXPECT_NE(d.find("folder"), std::string::npos) << d;
}

TEST(ConfigFile, FileOverTheLimitIsRefusedAndSmallerOneRead) {
  const std::string path = temp_path("big.yaml");
  {
    std::ofstream out(path);
    out << std::string(2000, '#') << "\n";
  }
  const std::string e = error_of([&] { vacgrasp::read_config_file(path, 1000); });
  EXPECT_NE(e.find("2001 bytes, more than the 1000"), std::string::npos) << e;
  EXPECT_EQ(vacgrasp::read_config_file(path, 4000).size(), 2001u);
  std::filesystem::remove(path);
  EXPECT_NE(error_of([&] { vacgrasp::read_config_file(path); }).find("cannot open"), std::string::npos);
}

TEST(ConfigFile, DuplicateKeyIsRefusedWithBothLines) {
  const std::string e = error_of([] { vacgrasp::parse_yaml_text("a: 1\nb:\n  c: 2\n  c: 3\n", "x.yaml"); });
  EXPECT_NE(e.find("x.yaml:4:3"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'c' (first at line 3)"), std::string::npos) << e;
  // Inside a list of maps too.
  const std::string l = error_of([] { vacgrasp::parse_yaml_text("levels:\n  - {name: I, name: II}\n", "y.yaml"); });
  EXPECT_NE(l.find("duplicate key 'name'"), std::string::npos) << l;
  EXPECT_EQ(error_of([] { vacgrasp::parse_yaml_text("a: 1\nb: {a: 2}\n", "z.yaml"); }), "(no error)");
}

TEST(ConfigFile, ParamsFromYamlRefusesDuplicateKeys) {
  const std::string e =
      error_of([] { vacgrasp::Params::from_yaml_text("rate_hz: 5\nrate_hz: 50\n", "p.yaml", "component 'c'"); });
  EXPECT_NE(e.find("p.yaml:2:1"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'rate_hz'"), std::string::npos) << e;
}

TEST(ConfigFile, AliasBombIsRefusedNotWalkedForever) {
  std::string y = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    y += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int j = 0; j < 10; ++j) y += std::string(j ? ", " : "") + "*a" + std::to_string(i - 1);
    y += "]\n";
  }
  const std::string e = error_of([&] { vacgrasp::parse_yaml_text(y, "bomb.yaml"); });
  EXPECT_NE(e.find("too large"), std::string::npos) << e;
}
