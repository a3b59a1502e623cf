#include "cli/args.h"

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace zc::cli {

Args::Args(int argc, char **argv, const std::set<std::string> &valued,
           const std::set<std::string> &flags)
{
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            help_ = true;
            continue;
        }
        // The one short option: -o FILE (or -o=FILE) is the subcommand's --o or --output.
        if (a == "-o" || a.compare(0, 3, "-o=") == 0) {
            const std::string name = valued.count("o") ? "o" : "output";
            if (!valued.count(name))
                throw UsageError("unknown option -o");
            a = "--" + name + a.substr(2);
        }
        // -j N (-jN, -j=N) is --jobs, for the subcommands that run in parallel.
        if (a.compare(0, 2, "-j") == 0 && a.compare(0, 3, "-jo") != 0 && valued.count("jobs")) {
            std::string rest = a.substr(2);
            if (!rest.empty() && rest[0] == '=')
                rest = rest.substr(1);
            a = rest.empty() ? "--jobs" : "--jobs=" + rest;
        }
        if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
            std::string name = a.substr(2), value;
            bool inline_value = false;
            auto eq = name.find('=');
            if (eq != std::string::npos) {
                value = name.substr(eq + 1);
                name = name.substr(0, eq);
                inline_value = true;
            }
            if (flags.count(name)) {
                if (inline_value)
                    throw UsageError("option --" + name + " takes no value");
                flags_.insert(name);
            } else if (valued.count(name)) {
                if (!inline_value) {
                    if (i + 1 >= argc)
                        throw UsageError("option --" + name + " needs a value");
                    value = argv[++i];
                }
                values_[name] = value;
            } else {
                throw UsageError("unknown option --" + name);
            }
            continue;
        }
        positional_.push_back(a);
    }
}

void Args::no_positional() const
{
    if (!positional_.empty())
        throw UsageError("unexpected argument '" + positional_[0] + "'");
}

std::string Args::str(const std::string &name) const
{
    auto it = values_.find(name);
    if (it == values_.end())
        throw UsageError("missing required option --" + name);
    return it->second;
}

std::string Args::str(const std::string &name, const std::string &def) const
{
    auto it = values_.find(name);
    return it == values_.end() ? def : it->second;
}

double Args::real(const std::string &name) const
{
    auto v = parse_real(str(name));
    if (!v)
        throw UsageError("option --" + name + ": '" + str(name) + "' is not a finite number");
    return *v;
}

double Args::real(const std::string &name, double def) const
{
    return has(name) ? real(name) : def;
}

long Args::integer(const std::string &name) const
{
    auto v = parse_integer(str(name));
    if (!v)
        throw UsageError("option --" + name + ": '" + str(name) + "' is not an integer");
    return *v;
}

long Args::integer(const std::string &name, long def) const
{
    return has(name) ? integer(name) : def;
}

std::vector<std::string> Args::list(const std::string &name) const
{
    if (!has(name))
        return {};
    std::vector<std::string> out;
    for (auto &s : split(str(name), ','))
        if (!trim(s).empty())
            out.push_back(trim(s));
    return out;
}

std::vector<double> Args::reals(const std::string &name) const
{
    std::vector<double> out;
    for (auto &s : list(name)) {
        auto v = parse_real(s);
        if (!v)
            throw UsageError("option --" + name + ": '" + s + "' is not a finite number");
        out.push_back(*v);
    }
    return out;
}

std::optional<double> parse_real(std::string_view text)
{
    // Fast path (OBS.csv has tens of thousands of numbers): std::from_chars, without a copy
    // or the locale. It takes the value only when it is a normal double read from the whole
    // trimmed text, where it equals strtod's (both round correctly), or an exact zero; everything
    // else (a sign '+', hex, subnormals, underflow, overflow, junk) goes through strtod's rules below.
    {
        const char *b = text.data(), *e = b + text.size();
        while (b < e && (*b == ' ' || *b == '\t' || *b == '\r'))
            b++;
        while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r'))
            e--;
        double v = 0;
        const auto r = std::from_chars(b, e, v);
        if (b < e && r.ec == std::errc() && r.ptr == e) {
            if (std::isnormal(v))
                return v;
            // An exact zero (a planar target's Z column): only '0', '.' and a sign before the
            // exponent, so no underflow (1e-400) reads as zero here.
            bool zero = true;
            for (const char *c = b; c < e && *c != 'e' && *c != 'E'; c++)
                zero = zero && (*c == '0' || *c == '.' || *c == '-');
            if (v == 0 && zero)
                return v;
        }
    }
    std::string t = trim(std::string(text));
    if (t.empty())
        return std::nullopt;
    char *end = nullptr;
    errno = 0;
    double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v))
        return std::nullopt;
    return v;
}

std::string why_not_real(std::string_view text)
{
    std::string t = trim(std::string(text));
    if (t.empty())
        return "is empty";
    char *end = nullptr;
    errno = 0;
    double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size())
        return "is not a number";
    if (std::isnan(v))
        return "is not a number (NaN)";
    if (std::isinf(v) || (errno == ERANGE && std::fabs(v) > 1))
        return "is out of the range of a double (overflow)";
    if (errno == ERANGE)
        return "is too close to zero to be represented (underflow)";
    return "is a finite number";
}

std::optional<std::pair<int, int>> parse_size(const std::string &text)
{
    const auto parts = split(text, 'x');
    if (parts.size() != 2)
        return std::nullopt;
    const auto w = parse_integer(parts[0]), h = parse_integer(parts[1]);
    if (!w || !h || *w < 2 || *h < 2 || *w > 999999 || *h > 999999)
        return std::nullopt;
    return std::make_pair(int(*w), int(*h));
}

std::optional<long> parse_integer(const std::string &text)
{
    std::string t = trim(text);
    if (t.empty())
        return std::nullopt;
    char *end = nullptr;
    errno = 0;
    long v = std::strtol(t.c_str(), &end, 10);
    if (end != t.c_str() + t.size() || errno == ERANGE)
        return std::nullopt;
    return v;
}

std::vector<std::string> split(const std::string &text, char sep)
{
    std::vector<std::string> out;
    std::string cur;
    for (char c : text) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur.push_back(c);
        }
    }
    out.push_back(cur);
    return out;
}

std::string trim(const std::string &text)
{
    size_t b = text.find_first_not_of(" \t\r");
    if (b == std::string::npos)
        return "";
    size_t e = text.find_last_not_of(" \t\r");
    return text.substr(b, e - b + 1);
}

} // namespace zc::cli
