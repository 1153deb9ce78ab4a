// Writes the inputs of the browser tests (tests/viewer/viewer_browser.test.mjs)
// into OUT_DIR:
//   regrasp_plan.json  a pick-and-place plan on scenes/regrasp.yaml, for
//                      `foliate view` to turn into regrasp.html;
//   dual_cell.html     the page of a two-arm hand-over plan in a test cell
//                      built in code (fixture_scenes.hpp), written through the
//                      library with the page template TEMPLATE;
//   tracked_plan.json  the robot of scenes/regrasp.yaml standing still while
//                      an extra obstacle (a sphere, the plan's
//                      obstacle_tracks) crosses the scene, for `foliate view`
//                      to turn into tracked.html.
// Usage: viewer_fixture OUT_DIR TEMPLATE
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "foliate/core/error.hpp"
#include "foliate/plan/plan_json.hpp"
#include "foliate/plan/view_export.hpp"
#include "foliate/scene/scene_loader.hpp"
#include "viewer/fixture_scenes.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: viewer_fixture OUT_DIR TEMPLATE\n";
    return 2;
  }
  const std::string out_dir = argv[1];
  const std::string template_path = argv[2];
  try {
    std::error_code ignored;
    std::filesystem::create_directories(out_dir, ignored);
    const foliate::Scene regrasp =
        foliate::load_scene(std::string(FOLIATE_SOURCE_DIR) + "/scenes/regrasp.yaml");
    foliate::write_plan_file(foliate::test::make_pick_place_plan(regrasp, "ch3-1", false),
                             out_dir + "/regrasp_plan.json");

    foliate::write_plan_file(foliate::test::make_tracked_plan(regrasp, "ch3-1"),
                             out_dir + "/tracked_plan.json");

    std::ifstream in(template_path, std::ios::binary);
    if (!in) throw foliate::InputError(template_path, "template", "cannot read (run scripts/build-viewer)");
    std::ostringstream page_template;
    page_template << in.rdbuf();
    const foliate::Scene dual = foliate::test::make_cell_scene(2);
    const foliate::Plan handover = foliate::test::make_pick_place_plan(dual, "", true);
    std::ofstream page(out_dir + "/dual_cell.html", std::ios::binary | std::ios::trunc);
    page << foliate::render_view_page(page_template.str(), template_path,
                                      foliate::make_view_bundle(dual, handover, "dual_cell (fixture)"));
    if (!page) throw foliate::InputError(out_dir + "/dual_cell.html", "output", "cannot write");
  } catch (const foliate::InputError& error) {
    std::cerr << "error: " << error.what() << "\n";
    return 2;
  }
  return 0;
}
