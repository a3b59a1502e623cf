#include "adjust/from_observations.h"

#include <map>

namespace zc::adjust {

Problem problem_from_observations(const std::vector<Observation> &obs, const std::string &source, double r0)
{
    Problem p;
    p.source = source;
    p.r0 = r0;
    std::map<std::string, size_t> index;
    for (const Observation &o : obs) {
        auto it = index.find(o.image);
        if (it == index.end()) {
            it = index.emplace(o.image, p.images.size()).first;
            p.images.push_back({o.image, {}});
        }
        ImagePoint pt;
        pt.X << o.X, o.Y, o.Z;
        pt.x << o.x, o.y;
        pt.weight = o.sigma > 0 ? 1 / (o.sigma * o.sigma) : 1;
        pt.point = o.point;
        pt.line = o.line;
        p.images[it->second].points.push_back(pt);
    }
    return p;
}

} // namespace zc::adjust
