// The heap of a batch command (calibrate, grid, principal-point): set up once, at its start.
#pragma once

#include <cstddef>

namespace zc::cli {

// What prepare_batch_heap() did.
struct BatchHeap {
    std::size_t reserved = 0; // bytes added to the heap ahead of use (address space only)
    bool huge_pages = false;  // the kernel accepted transparent huge pages for them
    std::size_t padded = 0;   // bytes skipped so that the reserve's use starts on a 2 MiB boundary
};

// Prepares glibc's heap for a command that allocates and frees tens of megabytes in a fraction
// of a second, where the first touch of each fresh 4 KiB page (a page fault, ~10 us on a
// virtual machine) had become half of the command's time: `zoomcal calibrate` at 80 images
// took 5,500 faults for 150 ms. Freed memory stays in the heap and is used again (no trimming,
// blocks up to 32 MiB from the heap rather than from mmap), the main heap grows `reserve_bytes`
// (virtual address space) at a time, and the kernel is asked (madvise MADV_HUGEPAGE) to back
// that region with 2 MiB pages where transparent huge pages are enabled (always or madvise):
// one fault per 2 MiB. The heap's use then starts at the next 2 MiB boundary (the bytes below
// it, at most 2 MiB of address space, are kept allocated and never touched): a huge page needs
// a whole aligned 2 MiB, and the part of the reserve below the first boundary would otherwise
// take up to 512 small faults. Results do not depend on any of it. Best effort: where glibc or
// the kernel refuses a setting, the rest still applies; nothing is reported. Call once, before
// the command's work, on its main thread.
BatchHeap prepare_batch_heap(std::size_t reserve_bytes = std::size_t(64) << 20);

// The same for the calling thread's own malloc arena (glibc gives a thread other than the main
// one an arena of its own, 64 MiB of address space that the reserve above makes usable at once):
// the arena is advised for huge pages, its use starts at a 2 MiB boundary, and its first huge
// page is touched now. For the threads that work for a batch command (parallel_for's pool, a
// thread of the command's own), called when they start, so that this happens while the main
// thread still reads its input. Returns true when the arena was advised now or before; false
// (nothing done) before prepare_batch_heap(), for a thread that uses the main heap, or where the
// kernel refuses the advice. Finding the arena reads /proc/self/maps, once per arena.
bool prepare_thread_heap();

} // namespace zc::cli
