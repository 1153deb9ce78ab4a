// The `foliate` command: check scenes, plan, validate, view, benchmark, run.
#include <iostream>

#include "foliate/apps/cli_support.hpp"
#include "foliate/apps/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"foliate: optimal planning and control for industrial manipulation"};
  app.require_subcommand(1);
  int exit_code = 0;
  foliate::apps::add_check_command(app, exit_code);
  foliate::apps::add_plan_command(app, exit_code);
  foliate::apps::add_validate_command(app, exit_code);
  foliate::apps::add_view_command(app, exit_code);
  foliate::apps::add_bench_command(app, exit_code);
  foliate::apps::add_report_command(app, exit_code);
  foliate::apps::add_run_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors are bad input too: exit 2 (help and version exit 0).
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return exit_code;
}
