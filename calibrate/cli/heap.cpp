#include "cli/heap.h"

#include <cstdint>
#include <cstdlib>

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

namespace zc::cli {

BatchHeap prepare_batch_heap(std::size_t reserve_bytes)
{
    BatchHeap h;
    const std::size_t max_int = 1u << 30;
    mallopt(M_MMAP_THRESHOLD, 32 << 20); // glibc's largest; a fixed threshold also ends its sliding one
    mallopt(M_TRIM_THRESHOLD, int(max_int)); // never give memory back mid-command
    mallopt(M_TOP_PAD, int(reserve_bytes < max_int ? reserve_bytes : max_int));
    // Grow the heap now, by one block past its top (the call through a volatile pointer so the
    // compiler cannot drop the malloc/free pair), and advise the new region.
    char *before = static_cast<char *>(sbrk(0));
    void *(*volatile allocate)(std::size_t) = std::malloc;
    void *block = allocate(std::size_t(1) << 20);
    char *after = static_cast<char *>(sbrk(0));
    std::free(block);
    if (before == reinterpret_cast<char *>(-1) || after == reinterpret_cast<char *>(-1) || !(after > before))
        return h;
    const long page_size = sysconf(_SC_PAGESIZE);
    const std::uintptr_t page = page_size > 0 ? std::uintptr_t(page_size) : 4096;
    const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(before) + page - 1) & ~(page - 1);
    const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(after) & ~(page - 1);
    if (b <= a)
        return h;
    h.reserved = std::size_t(b - a);
#ifdef MADV_HUGEPAGE
    h.huge_pages = madvise(reinterpret_cast<void *>(a), b - a, MADV_HUGEPAGE) == 0;
#endif
    return h;
}

} // namespace zc::cli
