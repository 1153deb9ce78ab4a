#include "foliate/control/controller_spec.hpp"

#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string_view>
#include <utility>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {

using nlohmann::json;

std::string number_text(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

struct ParameterField {
  const char* name;
  double ControllerParameters::*member;
  bool zero_allowed;  // >= 0 instead of > 0
};

// Every parameter, in the order of the struct (and of the JSON object).
constexpr ParameterField kParameterFields[] = {
    {"gain", &ControllerParameters::gain, false},
    {"damping_ratio", &ControllerParameters::damping_ratio, false},
    {"control_weight", &ControllerParameters::control_weight, false},
    {"zero_velocity_weight", &ControllerParameters::zero_velocity_weight, true},
    {"slack_weight", &ControllerParameters::slack_weight, false},
    {"fallback_weight", &ControllerParameters::fallback_weight, false},
    {"tolerance", &ControllerParameters::tolerance, false},
    {"velocity_tolerance", &ControllerParameters::velocity_tolerance, false},
    {"timeout", &ControllerParameters::timeout, false},
    {"rate_hz", &ControllerParameters::rate_hz, false},
    {"simulation_rate_hz", &ControllerParameters::simulation_rate_hz, false},
};

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    throw InputError(source_, field, reason);
  }

  void only_keys(const json& object, const std::string& path,
                 std::initializer_list<std::string_view> keys) const {
    for (auto it = object.begin(); it != object.end(); ++it) {
      bool known = false;
      for (std::string_view k : keys) known = known || it.key() == k;
      if (!known) {
        std::string list;
        for (std::string_view k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(join(path, it.key()), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  double number(const json& value, const std::string& field) const {
    if (!value.is_number()) fail(field, "expected a number, got " + value.dump());
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(field, "not finite");
    return x;
  }

  std::string string(const json& value, const std::string& field) const {
    if (!value.is_string()) fail(field, "expected a string, got " + value.dump());
    return value.get<std::string>();
  }

 private:
  const std::string& source_;
};

}  // namespace

const char* to_string(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kModeChange:
      return "mode_change";
    case ControllerKind::kJointTarget:
      return "joint_target";
  }
  return "?";
}

double ControllerParameters::damping() const { return 2.0 * damping_ratio * std::sqrt(gain); }

void check_parameters(const ControllerParameters& parameters, const std::string& source) {
  for (const ParameterField& f : kParameterFields) {
    const double x = parameters.*(f.member);
    const bool ok = std::isfinite(x) && (f.zero_allowed ? x >= 0.0 : x > 0.0);
    if (!ok) {
      throw InputError(
          source, std::string("parameters.") + f.name,
          std::string("must be finite and ") + (f.zero_allowed ? ">= 0" : "> 0") + ", got " + number_text(x));
    }
  }
}

ControllerSpec ControllerSpec::mode_change(std::string mode, std::string target_mode, int alternative,
                                           const ControllerParameters& parameters) {
  ControllerSpec spec;
  spec.kind = ControllerKind::kModeChange;
  spec.mode = std::move(mode);
  spec.target_mode = std::move(target_mode);
  spec.alternative = alternative;
  spec.parameters = parameters;
  return spec;
}

ControllerSpec ControllerSpec::joint_target(std::string mode, VecX target,
                                            const ControllerParameters& parameters) {
  ControllerSpec spec;
  spec.kind = ControllerKind::kJointTarget;
  spec.mode = std::move(mode);
  spec.target = std::move(target);
  spec.parameters = parameters;
  return spec;
}

json controller_spec_to_json(const ControllerSpec& spec) {
  json parameters = json::object();
  for (const ParameterField& f : kParameterFields) parameters[f.name] = spec.parameters.*(f.member);
  json out{{"kind", to_string(spec.kind)}, {"mode", spec.mode}};
  if (spec.kind == ControllerKind::kModeChange) {
    out["target_mode"] = spec.target_mode;
    if (spec.alternative >= 0) out["alternative"] = spec.alternative;
  } else {
    json target = json::array();
    for (Eigen::Index i = 0; i < spec.target.size(); ++i) target.push_back(spec.target[i]);
    out["target"] = std::move(target);
  }
  out["parameters"] = std::move(parameters);
  return out;
}

ControllerSpec controller_spec_from_json(const json& value, const std::string& source,
                                         const std::string& path) {
  const Reader r(source);
  if (!value.is_object())
    r.fail(path.empty() ? "<controller>" : path, "expected an object, got " + value.dump());
  auto member = [&](const char* key) -> const json& {
    const auto it = value.find(key);
    if (it == value.end()) r.fail(join(path, key), "missing");
    return *it;
  };
  ControllerSpec spec;
  const std::string kind = r.string(member("kind"), join(path, "kind"));
  if (kind == "mode_change") {
    spec.kind = ControllerKind::kModeChange;
    r.only_keys(value, path, {"kind", "mode", "target_mode", "alternative", "parameters"});
  } else if (kind == "joint_target") {
    spec.kind = ControllerKind::kJointTarget;
    r.only_keys(value, path, {"kind", "mode", "target", "parameters"});
  } else {
    r.fail(join(path, "kind"), "unknown controller kind '" + kind + "' (mode_change, joint_target)");
  }
  spec.mode = r.string(member("mode"), join(path, "mode"));
  if (spec.mode.empty()) r.fail(join(path, "mode"), "empty mode name");
  if (spec.kind == ControllerKind::kModeChange) {
    spec.target_mode = r.string(member("target_mode"), join(path, "target_mode"));
    if (spec.target_mode.empty()) r.fail(join(path, "target_mode"), "empty mode name");
    if (const auto it = value.find("alternative"); it != value.end()) {
      const std::string field = join(path, "alternative");
      if (!it->is_number_integer() || it->get<long long>() < 0 || it->get<long long>() > 1'000'000) {
        r.fail(field, "expected a non-negative integer, got " + it->dump());
      }
      spec.alternative = it->get<int>();
    }
  } else {
    const json& target = member("target");
    const std::string field = join(path, "target");
    if (!target.is_array() || target.empty()) r.fail(field, "expected a non-empty array of numbers");
    spec.target.resize(static_cast<Eigen::Index>(target.size()));
    for (std::size_t i = 0; i < target.size(); ++i) {
      spec.target[static_cast<Eigen::Index>(i)] = r.number(target[i], field + "[" + std::to_string(i) + "]");
    }
  }
  if (const auto it = value.find("parameters"); it != value.end()) {
    const std::string base = join(path, "parameters");
    if (!it->is_object()) r.fail(base, "expected an object, got " + it->dump());
    for (auto p = it->begin(); p != it->end(); ++p) {
      const ParameterField* field = nullptr;
      for (const ParameterField& f : kParameterFields) {
        if (p.key() == f.name) field = &f;
      }
      if (field == nullptr) {
        std::string list;
        for (const ParameterField& f : kParameterFields)
          list += (list.empty() ? "" : ", ") + std::string(f.name);
        r.fail(base + "." + p.key(), "unknown parameter (expected one of: " + list + ")");
      }
      spec.parameters.*(field->member) = r.number(p.value(), base + "." + p.key());
    }
    try {
      check_parameters(spec.parameters, source);
    } catch (const InputError& e) {
      throw InputError(source, join(path, e.field()), e.reason());
    }
  }
  return spec;
}

}  // namespace foliate
