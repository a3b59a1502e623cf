// A small command-line parser shared by the subcommands: `--name value`, `--name=value`,
// boolean `--flag`, positional arguments, the short option `-o FILE` (`-o=FILE`),
// which means `--o` when the subcommand has that option, else `--output`, and `-j N` (`-jN`),
// which means `--jobs` where the subcommand has it. Unknown options and missing or malformed
// values throw zc::UsageError naming the option.
#pragma once

#include <map>
#include <optional>
#include <utility>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "cli/command.h"

namespace zc::cli {

class Args {
  public:
    // `valued`: options that take a value; `flags`: boolean options. Both without "--".
    // argv[0] (the subcommand name) is skipped; `--help`/`-h` sets help().
    Args(int argc, char **argv, const std::set<std::string> &valued,
         const std::set<std::string> &flags = {});

    bool help() const { return help_; }
    bool flag(const std::string &name) const { return flags_.count(name) != 0; }
    bool has(const std::string &name) const { return values_.count(name) != 0; }
    const std::vector<std::string> &positional() const { return positional_; }
    // For commands that take no positional argument: UsageError naming the first one given.
    void no_positional() const;

    std::string str(const std::string &name) const;                       // required
    std::string str(const std::string &name, const std::string &def) const; // optional
    double real(const std::string &name) const;                           // required, finite
    double real(const std::string &name, double def) const;
    long integer(const std::string &name) const;
    long integer(const std::string &name, long def) const;
    // Comma-separated list ("a,b,c"); empty when absent.
    std::vector<std::string> list(const std::string &name) const;
    std::vector<double> reals(const std::string &name) const;

  private:
    bool help_ = false;
    std::map<std::string, std::string> values_;
    std::set<std::string> flags_;
    std::vector<std::string> positional_;
};

// Parses a whole string as a finite double; nullopt if it is not one.
std::optional<double> parse_real(std::string_view text);
// Why parse_real refuses `text`, for messages: "is empty", "is not a number", "is not a number
// (NaN)", "is out of the range of a double (overflow)", "is too close to zero ... (underflow)".
std::string why_not_real(std::string_view text);
// Parses a whole string as a base-10 integer; nullopt if it is not one.
std::optional<long> parse_integer(const std::string &text);
// An image size "WIDTHxHEIGHT" in pixels, integers 2 .. 999999 each; nullopt otherwise.
std::optional<std::pair<int, int>> parse_size(const std::string &text);
// Splits on a separator, keeping empty fields.
std::vector<std::string> split(const std::string &text, char sep);
// Removes leading and trailing blanks (space, tab, CR).
std::string trim(const std::string &text);

} // namespace zc::cli
