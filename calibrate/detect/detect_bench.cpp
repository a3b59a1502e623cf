#include "detect/detect_bench.h"

#include <chrono>
#include <cmath>
#include <map>

#include "cli/command.h"

namespace zc {

IdentificationStats run_identification(const Target &target, const SceneSpec &spec, const RenderOptions &opt,
                                       int count, const DetectOptions &dopt)
{
    IdentificationStats st;
    double se = 0, ms = 0;
    for (const Scene &s : render_scenes(target, spec, opt, count)) {
        st.images++;
        std::map<std::string, Observation> truth;
        for (const Observation &o : s.truth)
            truth[o.point] = o;
        std::map<std::string, bool> eligible;
        for (const Observation &o : inside_windows(s.truth, s.camera, 15))
            eligible[o.point] = true;
        st.eligible += static_cast<int>(eligible.size());
        Detection det;
        auto t0 = std::chrono::steady_clock::now();
        try {
            det = detect_target(s.image, target, "scene", dopt);
        } catch (const InputError &e) {
            if (st.images_failed++ == 0)
                st.first_failure = e.what();
        }
        ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        for (const Observation &o : det.points) {
            auto it = truth.find(o.point);
            double e = it == truth.end() ? 1e9 : std::hypot(o.x - it->second.x, o.y - it->second.y);
            if (e > 0.5) {
                st.misidentified++;
                continue;
            }
            if (eligible.count(o.point))
                st.identified++;
            else
                st.extra++;
            se += e * e;
            st.max_error = std::max(st.max_error, e);
        }
    }
    int ok = st.identified + st.extra;
    st.rms = ok > 0 ? std::sqrt(se / ok) : 0;
    st.ms_per_image = st.images > 0 ? ms / st.images : 0;
    return st;
}

} // namespace zc
