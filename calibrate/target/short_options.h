// `-o FILE` for the subcommands of this part: cli::Args knows only long options, so the
// short form is rewritten to `--o FILE` before parsing (the strings live in `storage`).
#pragma once

#include <string>
#include <vector>

namespace zc {

inline std::vector<char *> with_long_output_option(int argc, char **argv, std::vector<std::string> &storage)
{
    storage.assign(argv, argv + argc);
    std::vector<char *> out;
    for (std::string &s : storage) {
        if (s == "-o")
            s = "--o";
        out.push_back(s.data());
    }
    out.push_back(nullptr);
    return out;
}

} // namespace zc
