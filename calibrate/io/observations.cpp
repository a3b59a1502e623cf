#include "io/observations.h"

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "cli/args.h"
#include "cli/command.h"

namespace zc {

static const char *const kColumns[] = {"image", "point", "X", "Y", "Z", "x", "y", "sigma"};

std::string read_text_file(const std::string &path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw InputError(path + ": cannot open for reading");
    std::ostringstream ss;
    ss << f.rdbuf();
    if (f.bad())
        throw InputError(path + ": read error");
    return ss.str();
}

std::vector<Observation> parse_observations(const std::string &text, const std::string &source)
{
    std::vector<Observation> out;
    std::istringstream in(text);
    std::string raw;
    int lineno = 0;
    size_t ncols = 0;
    std::set<std::pair<std::string, std::string>> seen;
    while (std::getline(in, raw)) {
        lineno++;
        std::string line = cli::trim(raw);
        if (line.empty() || line[0] == '#')
            continue;
        auto fields = cli::split(line, ',');
        for (auto &f : fields)
            f = cli::trim(f);
        if (ncols == 0) {
            if (fields.size() != 7 && fields.size() != 8)
                throw InputError(source + ":" + std::to_string(lineno) +
                                 ": header must be image,point,X,Y,Z,x,y[,sigma]");
            for (size_t c = 0; c < fields.size(); c++)
                if (fields[c] != kColumns[c])
                    throw InputError(source + ":" + std::to_string(lineno) + ": header column " +
                                     std::to_string(c + 1) + " is '" + fields[c] + "', expected '" +
                                     kColumns[c] + "'");
            ncols = fields.size();
            continue;
        }
        if (fields.size() != ncols)
            throw InputError(source + ":" + std::to_string(lineno) + ": " +
                             std::to_string(fields.size()) + " fields, expected " +
                             std::to_string(ncols));
        Observation o;
        o.line = lineno;
        o.image = fields[0];
        o.point = fields[1];
        if (o.image.empty() || o.point.empty())
            throw InputError(source + ":" + std::to_string(lineno) + ": empty " +
                             (o.image.empty() ? "image" : "point"));
        double *dst[5] = {&o.X, &o.Y, &o.Z, &o.x, &o.y};
        for (int c = 0; c < 5; c++) {
            auto v = cli::parse_real(fields[2 + c]);
            if (!v)
                throw InputError(source + ":" + std::to_string(lineno) + ": column '" +
                                 kColumns[2 + c] + "': '" + fields[2 + c] +
                                 "' is not a finite number");
            *dst[c] = *v;
        }
        if (ncols == 8 && !fields[7].empty()) {
            auto v = cli::parse_real(fields[7]);
            if (!v || !(*v > 0))
                throw InputError(source + ":" + std::to_string(lineno) + ": column 'sigma': '" +
                                 fields[7] + "' is not a positive finite number");
            o.sigma = *v;
        }
        if (!seen.insert({o.image, o.point}).second)
            throw InputError(source + ":" + std::to_string(lineno) + ": point '" + o.point +
                             "' appears twice in image '" + o.image + "'");
        out.push_back(std::move(o));
    }
    if (ncols == 0)
        throw InputError(source + ": no header line (expected image,point,X,Y,Z,x,y[,sigma])");
    return out;
}

std::vector<Observation> read_observations(const std::string &path)
{
    return parse_observations(read_text_file(path), path);
}

std::string format_observations(const std::vector<Observation> &obs)
{
    bool with_sigma = false;
    for (const auto &o : obs)
        with_sigma = with_sigma || o.sigma > 0;
    std::string s = with_sigma ? "image,point,X,Y,Z,x,y,sigma\n" : "image,point,X,Y,Z,x,y\n";
    char buf[256];
    for (const auto &o : obs) {
        std::snprintf(buf, sizeof buf, ",%.17g,%.17g,%.17g,%.17g,%.17g", o.X, o.Y, o.Z, o.x, o.y);
        s += o.image + "," + o.point + buf;
        if (with_sigma) {
            if (o.sigma > 0) {
                std::snprintf(buf, sizeof buf, ",%.6g", o.sigma);
                s += buf;
            } else {
                s += ",";
            }
        }
        s += "\n";
    }
    return s;
}

void write_observations(const std::string &path, const std::vector<Observation> &obs)
{
    std::ofstream f(path, std::ios::binary);
    if (!f)
        throw InputError(path + ": cannot open for writing");
    f << format_observations(obs);
    if (!f)
        throw InputError(path + ": write error");
}

} // namespace zc
