#include "foliate/bench/suite.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "foliate/core/error.hpp"
#include "foliate/core/random.hpp"

namespace foliate::bench {
namespace {

int line_of(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

class SuiteParser {
 public:
  SuiteParser(std::string source, const PlannerRegistry& registry)
      : source_(std::move(source)), registry_(registry) {}

  Suite parse(const std::string& yaml_text) {
    YAML::Node root;
    try {
      root = YAML::Load(yaml_text);
    } catch (const YAML::Exception& e) {
      throw InputError(source_, e.mark.line >= 0 ? e.mark.line + 1 : 0, "yaml", e.msg);
    }
    if (!root.IsMap()) throw InputError(source_, line_of(root), "suite", "expected a map at the top level");
    check_keys(root, "",
               {"name", "description", "scene", "tasks", "runs", "time_s", "seed", "cost", "planners",
                "published", "report"});
    Suite suite;
    suite.path = source_;
    suite.name = required_text(root, "name", "");
    if (root["description"]) suite.description = text(root["description"], "description");
    const std::string scene = required_text(root, "scene", "");
    const std::filesystem::path base = std::filesystem::path(source_).parent_path();
    suite.scene_path =
        std::filesystem::path(scene).is_absolute() ? scene : (base / scene).lexically_normal().string();
    if (root["runs"]) suite.runs = positive_int(root["runs"], "runs");
    if (root["time_s"]) suite.time_s = positive_real(root["time_s"], "time_s");
    if (root["seed"]) suite.seed = unsigned_int(root["seed"], "seed");
    if (root["cost"]) suite.cost = cost_model(root["cost"]);
    parse_tasks(root, suite);
    parse_planners(root, suite);
    if (root["published"]) parse_published(root["published"], suite);
    if (root["report"]) parse_report(root["report"], suite);
    return suite;
  }

 private:
  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& reason) const {
    throw InputError(source_, line_of(node), field, reason);
  }

  void check_keys(const YAML::Node& map, const std::string& prefix,
                  const std::set<std::string>& allowed) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        fail(kv.first, prefix + key, "unknown key (known: " + known + ")");
      }
    }
  }

  std::string text(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(node, field, "expected a text value");
    return node.Scalar();
  }

  std::string required_text(const YAML::Node& map, const std::string& key, const std::string& prefix) const {
    const YAML::Node node = map[key];
    if (!node) fail(map, prefix + key, "missing");
    std::string value = text(node, prefix + key);
    if (value.empty()) fail(node, prefix + key, "must not be empty");
    return value;
  }

  double real(const YAML::Node& node, const std::string& field) const {
    const std::string s = text(node, field);
    try {
      std::size_t used = 0;
      const double v = std::stod(s, &used);
      if (used == s.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    fail(node, field, "expected a finite number, got '" + s + "'");
  }

  double positive_real(const YAML::Node& node, const std::string& field) const {
    const double v = real(node, field);
    if (!(v > 0.0)) fail(node, field, "must be positive, got " + node.Scalar());
    return v;
  }

  long integer(const YAML::Node& node, const std::string& field) const {
    const std::string s = text(node, field);
    try {
      std::size_t used = 0;
      const long v = std::stol(s, &used);
      if (used == s.size()) return v;
    } catch (const std::exception&) {
    }
    fail(node, field, "expected an integer, got '" + s + "'");
  }

  int positive_int(const YAML::Node& node, const std::string& field) const {
    const long v = integer(node, field);
    if (v < 1 || v > 1000000) fail(node, field, "must be in [1, 1000000], got " + node.Scalar());
    return static_cast<int>(v);
  }

  std::uint64_t unsigned_int(const YAML::Node& node, const std::string& field) const {
    const std::string s = text(node, field);
    try {
      std::size_t used = 0;
      if (!s.empty() && s[0] != '-') {
        const unsigned long long v = std::stoull(s, &used);
        if (used == s.size()) return v;
      }
    } catch (const std::exception&) {
    }
    fail(node, field, "expected a non-negative integer, got '" + s + "'");
  }

  std::vector<std::string> text_list(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence()) fail(node, field, "expected a list");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < node.size(); ++i)
      out.push_back(text(node[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  CostModel cost_model(const YAML::Node& node) const {
    if (!node.IsMap()) fail(node, "cost", "expected a map");
    check_keys(node, "cost.", {"path_metric", "transition_cost"});
    CostModel cost;
    if (node["path_metric"]) {
      const std::string m = text(node["path_metric"], "cost.path_metric");
      if (m == "joint_length") {
        cost.path_metric = CostModel::PathMetric::kJointLength;
      } else if (m == "duration") {
        cost.path_metric = CostModel::PathMetric::kDuration;
      } else {
        fail(node["path_metric"], "cost.path_metric", "expected joint_length or duration, got '" + m + "'");
      }
    }
    if (node["transition_cost"]) {
      cost.transition_cost = real(node["transition_cost"], "cost.transition_cost");
      if (cost.transition_cost < 0.0) fail(node["transition_cost"], "cost.transition_cost", "must be >= 0");
    }
    return cost;
  }

  void parse_tasks(const YAML::Node& root, Suite& suite) const {
    const YAML::Node tasks = root["tasks"];
    if (!tasks) fail(root, "tasks", "missing");
    if (!tasks.IsSequence() || tasks.size() == 0)
      fail(tasks, "tasks", "expected a non-empty list of task names");
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const std::string name = text(tasks[i], "tasks[" + std::to_string(i) + "]");
      if (suite.task_lines.count(name)) fail(tasks[i], "tasks", "duplicate task '" + name + "'");
      suite.tasks.push_back(name);
      suite.task_lines[name] = line_of(tasks[i]);
    }
  }

  void parse_planners(const YAML::Node& root, Suite& suite) const {
    const YAML::Node planners = root["planners"];
    if (!planners) fail(root, "planners", "missing");
    if (!planners.IsSequence() || planners.size() == 0)
      fail(planners, "planners", "expected a non-empty list");
    std::set<std::string> names, families;
    for (std::size_t i = 0; i < planners.size(); ++i) {
      const YAML::Node entry = planners[i];
      const std::string prefix = "planners[" + std::to_string(i) + "].";
      if (!entry.IsMap()) fail(entry, "planners[" + std::to_string(i) + "]", "expected a map");
      check_keys(entry, prefix,
                 {"name", "type", "params", "sweep", "runs", "time_s", "tasks", "description"});
      SuitePlanner base;
      base.line = line_of(entry);
      base.type = required_text(entry, "type", prefix);
      const auto known = registry_.list();
      bool found = false;
      std::string known_names;
      for (const auto& [n, d] : known) {
        found = found || n == base.type;
        known_names += (known_names.empty() ? "" : ", ") + n;
      }
      if (!found)
        fail(entry["type"], prefix + "type",
             "unknown planner '" + base.type + "' (known: " + known_names + ")");
      base.family = entry["name"] ? text(entry["name"], prefix + "name") : base.type;
      if (base.family.empty()) fail(entry["name"], prefix + "name", "must not be empty");
      if (!families.insert(base.family).second)
        fail(entry, prefix + "name", "duplicate planner '" + base.family + "'");
      base.runs = entry["runs"] ? positive_int(entry["runs"], prefix + "runs") : suite.runs;
      base.time_s = entry["time_s"] ? positive_real(entry["time_s"], prefix + "time_s") : suite.time_s;
      if (entry["tasks"]) {
        for (const auto& t : text_list(entry["tasks"], prefix + "tasks")) {
          if (!suite.task_lines.count(t))
            fail(entry["tasks"], prefix + "tasks", "task '" + t + "' is not in the suite's tasks");
        }
        const auto subset = text_list(entry["tasks"], prefix + "tasks");
        for (const auto& t : suite.tasks) {
          if (std::find(subset.begin(), subset.end(), t) != subset.end()) base.tasks.push_back(t);
        }
      } else {
        base.tasks = suite.tasks;
      }
      if (const YAML::Node params = entry["params"]) {
        if (!params.IsMap()) fail(params, prefix + "params", "expected a map of key: value");
        for (const auto& kv : params) {
          const std::string key = kv.first.as<std::string>();
          base.params[key] = text(kv.second, prefix + "params." + key);
        }
      }
      std::vector<std::pair<std::string, std::vector<std::string>>> sweep;
      if (const YAML::Node s = entry["sweep"]) {
        if (!s.IsMap() || s.size() == 0) fail(s, prefix + "sweep", "expected a map of parameter: [values]");
        for (const auto& kv : s) {
          const std::string key = kv.first.as<std::string>();
          if (base.params.count(key)) fail(kv.first, prefix + "sweep." + key, "also given in params");
          auto values = text_list(kv.second, prefix + "sweep." + key);
          if (values.empty()) fail(kv.second, prefix + "sweep." + key, "expected at least one value");
          sweep.emplace_back(key, std::move(values));
        }
      }
      for (auto& planner : expand(base, sweep)) {
        if (!names.insert(planner.name).second)
          fail(entry, prefix + "name", "duplicate planner name '" + planner.name + "'");
        try {
          (void)registry_.make(planner.type, params_for_run(planner.params, 0));
        } catch (const InputError& e) {
          fail(entry, prefix + "params", planner.name + ": " + e.field() + ": " + e.reason());
        }
        suite.planners.push_back(std::move(planner));
      }
    }
  }

  static std::vector<SuitePlanner> expand(
      const SuitePlanner& base, const std::vector<std::pair<std::string, std::vector<std::string>>>& sweep) {
    std::vector<SuitePlanner> out{base};
    if (sweep.empty()) {
      out.front().name = base.family;
      return out;
    }
    for (const auto& [key, values] : sweep) {
      std::vector<SuitePlanner> next;
      for (const auto& p : out) {
        for (const auto& v : values) {
          SuitePlanner q = p;
          q.params[key] = v;
          q.sweep[key] = v;
          next.push_back(std::move(q));
        }
      }
      out = std::move(next);
    }
    for (auto& p : out) {
      // "{key}" placeholders in the entry's name take the values; otherwise
      // the values are appended as "[k=v,...]" in the sweep's order.
      std::string name = base.family;
      bool templated = false;
      for (const auto& [key, values] : sweep) {
        const std::string placeholder = "{" + key + "}";
        for (std::size_t pos; (pos = name.find(placeholder)) != std::string::npos;) {
          name.replace(pos, placeholder.size(), p.sweep.at(key));
          templated = true;
        }
      }
      if (!templated) {
        name += "[";
        for (std::size_t i = 0; i < sweep.size(); ++i) {
          name += (i ? "," : "") + sweep[i].first + "=" + p.sweep.at(sweep[i].first);
        }
        name += "]";
      }
      p.name = name;
    }
    return out;
  }

  void parse_published(const YAML::Node& node, Suite& suite) const {
    if (!node.IsSequence()) fail(node, "published", "expected a list");
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node e = node[i];
      const std::string prefix = "published[" + std::to_string(i) + "].";
      if (!e.IsMap()) fail(e, "published[" + std::to_string(i) + "]", "expected a map");
      check_keys(e, prefix,
                 {"task", "planner", "metric", "at_time_s", "mean", "sem", "success_rate", "runs", "source",
                  "note"});
      PublishedValue v;
      v.task = required_text(e, "task", prefix);
      if (!suite.task_lines.count(v.task))
        fail(e["task"], prefix + "task", "task '" + v.task + "' is not in the suite's tasks");
      v.planner = required_text(e, "planner", prefix);
      bool known = false;
      for (const auto& p : suite.planners) known = known || p.name == v.planner || p.family == v.planner;
      if (!known)
        fail(e["planner"], prefix + "planner", "planner '" + v.planner + "' is not in the suite's planners");
      v.metric = e["metric"] ? text(e["metric"], prefix + "metric") : "cost";
      if (e["at_time_s"]) v.at_time_s = positive_real(e["at_time_s"], prefix + "at_time_s");
      if (e["mean"]) v.mean = real(e["mean"], prefix + "mean");
      if (e["sem"]) {
        v.sem = real(e["sem"], prefix + "sem");
        if (*v.sem < 0.0) fail(e["sem"], prefix + "sem", "must be >= 0");
      }
      if (e["success_rate"]) {
        v.success_rate = real(e["success_rate"], prefix + "success_rate");
        if (*v.success_rate < 0.0 || *v.success_rate > 1.0)
          fail(e["success_rate"], prefix + "success_rate", "must be in [0, 1]");
      }
      if (e["runs"]) v.runs = positive_int(e["runs"], prefix + "runs");
      if (!v.mean && !v.success_rate)
        fail(e, prefix + "mean", "a published value needs mean or success_rate");
      if (e["source"]) v.source = text(e["source"], prefix + "source");
      if (e["note"]) v.note = text(e["note"], prefix + "note");
      suite.published.push_back(std::move(v));
    }
  }

  void parse_report(const YAML::Node& node, Suite& suite) const {
    if (!node.IsMap()) fail(node, "report", "expected a map");
    check_keys(node, "report.", {"metrics", "reference_planner", "normalize_metric", "at_times_s"});
    if (node["metrics"]) suite.report.metrics = text_list(node["metrics"], "report.metrics");
    if (node["reference_planner"]) {
      suite.report.reference_planner = text(node["reference_planner"], "report.reference_planner");
      bool known = false;
      for (const auto& p : suite.planners) known = known || p.name == suite.report.reference_planner;
      if (!known) {
        fail(node["reference_planner"], "report.reference_planner",
             "planner '" + suite.report.reference_planner + "' is not in the suite's planners");
      }
    }
    if (node["normalize_metric"])
      suite.report.normalize_metric = text(node["normalize_metric"], "report.normalize_metric");
    if (const YAML::Node t = node["at_times_s"]) {
      if (!t.IsSequence()) fail(t, "report.at_times_s", "expected a list of times [s]");
      for (std::size_t i = 0; i < t.size(); ++i) {
        suite.report.at_times_s.push_back(
            positive_real(t[i], "report.at_times_s[" + std::to_string(i) + "]"));
      }
    }
  }

  std::string source_;
  const PlannerRegistry& registry_;
};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

}  // namespace

const SuitePlanner* Suite::find_planner(const std::string& planner_name) const {
  for (const auto& p : planners) {
    if (p.name == planner_name) return &p;
  }
  return nullptr;
}

Suite load_suite_string(const std::string& yaml_text, const std::string& source_path,
                        const PlannerRegistry& registry) {
  return SuiteParser(source_path, registry).parse(yaml_text);
}

Suite load_suite(const std::string& path, const PlannerRegistry& registry) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "suite", "cannot open the suite file");
  std::stringstream text;
  text << in.rdbuf();
  return load_suite_string(text.str(), path, registry);
}

nlohmann::json suite_to_json(const Suite& suite) {
  nlohmann::json j;
  j["name"] = suite.name;
  j["description"] = suite.description;
  j["path"] = suite.path;
  j["scene"] = suite.scene_path;
  j["tasks"] = suite.tasks;
  j["runs"] = suite.runs;
  j["time_s"] = suite.time_s;
  j["seed"] = suite.seed;
  if (suite.cost) {
    j["cost"] = {{"path_metric",
                  suite.cost->path_metric == CostModel::PathMetric::kDuration ? "duration" : "joint_length"},
                 {"transition_cost", suite.cost->transition_cost}};
  }
  j["planners"] = nlohmann::json::array();
  for (const auto& p : suite.planners) {
    j["planners"].push_back({{"name", p.name},
                             {"family", p.family},
                             {"type", p.type},
                             {"params", p.params},
                             {"sweep", p.sweep},
                             {"runs", p.runs},
                             {"time_s", p.time_s},
                             {"tasks", p.tasks}});
  }
  j["published"] = nlohmann::json::array();
  for (const auto& v : suite.published) {
    j["published"].push_back({{"task", v.task},
                              {"planner", v.planner},
                              {"metric", v.metric},
                              {"at_time_s", optional_json(v.at_time_s)},
                              {"mean", optional_json(v.mean)},
                              {"sem", optional_json(v.sem)},
                              {"success_rate", optional_json(v.success_rate)},
                              {"runs", v.runs ? nlohmann::json(*v.runs) : nlohmann::json()},
                              {"source", v.source},
                              {"note", v.note}});
  }
  j["report"] = {{"metrics", suite.report.metrics},
                 {"reference_planner", suite.report.reference_planner},
                 {"normalize_metric", suite.report.normalize_metric},
                 {"at_times_s", suite.report.at_times_s}};
  return j;
}

PlannerParams params_for_run(const PlannerParams& params, int run) {
  PlannerParams out = params;
  for (auto& [key, value] : out) {
    for (std::size_t at = value.find("{run}"); at != std::string::npos; at = value.find("{run}", at))
      value.replace(at, 5, std::to_string(run));
  }
  return out;
}

std::uint64_t derive_seed(std::uint64_t base_seed, const std::string& suite, const std::string& task,
                          const std::string& planner, int k) {
  return Rng(base_seed)
      .stream(fnv1a(suite))
      .stream(fnv1a(task))
      .stream(fnv1a(planner))
      .stream(static_cast<std::uint64_t>(k))
      .seed();
}

}  // namespace foliate::bench
