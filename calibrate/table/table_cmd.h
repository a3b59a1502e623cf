// `zoomcal table`: the subcommand's entry point (registered as "table" with
// ZC_REGISTER_COMMAND; declared here so tests can drive it without the zoomcal binary).
#pragma once

namespace zc::table {

// argv[0] is "table", argv[1] the action (build, lookup, info, check). Returns the exit status;
// throws zc::InputError (exit 1) or zc::UsageError (exit 2) as cli/command.h says.
int run_table_command(int argc, char **argv);

} // namespace zc::table
