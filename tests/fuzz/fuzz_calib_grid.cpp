// libFuzzer harness for the two CSV readers of the zoom pipeline: GRID.csv (table/grid.h,
// read by `zoomcal table build`) and the capture manifest as `zoomcal grid` reads it
// (zoom/zoom_grid.h). Any bytes must give a result or a zc::InputError, never a crash, a
// hang or another exception; an accepted grid must also build a table that lib opens.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/limits.h"
#include "table/builder.h"
#include "table/grid.h"
#include "zoom/zoom_grid.h"
#include "zoomcal/zoomcal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const std::string text(reinterpret_cast<const char *>(data), size);
    // The limits in force, lowered so that inputs of the fuzzer's size reach them.
    zc::io::InputLimits &lim = zc::io::input_limits();
    lim.max_line_bytes = 512;
    lim.max_records = 300;
    lim.max_grid_nodes = 200;
    try {
        zc::table::Grid grid = zc::table::to_grid(zc::table::parse_grid_csv(text, "fuzz.csv"));
        if (grid.nz() * grid.nf() <= 64) { // keep each input fast
            zc::table::BuildOptions opt;
            opt.date = "fuzz";
            zc::table::BuiltTable t = zc::table::build_table(grid, opt);
            zc_table tab;
            if (zc_table_open(&tab, t.image.data(), t.image.size()) != ZC_OK)
                std::abort(); // the builder wrote a table lib refuses
        }
    } catch (const zc::InputError &) {
    }
    try {
        std::vector<zc::zoom::Capture> caps = zc::zoom::parse_manifest(text, "captures.csv");
        for (const auto &c : caps)
            if (c.file.empty() || c.line < 2)
                std::abort();
    } catch (const zc::InputError &) {
    }
    return 0;
}
