#include "adjust/from_observations.h"

#include <string_view>
#include <unordered_map>

namespace zc::adjust {

Problem problem_from_observations(const std::vector<Observation> &obs, const std::string &source, double r0)
{
    Problem p;
    p.source = source;
    p.r0 = r0;
    // Images in the order of their first observation; each image's points in file order.
    std::unordered_map<std::string_view, size_t> index;
    std::vector<size_t> image_of(obs.size()), count;
    for (size_t k = 0; k < obs.size(); k++) {
        auto it = index.find(obs[k].image);
        if (it == index.end()) {
            it = index.emplace(obs[k].image, p.images.size()).first;
            p.images.push_back({obs[k].image, {}});
            count.push_back(0);
        }
        image_of[k] = it->second;
        count[it->second]++;
    }
    for (size_t j = 0; j < p.images.size(); j++)
        p.images[j].points.reserve(count[j]);
    for (size_t k = 0; k < obs.size(); k++) {
        const Observation &o = obs[k];
        ImagePoint pt;
        pt.X << o.X, o.Y, o.Z;
        pt.x << o.x, o.y;
        pt.weight = o.sigma > 0 ? 1 / (o.sigma * o.sigma) : 1;
        pt.point = o.point;
        pt.line = o.line;
        p.images[image_of[k]].points.push_back(std::move(pt));
    }
    return p;
}

} // namespace zc::adjust
