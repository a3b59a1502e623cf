// Subcommand registry of the `zoomcal` host tool.
//
// Each subcommand lives in its own file and registers itself with ZC_REGISTER_COMMAND, so
// adding one never touches main.cpp. The zoomcal binary links every calibrate object
// directly (not through an archive), so every registrar runs.
//
// Exit codes (docs/architecture.md): 0 success, 1 bad input (message names the file and what is
// wrong), 2 usage error. Throw zc::InputError or zc::UsageError; main() maps them.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace zc {

// Bad input data: a file that cannot be read or holds something wrong. Exit status 1.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Bad command line. Exit status 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

namespace cli {

// argv[0] is the subcommand's name; returns the process exit status.
using CommandFn = int (*)(int argc, char **argv);

struct Command {
    const char *name;    // e.g. "table"
    const char *summary; // one line for `zoomcal --help`
    CommandFn run;
};

void register_command(const Command &command);
const std::vector<Command> &commands();

struct Registrar {
    explicit Registrar(const Command &command) { register_command(command); }
};

} // namespace cli
} // namespace zc

#define ZC_REGISTER_COMMAND(ident, name, summary, fn) \
    static const ::zc::cli::Registrar ident##_registrar(::zc::cli::Command{name, summary, fn})
