# Viewer tests (docs/viewer.md). viewer_fixture writes a regrasp plan, a
# plan with a moving extra obstacle and a two-arm page; `foliate view` turns
# the plans into pages; node's test runner
# drives both pages in headless Debian Chromium (playwright-core from
# viewer/node_modules, installed by scripts/build-viewer). Screenshots and
# pages stay in ${PROJECT_BINARY_DIR}/test-artifacts/viewer.
add_executable(viewer_fixture viewer_fixture.cpp)
target_link_libraries(viewer_fixture PRIVATE foliate::foliate foliate_warnings foliate_sanitizers)
target_include_directories(viewer_fixture PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(viewer_fixture PRIVATE FOLIATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(viewer_artifacts ${PROJECT_BINARY_DIR}/test-artifacts/viewer)
set(viewer_template ${PROJECT_SOURCE_DIR}/viewer/dist/viewer.html)

add_test(NAME viewer.fixture COMMAND viewer_fixture ${viewer_artifacts} ${viewer_template})
set_tests_properties(viewer.fixture PROPERTIES FIXTURES_SETUP viewer_inputs LABELS "viewer")

add_test(NAME viewer.page
  COMMAND foliate_cli view ${viewer_artifacts}/regrasp_plan.json --scene ${PROJECT_SOURCE_DIR}/scenes/regrasp.yaml
          --template ${viewer_template} -o ${viewer_artifacts}/regrasp.html)
set_tests_properties(viewer.page PROPERTIES FIXTURES_REQUIRED viewer_inputs FIXTURES_SETUP viewer_pages LABELS "viewer")

# A plan with an extra obstacle track (the moving sphere of an execution log).
add_test(NAME viewer.tracked_page
  COMMAND foliate_cli view ${viewer_artifacts}/tracked_plan.json --scene ${PROJECT_SOURCE_DIR}/scenes/regrasp.yaml
          --template ${viewer_template} -o ${viewer_artifacts}/tracked.html)
set_tests_properties(viewer.tracked_page PROPERTIES FIXTURES_REQUIRED viewer_inputs FIXTURES_SETUP viewer_pages
  LABELS "viewer")

# A plan from the real planner (the `reach` motion task: no transitions); the
# scene is found from the plan's scene name.
add_test(NAME viewer.reach_plan
  COMMAND foliate_cli plan ${PROJECT_SOURCE_DIR}/scenes/regrasp.yaml --task reach --planner motion --time 1 --seed 1
          -o ${viewer_artifacts}/reach_plan.json)
set_tests_properties(viewer.reach_plan PROPERTIES FIXTURES_REQUIRED viewer_inputs FIXTURES_SETUP viewer_reach_plan
  LABELS "viewer")
add_test(NAME viewer.reach_page
  COMMAND foliate_cli view ${viewer_artifacts}/reach_plan.json --template ${viewer_template}
          -o ${viewer_artifacts}/reach.html)
set_tests_properties(viewer.reach_page PROPERTIES FIXTURES_REQUIRED viewer_reach_plan FIXTURES_SETUP viewer_pages
  LABELS "viewer")

add_test(NAME viewer.cli_errors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_cli_errors.sh $<TARGET_FILE:foliate_cli> ${viewer_artifacts} ${PROJECT_SOURCE_DIR})
set_tests_properties(viewer.cli_errors PROPERTIES FIXTURES_REQUIRED viewer_inputs LABELS "viewer")

find_program(FOLIATE_NODE node)
if(FOLIATE_NODE)
  add_test(NAME viewer.timeline COMMAND ${FOLIATE_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/timeline.test.mjs)
  set_tests_properties(viewer.timeline PROPERTIES LABELS "viewer")
  add_test(NAME viewer.browser COMMAND ${FOLIATE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_browser.test.mjs)
  set_tests_properties(viewer.browser PROPERTIES
    FIXTURES_REQUIRED "viewer_inputs;viewer_reach_plan;viewer_pages"
    ENVIRONMENT "FOLIATE_VIEWER_ARTIFACTS=${viewer_artifacts}"
    TIMEOUT 300
    LABELS "viewer;browser")
else()
  message(WARNING "node not found: the viewer's node and browser tests are not registered (scripts/install-deps)")
endif()
