// A table image held in 8-byte aligned memory and opened with lib's zc_table_open: how the
// host reads a .zct (from a file or from the builder) before looking anything up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "zoomcal/table.h"

namespace zc::table {

class TableImage {
  public:
    // Copies `bytes` and opens them; throws zc::InputError "<name>: not a valid zoomcal table:
    // <reason>" when zc_table_open refuses them.
    TableImage(const void *bytes, size_t size, const std::string &name);
    explicit TableImage(const std::vector<uint8_t> &bytes, const std::string &name = "table")
        : TableImage(bytes.data(), bytes.size(), name)
    {
    }
    // Reads and opens a .zct file (InputError naming the path).
    static TableImage read(const std::string &path);

    TableImage(const TableImage &) = delete; // the view points into storage_
    TableImage &operator=(const TableImage &) = delete;
    TableImage(TableImage &&other) noexcept;

    const zc_table &table() const { return table_; }
    const zc_table *operator->() const { return &table_; }

  private:
    std::vector<double> storage_;
    zc_table table_{};
};

} // namespace zc::table
