// PP.yaml's principal point, read with a strict line reader (principal_point_file.h).
#include "io/principal_point_file.h"

#include <cmath>
#include <map>
#include <sstream>

#include "cli/args.h"
#include "cli/command.h"
#include "io/observations.h"

namespace zc::io {

PrincipalPointFile read_principal_point_file(const std::string &path)
{
    const std::string text = read_text_file(path);
    std::map<std::string, double> values;
    std::istringstream in(text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
        n++;
        if (line.empty() || line[0] == ' ' || line[0] == '-' || line[0] == '%' || line[0] == '#')
            continue; // nested entries, document markers, comments
        const auto colon = line.find(':');
        if (colon == std::string::npos)
            continue;
        const std::string key = line.substr(0, colon);
        if (key != "x0" && key != "y0" && key != "sigma_x0" && key != "sigma_y0")
            continue;
        const auto v = cli::parse_real(cli::trim(line.substr(colon + 1)));
        if (!v)
            throw InputError(path + ":" + std::to_string(n) + ": " + key + " is not a finite number");
        if (!values.emplace(key, *v).second)
            throw InputError(path + ":" + std::to_string(n) + ": " + key + " given twice");
    }
    for (const char *k : {"x0", "y0"})
        if (!values.count(k))
            throw InputError(path + ": no '" + k + ":' line (expected the output of zoomcal principal-point)");
    PrincipalPointFile pp;
    pp.x0 = values["x0"];
    pp.y0 = values["y0"];
    pp.sigma_x0 = values.count("sigma_x0") ? values["sigma_x0"] : 0;
    pp.sigma_y0 = values.count("sigma_y0") ? values["sigma_y0"] : 0;
    return pp;
}

} // namespace zc::io
