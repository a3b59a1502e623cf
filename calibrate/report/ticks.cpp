#include "report/ticks.h"

#include <cmath>
#include <cstdio>

#include "cli/command.h"

namespace zc::report {

Ticks nice_ticks(double lo, double hi, int max_ticks)
{
    if (!std::isfinite(lo) || !std::isfinite(hi))
        throw InputError("plot axis: the data range is not finite");
    if (max_ticks < 1)
        throw InputError("plot axis: at least one tick interval is needed");
    if (lo > hi)
        std::swap(lo, hi);
    if (hi - lo <= 1e-12 * std::max(std::fabs(lo), std::fabs(hi))) {
        const double w = lo == 0 ? 1 : 0.1 * std::fabs(lo);
        lo -= w;
        hi += w;
    }
    // The smallest 1-2-5 step that covers [lo, hi] in at most max_ticks intervals.
    const double raw = (hi - lo) / max_ticks;
    double power = std::pow(10.0, std::floor(std::log10(raw)));
    static const double mantissas[] = {1, 2, 5, 10};
    Ticks t;
    for (int pass = 0; pass < 2; pass++) {
        for (double m : mantissas) {
            const double step = m * power;
            const double a = std::floor(lo / step + 1e-9) * step, b = std::ceil(hi / step - 1e-9) * step;
            if ((b - a) / step <= max_ticks + 1e-9) {
                t.step = step;
                t.lo = a;
                t.hi = b;
                pass = 2;
                break;
            }
        }
        power *= 10; // rounding pushed every mantissa over: try the next decade
    }
    const int e = int(std::floor(std::log10(t.step) + 1e-9));
    t.decimals = e >= 0 ? 0 : std::min(15, -e);
    const int n = int(std::lround((t.hi - t.lo) / t.step));
    for (int k = 0; k <= n; k++) {
        double v = t.lo + k * t.step;
        if (std::fabs(v) < 1e-9 * t.step)
            v = 0;
        t.values.push_back(v);
    }
    return t;
}

std::string tick_label(double value, int decimals)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
    std::string s = buf;
    if (s.find_first_not_of("-0.") == std::string::npos)
        return decimals > 0 ? std::string("0.") + std::string(size_t(decimals), '0') : "0";
    return s;
}

} // namespace zc::report
