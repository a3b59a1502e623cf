// C source for linking a table image into firmware (`zoomcal table build --emit-c OUT.c`).
//
// OUT.c defines
//   const unsigned char SYMBOL[N];   8-byte aligned, the .zct bytes (zc_table_open reads it in place)
//   const size_t SYMBOL_size;        N
// and OUT.h declares them (C and C++). Firmware does
//   zc_table t; zc_table_open(&t, SYMBOL, SYMBOL_size);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace zc::table {

struct EmittedC {
    std::string source; // OUT.c
    std::string header; // OUT.h
};

// `symbol`: a C identifier; `header_name`: the file name OUT.c includes ("kth-table10.h");
// `provenance`: copied into a comment. Throws std::invalid_argument for a bad symbol.
EmittedC emit_c(const std::vector<uint8_t> &image, const std::string &symbol,
                const std::string &header_name, const std::string &provenance);

// Whether `symbol` is a C identifier emit_c accepts ([A-Za-z_][A-Za-z0-9_]*, not empty).
bool valid_symbol(const std::string &symbol);

// The default symbol for an output path: "zc_table_" + its stem with every character outside
// [A-Za-z0-9_] replaced by '_' ("tables/kth-table10.c" -> "zc_table_kth_table10").
std::string default_symbol(const std::string &path);

// The header path that goes with an OUT.c path: the same path ending in ".h".
std::string header_path_for(const std::string &c_path);

} // namespace zc::table
