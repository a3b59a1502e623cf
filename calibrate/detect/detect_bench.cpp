#include "detect/detect_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>

#include "cli/command.h"

namespace zc {

double face_view_angle(const Target &t, int face, const Vec3 &X, const Camera &cam)
{
    const Face &f = t.faces[face];
    const double N[3] = {f.U[1] * f.V[2] - f.U[2] * f.V[1], f.U[2] * f.V[0] - f.U[0] * f.V[2],
                         f.U[0] * f.V[1] - f.U[1] * f.V[0]};
    const double d[3] = {cam.pose.tx - X[0], cam.pose.ty - X[1], cam.pose.tz - X[2]};
    double dot = N[0] * d[0] + N[1] * d[1] + N[2] * d[2];
    double len = std::sqrt((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * (N[0] * N[0] + N[1] * N[1] + N[2] * N[2]));
    return std::acos(std::clamp(dot / std::max(len, 1e-300), -1.0, 1.0)) * 180 / M_PI;
}

IdentificationStats run_identification(const Target &target, const SceneSpec &spec, const RenderOptions &opt,
                                       int count, const DetectOptions &dopt, double max_face_angle)
{
    IdentificationStats st;
    double se = 0, ms = 0, cpu = 0;
    for (const Scene &s : render_scenes(target, spec, opt, count)) {
        st.images++;
        std::map<std::string, Observation> truth;
        for (const Observation &o : s.truth)
            truth[o.point] = o;
        std::map<std::string, bool> eligible;
        for (const Observation &o : inside_windows(s.truth, s.camera, 15)) {
            const ControlPoint &p = target.points[target.find(o.point)];
            if (face_view_angle(target, p.face, p.X, s.camera) <= max_face_angle)
                eligible[o.point] = true;
        }
        st.eligible += static_cast<int>(eligible.size());
        Detection det;
        auto t0 = std::chrono::steady_clock::now();
        std::clock_t c0 = std::clock();
        try {
            det = detect_target(s.image, target, "scene", dopt);
        } catch (const InputError &e) {
            if (st.images_failed++ == 0)
                st.first_failure = e.what();
        }
        ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        cpu += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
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
    st.cpu_ms_per_image = st.images > 0 ? cpu / st.images : 0;
    return st;
}

} // namespace zc
