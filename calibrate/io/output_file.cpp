// Atomic outputs: temporary sibling, checked writes, optional fsync, rename (output_file.h).
#include "io/output_file.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/command.h"

namespace zc::io {
namespace {

std::string folder_of(const std::string &path)
{
    const auto slash = path.find_last_of('/');
    if (slash == std::string::npos)
        return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string &path)
{
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string reason(int err) { return std::strerror(err); }

} // namespace

StagedOutput::StagedOutput(std::string path) : path_(std::move(path))
{
    if (path_.empty())
        throw InputError("output path is empty");
    if (path_.back() == '/')
        throw InputError(path_ + ": is a folder, expected a file name");
    struct stat st;
    if (::stat(path_.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode))
            throw InputError(path_ + ": is a folder, expected a file name");
        if (!S_ISREG(st.st_mode)) {
            // A device or pipe (/dev/stdout, /dev/full, a FIFO): nothing to rename over, so
            // write it directly; errors are still checked and reported.
            fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
            if (fd_ < 0)
                throw InputError(path_ + ": cannot open for writing: " + reason(errno));
            direct_ = true;
            return;
        }
    }
    // Through a symbolic link, the file it names is replaced, not the link.
    target_ = path_;
    if (char *real = ::realpath(path_.c_str(), nullptr)) {
        target_ = real;
        std::free(real);
    }
    const std::string folder = folder_of(target_);
    std::string templ = folder + "/." + base_of(target_) + ".tmp.XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    fd_ = ::mkstemp(buf.data());
    if (fd_ < 0)
        throw InputError(path_ + ": cannot write (folder '" + folder + "': " + reason(errno) + ")");
    tmp_.assign(buf.data());
    // mkstemp creates 0600; outputs get the usual permissions under the umask.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(fd_, 0666 & ~mask) != 0)
        fail("cannot set permissions: " + reason(errno));
}

StagedOutput::StagedOutput(StagedOutput &&other) noexcept
    : path_(std::move(other.path_)), target_(std::move(other.target_)), tmp_(std::move(other.tmp_)),
      fd_(other.fd_), direct_(other.direct_), committed_(other.committed_)
{
    other.fd_ = -1;
    other.tmp_.clear();
    other.committed_ = true;
}

StagedOutput::~StagedOutput()
{
    if (fd_ >= 0)
        ::close(fd_);
    if (!committed_ && !tmp_.empty())
        ::unlink(tmp_.c_str());
}

void StagedOutput::fail(const std::string &what)
{
    if (fd_ >= 0)
        ::close(fd_);
    fd_ = -1;
    if (!tmp_.empty())
        ::unlink(tmp_.c_str());
    tmp_.clear();
    committed_ = true; // nothing left to clean up
    if (direct_)
        throw InputError(path_ + ": " + what);
    throw InputError(path_ + ": " + what + " (previous content, if any, left unchanged)");
}

void StagedOutput::write(std::string_view bytes)
{
    if (fd_ < 0)
        throw InputError(path_ + ": write after commit or failure");
    const char *p = bytes.data();
    size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd_, p, left);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            fail("write error: " + reason(errno));
        }
        if (n == 0)
            fail("write error: no progress");
        p += n;
        left -= size_t(n);
    }
}

void StagedOutput::sync()
{
    if (fd_ < 0)
        throw InputError(path_ + ": sync after commit or failure");
    if (!direct_ && ::fdatasync(fd_) != 0)
        fail("fdatasync failed: " + reason(errno));
}

void StagedOutput::commit(bool durable)
{
    if (fd_ < 0)
        throw InputError(path_ + ": commit after commit or failure");
    if (durable && !direct_ && ::fsync(fd_) != 0)
        fail("fsync failed: " + reason(errno));
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {
        fd_ = -1;
        fail("write error on close: " + reason(errno));
    }
    if (direct_) {
        committed_ = true;
        return;
    }
    if (::rename(tmp_.c_str(), target_.c_str()) != 0)
        fail("cannot rename into place: " + reason(errno));
    committed_ = true;
    tmp_.clear();
    if (durable) {
        const int dfd = ::open(folder_of(target_).c_str(), O_RDONLY | O_DIRECTORY);
        if (dfd >= 0) {
            ::fsync(dfd); // best effort: some file systems refuse fsync on folders
            ::close(dfd);
        }
    }
}

void write_file_atomic(const std::string &path, std::string_view bytes, bool durable)
{
    StagedOutput out(path);
    out.write(bytes);
    out.commit(durable);
}

} // namespace zc::io
