#include "jitter/jitter.h"

#include <cmath>
#include <map>

#include "cli/command.h"

namespace zc {

JitterStats frame_differences(const std::vector<std::vector<Observation>> &frames)
{
    if (frames.size() < 2)
        throw InputError("jitter analysis needs at least two frames");
    JitterStats st;
    std::vector<double> dx, dy;
    for (size_t k = 0; k + 1 < frames.size(); k++) {
        std::map<std::string, const Observation *> prev;
        for (const Observation &o : frames[k])
            prev[o.point] = &o;
        for (const Observation &o : frames[k + 1]) {
            auto it = prev.find(o.point);
            if (it == prev.end())
                continue;
            dx.push_back(o.x - it->second->x);
            dy.push_back(o.y - it->second->y);
        }
        st.pairs++;
    }
    if (dx.empty())
        throw InputError("no control point is seen in two consecutive frames");
    st.count = static_cast<int>(dx.size());
    auto stats = [](const std::vector<double> &d) {
        AxisStats a;
        for (double v : d) {
            a.mean += v;
            a.max = std::max(a.max, std::fabs(v));
        }
        a.mean /= d.size();
        for (double v : d)
            a.sigma += (v - a.mean) * (v - a.mean);
        a.sigma = d.size() > 1 ? std::sqrt(a.sigma / (d.size() - 1)) : 0;
        return a;
    };
    st.x = stats(dx);
    st.y = stats(dy);
    return st;
}

cv::Mat average_frames(const std::vector<cv::Mat> &frames, const std::vector<std::string> &names)
{
    if (frames.empty())
        throw InputError("no frames to average");
    cv::Mat sum = cv::Mat::zeros(frames[0].size(), CV_64F), f;
    for (size_t k = 0; k < frames.size(); k++) {
        const cv::Mat &m = frames[k];
        if (m.size() != frames[0].size() || m.type() != frames[0].type() || m.channels() != 1 ||
            (m.depth() != CV_8U && m.depth() != CV_16U))
            throw InputError(names[k] + ": frame differs from " + names[0] +
                             " in size or pixel type (averaging needs equal one-channel 8/16-bit frames)");
        m.convertTo(f, CV_64F, m.depth() == CV_8U ? 256.0 : 1.0);
        sum += f;
    }
    cv::Mat out;
    sum.convertTo(out, CV_16U, 1.0 / frames.size());
    return out;
}

} // namespace zc
