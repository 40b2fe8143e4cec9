#include "common/config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace dr {

std::string repositoryRoot() {
  if (const char* env = std::getenv("DR_ROOT")) return env;
  return DR_SOURCE_DIR;
}

std::string alphapilotDataDir(const std::string& given) {
  const char* env = std::getenv("DR_ALPHAPILOT_DATA");
  std::error_code ec;  // the clone's sibling shared/, through the workspace's symlink if built there
  const std::string fallback =
      (std::filesystem::weakly_canonical(repositoryRoot() + "/..", ec) / "shared" / "alphapilot").string();
  std::string dir, source;
  if (!given.empty()) dir = given, source = "the given folder";
  else if (env && *env) dir = env, source = "DR_ALPHAPILOT_DATA";
  else dir = fallback, source = "the default folder";
  if (std::ifstream(dir + "/challenge_final.yaml")) return dir;
  throw ConfigError("AlphaPilot data not found: " + source + " '" + dir +
                    "' has no challenge_final.yaml (tried: given folder '" + given + "', DR_ALPHAPILOT_DATA='" +
                    (env ? env : "") + "', default '" + fallback +
                    "'). Point the stack at FlightGoggles' AlphaPilot files with DR_ALPHAPILOT_DATA=DIR, "
                    "the tools' --data DIR or the launch argument alphapilot_data:=DIR");
}

std::string alphapilotFile(const std::string& path, const std::string& given) {
  if (!path.empty() && path[0] == '/') return path;
  return alphapilotDataDir(given) + "/" + path;
}

namespace {
// yaml-cpp keeps both entries of a key written twice and answers lookups with the first: a file
// that says two things is refused instead. Map keys must be scalars (names), at any depth.
void checkKeys(const YAML::Node& n, const std::string& file, const std::string& path, int depth = 0) {
  if (depth > 64) throw ConfigError(file + ": nested deeper than 64 levels at '" + path + "'");
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) checkKeys(n[i], file, path + "[" + std::to_string(i) + "]", depth + 1);
  } else if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar())
        throw ConfigError(file + ": a key under '" + path + "' is not a name (a list or a map is used as a key)");
      const std::string key = path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
      if (!seen.insert(kv.first.Scalar()).second) throw ConfigError(file + ": key '" + key + "' is given twice");
      checkKeys(kv.second, file, key, depth + 1);
    }
  }
}
}  // namespace

YamlFile YamlFile::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return fromString(text.str(), path);
}

YamlFile YamlFile::fromString(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": malformed YAML: " + e.what());
  }
  checkKeys(root, name, "");
  return YamlFile(root, name, "");
}

namespace {
size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> d(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = d[0];
    d[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return d[b.size()];
}

// Of `names`, the one nearest to `key` if it is near enough to be a misspelling of it ("" if none).
std::string nearest(const std::string& key, const std::vector<std::string>& names) {
  std::string best;
  size_t d = std::max<size_t>(3, key.size() / 3) + 1;
  for (const std::string& n : names) {
    const size_t e = editDistance(key, n);
    if (e < d) d = e, best = n;
  }
  return best;
}
}  // namespace

std::string YamlFile::where(const std::string& key) const {
  return file_ + ": key '" + prefix_ + key + "'";
}

void YamlFile::fail(const std::string& key, const std::string& msg) const {
  throw ConfigError(where(key) + ": " + msg);
}

bool YamlFile::has(const std::string& key) const {
  ask(key);
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

YAML::Node YamlFile::get(const std::string& key) const {
  ask(key);
  if (!node_.IsMap()) throw ConfigError(file_ + ": '" + prefix_ + "' is not a map");
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) {
    std::vector<std::string> present;
    for (const auto& kv : node_) present.push_back(kv.first.Scalar());
    const std::string near = nearest(key, present);
    fail(key, near.empty() ? "missing" : "missing (the file has '" + prefix_ + near + "')");
  }
  return n;
}

YamlFile YamlFile::child(const std::string& key) const {
  YAML::Node n = get(key);
  if (!n.IsMap()) fail(key, "expected a map");
  YamlFile c(n, file_, prefix_ + key + ".");
  c.asked_ = asked_;
  return c;
}

std::vector<std::string> YamlFile::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) ask(out.emplace_back(kv.first.Scalar()));  // keys are scalars (checkKeys)
  return out;
}

void YamlFile::refuseUnknownKeys() const { refuseUnknown(node_, prefix_); }

void YamlFile::refuseUnknown(const YAML::Node& n, const std::string& prefix) const {
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string key = prefix + kv.first.Scalar();
    if (asked_->count(key)) {
      refuseUnknown(kv.second, key + ".");
      continue;
    }
    std::vector<std::string> known;
    for (const std::string& k : *asked_)
      if (k.compare(0, prefix.size(), prefix) == 0 && k.find('.', prefix.size()) == std::string::npos)
        known.push_back(k.substr(prefix.size()));
    const std::string near = nearest(kv.first.Scalar(), known);
    throw ConfigError(file_ + ": key '" + key + "' is not a known key" +
                      (near.empty() ? std::string(" (nothing reads it)") : " (did you mean '" + prefix + near + "'?)"));
  }
}

namespace {
// The node as a T; else the key fails: "<what> '<node>' is not <kind>".
template <class T>
T as(const YamlFile& y, const std::string& key, const YAML::Node& n, const char* what, const char* kind) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    y.fail(key, std::string(what) + " '" + YamlFile::show(n) + "' is not " + kind);
  }
}

// The key fails unless v is finite and within [min, max] (`shown`: v as the message gives it).
template <class T>
void checkRange(const YamlFile& y, const std::string& key, T v, const std::string& shown, T min, T max) {
  if (std::isfinite(static_cast<double>(v)) && v >= min && v <= max) return;
  std::stringstream s;
  s << "value " << shown << " outside the allowed range [" << min << ", " << max << "]";
  y.fail(key, s.str());
}
}  // namespace

double YamlFile::getDouble(const std::string& key, double min, double max) const {
  const YAML::Node n = get(key);
  const double v = as<double>(*this, key, n, "value", "a number");
  checkRange(*this, key, v, show(n), min, max);
  return v;
}

int YamlFile::getInt(const std::string& key, int min, int max) const {
  const int v = as<int>(*this, key, get(key), "value", "an integer");
  checkRange(*this, key, v, std::to_string(v), min, max);
  return v;
}

bool YamlFile::getBool(const std::string& key) const { return as<bool>(*this, key, get(key), "value", "true/false"); }

std::string YamlFile::getString(const std::string& key) const {
  YAML::Node n = get(key);
  if (!n.IsScalar()) fail(key, "expected a string, got '" + show(n) + "'");
  return n.as<std::string>();
}

std::string YamlFile::getEnum(const std::string& key, const std::vector<std::string>& allowed) const {
  const std::string v = getString(key);
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
  fail(key, "value '" + v + "' is not one of " + list);
}

std::vector<double> YamlFile::getDoubles(const std::string& key, size_t count) const {
  YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list of numbers, got '" + show(n) + "'");
  if (count && n.size() != count)
    fail(key, "expected " + std::to_string(count) + " numbers, got " + std::to_string(n.size()));
  std::vector<double> out;
  for (const auto& e : n) {
    const double v = as<double>(*this, key, e, "element", "a number");
    if (!std::isfinite(v)) fail(key, "element '" + show(e) + "' is not finite");
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> YamlFile::getStrings(const std::string& key) const {
  YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list of strings, got '" + show(n) + "'");
  std::vector<std::string> out;
  for (const auto& e : n) {
    if (!e.IsScalar()) fail(key, "element '" + show(e) + "' is not a string");
    out.push_back(e.Scalar());
  }
  return out;
}

Eigen::Vector3d YamlFile::getVector3(const std::string& key) const {
  return Eigen::Vector3d(getDoubles(key, 3).data());
}

}  // namespace dr
