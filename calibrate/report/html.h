// The report as one self-contained HTML file: inline SVG figures (no scripts, no network, no
// other files), a header with what was calibrated, from which files, when, by which version and
// the figures that matter, and a print style (one figure per page break at most).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "report/figures.h"

namespace zc::report {

struct ReportInputs {
    std::optional<Result> result;                 // --result
    std::optional<std::vector<Observation>> observations;
    std::string observations_path;
    std::optional<table::Grid> grid;              // --grid
    std::optional<TableInput> table;              // --table
    std::optional<PrincipalPointResult> pp;       // --principal-point
    std::optional<std::vector<Observation>> zoom_observations;
    std::string zoom_observations_path;
    std::string title;                            // of the page; empty: derived
    std::string date;                             // when, UTC text; empty: now
};

struct Report {
    std::string html;
    int figures = 0;                 // rendered figures
    std::vector<std::string> keys;   // their keys, in order
    std::vector<std::string> notes;  // what could not be drawn, and why
};

// Draws every figure the inputs allow (gnuplot) and assembles the page. Throws zc::UsageError
// when neither a result nor a grid is given, zc::InputError for gnuplot missing or failing and
// for inconsistent inputs.
Report build_report(const ReportInputs &in);

// Text for HTML: & < > " escaped.
std::string html_escape(const std::string &text);

} // namespace zc::report
