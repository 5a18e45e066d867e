// Scenario files: YAML read into a located tree, with includes, command-line overrides, typed and
// range-checked access, and errors that name the file, line, key path, what was expected and found.
//
// Every key is read (and thereby documented) in exactly one place: the reader of the part that owns it.
// A Section in documenting mode records each key (type, default, unit, range, text) instead of reading,
// which is how `sortsim scenario-reference` writes docs/scenario-reference.md. Defaults that a reader
// applies are written back into the tree, so the resolved scenario written to every run is complete.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace sortsim::config {

struct Location {
  std::string file;  // file path, "--set" for the command line, "default" for applied defaults
  int line = 0;      // 1-based; 0 when unknown
  int column = 0;
  std::string str() const;  // "file:line:col"
};

// Raised for every bad input in a scenario. what() is the full, user-facing message.
class Error : public std::runtime_error {
 public:
  Error(const Location& where, const std::string& key_path, const std::string& expected,
        const std::string& found);
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Allowed interval of a number. Unbounded by default.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range at_least(double a) { return {a, std::numeric_limits<double>::infinity(), false, false}; }
  static Range above(double a) { return {a, std::numeric_limits<double>::infinity(), true, false}; }
  static Range between(double a, double b) { return {a, b, false, false}; }
  static Range fraction() { return {0.0, 1.0, false, false}; }
  bool contains(double x) const;
  std::string str() const;  // "> 0", "in [0, 1]", ...
};

// What a key means: its unit (SI, or _px/_frames spelled out) and one sentence of documentation.
struct Doc {
  const char* unit = "";
  const char* text = "";
  Range range = {};
};

struct Node;  // located YAML tree (core/src/config_tree.hpp)
class Documenter;

class Section {
 public:
  // Optional keys: absent -> the default, which is written back into the resolved tree.
  double get(const std::string& key, double default_value, const Doc& doc);
  int get(const std::string& key, int default_value, const Doc& doc);
  long long get_int64(const std::string& key, long long default_value, const Doc& doc);
  bool get(const std::string& key, bool default_value, const Doc& doc);
  std::string get(const std::string& key, const std::string& default_value, const Doc& doc);
  std::string get(const std::string& key, const char* default_value, const Doc& doc) {
    return get(key, std::string(default_value), doc);
  }
  Eigen::Vector3d get(const std::string& key, const Eigen::Vector3d& default_value, const Doc& doc);
  std::vector<double> get(const std::string& key, const std::vector<double>& default_value,
                          const Doc& doc);
  // A string from a fixed set (model names and the like); the error lists the valid ones.
  std::string choice(const std::string& key, const std::string& default_value,
                     const std::vector<std::string>& choices, const Doc& doc);

  // Required keys: absent -> Error naming the key and where it should have been.
  double require_double(const std::string& key, const Doc& doc);
  int require_int(const std::string& key, const Doc& doc);
  std::string require_string(const std::string& key, const Doc& doc);
  Eigen::Vector3d require_vector3(const std::string& key, const Doc& doc);

  // Sub-mapping. Absent -> an empty section (all its keys take defaults) unless required.
  Section section(const std::string& key, const char* doc, bool required = false);
  // Mapping whose keys are names chosen by the user (particle classes, hoppers ...). Each entry is a
  // section; `entry_doc` documents what one entry is. In documenting mode one entry named "<name>".
  std::vector<std::pair<std::string, Section>> named_sections(const std::string& key,
                                                               const char* doc,
                                                               const char* entry_doc,
                                                               bool required = false);
  // Sequence of mappings.
  std::vector<Section> list(const std::string& key, const char* doc, bool required = false);

  bool has(const std::string& key) const;
  // Marks `key` as valid here without reading it (the settings of an alternative not chosen, e.g.
  // another algorithm's section): it is kept in the resolved scenario but its keys are not checked.
  void ignore(const std::string& key);
  bool documenting() const { return doc_ != nullptr; }
  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const;
  Location location() const;                          // where this section is
  Location location_of(const std::string& key) const;  // where key's value is (or this section)

  // Cross-key checks: raises Error at `key` unless ok. No-op in documenting mode.
  void check(bool ok, const std::string& key, const std::string& expected,
             const std::string& found) const;
  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& found) const;

  // Every key present in this mapping must have been read (by any reader of this mapping); else
  // Error naming the key and the valid ones. Scenario::check_unknown_keys() does it for the whole
  // tree once every part has read its keys.
  void done();

  Section(Node* node, std::string path, Location parent_location, Documenter* doc);
  Section() = default;

 private:
  Node* find(const std::string& key) const;
  Node* find_or_add(const std::string& key);
  void mark(const std::string& key);
  Node* node_ = nullptr;
  std::string path_;
  Location parent_location_;
  Documenter* doc_ = nullptr;
};

// A scenario: a YAML file with its includes merged, plus command-line overrides.
//   include: base.yaml        (or a list; paths relative to the including file; later wins)
// Mappings merge key by key; a scalar or sequence replaces what the base had.
class Scenario {
 public:
  static Scenario load(const std::string& path);
  static Scenario from_string(const std::string& yaml_text, const std::string& name);
  Scenario();
  ~Scenario();
  Scenario(Scenario&&) noexcept;
  Scenario& operator=(Scenario&&) noexcept;
  Scenario(const Scenario&);

  // "a.b.c=value"; value is YAML ("5e-6", "[0,0,-9.81]", "true"). Raises Error on bad syntax.
  void set(const std::string& assignment);
  Section root();
  // After all parts have read: every key in every section a reader opened must be known there.
  void check_unknown_keys() const;
  // The resolved tree (includes merged, overrides and read defaults applied) as YAML.
  std::string to_yaml() const;
  const std::string& file() const { return file_; }

 private:
  std::unique_ptr<Node> root_;
  std::string file_;
};

// Collects the documentation of every key while readers run in documenting mode.
class Documenter {
 public:
  struct Entry {
    std::string path, type, default_value, unit, range, text;
    bool required = false;
    bool is_section = false;
  };
  void add(Entry e);
  const std::vector<Entry>& entries() const { return entries_; }
  Section root();
  std::string markdown() const;  // the scenario reference
  Documenter();
  ~Documenter();

 private:
  std::vector<Entry> entries_;
  std::unique_ptr<Node> empty_;
};

// Shortest decimal text that reads back to the same double (used for resolved files and JSON).
std::string format_double(double x);

}  // namespace sortsim::config
