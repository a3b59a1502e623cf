// Tick marks for plot axes: "nice" values (1, 2 or 5 times a power of ten) covering a data
// range, as the axes of every zoomcal figure use them (gnuplot is told the ticks explicitly, so
// the figures' axes end on a tick and their labels carry just the decimals the step needs).
#pragma once

#include <string>
#include <vector>

namespace zc::report {

struct Ticks {
    double lo = 0, hi = 1;      // the axis range: the first and last tick, enclosing the data
    double step = 1;            // between ticks, 1, 2 or 5 x 10^k (and > 0)
    int decimals = 0;           // decimals a label needs to show `step` exactly (0..15)
    std::vector<double> values; // lo, lo + step, ..., hi (2..max_ticks + 1 values)
};

// Ticks for data in [lo, hi] (any order; equal values are widened to +-1 % of their magnitude,
// or +-1 around 0), with at most `max_ticks` intervals (>= 1; about max_ticks / 2 at least).
// Throws zc::InputError for a non-finite bound or max_ticks < 1.
Ticks nice_ticks(double lo, double hi, int max_ticks = 6);

// A tick label: `value` with `decimals` decimals, "-0" written "0"; with more than 5 decimals
// an integer times a power of ten ("15e-9"). Units are the caller's.
std::string tick_label(double value, int decimals);

} // namespace zc::report
