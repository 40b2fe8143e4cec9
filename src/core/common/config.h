// YAML loading with validation, every error naming the file, the key and the value: the one place where parameter
// files are read. A module's params struct has a static fromYaml(const YamlFile&) built from these helpers; an
// optional key's default is the struct member's initializer (y.getDouble("key", p.key, min, max)).
#pragma once
#include <Eigen/Dense>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace dr {

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

// A parsed YAML file (or a sub-map of one) that remembers where it came from.
class YamlFile {
 public:
  // Throws ConfigError if the file is missing or not valid YAML.
  static YamlFile load(const std::string& path);
  static YamlFile fromString(const std::string& text, const std::string& name = "<string>");
  YamlFile(YAML::Node node, std::string file, std::string prefix)
      : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)),
        asked_(std::make_shared<std::set<std::string>>()) {}

  bool has(const std::string& key) const;
  YamlFile child(const std::string& key) const;  // throws if missing / not a map
  std::vector<std::string> keys() const;

  // Required scalars, checked against an inclusive range (and finiteness); with a default `def`, optional.
  double getDouble(const std::string& key, double min, double max) const;
  double getDouble(const std::string& key, double def, double min, double max) const {
    return has(key) ? getDouble(key, min, max) : def;
  }
  int getInt(const std::string& key, int min, int max) const;
  int getInt(const std::string& key, int def, int min, int max) const { return has(key) ? getInt(key, min, max) : def; }
  bool getBool(const std::string& key) const;
  bool getBool(const std::string& key, bool def) const { return has(key) ? getBool(key) : def; }
  std::string getString(const std::string& key) const;
  std::string getString(const std::string& key, const std::string& def) const {
    return has(key) ? getString(key) : def;
  }
  // One of a fixed set of words.
  std::string getEnum(const std::string& key, const std::vector<std::string>& allowed) const;
  std::string getEnum(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) const {
    return has(key) ? getEnum(key, allowed) : def;
  }
  std::vector<double> getDoubles(const std::string& key, size_t count) const;  // count 0 = any
  std::vector<std::string> getStrings(const std::string& key) const;
  Eigen::Vector3d getVector3(const std::string& key) const;

  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }
  std::string where(const std::string& key) const;  // "file: key a.b.c"
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const;
  static std::string show(const YAML::Node& n) { return YAML::Dump(n); }  // a value as the file writes it, for messages
  // Strict files: the views of one file share the keys asked of them (has, get*, child; keys() asks every key of
  // its map). Refuses (ConfigError) the first key under this view that no one asked for, naming the file, the key
  // and the nearest key that was asked for: call it once every loader of the file has read it.
  void refuseUnknownKeys() const;

 private:
  YAML::Node get(const std::string& key) const;
  void ask(const std::string& key) const { asked_->insert(prefix_ + key); }
  void refuseUnknown(const YAML::Node& n, const std::string& prefix) const;
  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::shared_ptr<std::set<std::string>> asked_;  // full keys (a.b.c)
};

// The repository root holding config/: $DR_ROOT if set, else the source tree this was built from.
// Tools default their config paths to it (each also takes an explicit path).
std::string repositoryRoot();

// Where FlightGoggles' AlphaPilot data lives (challenge file, nominal gates, official draws, test
// vectors; never copied into this repository). The first of: `given` (a tool flag or node parameter,
// if not empty), $DR_ALPHAPILOT_DATA, <repository root>/../shared/alphapilot. Throws ConfigError
// naming every place tried when the chosen folder has no challenge_final.yaml.
std::string alphapilotDataDir(const std::string& given = "");
// A file of that folder: an absolute path is kept, a relative one is taken inside the folder.
std::string alphapilotFile(const std::string& path, const std::string& given = "");

}  // namespace dr
