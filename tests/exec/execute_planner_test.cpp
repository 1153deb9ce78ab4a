// The bench planner `execute`: parameters (defaults, ranges, files), a
// run with the random sphere on ch4-1 (a plan that is the log, the
// executor's statistics with the sphere's draws), the same seed giving the
// same run, and the registry the command line uses.
#include "foliate/exec/execute_planner.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "exec_test_support.hpp"
#include "foliate/core/error.hpp"

namespace foliate {
namespace {

PlannerParams sphere_params() {
  return {{"controllers", "bench/suites/data/ch4-1-pick-place.json"},
          {"disturbances", "bench/suites/data/ch4-sphere-disturbances.yaml"},
          {"random_sphere", "arm"},
          {"aim_time_min", "0.2"},
          {"aim_time_max", "0.3"},
          {"dwell_max", "0.5"}};
}

std::string param_error(const PlannerParams& params) {
  try {
    ExecutePlanner::from_params(params);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "--param");
    return e.field();
  }
  return "no error";
}

TEST(ExecutePlanner, ParametersAreChecked) {
  auto planner = ExecutePlanner::from_params(sphere_params());
  const auto& s = dynamic_cast<ExecutePlanner&>(*planner).settings();
  // Relative to the working directory, else to the source tree.
  EXPECT_TRUE(std::filesystem::equivalent(s.controllers, testing::kSequencePath)) << s.controllers;
  EXPECT_DOUBLE_EQ(s.executor.rate_hz, 200.0);
  EXPECT_FALSE(s.sphere_cross);
  EXPECT_EQ(planner->name(), "execute");

  EXPECT_EQ(param_error({}), "controllers");
  EXPECT_EQ(param_error({{"controllers", "no/such/file.json"}}), "controllers");
  PlannerParams p = sphere_params();
  p["sphere_speed"] = "1";
  EXPECT_EQ(param_error(p), "sphere_speed");  // unknown key
  p = sphere_params();
  p["sphere_speed_min"] = "-0.1";
  EXPECT_EQ(param_error(p), "sphere_speed_min");
  p = sphere_params();
  p.erase("disturbances");
  EXPECT_EQ(param_error(p), "random_sphere");  // a sphere of no template
  p = sphere_params();
  p["sphere_path"] = "zigzag";
  EXPECT_EQ(param_error(p), "sphere_path");
  p = sphere_params();
  p["aim_time_max"] = "0.1";
  EXPECT_EQ(param_error(p), "aim_time_max");
  p = sphere_params();
  p["rate"] = "0";
  EXPECT_EQ(param_error(p), "rate");
  p = sphere_params();
  p["disturbances"] = "no/such/file.yaml";
  EXPECT_EQ(param_error(p), "disturbances");
}

TEST(ExecutePlanner, RandomSphereRunIsTheLogAndRepeatsWithItsSeed) {
  auto first = ExecutePlanner::from_params(sphere_params());
  auto second = ExecutePlanner::from_params(sphere_params());
  Rng rng_a(11), rng_b(11);
  const Problem& problem = testing::ch4_1_problem();
  const PlannerResult a = first->solve(problem, Termination::never(), rng_a, {});
  const PlannerResult b = second->solve(problem, Termination::never(), rng_b, {});
  ASSERT_TRUE(a.plan);
  const nlohmann::json& s = a.stats;
  for (const char* key :
       {"success", "collisions", "limit_violations", "min_distance_m", "min_sphere_distance_m", "fallbacks",
        "sphere_speed_mps", "sphere_aim_time_s", "sphere_start", "nominal_duration_s"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_EQ(s["limit_violations"], 0);
  EXPECT_EQ(a.status == PlanStatus::kSolved, s["success"].get<bool>());
  // Aimed at the gripper during the first fifth to third of the nominal run.
  const double t = s["sphere_aim_time_s"], nominal = s["nominal_duration_s"];
  EXPECT_GE(t, 0.2 * nominal - 1e-9);
  EXPECT_LE(t, 0.3 * nominal + 1e-9);
  EXPECT_EQ(s["sphere_aim_link"], "left_grasp_frame");
  EXPECT_TRUE(s.contains("sphere_path_clearance_m"));
  EXPECT_GE(s["min_sphere_distance_m"].get<double>(), 0.02 - 1e-6);
  ASSERT_EQ(a.plan->obstacle_tracks.size(), 1u);
  EXPECT_EQ(a.plan->obstacle_tracks[0].name, "arm");
  EXPECT_EQ(s["sphere_radius_m"], 0.08);
  EXPECT_EQ(a.plan->stats, s);
  // The same seed, the same run.
  ASSERT_TRUE(b.plan);
  EXPECT_EQ(a.stats, b.stats);
  EXPECT_EQ(a.plan->duration(), b.plan->duration());
  // Another seed, another sphere.
  Rng rng_c(12);
  const PlannerResult c =
      ExecutePlanner::from_params(sphere_params())->solve(problem, Termination::never(), rng_c, {});
  EXPECT_NE(c.stats["sphere_start"], a.stats["sphere_start"]);
}

TEST(ExecutePlanner, TemplateWithoutTheRandomSphereIsAnInputError) {
  PlannerParams p = sphere_params();
  p["random_sphere"] = "hand";
  Rng rng(1);
  try {
    ExecutePlanner::from_params(p)->solve(testing::ch4_1_problem(), Termination::never(), rng, {});
    ADD_FAILURE() << "no error for a sphere the template lacks";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("ch4-sphere-disturbances.yaml"), std::string::npos) << e.what();
    EXPECT_EQ(e.field(), "spheres");
  }
}

TEST(ExecutePlanner, RegistryHoldsTheBuiltinsAndExecute) {
  const PlannerRegistry& registry = execution_planners();
  std::vector<std::string> names;
  for (const auto& [name, description] : registry.list()) names.push_back(name);
  for (const auto& [name, description] : PlannerRegistry::builtin().list()) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
  EXPECT_NE(std::find(names.begin(), names.end(), "execute"), names.end());
  EXPECT_NO_THROW(registry.make("execute", sphere_params()));
}

}  // namespace
}  // namespace foliate
