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
        const double w = lo == 0 ? 1 : 0.01 * std::fabs(lo);
        lo -= w;
        hi += w;
    }
    // The smallest 1-2-5 step that covers [lo, hi] in at most max_ticks intervals.
    const double raw = (hi - lo) / max_ticks;
    double power = std::pow(10.0, std::floor(std::log10(raw)));
    static const double mantissas[] = {1, 2, 5, 10};
    Ticks t;
    bool found = false;
    // A range across 0 needs at least two intervals whatever the step: allowed after a decade.
    for (int pass = 0; pass < 40 && !found; pass++, power *= 10) {
        const int limit = pass >= 2 ? std::max(max_ticks, 2) : max_ticks;
        for (double m : mantissas) {
            const double step = m * power;
            double a = std::floor(lo / step + 1e-9) * step, b = std::ceil(hi / step - 1e-9) * step;
            if (a > lo) // rounding of a large offset: never leave data outside
                a -= step;
            if (b < hi)
                b += step;
            if ((b - a) / step <= limit + 1e-6) {
                t.step = step;
                t.lo = a;
                t.hi = b;
                found = true;
                break;
            }
        }
    }
    if (!found)
        throw InputError("plot axis: no tick step found for the range");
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
    if (decimals > 5) {
        // Small steps: an integer times 10^-decimals ("15e-9"), not a row of zeros.
        const long long k = std::llround(value * std::pow(10.0, decimals));
        if (k == 0)
            return "0";
        std::snprintf(buf, sizeof buf, "%llde-%d", k, decimals);
        return buf;
    }
    std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
    std::string s = buf;
    if (s.find_first_not_of("-0.") == std::string::npos)
        return decimals > 0 ? std::string("0.") + std::string(size_t(decimals), '0') : "0";
    return s;
}

} // namespace zc::report
