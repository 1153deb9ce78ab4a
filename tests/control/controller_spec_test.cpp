// Controller specifications: the seed's defaults, JSON round trips, bad
// JSON and bad specs against the generated graph of scenes/regrasp.yaml,
// each an InputError that names its field.
#include "foliate/control/controller_spec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "control_test_support.hpp"
#include "foliate/control/controller.hpp"
#include "foliate/core/error.hpp"

namespace foliate {
namespace {

using nlohmann::json;
using testing::shipped_graph;

constexpr const char* kPlaced = "cube@lower_table/bottom";
constexpr const char* kGrasped = "cube@hand/top";
constexpr const char* kUpper = "cube@upper_table/bottom";

// The field of the InputError `f` throws ("" when it throws none).
template <typename F>
std::string error_field(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.field();
  }
  return "";
}

TEST(ControllerSpec, DefaultsAreTheSeeds) {
  const ControllerParameters p;
  EXPECT_EQ(p.gain, 20.0);
  EXPECT_EQ(p.damping_ratio, 1.1);
  EXPECT_DOUBLE_EQ(p.damping(), 2.0 * 1.1 * std::sqrt(20.0));
  EXPECT_EQ(p.control_weight, 1e-3);
  EXPECT_EQ(p.zero_velocity_weight, 1e-3);
  EXPECT_EQ(p.slack_weight, 1.0);
  EXPECT_EQ(p.timeout, 10.0);
  EXPECT_EQ(p.rate_hz, 200.0);
  EXPECT_EQ(p.simulation_rate_hz, 40.0);
  EXPECT_GE(p.fallback_weight, 1e3);
  EXPECT_NO_THROW(check_parameters(p, "test"));
}

TEST(ControllerSpec, JsonRoundTrip) {
  ControllerParameters p;
  p.gain = 12.5;
  p.tolerance = 2e-3;
  p.zero_velocity_weight = 0.0;
  const ControllerSpec a = ControllerSpec::mode_change(kPlaced, kGrasped, 2, p);
  const json ja = controller_spec_to_json(a);
  EXPECT_EQ(ja.at("kind"), "mode_change");
  EXPECT_EQ(ja.at("alternative"), 2);
  EXPECT_EQ(ja.at("parameters").size(), 11u);  // every parameter is written
  const ControllerSpec ra = controller_spec_from_json(json::parse(ja.dump()), "a.json");
  EXPECT_EQ(ra.kind, ControllerKind::kModeChange);
  EXPECT_EQ(ra.mode, kPlaced);
  EXPECT_EQ(ra.target_mode, kGrasped);
  EXPECT_EQ(ra.alternative, 2);
  EXPECT_EQ(ra.parameters.gain, 12.5);
  EXPECT_EQ(ra.parameters.tolerance, 2e-3);
  EXPECT_EQ(ra.parameters.zero_velocity_weight, 0.0);
  EXPECT_EQ(ra.parameters.damping_ratio, 1.1);
  EXPECT_EQ(controller_spec_to_json(ra), ja);

  VecX target(7);
  target << 0.1, -0.2, 0.3, -1.0, 0.5, 1.0 / 3.0, std::nextafter(1.0, 2.0);
  const ControllerSpec b = ControllerSpec::joint_target(kPlaced, target);
  const json jb = controller_spec_to_json(b);
  EXPECT_FALSE(jb.contains("target_mode"));
  EXPECT_FALSE(jb.contains("alternative"));
  const ControllerSpec rb = controller_spec_from_json(json::parse(jb.dump()), "b.json");
  EXPECT_EQ(rb.kind, ControllerKind::kJointTarget);
  EXPECT_EQ(rb.target, target);  // bit for bit
  EXPECT_EQ(rb.alternative, -1);

  // Parameters may be left out: the defaults.
  const ControllerSpec c = controller_spec_from_json(
      json{{"kind", "mode_change"}, {"mode", kGrasped}, {"target_mode", kUpper}}, "c.json");
  EXPECT_EQ(c.parameters.gain, 20.0);
  EXPECT_EQ(c.alternative, -1);
}

TEST(ControllerSpec, BadJsonNamesTheField) {
  const json good{{"kind", "mode_change"}, {"mode", kPlaced}, {"target_mode", kGrasped}, {"alternative", 0}};
  auto with = [&](const std::string& key, const json& value) {
    json j = good;
    j[key] = value;
    return j;
  };
  auto read = [](const json& j) {
    return [j] { controller_spec_from_json(j, "spec.json", "controllers[3]"); };
  };
  EXPECT_EQ(error_field(read(good)), "");
  EXPECT_EQ(error_field(read(json::array())), "controllers[3]");
  EXPECT_EQ(error_field(read(with("kind", "teleport"))), "controllers[3].kind");
  EXPECT_EQ(error_field(read(with("kind", 3))), "controllers[3].kind");
  EXPECT_EQ(error_field(read(with("mode", ""))), "controllers[3].mode");
  EXPECT_EQ(error_field(read(with("mode", 1))), "controllers[3].mode");
  EXPECT_EQ(error_field(read(with("alternative", -1))), "controllers[3].alternative");
  EXPECT_EQ(error_field(read(with("alternative", 1.5))), "controllers[3].alternative");
  EXPECT_EQ(error_field(read(with("target", json::array({1.0})))),
            "controllers[3].target");  // unknown key here
  EXPECT_EQ(error_field(read(with("speed", 1))), "controllers[3].speed");
  EXPECT_EQ(error_field(read(with("parameters", json{{"gain", -1.0}}))), "controllers[3].parameters.gain");
  EXPECT_EQ(error_field(read(with("parameters", json{{"gain", "high"}}))), "controllers[3].parameters.gain");
  EXPECT_EQ(error_field(read(with("parameters", json{{"timeout", 0.0}}))),
            "controllers[3].parameters.timeout");
  EXPECT_EQ(error_field(read(with("parameters", json{{"stiffness", 1.0}}))),
            "controllers[3].parameters.stiffness");
  EXPECT_EQ(error_field(read(with("parameters", 5))), "controllers[3].parameters");
  json missing = good;
  missing.erase("target_mode");
  EXPECT_EQ(error_field(read(missing)), "controllers[3].target_mode");

  const json target{{"kind", "joint_target"}, {"mode", kPlaced}, {"target", {0.0, 0.1}}};
  EXPECT_EQ(error_field(read(target)), "");
  json t1 = target;
  t1["target"] = json::array();
  EXPECT_EQ(error_field(read(t1)), "controllers[3].target");
  t1["target"] = json::array({0.0, "x"});
  EXPECT_EQ(error_field(read(t1)), "controllers[3].target[1]");
  json t2 = target;
  t2["target_mode"] = kGrasped;
  EXPECT_EQ(error_field(read(t2)), "controllers[3].target_mode");
  // The top level has no path prefix.
  EXPECT_EQ(error_field([&] { controller_spec_from_json(with("kind", "x"), "spec.json"); }), "kind");
}

TEST(ControllerSpec, ParametersOutOfRange) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::pair<double ControllerParameters::*, const char*> fields[] = {
      {&ControllerParameters::gain, "parameters.gain"},
      {&ControllerParameters::damping_ratio, "parameters.damping_ratio"},
      {&ControllerParameters::control_weight, "parameters.control_weight"},
      {&ControllerParameters::slack_weight, "parameters.slack_weight"},
      {&ControllerParameters::fallback_weight, "parameters.fallback_weight"},
      {&ControllerParameters::tolerance, "parameters.tolerance"},
      {&ControllerParameters::velocity_tolerance, "parameters.velocity_tolerance"},
      {&ControllerParameters::timeout, "parameters.timeout"},
      {&ControllerParameters::rate_hz, "parameters.rate_hz"},
      {&ControllerParameters::simulation_rate_hz, "parameters.simulation_rate_hz"},
  };
  for (const auto& [member, name] : fields) {
    for (double bad : {0.0, -1.0, nan, inf}) {
      ControllerParameters p;
      p.*member = bad;
      EXPECT_EQ(error_field([&] { check_parameters(p, "x"); }), name) << bad;
    }
  }
  ControllerParameters p;
  p.zero_velocity_weight = 0.0;  // allowed: no damping rows
  EXPECT_NO_THROW(check_parameters(p, "x"));
  p.zero_velocity_weight = -1e-3;
  EXPECT_EQ(error_field([&] { check_parameters(p, "x"); }), "parameters.zero_velocity_weight");
}

TEST(ControllerSpec, ResolvedAgainstTheGraph) {
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  const Controller grasp(graph, ControllerSpec::mode_change(kPlaced, kGrasped, 1));
  EXPECT_EQ(grasp.mode(), graph.mode_index(kPlaced));
  EXPECT_EQ(grasp.target_mode(), graph.mode_index(kGrasped));
  ASSERT_NE(grasp.target_rows(), nullptr);
  EXPECT_EQ(grasp.target_rows()->constraints().size(), 1u);
  EXPECT_EQ(grasp.target_rows()->constraints()[0].name(), "grasp.hand.cube.top@-90deg");
  EXPECT_EQ(grasp.safety_rows().constraints().size(), graph.shared().size());
  EXPECT_EQ(grasp.controls(), 7);
  EXPECT_TRUE(grasp.box_bounds());
  EXPECT_DOUBLE_EQ(grasp.damping(), 2.0 * 1.1 * std::sqrt(20.0));

  const Controller place(graph, ControllerSpec::mode_change(kGrasped, kUpper));
  ASSERT_NE(place.target_rows(), nullptr);
  EXPECT_EQ(place.target_rows()->constraints()[0].name(), "placement.cube.bottom@upper_table");

  VecX q = VecX::Zero(7);
  const Controller hold(graph, ControllerSpec::joint_target(kGrasped, q));
  EXPECT_EQ(hold.target_rows(), nullptr);
  EXPECT_EQ(hold.target_mode(), -1);
  EXPECT_EQ(hold.joint_target(), q);

  // The spec comes out as it went in.
  EXPECT_EQ(controller_spec_to_json(grasp.spec()),
            controller_spec_to_json(ControllerSpec::mode_change(kPlaced, kGrasped, 1)));
}

TEST(ControllerSpec, BadSpecsNameTheField) {
  const ConstraintGraph& graph = shipped_graph("regrasp.yaml");
  auto build = [&](const ControllerSpec& spec) {
    return [&graph, spec] { Controller c(graph, spec, "seq.json"); };
  };
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change("cube@moon/bottom", kGrasped, 0))), "mode");
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, "cube@hand/sideways", 0))), "target_mode");
  // Two placements are not neighbours (no mode change puts an object from
  // one surface onto another).
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, kUpper))), "target_mode");
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, kPlaced))), "target_mode");
  // The grasp through the resting face is blocked in the generated graph.
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, "cube@hand/bottom", 0))), "target_mode");
  // Four quarter turns: an alternative in 0..3 is needed.
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, kGrasped))), "alternative");
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, kGrasped, 4))), "alternative");
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kGrasped, kUpper, 0))), "alternative");
  ControllerParameters bad;
  bad.damping_ratio = -1.0;
  EXPECT_EQ(error_field(build(ControllerSpec::mode_change(kPlaced, kGrasped, 0, bad))),
            "parameters.damping_ratio");

  const Scene& scene = graph.scene();
  EXPECT_EQ(error_field(build(ControllerSpec::joint_target(kPlaced, VecX::Zero(6)))), "target");
  VecX outside = VecX::Zero(7);
  outside[3] = scene.model.upper_limits()[3] + 0.01;
  EXPECT_EQ(error_field(build(ControllerSpec::joint_target(kPlaced, outside))), "target[3]");
  VecX nan = VecX::Zero(7);
  nan[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_field(build(ControllerSpec::joint_target(kPlaced, nan))), "target[5]");
  ControllerSpec with_target_mode = ControllerSpec::joint_target(kPlaced, VecX::Zero(7));
  with_target_mode.target_mode = kGrasped;
  EXPECT_EQ(error_field(build(with_target_mode)), "target_mode");

  try {
    Controller c(graph, ControllerSpec::mode_change(kPlaced, kUpper), "seq.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "seq.json");
    EXPECT_NE(e.reason().find("not a neighbour"), std::string::npos) << e.reason();
    EXPECT_NE(e.reason().find(kGrasped), std::string::npos) << e.reason();  // lists the neighbours
  }
}

}  // namespace
}  // namespace foliate
