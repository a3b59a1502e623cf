#include "cli/command.h"

namespace zc::cli {

// Function-local static: registrars in other translation units may run before any global
// of this file is constructed.
static std::vector<Command> &registry()
{
    static std::vector<Command> r;
    return r;
}

void register_command(const Command &command) { registry().push_back(command); }

const std::vector<Command> &commands() { return registry(); }

} // namespace zc::cli
