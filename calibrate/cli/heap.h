// The heap of a batch command (calibrate, grid, principal-point): set up once, at its start.
#pragma once

#include <cstddef>

namespace zc::cli {

// What prepare_batch_heap() did.
struct BatchHeap {
    std::size_t reserved = 0; // bytes added to the heap ahead of use (address space only)
    bool huge_pages = false;  // the kernel accepted transparent huge pages for them
};

// Prepares glibc's heap for a command that allocates and frees tens of megabytes in a fraction
// of a second, where the first touch of each fresh 4 KiB page (a page fault, ~10 us on a
// virtual machine) had become half of the command's time: `zoomcal calibrate` at 80 images
// took 5,500 faults for 150 ms. Freed memory stays in the heap and is used again (no trimming,
// blocks up to 32 MiB from the heap rather than from mmap), the main heap grows `reserve_bytes`
// (virtual address space) at a time, and the kernel is asked (madvise MADV_HUGEPAGE) to back that region with 2 MiB pages where transparent huge pages are
// enabled (always or madvise): one fault per 2 MiB. Results do not depend on it. Best effort:
// where glibc or the kernel refuses a setting, the rest still applies; nothing is reported.
// Call once, before the command's work, on its main thread.
BatchHeap prepare_batch_heap(std::size_t reserve_bytes = std::size_t(64) << 20);

} // namespace zc::cli
