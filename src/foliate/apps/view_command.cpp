// `foliate view PLAN.json [--scene SCENE] -o PAGE.html`: writes one
// self-contained HTML page (viewer script, robot URDFs, scene and plan inside)
// that shows the plan in a browser opened from disk. docs/viewer.md.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "foliate/apps/cli_support.hpp"
#include "foliate/apps/commands.hpp"
#include "foliate/core/error.hpp"
#include "foliate/plan/plan_json.hpp"
#include "foliate/plan/view_export.hpp"
#include "foliate/scene/scene_loader.hpp"

namespace foliate::apps {
namespace {

namespace fs = std::filesystem;

struct ViewOptions {
  std::string plan_path;
  std::string scene_path;  // empty: found from the plan's scene name
  std::string output_path;
  std::string template_path;  // empty: the installed or built viewer template
  ViewSettings settings;
};

fs::path executable_dir() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : exe.parent_path();
}

bool is_file(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

// Where the page template may be: an explicit option, $FOLIATE_VIEWER_TEMPLATE,
// beside an installed binary, or the source tree's build (scripts/build-viewer).
std::vector<fs::path> template_candidates() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("FOLIATE_VIEWER_TEMPLATE"); env && *env) out.emplace_back(env);
  if (const fs::path dir = executable_dir(); !dir.empty()) {
    out.push_back(dir / ".." / "share" / "foliate" / "viewer" / "viewer.html");
  }
  out.push_back(fs::path(FOLIATE_SOURCE_DIR) / "viewer" / "dist" / "viewer.html");
  return out;
}

// Scene files a plan's scene name may refer to, most specific first.
std::vector<fs::path> scene_candidates(const std::string& plan_path, const std::string& scene) {
  std::vector<fs::path> out;
  if (scene.empty()) return out;
  const std::string file = fs::path(scene).has_extension() ? scene : scene + ".yaml";
  out.push_back(fs::path(plan_path).parent_path() / file);
  out.push_back(fs::path("scenes") / file);
  if (const fs::path dir = executable_dir(); !dir.empty()) {
    out.push_back(dir / ".." / "share" / "foliate" / "scenes" / file);
  }
  out.push_back(fs::path(FOLIATE_SOURCE_DIR) / "scenes" / file);
  return out;
}

std::string read_file(const fs::path& path, const std::string& field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), field, "cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int run_view(const ViewOptions& options) {
  const Plan plan = read_plan_file(options.plan_path);

  std::string scene_path = options.scene_path;
  if (scene_path.empty()) {
    for (const fs::path& candidate : scene_candidates(options.plan_path, plan.scene)) {
      if (is_file(candidate)) {
        scene_path = candidate.string();
        break;
      }
    }
    if (scene_path.empty()) {
      throw InputError(options.plan_path, "scene",
                       "scene '" + plan.scene +
                           "' not found beside the plan, in scenes/ or in the installed scenes; "
                           "pass --scene SCENE.yaml");
    }
  }
  const Scene scene = load_scene(scene_path);

  std::string template_path = options.template_path;
  if (template_path.empty()) {
    for (const fs::path& candidate : template_candidates()) {
      if (is_file(candidate)) {
        template_path = candidate.string();
        break;
      }
    }
    if (template_path.empty()) {
      throw InputError((fs::path(FOLIATE_SOURCE_DIR) / "viewer" / "dist" / "viewer.html").string(),
                       "template",
                       "viewer template not found: run scripts/build-viewer, or pass --template or set "
                       "FOLIATE_VIEWER_TEMPLATE");
    }
  }
  const std::string page_template = read_file(template_path, "template");

  const nlohmann::json bundle =
      make_view_bundle(scene, plan, options.plan_path, options.settings, plan.obstacle_tracks);
  const std::string page = render_view_page(page_template, template_path, bundle);

  std::ofstream out(options.output_path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(options.output_path, "output", "cannot write the file");
  out << page;
  out.close();
  if (!out) throw InputError(options.output_path, "output", "writing the file failed");
  std::cout << "wrote " << options.output_path << " (" << bundle["timeline"]["samples"].size() << " samples, "
            << plan.duration() << " s, " << bundle["transitions"].size() << " transitions)\n";
  return 0;
}

}  // namespace

void add_view_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ViewOptions>();
  CLI::App* command = app.add_subcommand(
      "view", "Write a self-contained HTML page that shows a plan in its scene (opens from disk, no server)");
  command->add_option("plan", options->plan_path, "Plan JSON file")->required();
  command->add_option("--scene", options->scene_path,
                      "Scene YAML file (default: the scene the plan names, beside the plan or in scenes/)");
  command->add_option("-o,--output", options->output_path, "HTML page to write")->required();
  command->add_option("--template", options->template_path,
                      "Viewer page template (default: installed, or viewer/dist/viewer.html)");
  command
      ->add_option("--max-joint-step", options->settings.max_joint_step,
                   "Largest coordinate change between exported samples [rad or m]")
      ->check(CLI::PositiveNumber);
  command->add_option("--max-samples", options->settings.max_samples, "Most samples in the page")
      ->check(CLI::Range(2, 1000000));
  command->callback([options, &exit_code] { exit_code = run_guarded([&] { return run_view(*options); }); });
}

}  // namespace foliate::apps
