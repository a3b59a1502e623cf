#include "table/table_image.h"

#include <cstring>

#include "cli/command.h"
#include "io/observations.h"
#include "zoomcal/status.h"

namespace zc::table {

TableImage::TableImage(const void *bytes, size_t size, const std::string &name)
    : storage_(size / sizeof(double) + 1, 0.0)
{
    if (size)
        std::memcpy(storage_.data(), bytes, size);
    const int rc = zc_table_open(&table_, storage_.data(), size);
    if (rc != ZC_OK)
        throw InputError(name + ": not a valid zoomcal table: " + zc_status_str(rc));
}

TableImage TableImage::read(const std::string &path)
{
    const std::string bytes = read_text_file(path);
    return TableImage(bytes.data(), bytes.size(), path);
}

// A moved vector keeps its buffer, so the view stays valid.
TableImage::TableImage(TableImage &&other) noexcept
    : storage_(std::move(other.storage_)), table_(other.table_)
{
}

} // namespace zc::table
