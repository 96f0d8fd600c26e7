#include <vacgrasp/config_file.hpp>
#include <vacgrasp/params.hpp>

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <sys/stat.h>

namespace vacgrasp {

namespace {

std::string located(const std::string& source, const YAML::Mark& mark) {
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

std::string read_config_file(const std::string& path, std::size_t max_bytes) {
  auto fail = [&](const std::string& message) { return ConfigError::located(path, "", "", message); };
  // Opened first and checked through the descriptor, so the file checked is
  // the file read (no swap between a stat() and an open()).
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw fail(std::string("cannot open file: ") + std::strerror(errno));
  struct stat st {};
  if (fstat(fileno(file.get()), &st) != 0) throw fail(std::string("cannot stat file: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode) ? "a folder" : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                       : S_ISFIFO(st.st_mode)                                                     ? "a FIFO"
                                                                                                  : "not a regular file";
    throw fail(std::string("expected a regular file, got ") + kind);
  }
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    throw fail("file is " + std::to_string(st.st_size) + " bytes, more than the " + std::to_string(max_bytes) +
               " a configuration file may have");
  }
  std::string text;
  char buffer[65536];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) {
    if (text.size() + n > max_bytes) {
      throw fail("file grew past the " + std::to_string(max_bytes) + " bytes a configuration file may have");
    }
    text.append(buffer, n);
  }
  if (std::ferror(file.get())) throw fail(std::string("read failed: ") + std::strerror(errno));
  return text;
}

namespace {

// Walks every map; `budget` bounds the walk of a document whose aliases
// share nodes (yaml-cpp does not copy them, a walk would visit each use).
void check_node(const YAML::Node& node, const std::string& source, std::size_t& budget, int depth) {
  if (budget == 0 || depth > 1000) {
    throw ConfigError::located(located(source, node.Mark()), "", "",
                               "the document is too large or too deeply nested once its aliases are expanded");
  }
  --budget;
  if (node.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : node) {
      if (kv.first.IsScalar()) {
        const auto [it, inserted] = seen.emplace(kv.first.Scalar(), kv.first.Mark());
        if (!inserted) {
          const std::string first =
              it->second.line >= 0 ? " (first at line " + std::to_string(it->second.line + 1) + ")" : "";
          const std::string where = located(source, kv.first.Mark());
          const std::string message =
              "duplicate key '" + kv.first.Scalar() + "'" + first + ": a key may appear once in a map";
          throw ConfigError(where, kv.first.Scalar(), message, where + ": " + message);
        }
      } else {
        check_node(kv.first, source, budget, depth + 1);
      }
      check_node(kv.second, source, budget, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& e : node) check_node(e, source, budget, depth + 1);
  }
}

}  // namespace

void check_unique_keys(const YAML::Node& root, const std::string& source) {
  std::size_t budget = 1000000;
  check_node(root, source, budget, 0);
}

YAML::Node parse_yaml_text(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError::located(located(source, e.mark), "", "", "invalid YAML: " + e.msg);
  }
  check_unique_keys(root, source);
  return root;
}

}  // namespace vacgrasp
