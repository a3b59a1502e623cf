#include "cli/heap.h"

#include <atomic>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <utility>
#include <vector>

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

namespace zc::cli {

namespace {

constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;

std::atomic<bool> g_batch{false};

// Blocks kept allocated for the rest of the process: the pads below a 2 MiB boundary (reachable
// from here, so a leak checker does not count them).
std::mutex g_mutex;
std::vector<void *> *g_pads = nullptr;                                     // under g_mutex
std::vector<std::pair<std::uintptr_t, std::uintptr_t>> *g_arenas = nullptr; // advised ranges, under g_mutex

void keep(void *pad)
{
    if (!g_pads)
        g_pads = new std::vector<void *>;
    g_pads->push_back(pad);
}

// A block of the heap's top from about `p` (where the next block from the top begins, to
// within a chunk header or two) to the next 2 MiB boundary at least 64 KiB above it, kept, so
// that the heap's later blocks start at the boundary. The allocation goes through a volatile
// pointer so the compiler cannot drop it. Returns the pad's size, 0 when none was made (the
// block came from elsewhere than the top: freed again).
std::size_t pad_to_boundary(std::uintptr_t p)
{
    const std::uintptr_t boundary = (p + (std::uintptr_t(64) << 10) + kHugePage - 1) & ~(kHugePage - 1);
    void *(*volatile allocate)(std::size_t) = std::malloc;
    void *pad = allocate(std::size_t(boundary - p));
    if (!pad)
        return 0;
    const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(pad);
    if (at < p || at - p > 4096) {
        std::free(pad);
        return 0;
    }
    keep(pad);
    return std::size_t(boundary - p);
}

// The anonymous private read-write mapping of /proc/self/maps that contains `address`, not the
// main heap, with the anonymous inaccessible mapping right after it if there is one (the rest of
// a glibc arena's heap, made writable as the arena grows): their range, or {0, 0}.
std::pair<std::uintptr_t, std::uintptr_t> arena_mapping(std::uintptr_t address)
{
    std::pair<std::uintptr_t, std::uintptr_t> found{0, 0};
    std::FILE *f = std::fopen("/proc/self/maps", "r");
    if (!f)
        return found;
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
        std::uintptr_t a = 0, b = 0;
        char perms[8] = {0};
        unsigned long long offset = 0, inode = 0;
        unsigned dev_major = 0, dev_minor = 0;
        int name_at = 0;
        if (std::sscanf(line, "%" SCNxPTR "-%" SCNxPTR " %7s %llx %x:%x %llu %n", &a, &b, perms, &offset,
                        &dev_major, &dev_minor, &inode, &name_at) < 7)
            continue;
        const char *name = line + name_at;
        const bool anonymous = inode == 0 && (name[0] == '\n' || name[0] == 0);
        if (found.second != 0) { // the mapping after the arena's
            if (a == found.second && anonymous && std::strncmp(perms, "---p", 4) == 0)
                found.second = b;
            break;
        }
        if (!(a <= address && address < b))
            continue;
        if (!anonymous || std::strncmp(perms, "rw-p", 4) != 0)
            break;
        found = {a, b};
    }
    std::fclose(f);
    return found;
}

} // namespace

BatchHeap prepare_batch_heap(std::size_t reserve_bytes)
{
    BatchHeap h;
    const std::size_t max_int = 1u << 30;
    mallopt(M_MMAP_THRESHOLD, 32 << 20); // glibc's largest; a fixed threshold also ends its sliding one
    mallopt(M_TRIM_THRESHOLD, int(max_int)); // never give memory back mid-command
    mallopt(M_TOP_PAD, int(reserve_bytes < max_int ? reserve_bytes : max_int));
    // Grow the heap now, by one block past its top (the call through a volatile pointer so the
    // compiler cannot drop it), and advise the new region. The block is the top's first: resized
    // in place, it becomes the pad to the first 2 MiB boundary of the region, or is freed.
    char *before = static_cast<char *>(sbrk(0));
    void *(*volatile allocate)(std::size_t) = std::malloc;
    void *block = allocate(std::size_t(1) << 20);
    char *after = static_cast<char *>(sbrk(0));
    if (before == reinterpret_cast<char *>(-1) || after == reinterpret_cast<char *>(-1) || !(after > before)) {
        std::free(block);
        return h;
    }
    const long page_size = sysconf(_SC_PAGESIZE);
    const std::uintptr_t page = page_size > 0 ? std::uintptr_t(page_size) : 4096;
    const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(before) + page - 1) & ~(page - 1);
    const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(after) & ~(page - 1);
    if (b <= a) {
        std::free(block);
        return h;
    }
    h.reserved = std::size_t(b - a);
#ifdef MADV_HUGEPAGE
    h.huge_pages = madvise(reinterpret_cast<void *>(a), b - a, MADV_HUGEPAGE) == 0;
#endif
    g_batch.store(true);
    const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(block);
    const std::uintptr_t boundary = (at + (std::uintptr_t(64) << 10) + kHugePage - 1) & ~(kHugePage - 1);
    void *pad = h.huge_pages && block ? std::realloc(block, std::size_t(boundary - at)) : nullptr;
    if (pad && reinterpret_cast<std::uintptr_t>(pad) == at) {
        std::lock_guard<std::mutex> lock(g_mutex);
        keep(pad);
        h.padded = std::size_t(boundary - at);
    } else {
        std::free(pad ? pad : block);
    }
    return h;
}

bool prepare_thread_heap()
{
    if (!g_batch.load())
        return false;
    void *(*volatile allocate)(std::size_t) = std::malloc;
    void *probe = allocate(64); // creates this thread's arena if it has none yet
    if (!probe)
        return false;
    const std::uintptr_t p = reinterpret_cast<std::uintptr_t>(probe);
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_arenas)
        for (const auto &r : *g_arenas)
            if (r.first <= p && p < r.second) {
                std::free(probe);
                return true; // an arena advised before (a thread that ended gave it to this one)
            }
    const auto range = arena_mapping(p);
    bool advised = false;
#ifdef MADV_HUGEPAGE
    advised = range.second > range.first &&
              madvise(reinterpret_cast<void *>(range.first), range.second - range.first, MADV_HUGEPAGE) == 0;
#endif
    if (!advised) {
        std::free(probe);
        return false;
    }
    if (!g_arenas)
        g_arenas = new std::vector<std::pair<std::uintptr_t, std::uintptr_t>>;
    g_arenas->push_back(range);
    // A fresh arena: the probe is its first block and the pad starts at or just after it.
    pad_to_boundary(p);
    std::free(probe);
    // The first huge page touched now (this thread's start), not in the middle of its first loop.
    if (char *first = static_cast<char *>(allocate(std::size_t(1) << 20))) {
        *static_cast<volatile char *>(first) = 0;
        std::free(first);
    }
    return true;
}

} // namespace zc::cli
