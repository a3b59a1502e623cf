// Outputs that are never lost: every file zoomcal writes goes through here.
//
// A file is written to a temporary sibling in the target's folder (".NAME.tmp.XXXXXX"), checked
// after every write and after close, fsynced when `durable` (results of a long run), and renamed
// over the target only when complete. A failure at any step removes the temporary and throws
// zc::InputError naming the target and the system's reason (exit status 1), so the previous
// content of the target stays byte-identical. A target that is a device or a pipe (/dev/stdout,
// /dev/full) is written directly, with every error still checked.
//
// Several outputs of one command (a table and its C source, say) are staged with StagedOutput
// and committed together at the end, after every option was validated: either all of them are
// renamed into place, or none is touched.
#pragma once

#include <string>
#include <string_view>

namespace zc::io {

// A file being written: bytes go to the temporary, commit() renames it over `path`.
// Destroying an uncommitted StagedOutput removes the temporary and leaves `path` alone.
class StagedOutput {
  public:
    // Creates the temporary in the folder of `path`. Throws InputError when it cannot.
    explicit StagedOutput(std::string path);
    StagedOutput(const StagedOutput &) = delete;
    StagedOutput &operator=(const StagedOutput &) = delete;
    StagedOutput(StagedOutput &&other) noexcept;
    StagedOutput &operator=(StagedOutput &&) = delete;
    ~StagedOutput();

    // Appends bytes; throws InputError (with `path` named) on any write error (disk full,
    // file-size limit, I/O error).
    void write(std::string_view bytes);
    // Flushes what was written so far to the disk (fdatasync), for a durable output written in
    // parts while other work goes on: commit(true) then has only the rest to flush. Nothing for
    // a device or pipe. Throws InputError (the temporary removed) on failure.
    void sync();
    // Flushes, optionally fsyncs (file and folder), closes and renames into place. Throws
    // InputError on failure, after removing the temporary.
    void commit(bool durable = false);

    const std::string &path() const { return path_; }
    // True for a device or pipe, written in place: what is written there cannot be taken back.
    bool direct() const { return direct_; }

  private:
    void fail(const std::string &what);
    std::string path_;   // as given, for messages
    std::string target_; // the regular file replaced (symbolic links resolved)
    std::string tmp_;
    int fd_ = -1;
    bool direct_ = false; // a device or pipe, written in place
    bool committed_ = false;
};

// The whole of `bytes` as the new content of `path`, atomically (see above).
void write_file_atomic(const std::string &path, std::string_view bytes, bool durable = false);

} // namespace zc::io
