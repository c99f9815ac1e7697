#include "rtmanip/io/scenario.hpp"
#include "rtmanip/io/format.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace rtmanip::io {

ScenarioError::ScenarioError(std::string file, int line, std::string key,
                             const std::string& message)
    : std::runtime_error(file + ":" + (line > 0 ? std::to_string(line) + ":" : std::string()) +
                         (key.empty() ? std::string() : " " + key + ":") + " " + message),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

namespace {

/// What all Params of one document share: the file name and the overridden paths.
struct Document {
  std::string file;
  std::set<std::string> overridden;  // dotted paths given with --set
};

std::string join_path(const std::string& prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  if (key.empty()) return prefix;
  return prefix + "." + std::string(key);
}

int line_of(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

std::function<void(const std::string&)>& key_log() {
  static std::function<void(const std::string&)> log;
  return log;
}

/// "model.links[2].a_m" -> "model.links[].a_m".
std::string normalized_path(const std::string& p) {
  std::string out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    out += p[i];
    if (p[i] == '[') {
      while (i + 1 < p.size() && p[i + 1] != ']') ++i;
    }
  }
  return out;
}

}  // namespace

struct Params::Impl {
  std::shared_ptr<Document> doc;
  YAML::Node node;
  std::string path;
  int line = 0;               // where this mapping starts
  bool bracket_keys = false;  // keys the author chooses: "<path>[<key>]", logged "<path>[]"
  mutable std::set<std::string> used;
  mutable std::map<std::string, std::shared_ptr<Impl>> children;

  [[nodiscard]] std::string key_path(std::string_view key) const {
    if (bracket_keys && !key.empty()) return path + "[" + std::string(key) + "]";
    return join_path(path, key);
  }

  [[nodiscard]] bool overridden(const std::string& full) const {
    for (const auto& o : doc->overridden) {
      if (full == o || full.rfind(o + ".", 0) == 0 || o.rfind(full + ".", 0) == 0) return true;
    }
    return false;
  }

  [[noreturn]] void fail_at(std::string_view key, const YAML::Node* value,
                            const std::string& message) const {
    const std::string full = key_path(key);
    int ln = line;
    if (value != nullptr && value->IsDefined()) ln = line_of(*value);
    if (!key.empty() && overridden(full)) {
      throw ScenarioError(doc->file, 0, full, message + " (value given with --set)");
    }
    throw ScenarioError(doc->file, ln, full.empty() ? "(document)" : full, message);
  }

  // Marks a key as read (and reports its path to the key log, if one is set).
  void mark(std::string_view key) const {
    used.insert(std::string(key));
    if (const auto& log = key_log(); log) log(normalized_path(key_path(key)));
  }

  // Looks up a key, marking it used. Returns an undefined node if absent.
  [[nodiscard]] YAML::Node get(std::string_view key) const {
    mark(key);
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node n = node[std::string(key)];
    return n;
  }

  [[nodiscard]] YAML::Node require(std::string_view key) const {
    YAML::Node n = get(key);
    if (!n.IsDefined() || n.IsNull()) fail_at(key, nullptr, "missing required key");
    return n;
  }

  [[nodiscard]] double to_number(std::string_view key, const YAML::Node& n) const {
    if (!n.IsScalar()) fail_at(key, &n, "expected a number, got " + describe(n));
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail_at(key, &n, "expected a number, got " + describe(n));
    }
    if (!std::isfinite(v)) fail_at(key, &n, "must be a finite number, got " + describe(n));
    return v;
  }

  [[nodiscard]] long to_integer(std::string_view key, const YAML::Node& n) const {
    if (!n.IsScalar()) fail_at(key, &n, "expected an integer, got " + describe(n));
    try {
      return n.as<long>();
    } catch (const YAML::Exception&) {
      fail_at(key, &n, "expected an integer, got " + describe(n));
    }
  }

  [[nodiscard]] bool to_bool(std::string_view key, const YAML::Node& n) const {
    if (!n.IsScalar()) fail_at(key, &n, "expected true or false, got " + describe(n));
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail_at(key, &n, "expected true or false, got " + describe(n));
    }
  }

  [[nodiscard]] std::string to_text(std::string_view key, const YAML::Node& n) const {
    if (!n.IsScalar()) fail_at(key, &n, "expected a string, got " + describe(n));
    return n.Scalar();
  }

  [[nodiscard]] std::vector<double> to_numbers(std::string_view key, const YAML::Node& n,
                                               std::size_t expected) const {
    if (!n.IsSequence()) fail_at(key, &n, "expected a list of numbers, got " + describe(n));
    if (n.size() == 0) fail_at(key, &n, "expected a non-empty list of numbers");
    if (expected != 0 && n.size() != expected) {
      fail_at(key, &n,
              "expected " + std::to_string(expected) + " numbers, got " + std::to_string(n.size()));
    }
    std::vector<double> out;
    out.reserve(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node item = n[i];
      if (!item.IsScalar()) {
        fail_at(key, &item,
                "item " + std::to_string(i) + ": expected a number, got " + describe(item));
      }
      double v = 0.0;
      try {
        v = item.as<double>();
      } catch (const YAML::Exception&) {
        fail_at(key, &item,
                "item " + std::to_string(i) + ": expected a number, got " + describe(item));
      }
      if (!std::isfinite(v)) {
        fail_at(key, &item,
                "item " + std::to_string(i) + ": must be finite, got " + describe(item));
      }
      out.push_back(v);
    }
    return out;
  }

  // The line of `key` itself in this mapping (0 if absent).
  [[nodiscard]] int key_line(std::string_view key) const {
    if (!node.IsMap()) return 0;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (it->first.Scalar() == key) return line_of(it->first);
    }
    return 0;
  }

  // A child mapping; `line` is where it is named (its key's line), which is where a missing
  // key of that mapping is reported.
  [[nodiscard]] std::shared_ptr<Impl> make_child(const std::string& name, YAML::Node n,
                                                 std::string child_path, int at_line) const {
    auto it = children.find(name);
    if (it != children.end()) return it->second;
    auto c = std::make_shared<Impl>();
    c->doc = doc;
    c->node = n;
    c->path = std::move(child_path);
    c->line = at_line > 0 ? at_line : line_of(c->node);
    children.emplace(name, c);
    return c;
  }

  void finish() const {
    if (!node.IsMap()) return;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (used.count(k) == 0) {
        const std::string full = key_path(k);
        if (overridden(full)) {
          throw ScenarioError(doc->file, 0, full, "unknown key (given with --set)");
        }
        throw ScenarioError(doc->file, line_of(it->first), full, "unknown key");
      }
    }
    for (const auto& [name, child] : children) child->finish();
  }
};

Params::Params() : impl_(std::make_shared<Impl>()) {
  impl_->doc = std::make_shared<Document>();
  impl_->node = YAML::Node(YAML::NodeType::Map);
}
Params::Params(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

double Params::number(std::string_view key) const {
  return impl_->to_number(key, impl_->require(key));
}
double Params::positive(std::string_view key) const {
  const YAML::Node n = impl_->require(key);
  const double v = impl_->to_number(key, n);
  if (!(v > 0.0)) impl_->fail_at(key, &n, "must be > 0, got " + io::format_number(v));
  return v;
}
double Params::non_negative(std::string_view key) const {
  const YAML::Node n = impl_->require(key);
  const double v = impl_->to_number(key, n);
  if (v < 0.0) impl_->fail_at(key, &n, "must be >= 0, got " + io::format_number(v));
  return v;
}
long Params::integer(std::string_view key) const {
  return impl_->to_integer(key, impl_->require(key));
}
std::string Params::text(std::string_view key) const {
  return impl_->to_text(key, impl_->require(key));
}
bool Params::boolean(std::string_view key) const {
  return impl_->to_bool(key, impl_->require(key));
}
std::vector<double> Params::numbers(std::string_view key, std::size_t expected_size) const {
  return impl_->to_numbers(key, impl_->require(key), expected_size);
}

std::vector<std::string> Params::texts(std::string_view key) const {
  const YAML::Node n = impl_->require(key);
  if (!n.IsSequence() || n.size() == 0)
    impl_->fail_at(key, &n, "expected a non-empty list of strings, got " + describe(n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node item = n[i];
    if (!item.IsScalar())
      impl_->fail_at(key, &item,
                     "item " + std::to_string(i) + ": expected a string, got " + describe(item));
    out.push_back(item.Scalar());
  }
  return out;
}

bool Params::has(std::string_view key) const {
  if (!impl_->node.IsMap()) return false;
  const YAML::Node n = impl_->node[std::string(key)];
  return n.IsDefined() && !n.IsNull();
}
bool Params::is_list(std::string_view key) const {
  if (!impl_->node.IsMap()) return false;
  const YAML::Node n = impl_->node[std::string(key)];
  return n.IsDefined() && n.IsSequence();
}
bool Params::is_mapping(std::string_view key) const {
  if (!impl_->node.IsMap()) return false;
  const YAML::Node n = impl_->node[std::string(key)];
  return n.IsDefined() && n.IsMap();
}
int Params::line(std::string_view key) const { return impl_->key_line(key); }

double Params::number(std::string_view key, double fallback) const {
  return has(key) ? number(key) : (impl_->mark(key), fallback);
}
double Params::positive(std::string_view key, double fallback) const {
  return has(key) ? positive(key) : (impl_->mark(key), fallback);
}
double Params::non_negative(std::string_view key, double fallback) const {
  return has(key) ? non_negative(key) : (impl_->mark(key), fallback);
}
long Params::integer(std::string_view key, long fallback) const {
  return has(key) ? integer(key) : (impl_->mark(key), fallback);
}
std::string Params::text(std::string_view key, std::string fallback) const {
  return has(key) ? text(key) : (impl_->mark(key), std::move(fallback));
}
bool Params::boolean(std::string_view key, bool fallback) const {
  return has(key) ? boolean(key) : (impl_->mark(key), fallback);
}
std::vector<double> Params::numbers(std::string_view key, std::vector<double> fallback,
                                    std::size_t expected_size) const {
  return has(key) ? numbers(key, expected_size) : (impl_->mark(key), std::move(fallback));
}
std::string Params::choice(std::string_view key, const std::vector<std::string>& choices,
                           std::string fallback) const {
  std::string v = text(key, std::move(fallback));
  for (const auto& c : choices) {
    if (c == v) return v;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  const YAML::Node n = impl_->get(key);
  impl_->fail_at(key, &n, "must be one of {" + list + "}, got '" + v + "'");
}

Params Params::child(std::string_view key) const {
  const YAML::Node n = impl_->require(key);
  if (!n.IsMap()) impl_->fail_at(key, &n, "expected a mapping, got " + describe(n));
  return Params(impl_->make_child(std::string(key), n, impl_->key_path(key), impl_->key_line(key)));
}
Params Params::named_entries(std::string_view key) const {
  const YAML::Node n = impl_->require(key);
  if (!n.IsMap()) impl_->fail_at(key, &n, "expected a mapping, got " + describe(n));
  auto c = impl_->make_child(std::string(key), n, impl_->key_path(key), impl_->key_line(key));
  c->bracket_keys = true;
  return Params(c);
}
std::optional<Params> Params::optional_child(std::string_view key) const {
  if (!has(key)) {
    impl_->mark(key);
    return std::nullopt;
  }
  return child(key);
}
std::vector<Params> Params::list(std::string_view key) const {
  const YAML::Node n = impl_->require(key);
  if (!n.IsSequence()) impl_->fail_at(key, &n, "expected a list of mappings, got " + describe(n));
  std::vector<Params> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node item = n[i];
    const std::string item_path = impl_->key_path(key) + "[" + std::to_string(i) + "]";
    if (!item.IsMap())
      impl_->fail_at(key, &item, "item " + std::to_string(i) + ": expected a mapping");
    out.push_back(Params(impl_->make_child(std::string(key) + "[" + std::to_string(i) + "]", item,
                                           item_path, line_of(item))));
  }
  return out;
}
std::vector<std::string> Params::keys() const {
  std::vector<std::string> out;
  if (!impl_->node.IsMap()) return out;
  for (auto it = impl_->node.begin(); it != impl_->node.end(); ++it)
    out.push_back(it->first.Scalar());
  return out;
}
std::string Params::path(std::string_view key) const { return impl_->key_path(key); }
const std::string& Params::file() const { return impl_->doc->file; }
void Params::fail(std::string_view key, const std::string& message) const {
  if (key.empty()) impl_->fail_at(key, nullptr, message);
  const YAML::Node n = impl_->node.IsMap() ? impl_->node[std::string(key)] : YAML::Node();
  impl_->fail_at(key, &n, message);
}
void Params::finish() const { impl_->finish(); }

void set_key_log(std::function<void(const std::string&)> log) { key_log() = std::move(log); }

Override parse_override(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw ScenarioError("--set", 0, std::string(text), "expected key.path=value");
  }
  Override o{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
  std::size_t start = 0;
  while (true) {
    const auto dot = o.path.find('.', start);
    const std::string seg =
        o.path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (seg.empty()) throw ScenarioError("--set", 0, o.path, "empty key in the path");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return o;
}

const std::vector<std::string>& integrator_names() {
  static const std::vector<std::string> names{"euler", "heun", "rk4", "semi_implicit_euler",
                                              "cvode"};
  return names;
}

struct ScenarioLoader {
  static std::vector<std::string> split(const std::string& path) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
      const auto dot = path.find('.', start);
      out.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    return out;
  }

  static bool is_index(const std::string& s) {
    return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
  }

  // Passing nodes by value shares them (yaml-cpp nodes are handles); assignment is avoided
  // on purpose, because Node::operator= writes through the handle.
  static void set_path(YAML::Node node, const std::vector<std::string>& segs, std::size_t i,
                       const YAML::Node& value, const std::string& file, const std::string& full) {
    const std::string& seg = segs[i];
    const bool last = i + 1 == segs.size();
    if (node.IsSequence()) {
      // At most 9 digits, so the number fits whatever it is (std::stoul would throw).
      if (!is_index(seg) || seg.size() > 9 || std::stoul(seg) >= node.size()) {
        throw ScenarioError(file, 0, full, "--set: '" + seg + "' is not an index of that list");
      }
      const std::size_t idx = std::stoul(seg);
      if (last) {
        node[idx] = value;
      } else {
        set_path(node[idx], segs, i + 1, value, file, full);
      }
      return;
    }
    if (!node.IsMap() && !node.IsNull()) {
      throw ScenarioError(file, 0, full, "--set: the parent of '" + seg + "' is not a mapping");
    }
    if (last) {
      node[seg] = value;
      return;
    }
    if (!node[seg].IsDefined() || node[seg].IsNull()) node[seg] = YAML::Node(YAML::NodeType::Map);
    set_path(node[seg], segs, i + 1, value, file, full);
  }

  static void apply(YAML::Node root, const std::string& file,
                    const std::vector<Override>& overrides, std::set<std::string>* paths) {
    for (const auto& o : overrides) {
      YAML::Node value;
      try {
        value = YAML::Load(o.value);
      } catch (const YAML::Exception& e) {
        throw ScenarioError(file, 0, o.path,
                            "--set value '" + o.value + "' is not valid YAML: " + e.msg);
      }
      if (!value.IsDefined() || value.IsNull()) {
        throw ScenarioError(file, 0, o.path, "--set needs a value");
      }
      set_path(root, split(o.path), 0, value, file, o.path);
      if (paths != nullptr) paths->insert(o.path);
    }
  }

  static Scenario load(YAML::Node root, const std::string& file,
                       const std::vector<Override>& overrides) {
    auto doc = std::make_shared<Document>();
    doc->file = file;
    if (!root.IsMap()) {
      throw ScenarioError(file, line_of(root), "(document)", "a scenario must be a YAML mapping");
    }
    apply(root, file, overrides, &doc->overridden);
    auto impl = std::make_shared<Params::Impl>();
    impl->doc = doc;
    impl->node = root;
    impl->line = 1;
    Params p(impl);

    Scenario s;
    s.file = file;
    s.root = p;
    s.name = p.text("name");
    if (s.name.empty() || s.name.find_first_of("/\\") != std::string::npos) {
      p.fail("name", "must be a non-empty name without slashes");
    }
    s.description = p.text("description", "");
    s.sample_time_s = p.positive("sample_time_s");
    s.duration_s = p.positive("duration_s");
    s.integrator = p.choice("integrator", integrator_names(), "rk4");
    const long substeps = p.integer("substeps", 1);
    if (substeps < 1 || substeps > 100000) p.fail("substeps", "must be an integer in [1, 100000]");
    s.substeps = static_cast<int>(substeps);
    s.model = p.child("model");
    s.model_type = s.model.text("type");
    if (auto c = p.optional_child("controller")) {
      s.controller = *c;
      s.controller_type = s.controller.text("type");
    } else {
      // No controller: block. An empty mapping of this document, so that a message about
      // it (e.g. an analysis that needs a controller) still names the file.
      auto none = std::make_shared<Params::Impl>();
      none->doc = impl->doc;
      none->node = YAML::Node(YAML::NodeType::Map);
      none->path = "controller";
      none->line = 1;
      s.controller = Params(none);
      s.controller_type = "";
    }
    return s;
  }
};

Scenario load_scenario_text(const std::string& yaml, const std::string& display_name,
                            const std::vector<Override>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(display_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "(syntax)", e.msg);
  }
  Scenario s = ScenarioLoader::load(root, display_name, overrides);
  s.source = yaml;
  s.overrides = overrides;
  return s;
}

Scenario reload(const Scenario& scenario, const std::vector<Override>& more) {
  std::vector<Override> all = scenario.overrides;
  all.insert(all.end(), more.begin(), more.end());
  return load_scenario_text(scenario.source, scenario.file, all);
}

std::string scenario_yaml(const Scenario& scenario, const std::vector<Override>& more,
                          const std::vector<std::string>& drop) {
  YAML::Node root;
  try {
    root = YAML::Load(scenario.source);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(scenario.file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "(syntax)", e.msg);
  }
  if (!root.IsMap()) {
    throw ScenarioError(scenario.file, line_of(root), "(document)",
                        "a scenario must be a YAML mapping");
  }
  std::vector<Override> all = scenario.overrides;
  all.insert(all.end(), more.begin(), more.end());
  ScenarioLoader::apply(root, scenario.file, all, nullptr);
  for (const auto& k : drop) root.remove(k);
  YAML::Emitter out;
  out << root;
  if (!out.good())
    throw ScenarioError(scenario.file, 0, "(document)",
                        std::string("cannot write YAML: ") + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

namespace {

/// The node at a dotted path of the scenario's document with its overrides applied, or an
/// undefined node.
YAML::Node node_at(const Scenario& scenario, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(scenario.source);
  } catch (const YAML::Exception&) {
    return YAML::Node(YAML::NodeType::Undefined);
  }
  ScenarioLoader::apply(root, scenario.file, scenario.overrides, nullptr);
  YAML::Node n = root;
  for (const std::string& seg : ScenarioLoader::split(path)) {
    if (n.IsSequence()) {
      if (!ScenarioLoader::is_index(seg) || seg.size() > 9 || std::stoul(seg) >= n.size())
        return YAML::Node(YAML::NodeType::Undefined);
      n.reset(n[std::stoul(seg)]);  // rebinds the handle (operator= would write through it)
    } else if (n.IsMap()) {
      const YAML::Node next = n[seg];
      if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
      n.reset(next);
    } else {
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return n;
}

}  // namespace

std::optional<double> number_at(const Scenario& scenario, const std::string& path) {
  const YAML::Node n = node_at(scenario, path);
  if (!n.IsDefined() || !n.IsScalar()) return std::nullopt;
  try {
    const double v = n.as<double>();
    if (std::isfinite(v)) return v;
  } catch (const YAML::Exception&) {
  }
  return std::nullopt;
}

std::optional<std::string> yaml_at(const Scenario& scenario, const std::string& path) {
  const YAML::Node n = node_at(scenario, path);
  if (!n.IsDefined()) return std::nullopt;
  YAML::Emitter out;
  out << YAML::Flow << n;
  if (!out.good()) return std::nullopt;
  return std::string(out.c_str());
}

std::string override_number(double v) { return format_number(v, 17); }

std::string override_numbers(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + override_number(v[i]);
  return s + "]";
}

Scenario load_scenario(const std::string& file, const std::vector<Override>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw ScenarioError(file, 0, "(file)", "is a directory, not a scenario file");
  }
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw ScenarioError(file, 0, "(file)", "no such scenario file");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(file, 0, "(file)", "cannot read the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return load_scenario_text(text.str(), file, overrides);
}

}  // namespace rtmanip::io
