#pragma once
// Subcommands of the `foliate` command, one file each. Every add_* function
// registers its subcommand on `app` and sets `exit_code` when it runs.
// Exit codes: 0 success, 1 expected failure (no plan in time, invalid plan,
// a failed execution),
// 2 bad input (the message "error: FILE[:LINE]: FIELD: REASON" on stderr).
#include <CLI/CLI.hpp>

namespace foliate::apps {

void add_check_command(CLI::App& app, int& exit_code);
void add_plan_command(CLI::App& app, int& exit_code);
void add_validate_command(CLI::App& app, int& exit_code);
void add_view_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);
void add_report_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);

}  // namespace foliate::apps
